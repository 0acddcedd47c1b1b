//! Scenario → [`Body`]: the lattice, the bond families and the constants, built once per run.
//! Pure: no I/O, no threads.

pub mod bonds;
pub mod lattice;
pub mod material;

use crate::config::{MaterialSpec, Scenario};
use bonds::{BondError, BondSet};
use lattice::Lattice;
use material::{BondFamily, FamilyKind, IsotropicConstants, LaminateConstants};

/// The material constants a body was built with.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Constants {
    Isotropic(IsotropicConstants),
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

    /// c_S of the short-range contact (MODEL.md [D11]): c (isotropic) or cm (laminate).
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
    #[error(transparent)]
    Bonds(#[from] BondError),
    #[error("{field}: {message}")]
    Invalid { field: String, message: String },
}

/// Everything fixed during a run: nodes, bonds, constants.
#[derive(Debug, Clone)]
pub struct Body {
    pub lattice: Lattice,
    pub bonds: BondSet,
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
                let bonds = BondSet::build(&lattice, g.horizon_m, spec.model.partial_volume, |_, _| {
                    Some(family)
                })?;
                Ok(Body {
                    lattice,
                    bonds,
                    constants: Constants::Isotropic(k),
                    ply_steps: Vec::new(),
                    node_volume_m3: a * a * a,
                    horizon_m: g.horizon_m,
                })
            }
            MaterialSpec::Laminate(m) => laminate::build(lattice, m, spec, a),
        }
    }

    /// Number of nodes.
    pub fn nodes(&self) -> usize {
        self.lattice.len()
    }
}

mod laminate {
    //! Laminate bond families (MODEL.md §4), filled in by the laminate module.
    use super::*;
    use crate::config::{LaminateSpec, PresetFile};

    pub(super) fn build(
        _lattice: Lattice,
        _m: &LaminateSpec,
        _spec: &PresetFile,
        _a: f64,
    ) -> Result<Body, ModelError> {
        Err(ModelError::Invalid {
            field: "material.kind".into(),
            message: "laminates are not available in this build".into(),
        })
    }
    #[allow(unused)]
    fn _k(_: LaminateConstants) {}
}
