//! What leaves the simulation: plain data, no references into the solver.
//!
//! A [`Snapshot`] is built by `sim::observe` at sample times and sent (in an `Arc`) to the UI and the
//! exporters. Everything here is owned, cheap to clone, and carries units in its field names.

use serde::{Deserialize, Serialize};

/// A regular 2-D grid of per-cell values (damage 0..1 unless stated otherwise), row-major, row 0 at the
/// *bottom* (smallest y / layer / z), so that drawing code flips it once. `NaN` marks a cell with no node
/// (outside the round plate), which renderers leave blank.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Grid {
    /// Cells per row.
    pub width: usize,
    /// Number of rows.
    pub height: usize,
    /// Physical size of one cell along the row (m); for the edge slice the arc length of an angular bin.
    pub cell_width_m: f64,
    /// Physical size of one cell across rows (m).
    pub cell_height_m: f64,
    /// Physical coordinate of the centre of cell (0, 0) along the row (m, or rad for the edge slice).
    pub origin_x: f64,
    /// Physical coordinate of the centre of cell (0, 0) across rows (m).
    pub origin_y: f64,
    /// `width * height` values, index `row * width + col`.
    pub values: Vec<f32>,
}

impl Grid {
    /// A grid of the given size filled with `NaN` (no node anywhere).
    pub fn empty(width: usize, height: usize, cell_width_m: f64, cell_height_m: f64) -> Self {
        Grid {
            width,
            height,
            cell_width_m,
            cell_height_m,
            origin_x: 0.0,
            origin_y: 0.0,
            values: vec![f32::NAN; width * height],
        }
    }

    /// Value at (col, row), `None` outside the grid; `Some(NaN)` where there is no node.
    pub fn get(&self, col: usize, row: usize) -> Option<f32> {
        (col < self.width && row < self.height).then(|| self.values[row * self.width + col])
    }

    /// Largest finite value, or 0 when the grid holds none.
    pub fn max_finite(&self) -> f32 {
        self.values
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .fold(0.0, f32::max)
    }
}

/// The projectile at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ProjectileSample {
    /// Height of the sphere's centre above the plate's bottom face (m).
    pub z_m: f64,
    /// Vertical velocity (m/s); negative while moving down into the plate.
    pub vz_m_s: f64,
    /// Upward contact force the plate exerts on the sphere (N).
    pub contact_force_n: f64,
    /// Whether any node touches the sphere.
    pub in_contact: bool,
    /// The sphere's centre has passed below the bottom face (docs/MODEL.md §7).
    pub perforated: bool,
    /// The sphere moves up and is out of contact (docs/MODEL.md §7).
    pub rebounded: bool,
}

impl ProjectileSample {
    /// Velocity into the plate (m/s), the sign every table and panel shows: positive while the ball
    /// moves down, negative after a rebound; never −0 (so that a ball at rest prints as 0).
    pub fn velocity_down_m_s(&self) -> f64 {
        -self.vz_m_s + 0.0
    }
}

/// The energy budget of docs/MODEL.md §7, all in joules.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct EnergyBudget {
    /// Kinetic energy of the projectile at t = 0: what the budget must add up to.
    pub projectile_kinetic_initial: f64,
    /// Kinetic energy of the projectile now.
    pub projectile_kinetic: f64,
    /// Kinetic energy of all plate nodes.
    pub plate_kinetic: f64,
    /// Elastic energy stored in intact bonds.
    pub strain: f64,
    /// Elastic energy carried away by bonds at the moment they broke.
    pub broken_bonds: f64,
    /// Energy dissipated by the Kelvin–Voigt damping so far.
    pub damping: f64,
    /// Energy stored in the penalty indenter and the short-range node springs.
    pub contact: f64,
    /// Initial energy minus the sum of all the terms above (integrator error).
    pub balance_error: f64,
}

/// Damaged areas of docs/MODEL.md §7 (mm²) at the snapshot's damage threshold.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct DamageAreas {
    /// φ_c used for the counts.
    pub threshold: f64,
    /// Top-face nodes with φ ≥ φ_c, times a² (mm²).
    pub top_area_mm2: f64,
    /// Bottom-face nodes with φ ≥ φ_c, times a² (mm²).
    pub bottom_area_mm2: f64,
    /// The part of `top_area_mm2` in the centre region r < R − 2δ (docs/MODEL.md [D12]).
    pub top_centre_area_mm2: f64,
    /// The part of `top_area_mm2` in the edge region r ≥ R − 2δ, next to the clamp.
    pub top_edge_area_mm2: f64,
    /// The part of `bottom_area_mm2` in the centre region r < R − 2δ.
    pub bottom_centre_area_mm2: f64,
    /// The part of `bottom_area_mm2` in the edge region r ≥ R − 2δ.
    pub bottom_edge_area_mm2: f64,
    /// Cells of the unrolled edge slice at or above the threshold, times a².
    pub edge_area_mm2: f64,
    /// `a² Σφ` over the top face (mm²): a threshold-free measure.
    pub top_damage_sum_mm2: f64,
    /// `a² Σφ` over the bottom face (mm²).
    pub bottom_damage_sum_mm2: f64,
    /// Broken directed bonds over all directed bonds.
    pub broken_bond_fraction: f64,
}

/// One row of the time series (`timeseries.csv`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Simulated time (s).
    pub t_s: f64,
    /// The ball's state.
    pub projectile: ProjectileSample,
    /// Damaged areas (mm²).
    pub damage: DamageAreas,
    /// Energy budget (J).
    pub energy: EnergyBudget,
}

/// One number of a [`Sample`]: its dotted name, how to read it and how to set it (a flag as 0.0 or
/// 1.0). [`SAMPLE_COLUMNS`] lists them all, once, for every file that stores samples column by column.
#[derive(Clone, Copy)]
pub struct SampleColumn {
    /// Dotted name, e.g. `projectile.vz_m_s` (the field's path in the [`Sample`]).
    pub name: &'static str,
    /// The value in a sample.
    pub get: fn(&Sample) -> f64,
    /// Store a value read back (the inverse of `get`).
    pub set: fn(&mut Sample, f64),
}

impl std::fmt::Debug for SampleColumn {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name)
    }
}

macro_rules! column {
    ($name:literal, $($field:ident).+) => {
        SampleColumn {
            name: $name,
            get: |s| s.$($field).+,
            set: |s, v| s.$($field).+ = v,
        }
    };
}

macro_rules! flag {
    ($name:literal, $($field:ident).+) => {
        SampleColumn {
            name: $name,
            get: |s| if s.$($field).+ { 1.0 } else { 0.0 },
            set: |s, v| s.$($field).+ = v != 0.0,
        }
    };
}

/// Every number of a [`Sample`], in the order `frames.bin` stores them (docs/FRAMES.md).
pub const SAMPLE_COLUMNS: [SampleColumn; 26] = [
    column!("t_s", t_s),
    column!("projectile.z_m", projectile.z_m),
    column!("projectile.vz_m_s", projectile.vz_m_s),
    column!("projectile.contact_force_n", projectile.contact_force_n),
    flag!("projectile.in_contact", projectile.in_contact),
    flag!("projectile.perforated", projectile.perforated),
    flag!("projectile.rebounded", projectile.rebounded),
    column!("damage.threshold", damage.threshold),
    column!("damage.top_area_mm2", damage.top_area_mm2),
    column!("damage.bottom_area_mm2", damage.bottom_area_mm2),
    column!("damage.top_centre_area_mm2", damage.top_centre_area_mm2),
    column!("damage.top_edge_area_mm2", damage.top_edge_area_mm2),
    column!(
        "damage.bottom_centre_area_mm2",
        damage.bottom_centre_area_mm2
    ),
    column!("damage.bottom_edge_area_mm2", damage.bottom_edge_area_mm2),
    column!("damage.edge_area_mm2", damage.edge_area_mm2),
    column!("damage.top_damage_sum_mm2", damage.top_damage_sum_mm2),
    column!("damage.bottom_damage_sum_mm2", damage.bottom_damage_sum_mm2),
    column!("damage.broken_bond_fraction", damage.broken_bond_fraction),
    column!(
        "energy.projectile_kinetic_initial",
        energy.projectile_kinetic_initial
    ),
    column!("energy.projectile_kinetic", energy.projectile_kinetic),
    column!("energy.plate_kinetic", energy.plate_kinetic),
    column!("energy.strain", energy.strain),
    column!("energy.broken_bonds", energy.broken_bonds),
    column!("energy.damping", energy.damping),
    column!("energy.contact", energy.contact),
    column!("energy.balance_error", energy.balance_error),
];

impl Sample {
    /// The column of `name` ([`SAMPLE_COLUMNS`]), if there is one.
    pub fn column(name: &str) -> Option<&'static SampleColumn> {
        SAMPLE_COLUMNS.iter().find(|c| c.name == name)
    }
}

/// Everything a viewer or exporter needs about one instant of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Snapshot {
    /// Which run this belongs to (the runner tags it; a restart increments it).
    pub run_id: u64,
    /// Steps taken so far.
    pub step: u64,
    /// Simulated time (s).
    pub time_s: f64,
    /// Planned end time (s).
    pub end_time_s: f64,
    /// Time step (s).
    pub dt_s: f64,
    /// True once the run reached its end time or stopped early.
    pub finished: bool,
    /// The latest sample (also the last entry of `history`).
    pub current: Sample,
    /// All samples so far, oldest first.
    pub history: Vec<Sample>,
    /// Damage of the top (impacted) face, x right, y up, one cell per node.
    pub top: Grid,
    /// Damage of the bottom face, same orientation as `top`.
    pub bottom: Grid,
    /// Unrolled edge slice: columns are angular bins (0..2π), rows are layers (bottom first).
    pub edge: Grid,
    /// Diametral cross-section y = 0: columns x, rows layers (bottom first).
    pub cross_section: Grid,
    /// Per interface k|k+1 (bottom first): fraction of each node's interlayer bonds to it that are broken.
    /// Empty for isotropic plates.
    pub delamination: Vec<Grid>,
    /// Delaminated area per interface (mm²), bottom first.
    pub delamination_mm2: Vec<f64>,
}
