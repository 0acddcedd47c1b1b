//! Scenario → [`Body`]: the lattice, the bond families and the constants, built once per run.
//! Pure: no I/O, no threads.

pub mod bonds;
pub mod lattice;
pub mod material;
pub mod stiffness;

use std::ops::ControlFlow;

use crate::config::{MaterialSpec, Scenario};
use bonds::{BondError, BondSet};
use lattice::Lattice;
use material::{BondFamily, FamilyKind, IsotropicConstants, LaminateConstants};

/// The material constants a body was built with.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Constants {
    /// One PMB family (docs/MODEL.md §3).
    Isotropic(IsotropicConstants),
    /// Fibre, matrix and interlayer families (docs/MODEL.md §4).
    Laminate(LaminateConstants),
}

impl Constants {
    /// Mass density ρ (kg/m³).
    pub fn density_kg_m3(&self) -> f64 {
        match self {
            Constants::Isotropic(c) => c.density_kg_m3,
            Constants::Laminate(c) => c.density_kg_m3,
        }
    }

    /// α of Eq. 6.
    pub fn alpha(&self) -> f64 {
        match self {
            Constants::Isotropic(c) => c.alpha,
            Constants::Laminate(c) => c.alpha,
        }
    }

    /// c_S of the short-range contact (docs/MODEL.md [D11]): c (isotropic) or cm (laminate).
    pub fn contact_micromodulus(&self) -> f64 {
        match self {
            Constants::Isotropic(c) => c.micromodulus,
            Constants::Laminate(c) => c.matrix_micromodulus,
        }
    }
}

/// Why a body cannot be built from a (validated) scenario.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// The bond set could not be built (or the build was cancelled).
    #[error(transparent)]
    Bonds(#[from] BondError),
    /// A scenario value the builder cannot use, although validation let it through.
    #[error("{field}: {message}")]
    Invalid {
        /// The preset field, e.g. `material.layup`.
        field: String,
        /// What is wrong with it.
        message: String,
    },
}

impl ModelError {
    /// The setup hook stopped the build ([`Body::build_with`]).
    pub fn is_cancelled(&self) -> bool {
        matches!(self, ModelError::Bonds(BondError::Cancelled))
    }
}

/// Setup progress: called with the fraction (0–1) of the bond build done; `Break` cancels it.
pub type SetupHook<'a> = dyn FnMut(f64) -> ControlFlow<()> + 'a;

/// The parts of a scenario that [`Body::build`] reads: two scenarios with equal inputs build the same
/// body (the explorer reuses the body, and its ω_max, when a restart changes nothing else).
#[derive(Debug, Clone, PartialEq)]
pub struct BodyInputs {
    geometry: crate::config::GeometrySpec,
    material: MaterialSpec,
    partial_volume: crate::config::PartialVolume,
}

impl BodyInputs {
    /// The body-defining parts of `scenario`.
    pub fn of(scenario: &Scenario) -> BodyInputs {
        let spec = &scenario.spec;
        BodyInputs {
            geometry: spec.geometry.clone(),
            material: spec.material.clone(),
            partial_volume: spec.model.partial_volume,
        }
    }
}

/// Everything fixed during a run: nodes, bonds, constants.
#[derive(Debug, Clone)]
pub struct Body {
    /// The nodes in lattice order, their rows, layers and clamp flags.
    pub lattice: Lattice,
    /// The bond runs, slabs and families.
    pub bonds: BondSet,
    /// The material constants the bonds were built from.
    pub constants: Constants,
    /// Fibre direction (in-plane lattice step) of each layer, empty for isotropic bodies.
    pub ply_steps: Vec<[i32; 2]>,
    /// Node volume V = a³ (m³).
    pub node_volume_m3: f64,
    /// Horizon δ (m).
    pub horizon_m: f64,
}

impl Body {
    /// Build the body of a scenario.
    pub fn build(scenario: &Scenario) -> Result<Body, ModelError> {
        Self::build_with(scenario, &mut |_| ControlFlow::Continue(()))
    }

    /// [`Body::build`] with a progress hook on the bond build, which can cancel it.
    pub fn build_with(scenario: &Scenario, progress: &mut SetupHook) -> Result<Body, ModelError> {
        let spec = &scenario.spec;
        let g = &spec.geometry;
        let lattice = Lattice::build(g);
        let a = g.spacing_m;
        match &spec.material {
            MaterialSpec::Isotropic(m) => {
                let k = IsotropicConstants::derive(m, g.horizon_m);
                let family = BondFamily {
                    kind: FamilyKind::Isotropic,
                    micromodulus: k.micromodulus,
                    critical_stretch: k.critical_stretch,
                };
                let bonds = BondSet::build_with(
                    &lattice,
                    g.horizon_m,
                    spec.model.partial_volume,
                    |_, _| Some(family),
                    progress,
                )?;
                Ok(Body {
                    lattice,
                    bonds,
                    constants: Constants::Isotropic(k),
                    ply_steps: Vec::new(),
                    node_volume_m3: a * a * a,
                    horizon_m: g.horizon_m,
                })
            }
            MaterialSpec::Laminate(m) => laminate::build(lattice, m, spec, a, progress),
        }
    }

    /// Number of nodes.
    pub fn nodes(&self) -> usize {
        self.lattice.len()
    }

    /// The energy (J) the plate would absorb if every bond that can stretch broke at its family's
    /// critical stretch: Σ ½·c·ν·s_c²·‖ξ‖·V² over the bonds, each once — the energy a bond carries
    /// away when it breaks (docs/MODEL.md §7), summed. Bonds with both ends clamped never stretch and
    /// are left out. With α > 0 a bond's threshold moves with its nodes' compression (§3); this uses
    /// the family value s_c = s00. A scale for impact energies, not a bound (a bond breaks a little past
    /// s_c, and with α > 0 past a higher threshold).
    pub fn breaking_capacity_j(&self) -> f64 {
        let v = self.node_volume_m3;
        let clamped = &self.lattice.clamped;
        let is_clamped = |i: u32| clamped.get(i as usize).copied().unwrap_or(false);
        self.bonds
            .runs
            .iter()
            .map(|run| {
                let st = &self.bonds.stencils[run.stencil as usize];
                let fam = &self.bonds.families[run.family as usize];
                let per_bond =
                    0.5 * fam.micromodulus * st.nu * fam.critical_stretch.powi(2) * st.len * v * v;
                let free = (0..run.len)
                    .filter(|&t| !(is_clamped(run.node + t) && is_clamped(run.nbr + t)))
                    .count();
                per_bond * free as f64
            })
            .sum()
    }

    /// Heap bytes held by the body: the lattice's arrays and the bond set's.
    pub fn heap_bytes(&self) -> usize {
        self.lattice.heap_bytes() + self.bonds.heap_bytes()
    }
}

mod laminate {
    //! Laminate bond families (docs/MODEL.md §4 [D3–D5]): in-ply matrix and fibre bonds, interlayer bonds
    //! between adjacent plies only.
    use super::*;
    use crate::config::layup::{FibreDirection, Layup};
    use crate::config::{InPlyBonds, LaminateSpec, PresetFile};

    /// The in-plane lattice step along a ply's fibre.
    pub(super) fn fibre_step(d: FibreDirection) -> [i32; 2] {
        match d {
            FibreDirection::Deg0 => [1, 0],
            FibreDirection::Deg90 => [0, 1],
            FibreDirection::Plus45 => [1, 1],
            FibreDirection::Minus45 => [1, -1],
        }
    }

    /// The family of a bond from a node of a ply with fibre step `f` along lattice offset `d`.
    pub(super) fn classify(
        k: &LaminateConstants,
        rule: InPlyBonds,
        f: [i32; 2],
        d: [i32; 3],
    ) -> Option<BondFamily> {
        match d[2].abs() {
            0 => {
                let cf = k.fiber_micromodulus(f);
                match rule {
                    InPlyBonds::FiberLine => {
                        // Exactly parallel to the fibre: the 2-D cross product vanishes (integers).
                        let parallel = d[0] * f[1] - d[1] * f[0] == 0;
                        Some(if parallel {
                            BondFamily {
                                kind: FamilyKind::Fibre,
                                micromodulus: k.matrix_micromodulus + cf,
                                critical_stretch: k.fiber_critical_stretch,
                            }
                        } else {
                            BondFamily {
                                kind: FamilyKind::Matrix,
                                micromodulus: k.matrix_micromodulus,
                                critical_stretch: k.matrix_critical_stretch,
                            }
                        })
                    }
                    InPlyBonds::AngularBlend => {
                        let dot = f64::from(d[0] * f[0] + d[1] * f[1]);
                        let cos2 = dot * dot
                            / (f64::from(d[0] * d[0] + d[1] * d[1])
                                * f64::from(f[0] * f[0] + f[1] * f[1]));
                        let sin2 = 1.0 - cos2;
                        Some(BondFamily {
                            kind: FamilyKind::Blend,
                            micromodulus: cf * cos2 + k.matrix_micromodulus * sin2,
                            critical_stretch: k.fiber_critical_stretch * cos2
                                + k.matrix_critical_stretch * sin2,
                        })
                    }
                }
            }
            1 => Some(BondFamily {
                kind: FamilyKind::Interlayer,
                micromodulus: k.interlayer_micromodulus,
                critical_stretch: k.interlayer_critical_stretch,
            }),
            _ => None,
        }
    }

    /// The fibre step of every layer (bottom first), from the preset's ply stack.
    pub(super) fn ply_steps(
        m: &LaminateSpec,
        n_layers: usize,
    ) -> Result<Vec<[i32; 2]>, ModelError> {
        let invalid = |e: crate::config::layup::LayupError| ModelError::Invalid {
            field: "material.layup".into(),
            message: e.to_string(),
        };
        let layup = Layup::parse(&m.layup).map_err(invalid)?;
        layup.check_layers(n_layers).map_err(invalid)?;
        Ok(layup.directions().into_iter().map(fibre_step).collect())
    }

    pub(super) fn build(
        lattice: Lattice,
        m: &LaminateSpec,
        spec: &PresetFile,
        a: f64,
        progress: &mut SetupHook,
    ) -> Result<Body, ModelError> {
        let delta = spec.geometry.horizon_m;
        let k = LaminateConstants::derive(m, a, delta);
        let ply_steps = ply_steps(m, lattice.n_layers)?;
        let bonds = BondSet::build_with(
            &lattice,
            delta,
            spec.model.partial_volume,
            |layer, d| classify(&k, m.in_ply_bonds, ply_steps[layer], d),
            progress,
        )?;
        Ok(Body {
            lattice,
            bonds,
            constants: Constants::Laminate(k),
            ply_steps,
            node_volume_m3: a * a * a,
            horizon_m: delta,
        })
    }
}
