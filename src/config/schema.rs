//! The preset file format: what a user writes in `presets/*.toml`.
//!
//! Every section and key is optional except where a physical case cannot be defined without it; defaults
//! are the paper's values (docs/MODEL.md). Unknown keys are rejected (`deny_unknown_fields`) so that a typo
//! never silently falls back to a default.

use serde::{Deserialize, Serialize};

/// A whole preset file. `D` is the type of the two values whose default depends on other fields
/// (`geometry.clamp_width_m`, `run.end_time_s`): `Option<f64>` as written ([`PresetInput`]), `f64`
/// once validated (the default, `PresetFile`, is what a [`super::Scenario`] holds), so that the
/// defaults are decided in one place (`config::validate`) and no reader falls back to one of its own.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(
    deny_unknown_fields,
    bound(
        serialize = "D: Serialize",
        deserialize = "D: Deserialize<'de>, GeometrySpec<D>: Default, RunSpec<D>: Default"
    )
)]
pub struct PresetFile<D = f64> {
    /// One line shown by `pdimpact presets`.
    #[serde(default)]
    pub description: String,
    /// `[geometry]`: the body's shape and lattice.
    #[serde(default)]
    pub geometry: GeometrySpec<D>,
    /// `[material]`: isotropic or laminate constants.
    #[serde(default)]
    pub material: MaterialSpec,
    /// `[model]`: constitutive law, damping, partial volumes, node contact.
    #[serde(default)]
    pub model: ModelSpec,
    /// `[projectile]`: the rigid ball.
    #[serde(default)]
    pub projectile: ProjectileSpec,
    /// `[run]`: time step, end time, sampling, early stop.
    #[serde(default)]
    pub run: RunSpec<D>,
    /// `[output]`: damage threshold and what is written.
    #[serde(default)]
    pub output: OutputSpec,
}

/// What kind of body is discretised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GeometryKind {
    /// The clamped circular plate of the paper (docs/MODEL.md §1 [D1]).
    Plate,
    /// A rectangular block, optionally periodic, for verification.
    Block,
}

/// A preset as written: the defaults that depend on other fields not yet decided.
pub type PresetInput = PresetFile<Option<f64>>;

impl PresetInput {
    /// The validated preset, with the two defaulted values decided (`config::validate`).
    pub(super) fn resolved(self, clamp_width_m: f64, end_time_s: f64) -> PresetFile {
        PresetFile {
            description: self.description,
            geometry: self.geometry.with_clamp_width(clamp_width_m),
            material: self.material,
            model: self.model,
            projectile: self.projectile,
            run: self.run.with_end_time(end_time_s),
            output: self.output,
        }
    }
}

impl PresetFile {
    /// The validated preset as input again, every value given (to change it and validate anew).
    pub fn to_input(&self) -> PresetInput {
        let s = self.clone();
        PresetFile {
            description: s.description,
            geometry: s
                .geometry
                .with_clamp_width(Some(self.geometry.clamp_width_m)),
            material: s.material,
            model: s.model,
            projectile: s.projectile,
            run: s.run.with_end_time(Some(self.run.end_time_s)),
            output: s.output,
        }
    }
}

/// `[geometry]`: lattice and shape (`D` as in [`PresetFile`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(
    deny_unknown_fields,
    default,
    bound(
        serialize = "D: Serialize",
        deserialize = "D: Deserialize<'de>, GeometrySpec<D>: Default"
    )
)]
pub struct GeometrySpec<D = f64> {
    /// Plate (the paper's case) or block (verification).
    pub kind: GeometryKind,
    /// Plate radius R (m).
    pub radius_m: f64,
    /// Plate thickness h = n_z·a (m).
    pub thickness_m: f64,
    /// Block edge length along x (m), a whole number of spacings.
    pub lx_m: f64,
    /// Block edge length along y (m), a whole number of spacings.
    pub ly_m: f64,
    /// Block edge length along z (m), a whole number of spacings.
    pub lz_m: f64,
    /// Block periodicity per axis (minimum-image bonds).
    pub periodic: [bool; 3],
    /// Lattice spacing a (m).
    pub spacing_m: f64,
    /// Horizon δ (m).
    pub horizon_m: f64,
    /// Width w of the clamped ring (m); unset means w = δ for a plate (docs/MODEL.md [D9]) and 0 for a
    /// block; 0 leaves the plate free.
    pub clamp_width_m: D,
}

impl<D> GeometrySpec<D> {
    /// The same geometry with `clamp_width_m` set to `w`.
    pub fn with_clamp_width<E>(self, w: E) -> GeometrySpec<E> {
        GeometrySpec {
            kind: self.kind,
            radius_m: self.radius_m,
            thickness_m: self.thickness_m,
            lx_m: self.lx_m,
            ly_m: self.ly_m,
            lz_m: self.lz_m,
            periodic: self.periodic,
            spacing_m: self.spacing_m,
            horizon_m: self.horizon_m,
            clamp_width_m: w,
        }
    }
}

impl Default for GeometrySpec<Option<f64>> {
    fn default() -> Self {
        GeometrySpec {
            kind: GeometryKind::Plate,
            radius_m: 0.02,
            thickness_m: 0.003,
            lx_m: 0.004,
            ly_m: 0.004,
            lz_m: 0.004,
            periodic: [false; 3],
            spacing_m: 0.0005,
            horizon_m: 0.0015,
            clamp_width_m: None,
        }
    }
}

/// `[material]`: isotropic epoxy or carbon/epoxy laminate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum MaterialSpec {
    /// `kind = "isotropic"`: one PMB bond family (the paper's epoxy).
    Isotropic(IsotropicSpec),
    /// `kind = "laminate"`: fibre, matrix and interlayer bond families (the paper's carbon/epoxy).
    Laminate(LaminateSpec),
}

impl Default for MaterialSpec {
    fn default() -> Self {
        MaterialSpec::Isotropic(IsotropicSpec::default())
    }
}

/// Isotropic PMB material (docs/MODEL.md §3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IsotropicSpec {
    /// Mass density ρ (kg/m³); node mass ρ·a³.
    pub density_kg_m3: f64,
    /// Bulk modulus K (Pa); gives c = 18K/(πδ⁴) unless `micromodulus` is set.
    pub bulk_modulus_pa: f64,
    /// Bond micromodulus c (N/m⁶), overriding the value derived from K.
    pub micromodulus: Option<f64>,
    /// Fracture energy G0 (J/m²); gives s00 = √(5G0/(9Kδ)) (Eq. 5) unless `critical_stretch` is set.
    pub fracture_energy_j_m2: f64,
    /// Critical stretch s00, overriding the value derived from G0.
    pub critical_stretch: Option<f64>,
    /// α of the time-dependent critical stretch (Eq. 6).
    pub alpha: f64,
}

impl Default for IsotropicSpec {
    fn default() -> Self {
        IsotropicSpec {
            density_kg_m3: 1300.0,
            bulk_modulus_pa: 2.528e9,
            micromodulus: None,
            fracture_energy_j_m2: 2370.0,
            critical_stretch: None,
            alpha: 0.25,
        }
    }
}

/// How in-ply bonds get their stiffness (docs/MODEL.md §4 [D3, D5]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InPlyBonds {
    /// Matrix family on every in-ply bond, fibre family added on bonds parallel to the fibre.
    FiberLine,
    /// c(φ) = cf cos²φ + cm sin²φ on every in-ply bond.
    AngularBlend,
}

/// Carbon/epoxy laminate (docs/MODEL.md §4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LaminateSpec {
    /// Mass density ρ of the laminate (kg/m³); node mass ρ·a³.
    pub density_kg_m3: f64,
    /// Ply modulus along the fibre E₁ (Pa), Eqs. 16–17.
    pub e1_pa: f64,
    /// Ply modulus across the fibre E₂ (Pa, ≤ E₁), Eqs. 16–17.
    pub e2_pa: f64,
    /// In-plane Poisson's ratio ν₁₂ (0 to 0.5).
    pub nu12: f64,
    /// κ of Eq. 16.
    pub fiber_volume_fraction: f64,
    /// Em of Eq. 22 (interlayer bonds).
    pub matrix_modulus_pa: f64,
    /// Fracture energy G of the fibre family (J/m²), gives its critical stretch.
    pub fiber_fracture_energy_j_m2: f64,
    /// Fracture energy G of the matrix and interlayer families (J/m²), gives their critical stretches.
    pub matrix_fracture_energy_j_m2: f64,
    /// Stacking sequence, bottom to top, one ply per lattice layer, e.g. "[+45/-45/0]s".
    pub layup: String,
    /// How in-ply bonds get their stiffness (fibre line or angular blend).
    pub in_ply_bonds: InPlyBonds,
    /// α of Eq. 6 applied to each family's critical stretch (0 = constant, the default [D6]).
    pub alpha: f64,
    /// Fibre micromodulus c_f (N/m⁶); `None` derives it (Eq. 16).
    pub fiber_micromodulus: Option<f64>,
    /// Matrix micromodulus c_m (N/m⁶); `None` derives it (Eq. 17).
    pub matrix_micromodulus: Option<f64>,
    /// Interlayer micromodulus c_in (N/m⁶); `None` derives it (Eq. 22).
    pub interlayer_micromodulus: Option<f64>,
    /// Fibre critical stretch s₀ (dimensionless); `None` derives it from the fibre fracture energy.
    pub fiber_critical_stretch: Option<f64>,
    /// Matrix critical stretch s₀ (dimensionless); `None` derives it from the matrix fracture energy.
    pub matrix_critical_stretch: Option<f64>,
    /// Interlayer critical stretch s₀ (dimensionless); `None` derives it from the matrix fracture energy.
    pub interlayer_critical_stretch: Option<f64>,
}

impl Default for LaminateSpec {
    fn default() -> Self {
        LaminateSpec {
            density_kg_m3: 1580.0,
            e1_pa: 142.1e9,
            e2_pa: 8.73e9,
            nu12: 0.33,
            fiber_volume_fraction: 0.10,
            matrix_modulus_pa: 3.792e9,
            fiber_fracture_energy_j_m2: 2.842e4,
            matrix_fracture_energy_j_m2: 2370.0,
            layup: "[+45/-45/0]s".to_string(),
            in_ply_bonds: InPlyBonds::FiberLine,
            alpha: 0.0,
            fiber_micromodulus: None,
            matrix_micromodulus: None,
            interlayer_micromodulus: None,
            fiber_critical_stretch: None,
            matrix_critical_stretch: None,
            interlayer_critical_stretch: None,
        }
    }
}

/// Bond constitutive law (docs/MODEL.md §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Constitutive {
    /// Prototype microelastic brittle: χ = 0 (Eq. 3).
    Pmb,
    /// Rate-dependent Kelvin–Voigt bond (Eq. 9).
    Rate,
}

/// Partial-volume weighting of bonds near the horizon (docs/MODEL.md [D8]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PartialVolume {
    /// ν = 1 on every bond: the paper's calibrations (Eqs. 5, 16, 22) are exact only so (the default).
    None,
    /// LAMMPS's linear ramp ν = (δ + a/2 − ‖ξ‖)/a within a/2 of the horizon, else 1.
    Lammps,
}

/// `[model]`: constitutive choices.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModelSpec {
    /// PMB (Eq. 3) or rate-dependent (Eq. 9) bonds.
    pub constitutive: Constitutive,
    /// Viscous coefficient χ (s), used by `rate` only.
    pub damping_s: f64,
    /// Partial-volume weighting of bonds cut by the horizon [D8].
    pub partial_volume: PartialVolume,
    /// LAMMPS-style short-range repulsion between nodes (docs/MODEL.md [D11]).
    pub short_range_contact: bool,
}

impl Default for ModelSpec {
    fn default() -> Self {
        ModelSpec {
            constitutive: Constitutive::Rate,
            damping_s: 1e-7,
            partial_volume: PartialVolume::None,
            short_range_contact: true,
        }
    }
}

/// How the projectile moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Motion {
    /// Integrated with its mass (momentum exchanged with the plate).
    Free,
    /// Constant velocity.
    Prescribed,
}

/// How the projectile touches the plate (docs/MODEL.md [D10]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ContactLaw {
    /// `K_p (Rp − r)²` indenter force.
    Penalty,
    /// Nodes inside the sphere are moved onto its surface.
    Kinematic,
}

/// `[projectile]`: the rigid sphere.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ProjectileSpec {
    /// Ball radius R_p (m).
    pub radius_m: f64,
    /// Ball density (kg/m³); mass (4/3)πR_p³ρ.
    pub density_kg_m3: f64,
    /// Impact speed (m/s, positive, directed towards the plate).
    pub velocity_m_s: f64,
    /// Gap between the sphere's lowest point and the top face at t = 0 (m).
    pub gap_m: f64,
    /// Free (momentum exchange) or prescribed constant velocity.
    pub motion: Motion,
    /// Penalty force or kinematic projection [D10].
    pub contact: ContactLaw,
    /// K_p of the penalty law (N/m²).
    pub penalty_n_m2: f64,
    /// `false` runs without a projectile (verification cases).
    pub enabled: bool,
}

impl Default for ProjectileSpec {
    fn default() -> Self {
        ProjectileSpec {
            radius_m: 0.005,
            density_kg_m3: 7900.0,
            velocity_m_s: 60.0,
            gap_m: 5e-5,
            motion: Motion::Free,
            contact: ContactLaw::Penalty,
            penalty_n_m2: 2.5e10,
            enabled: true,
        }
    }
}

/// `run.dt_s`: a time step in seconds, or `"auto"`: 0.8 × Δt_crit of the case, found when the run
/// starts (docs/MODEL.md §6), for a damping χ or a spacing that needs a smaller step than a preset's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeStep {
    /// Δt (s).
    Seconds(f64),
    /// 0.8 × Δt_crit.
    Auto,
}

impl TimeStep {
    /// Δt (s) when given as a number.
    pub fn seconds(self) -> Option<f64> {
        match self {
            TimeStep::Seconds(s) => Some(s),
            TimeStep::Auto => None,
        }
    }
}

impl From<f64> for TimeStep {
    fn from(s: f64) -> TimeStep {
        TimeStep::Seconds(s)
    }
}

impl Serialize for TimeStep {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            TimeStep::Seconds(v) => s.serialize_f64(*v),
            TimeStep::Auto => s.serialize_str("auto"),
        }
    }
}

impl<'de> Deserialize<'de> for TimeStep {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<TimeStep, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = TimeStep;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a time step in s (e.g. 5e-8) or \"auto\" (0.8 × Δt_crit)")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<TimeStep, E> {
                Ok(TimeStep::Seconds(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<TimeStep, E> {
                Ok(TimeStep::Seconds(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<TimeStep, E> {
                Ok(TimeStep::Seconds(v as f64))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<TimeStep, E> {
                match v {
                    "auto" => Ok(TimeStep::Auto),
                    _ => Err(E::invalid_value(serde::de::Unexpected::Str(v), &self)),
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// `[run]`: time stepping (`D` as in [`PresetFile`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(
    deny_unknown_fields,
    default,
    bound(
        serialize = "D: Serialize",
        deserialize = "D: Deserialize<'de>, RunSpec<D>: Default"
    )
)]
pub struct RunSpec<D = f64> {
    /// Time step Δt (s), or `"auto"` (0.8 × Δt_crit).
    pub dt_s: TimeStep,
    /// Simulated duration (s); unset picks the docs/MODEL.md §8 default.
    pub end_time_s: D,
    /// Stop once the projectile has been out of contact and no bond has broken for 20 µs.
    pub early_stop: bool,
    /// Run even when Δt exceeds 0.8 Δt_crit.
    pub allow_unstable_dt: bool,
    /// Record a time-series sample every this many steps.
    pub sample_every_steps: u64,
}

impl<D> RunSpec<D> {
    /// The same settings with `end_time_s` set to `t`.
    pub fn with_end_time<E>(self, t: E) -> RunSpec<E> {
        RunSpec {
            dt_s: self.dt_s,
            end_time_s: t,
            early_stop: self.early_stop,
            allow_unstable_dt: self.allow_unstable_dt,
            sample_every_steps: self.sample_every_steps,
        }
    }
}

impl Default for RunSpec<Option<f64>> {
    fn default() -> Self {
        RunSpec {
            dt_s: TimeStep::Seconds(2e-7),
            end_time_s: None,
            early_stop: false,
            allow_unstable_dt: false,
            sample_every_steps: 10,
        }
    }
}

/// `[output]`: observables.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSpec {
    /// φ_c: a node counts as damaged when φ ≥ φ_c (docs/MODEL.md [D12]).
    pub damage_threshold: f64,
}

impl Default for OutputSpec {
    fn default() -> Self {
        OutputSpec {
            damage_threshold: 0.3,
        }
    }
}
