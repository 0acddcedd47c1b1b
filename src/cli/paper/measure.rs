//! Reading one finished run at one of its sample steps into the rules' view of it
//! (`study::rules::Outcome`): the damage of its two faces and its edge slice from the grids of that
//! frame of `frames.bin`, the ball's state, the energy budget and the onsets from the samples up to it.
//!
//! Every card reads its runs this way, at their last frame or at a reading's step, so a run read at t
//! gives the same numbers whether it ended at t or went on (issue 20, item 3).

use crate::cli::CliError;
use crate::export::frames::Frames;
use crate::snapshot::Grid;
use crate::study::field::{Field, Node};
use crate::study::outcome::End;
use crate::study::rules::{Energies, Onset, Outcome};

/// What a measure needs of the case that ran (from its resolved preset).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    /// Lattice spacing a (m).
    pub spacing_m: f64,
    /// Plate radius R (m).
    pub radius_m: f64,
    /// Horizon δ (m).
    pub horizon_m: f64,
    /// The ball's radius Rp (m).
    pub ball_radius_m: f64,
}

impl Geometry {
    /// The geometry of a resolved case.
    pub fn of(scenario: &crate::config::Scenario) -> Geometry {
        let s = &scenario.spec;
        Geometry {
            spacing_m: s.geometry.spacing_m,
            radius_m: s.geometry.radius_m,
            horizon_m: s.geometry.horizon_m,
            ball_radius_m: s.projectile.radius_m,
        }
    }
}

/// The nodes of one face grid (one cell per node, NaN where there is none), in lattice coordinates.
fn face_nodes(g: &Grid, a: f64, layer: usize) -> Vec<Node> {
    let (i0, j0) = (
        (g.origin_x / a).round() as i32,
        (g.origin_y / a).round() as i32,
    );
    let mut nodes = Vec::new();
    for row in 0..g.height {
        for col in 0..g.width {
            let v = g.values[row * g.width + col];
            if !v.is_nan() {
                nodes.push(Node {
                    i: i0 + col as i32,
                    j: j0 + row as i32,
                    layer,
                    damage: f64::from(v),
                });
            }
        }
    }
    nodes
}

/// The run in `dir` read at step `step` (`None`: its last frame), areas at threshold `phi_c`.
pub fn read(
    dir: &std::path::Path,
    geometry: Geometry,
    step: Option<u64>,
    phi_c: f64,
) -> Result<Outcome, CliError> {
    let frames = Frames::open(dir).map_err(|e| CliError::Runtime(e.into()))?;
    let steps = frames.steps();
    let index = match step {
        None => steps.len().checked_sub(1),
        Some(n) => steps.iter().position(|&s| s == n),
    }
    .ok_or_else(|| {
        CliError::Runtime(anyhow::anyhow!(
            "{}: no frame at step {} (frames at {} steps)",
            frames.path().display(),
            step.map_or("last".into(), |n| n.to_string()),
            steps.len()
        ))
    })?;
    let snap = frames
        .snapshot(index)
        .map_err(|e| CliError::Runtime(e.into()))?;
    let a = geometry.spacing_m;
    let field = Field {
        spacing_m: a,
        radius_m: geometry.radius_m,
        horizon_m: geometry.horizon_m,
        top: face_nodes(&snap.top, a, 1),
        bottom: face_nodes(&snap.bottom, a, 0),
        edge_cells: snap.edge.values.iter().map(|&v| f64::from(v)).collect(),
    };
    let rows: Vec<(f64, f64, f64, f64)> = snap
        .history
        .iter()
        .map(|s| {
            (
                s.t_s,
                s.damage.top_area_mm2,
                s.damage.bottom_area_mm2,
                s.damage.edge_area_mm2,
            )
        })
        .collect();
    let now = &snap.current;
    let residual = now.projectile.velocity_down_m_s();
    let e = &now.energy;
    Ok(Outcome {
        time_s: snap.time_s,
        areas: field.areas(phi_c),
        max_areas: field.areas(0.0),
        end: End::of(now.projectile.perforated, residual),
        residual_m_s: residual,
        perforation_time_s: snap
            .history
            .iter()
            .find(|s| s.projectile.perforated)
            .map(|s| s.t_s),
        ring: field.ring(geometry.ball_radius_m),
        symmetry: field.bottom_symmetry(phi_c),
        onset: Onset::from_series(&rows),
        energy_j: Energies {
            projectile_kinetic_initial: e.projectile_kinetic_initial,
            projectile_kinetic: e.projectile_kinetic,
            plate_kinetic: e.plate_kinetic,
            strain: e.strain,
            broken_bonds: e.broken_bonds,
            damping: e.damping,
            contact: e.contact,
        },
    })
}
