//! The run summary (`summary.json`) and the tables (`timeseries.csv`, `damage.csv`) of a finished run.
//! Building them is pure; `write_*` functions write atomically.

use std::collections::BTreeMap;
use std::fmt;
use std::io::{self, Write};
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::atomic::write_atomic_with;
use crate::batch::BatchResult;
use crate::sim::{observe, Simulation};
use crate::snapshot::{DamageAreas, EnergyBudget, Sample};
use crate::study::outcome::End;

/// The projectile part of the summary.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ProjectileSummary {
    /// Impact speed (m/s).
    pub v0_m_s: f64,
    /// Final velocity along the direction of travel (m/s): positive = still moving down/through the
    /// plate, negative = rebounding.
    pub v_final_m_s: f64,
    /// Largest contact force over the run (N).
    pub max_force_n: f64,
    /// The ball's centre passed below the bottom face (docs/MODEL.md §7).
    pub perforated: bool,
    /// The ball ended moving up, out of contact (docs/MODEL.md §7).
    pub rebounded: bool,
    /// How the run left the ball: `perforated`, `stopped` (at rest or rebounding) or `moving` (still
    /// moving into the plate: the run decided nothing about perforation). Summaries written before it
    /// existed read as `None`; [`ProjectileSummary::end`] derives it then.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outcome: Option<End>,
}

impl ProjectileSummary {
    /// Perforated, stopped or still moving at the end of the run.
    pub fn end(&self) -> End {
        self.outcome
            .unwrap_or_else(|| End::of(self.perforated, self.v_final_m_s))
    }

    /// How the run left the ball: perforated, rebounded, in contact / embedded, or "no contact" when
    /// the contact force never rose above zero (a ball at rest, or a run too short to reach the plate).
    pub fn status(&self) -> &'static str {
        if self.perforated {
            "perforated"
        } else if self.rebounded {
            "rebounded"
        } else if self.max_force_n > 0.0 {
            "in contact / embedded"
        } else {
            "no contact"
        }
    }
}

/// The energy balance error as a percentage of the initial kinetic energy E₀; `None` when E₀ = 0 (a
/// ball at rest), where no relative figure exists.
pub fn balance_error_percent(e: &EnergyBudget) -> Option<f64> {
    (e.projectile_kinetic_initial > 0.0)
        .then(|| 100.0 * e.balance_error / e.projectile_kinetic_initial)
}

/// `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Preset name (or file stem) of the run.
    pub preset: String,
    /// Lattice nodes.
    pub nodes: usize,
    /// Bonds, each counted once.
    pub bonds: usize,
    /// Nodes held fixed by the clamp ring.
    pub clamped_nodes: usize,
    /// Energy that breaking every bond that can stretch would absorb (J, `model::Body::breaking_capacity_j`):
    /// a scale for the impact energy.
    pub breaking_capacity_j: f64,
    /// Time step Δt used (s).
    pub dt_s: f64,
    /// Critical time step Δt_crit = (2/ω_max)(√(1+ζ²) − ζ) the run was checked against (s).
    pub dt_crit_s: f64,
    /// The paper's Eq. 14 estimate of the critical step, for comparison (s).
    pub dt_eq14_s: f64,
    /// Largest angular frequency of the linearised lattice (rad/s).
    pub omega_max_rad_s: f64,
    /// Steps taken.
    pub steps: u64,
    /// End time the run was set to reach (s).
    pub end_time_s: f64,
    /// Simulated time actually reached (s).
    pub time_s: f64,
    /// Worker threads of the force kernel.
    pub threads: usize,
    /// Wall-clock time of the stepping (s), setup excluded.
    pub wall_time_s: f64,
    /// Directed bond evaluations per second of wall time over the whole run.
    pub bond_updates_per_s: f64,
    /// Stopped by the user (Ctrl-C) or an export failure before the end time.
    pub interrupted: bool,
    /// Ended by the optional early stop (`run.early_stop`) before the end time.
    pub stopped_early: bool,
    /// Why the run failed (e.g. a non-finite state), if it did.
    pub failure: Option<String>,
    /// What happened to the ball.
    pub projectile: ProjectileSummary,
    /// Damaged areas at the end (mm²).
    pub damage: DamageAreas,
    /// Energy budget at the end (J).
    pub energy_j: EnergyBudget,
    /// Delaminated area per interface, bottom first (mm²); empty for isotropic plates.
    pub delamination_mm2: Vec<f64>,
    /// Broken bonds (each counted once) per family.
    pub broken_bonds_by_family: BTreeMap<String, u64>,
}

impl Summary {
    /// Summarise a run from its final state and batch result.
    pub fn new(sim: &Simulation, result: &BatchResult) -> Summary {
        let last = result.last_sample;
        let v0 = sim.scenario.spec.projectile.velocity_m_s;
        let (_, delamination_mm2) =
            observe::delamination_maps(sim, sim.scenario.spec.output.damage_threshold);
        let body = &sim.body();
        Summary {
            preset: sim.scenario.name.clone(),
            nodes: body.nodes(),
            bonds: body.bonds.undirected(),
            clamped_nodes: body.lattice.clamped_count(),
            breaking_capacity_j: body.breaking_capacity_j(),
            dt_s: sim.dt_s(),
            dt_crit_s: sim.stability.dt_crit_s,
            dt_eq14_s: sim.stability.dt_eq14_s,
            omega_max_rad_s: sim.stability.omega_max_rad_s,
            steps: sim.step_count(),
            end_time_s: sim.end_time_s(),
            time_s: sim.time_s(),
            threads: sim.threads(),
            wall_time_s: result.wall_time_s,
            bond_updates_per_s: sim.step_count() as f64 * body.bonds.directed as f64
                / result.wall_time_s.max(1e-12),
            interrupted: result.interrupted,
            stopped_early: sim.stopped_early(),
            failure: result.failure.as_ref().map(|e| e.to_string()),
            projectile: ProjectileSummary {
                v0_m_s: v0,
                // `+ 0.0` turns the −0 of a ball at rest into 0.
                v_final_m_s: last.projectile.velocity_down_m_s(),
                max_force_n: sim.max_force_n(),
                perforated: last.projectile.perforated,
                rebounded: last.projectile.rebounded,
                outcome: Some(End::of(
                    last.projectile.perforated,
                    last.projectile.velocity_down_m_s(),
                )),
            },
            damage: last.damage,
            energy_j: last.energy,
            delamination_mm2,
            broken_bonds_by_family: observe::broken_by_family(sim)
                .into_iter()
                .map(|(k, n)| (k.name().to_string(), n / 2))
                .collect(),
        }
    }
}

/// The short human-readable report that `pdimpact run` prints: mesh and step, wall time and rate,
/// projectile, damaged areas, delamination, energy budget, failure.
impl fmt::Display for Summary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let p = &self.projectile;
        let d = &self.damage;
        let e = &self.energy_j;
        writeln!(
            f,
            "{}: {} nodes, {} bonds ({} clamped nodes), dt {:.3e} s (critical {:.3e} s), {} steps to {:.1} µs{}",
            self.preset,
            self.nodes,
            self.bonds,
            self.clamped_nodes,
            self.dt_s,
            self.dt_crit_s,
            self.steps,
            self.time_s * 1e6,
            if self.interrupted { " — INTERRUPTED" } else if self.stopped_early { " (early stop)" } else { "" }
        )?;
        writeln!(
            f,
            "  wall time {:.2} s on {}: {:.3e} bond updates/s ({:.3e} per thread)",
            self.wall_time_s,
            crate::config::text::plural(self.threads, "thread", "threads"),
            self.bond_updates_per_s,
            self.bond_updates_per_s / self.threads as f64
        )?;
        writeln!(
            f,
            "  projectile: {:.2} → {:.2} m/s, max force {:.0} N, {}",
            p.v0_m_s,
            p.v_final_m_s,
            p.max_force_n,
            p.status()
        )?;
        writeln!(
            f,
            "  damaged area (φ ≥ {}): top {:.2} mm² (centre {:.2}, edge {:.2}), bottom {:.2} mm² (centre {:.2}, edge {:.2}), edge slice {:.2} mm²; broken bonds {:.4}%",
            d.threshold,
            d.top_area_mm2,
            d.top_centre_area_mm2,
            d.top_edge_area_mm2,
            d.bottom_area_mm2,
            d.bottom_centre_area_mm2,
            d.bottom_edge_area_mm2,
            d.edge_area_mm2,
            100.0 * d.broken_bond_fraction
        )?;
        if !self.delamination_mm2.is_empty() {
            let list: Vec<String> = self
                .delamination_mm2
                .iter()
                .map(|a| format!("{a:.2}"))
                .collect();
            writeln!(
                f,
                "  delamination per interface (mm², bottom first): {}",
                list.join(", ")
            )?;
        }
        writeln!(
            f,
            "  energy (J): initial {:.4}, projectile {:.4}, plate kinetic {:.4}, strain {:.4}, broken bonds {:.4}, damping {:.4}, contact {:.4}, balance error {:.2e} ({})",
            e.projectile_kinetic_initial,
            e.projectile_kinetic,
            e.plate_kinetic,
            e.strain,
            e.broken_bonds,
            e.damping,
            e.contact,
            e.balance_error,
            balance_error_percent(e).map_or("no initial energy: no relative figure".to_string(), |p| format!("{p:.3}%"))
        )?;
        if let Some(failure) = &self.failure {
            writeln!(f, "  FAILED: {failure}")?;
        }
        Ok(())
    }
}

/// Write `summary.json` atomically.
pub fn write_summary(path: &Path, summary: &Summary) -> io::Result<()> {
    let json = serde_json::to_vec_pretty(summary).map_err(io::Error::other)?;
    crate::atomic::write_atomic(path, &json)
}

/// The columns of `timeseries.csv`: each header and the [`Sample`] column it holds
/// ([`crate::snapshot::SAMPLE_COLUMNS`]).
const TIMESERIES: [(&str, &str); 14] = [
    ("t_s", "t_s"),
    ("projectile_z_m", "projectile.z_m"),
    ("projectile_vz_m_s", "projectile.vz_m_s"),
    ("contact_force_n", "projectile.contact_force_n"),
    ("broken_bond_fraction", "damage.broken_bond_fraction"),
    ("top_area_mm2", "damage.top_area_mm2"),
    ("bottom_area_mm2", "damage.bottom_area_mm2"),
    ("edge_area_mm2", "damage.edge_area_mm2"),
    ("projectile_kinetic_j", "energy.projectile_kinetic"),
    ("plate_kinetic_j", "energy.plate_kinetic"),
    ("strain_j", "energy.strain"),
    ("damping_j", "energy.damping"),
    ("broken_bonds_j", "energy.broken_bonds"),
    ("contact_j", "energy.contact"),
];

/// Header of `timeseries.csv`.
pub const TIMESERIES_HEADER: [&str; 14] = {
    let mut names = [""; 14];
    let mut i = 0;
    while i < 14 {
        names[i] = TIMESERIES[i].0;
        i += 1;
    }
    names
};

/// Write `timeseries.csv` atomically.
pub fn write_timeseries(path: &Path, history: &[Sample]) -> io::Result<()> {
    write_timeseries_from(path, &mut history.iter().map(|s| Ok(*s)))
}

/// Write `timeseries.csv` atomically from samples read one at a time (a run's spool), so that they are
/// never all in memory.
pub fn write_timeseries_from(
    path: &Path,
    samples: &mut dyn Iterator<Item = io::Result<Sample>>,
) -> io::Result<()> {
    write_atomic_with(path, |w: &mut dyn Write| {
        let mut csv = csv::Writer::from_writer(w);
        csv.write_record(TIMESERIES_HEADER)?;
        let columns = TIMESERIES.map(|(_, name)| Sample::column(name).expect("a sample column"));
        for s in samples {
            let s = s?;
            csv.write_record(columns.iter().map(|c| format!("{:e}", (c.get)(&s))))?;
        }
        csv.flush()?;
        Ok(())
    })
}

/// Write `damage.csv` (one row per node) atomically.
pub fn write_damage(path: &Path, sim: &Simulation) -> io::Result<()> {
    let body = &sim.body();
    let phi = observe::damage(sim);
    let (below, above) = observe::delamination_fractions(&observe::interlayer_counts(sim));
    let angles = node_ply_angles_deg(sim);
    write_atomic_with(path, |w: &mut dyn Write| {
        let mut csv = csv::Writer::from_writer(w);
        csv.write_record([
            "x_m",
            "y_m",
            "z_m",
            "layer",
            "clamped",
            "damage",
            "ply_angle_deg",
            "delamination_below",
            "delamination_above",
        ])?;
        for i in 0..body.nodes() {
            let p = body.lattice.position[i];
            let layer = body.lattice.layer(i);
            csv.write_record([
                format!("{:e}", p[0]),
                format!("{:e}", p[1]),
                format!("{:e}", p[2]),
                layer.to_string(),
                u8::from(body.lattice.clamped[i]).to_string(),
                format!("{:e}", phi[i]),
                format!("{}", angles[i]),
                format!("{:e}", below[i]),
                format!("{:e}", above[i]),
            ])?;
        }
        csv.flush()?;
        Ok(())
    })
}

/// The `ply_angle_deg` column of `damage.csv` and of the VTU files, one value per node: the fibre angle
/// of its layer (degrees), and NaN where there is no fibre (isotropic bodies). The CSV writes NaN as
/// `NaN`, as the ASCII VTU does; `numpy.loadtxt`, pandas and ParaView read it as not-a-number.
pub fn node_ply_angles_deg(sim: &Simulation) -> Vec<f64> {
    let angles = ply_angles(sim);
    (0..sim.body().nodes())
        .map(|i| {
            angles
                .get(sim.body().lattice.layer(i))
                .copied()
                .unwrap_or(f64::NAN)
        })
        .collect()
}

/// Fibre angle of each layer (degrees), empty for isotropic bodies.
pub fn ply_angles(sim: &Simulation) -> Vec<f64> {
    sim.body()
        .ply_steps
        .iter()
        .map(|s| f64::from(s[1]).atan2(f64::from(s[0])).to_degrees().round())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_timeseries_column_reads_its_sample_field() {
        // A sample whose every number is distinct (its column index + 1, flags aside), so that a
        // column reading the wrong field shows.
        let mut s = Sample::default();
        for (k, c) in crate::snapshot::SAMPLE_COLUMNS.iter().enumerate() {
            (c.set)(&mut s, (k + 1) as f64);
        }
        let column = |name: &str| (Sample::column(name).expect(name).get)(&s);
        for (header, name) in TIMESERIES {
            assert!(Sample::column(name).is_some(), "{header}: {name}");
        }
        assert_eq!(column("t_s"), s.t_s);
        assert_eq!(column("projectile.vz_m_s"), s.projectile.vz_m_s);
        assert_eq!(column("energy.contact"), s.energy.contact);
        assert_eq!(column("damage.edge_area_mm2"), s.damage.edge_area_mm2);
        let names: std::collections::HashSet<_> = crate::snapshot::SAMPLE_COLUMNS
            .iter()
            .map(|c| c.name)
            .collect();
        assert_eq!(names.len(), crate::snapshot::SAMPLE_COLUMNS.len());
    }
}
