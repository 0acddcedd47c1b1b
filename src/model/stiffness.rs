//! The effective elastic stiffness of the lattice, from the stencil table (docs/MODEL.md §10 V2, V9).
//!
//! Under a small homogeneous strain ε (Cauchy–Born: every node follows x = (I + ε)X) a bond's stretch
//! (Eq. 4) is, to first order, s = ξ̂·ε·ξ̂ = m·ε_V with the Voigt strain ε_V = (ε_xx, ε_yy, ε_zz, γ_yz,
//! γ_xz, γ_xy) (engineering shears γ = 2ε) and m = (n_x², n_y², n_z², n_y n_z, n_x n_z, n_x n_y),
//! n = ξ/‖ξ‖. A bond stores the energy ½ c ν s² ‖ξ‖ V² (docs/MODEL.md §7), shared by its two nodes,
//! so the strain energy density of a node is
//!
//!   W = (1/V) Σ_j ¼ c ν s² ‖ξ‖ V² = ½ ε_V · C · ε_V,   C = ½ Σ_j c_j ν_j V ‖ξ_j‖ m_j m_jᵀ,
//!
//! i.e. C_ijkl = ½ Σ c ν V ξ_i ξ_j ξ_k ξ_l / ‖ξ‖³ in Voigt form (pascals). Central bonds give the Cauchy
//! relations (C12 = C66 and so on) by construction. This is what the verification tests measure from the
//! energy of deformed lattices; here it is summed directly, so `presets show --derived` can print it.
//! Pure: no I/O, and the body is not built (only the stencil and the bond families).

use nalgebra::{Matrix6, Vector3, Vector6};

use super::bonds::{stencils, Stencil};
use super::material::{IsotropicConstants, LaminateConstants};
use super::{laminate, ModelError};
use crate::config::{GeometryKind, MaterialSpec, Scenario};

/// The Voigt stiffness (Pa) of one node whose bonds are `bonds`: (reference vector ξ in m, c·ν in N/m⁶).
pub fn voigt(bonds: impl IntoIterator<Item = (Vector3<f64>, f64)>, volume_m3: f64) -> Matrix6<f64> {
    let mut c = Matrix6::zeros();
    for (xi, c_nu) in bonds {
        let len = xi.norm();
        let n = xi / len;
        let m = Vector6::new(
            n.x * n.x,
            n.y * n.y,
            n.z * n.z,
            n.y * n.z,
            n.x * n.z,
            n.x * n.y,
        );
        c += m * m.transpose() * (0.5 * c_nu * volume_m3 * len);
    }
    c
}

/// The Voigt stiffness of a node with the stencil's bonds for which `micromodulus(d)` gives c (N/m⁶);
/// `None` leaves the offset d out (no such bond). ν comes from the stencil.
pub fn of_stencil(
    stencil: &[Stencil],
    volume_m3: f64,
    mut micromodulus: impl FnMut([i32; 3]) -> Option<f64>,
) -> Matrix6<f64> {
    voigt(
        stencil
            .iter()
            .filter_map(|st| micromodulus(st.d).map(|c| (st.xi, c * st.nu))),
        volume_m3,
    )
}

/// The effective stiffness of a scenario's body.
#[derive(Debug, Clone, PartialEq)]
pub struct EffectiveStiffness {
    /// An interior node of an unbounded body of the material, every stencil bond present (isotropic
    /// materials; `None` for laminates, whose plies have no bulk of their own).
    pub bulk: Option<Matrix6<f64>>,
    /// Per layer, bottom first: a node away from the rim, with the bonds the body gives it (a face layer
    /// lacks the bonds that would leave the body; a ply has its in-ply bonds and the interlayer bonds to
    /// the plies that exist next to it).
    pub layers: Vec<Matrix6<f64>>,
    /// The mean of `layers`: the stiffness per unit volume of the whole thickness under one homogeneous
    /// strain.
    pub plate: Matrix6<f64>,
}

impl EffectiveStiffness {
    /// The stiffness of `scenario`'s body, from its stencil and bond families.
    pub fn of(scenario: &Scenario) -> Result<EffectiveStiffness, ModelError> {
        let g = &scenario.spec.geometry;
        let a = g.spacing_m;
        let volume = a * a * a;
        let stencil = stencils(a, g.horizon_m, scenario.spec.model.partial_volume);
        let (n_layers, periodic_z) = match g.kind {
            GeometryKind::Plate => ((g.thickness_m / a).round() as i32, false),
            GeometryKind::Block => ((g.lz_m / a).round() as i32, g.periodic[2]),
        };
        let exists = |k: i32, dz: i32| periodic_z || (0..n_layers).contains(&(k + dz));
        let (bulk, layers): (_, Vec<Matrix6<f64>>) = match &scenario.spec.material {
            MaterialSpec::Isotropic(m) => {
                let c = IsotropicConstants::derive(m, g.horizon_m).micromodulus;
                let bulk = of_stencil(&stencil, volume, |_| Some(c));
                let layers = (0..n_layers)
                    .map(|k| of_stencil(&stencil, volume, |d| exists(k, d[2]).then_some(c)))
                    .collect();
                (Some(bulk), layers)
            }
            MaterialSpec::Laminate(m) => {
                let constants = LaminateConstants::derive(m, a, g.horizon_m);
                let steps = laminate::ply_steps(m, n_layers.max(0) as usize)?;
                let layers = (0..n_layers)
                    .map(|k| {
                        of_stencil(&stencil, volume, |d| {
                            if !exists(k, d[2]) {
                                return None;
                            }
                            laminate::classify(&constants, m.in_ply_bonds, steps[k as usize], d)
                                .map(|f| f.micromodulus)
                        })
                    })
                    .collect();
                (None, layers)
            }
        };
        let plate = mean(&layers);
        Ok(EffectiveStiffness {
            bulk,
            layers,
            plate,
        })
    }
}

/// The mean of some matrices (zero for none).
fn mean(ms: &[Matrix6<f64>]) -> Matrix6<f64> {
    if ms.is_empty() {
        return Matrix6::zeros();
    }
    ms.iter().sum::<Matrix6<f64>>() / ms.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config;
    use crate::config::PartialVolume;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn v2_isotropic_bulk_is_cubic_with_c11_and_c12_of_the_targets() {
        // docs/MODEL.md §10 V2: C11 = 4.8071 GPa, C12 = 1.8467 GPa (no PV), quoted to 5 digits.
        let s = config::load("iso-60", &[]).unwrap();
        let c = EffectiveStiffness::of(&s).unwrap().bulk.unwrap();
        for i in 0..3 {
            assert!(
                rel(c[(i, i)], 4.8071e9) < 1e-5,
                "C{0}{0} {1:e}",
                i + 1,
                c[(i, i)]
            );
            // Central bonds: the Cauchy relation C44 = C12, and cubic symmetry.
            assert!(rel(c[(i + 3, i + 3)], 1.8467e9) < 1e-4, "C{0}{0}", i + 4);
            for j in 0..3 {
                if i != j {
                    assert!(rel(c[(i, j)], 1.8467e9) < 1e-4, "C{}{}", i + 1, j + 1);
                }
                // No coupling between normal and shear strains, nor between shears.
                assert!(c[(i, j + 3)].abs() < 1e-6 * c[(0, 0)]);
                if i != j {
                    assert!(c[(i + 3, j + 3)].abs() < 1e-6 * c[(0, 0)]);
                }
            }
        }
        assert!((c - c.transpose()).norm() < 1e-9 * c.norm());
    }

    #[test]
    fn v2_c11_is_the_stencil_sum_of_the_paper_micromodulus() {
        // C11 = ½ c V Σ ‖ξ‖ n_x⁴ with c = 18K/(πδ⁴), summed here by hand over the integer offsets with
        // i² + j² + k² ≤ 9 — an independent sum, not the stencil table.
        let (a, delta, k_bulk): (f64, f64, f64) = (0.0005, 0.0015, 2.528e9);
        let c = 18.0 * k_bulk / (std::f64::consts::PI * delta.powi(4));
        let mut c11 = 0.0;
        for i in -3i32..=3 {
            for j in -3i32..=3 {
                for k in -3i32..=3 {
                    let r2 = i * i + j * j + k * k;
                    if r2 == 0 || r2 > 9 {
                        continue;
                    }
                    let len = a * f64::from(r2).sqrt();
                    c11 += 0.5 * c * a.powi(3) * len * (f64::from(i) * a / len).powi(4);
                }
            }
        }
        let st = stencils(a, delta, PartialVolume::None);
        let m = of_stencil(&st, a.powi(3), |_| Some(c));
        assert!(rel(m[(0, 0)], c11) < 1e-12, "{:e} vs {c11:e}", m[(0, 0)]);
    }

    #[test]
    fn v9_single_zero_ply() {
        // docs/MODEL.md §10 V9: in-ply bonds only, fibre-line model: C11 = 21.759, C22 = 8.3285,
        // C12 = C66 = 2.6505 GPa (with Eq. 16's exact cm) [1e-4 rel]; nothing through the thickness.
        let s = config::load_sets(
            "lam0-60",
            &["geometry.thickness_m=0.0005", "material.layup=\"[0]\""],
        )
        .unwrap();
        let e = EffectiveStiffness::of(&s).unwrap();
        assert!(e.bulk.is_none());
        assert_eq!(e.layers.len(), 1);
        let c = e.layers[0];
        assert!(rel(c[(0, 0)], 21.759e9) < 1e-4, "C11 {:e}", c[(0, 0)]);
        assert!(rel(c[(1, 1)], 8.3285e9) < 1e-4, "C22 {:e}", c[(1, 1)]);
        assert!(rel(c[(0, 1)], 2.6505e9) < 1e-4, "C12 {:e}", c[(0, 1)]);
        assert!(rel(c[(5, 5)], 2.6505e9) < 1e-4, "C66 {:e}", c[(5, 5)]);
        for i in 0..6 {
            assert_eq!(c[(2, i)], 0.0, "no bond has a z component");
            assert_eq!(c[(3, i)], 0.0);
            assert_eq!(c[(4, i)], 0.0);
        }
        assert_eq!(e.plate, c);
    }

    #[test]
    fn plies_at_ninety_degrees_swap_c11_and_c22_and_plus_minus_45_flip_c16() {
        let load = |layup: &str| {
            let s = config::load_sets(
                "lam0-60",
                &[
                    "geometry.thickness_m=0.0005".to_string(),
                    format!("material.layup=\"{layup}\""),
                ],
            )
            .unwrap();
            EffectiveStiffness::of(&s).unwrap().layers[0]
        };
        let (c0, c90) = (load("[0]"), load("[90]"));
        assert!(rel(c90[(1, 1)], c0[(0, 0)]) < 1e-12);
        assert!(rel(c90[(0, 0)], c0[(1, 1)]) < 1e-12);
        let (p45, m45) = (load("[+45]"), load("[-45]"));
        assert!(p45[(0, 5)] > 0.0, "a +45° fibre couples ε_xx and γ_xy");
        assert!(rel(m45[(0, 5)], -p45[(0, 5)]) < 1e-12);
        assert!(rel(p45[(0, 0)], p45[(1, 1)]) < 1e-12);
    }

    #[test]
    fn the_interlayer_bonds_give_a_through_thickness_stiffness_of_em_between_two_plies() {
        // Two [0] plies: each node has its 25 interlayer bonds to the other ply, and ‖ξ‖ n_z⁴ = a cos³α,
        // so C33 = ½ cin V a Σ cos³α. Eq. 22 over one node's bonds says cin Σ cos³α V² = Em a², hence
        // C33 = ½ Em in each ply: the interface's stiffness Em (V10) shared by the nodes on its two sides.
        let s = config::load_sets(
            "lam0-60",
            &["geometry.thickness_m=0.001", "material.layup=\"[0]2\""],
        )
        .unwrap();
        let e = EffectiveStiffness::of(&s).unwrap();
        let em = 3.792e9;
        for c in &e.layers {
            assert!(rel(c[(2, 2)], 0.5 * em) < 1e-12, "C33 {:e}", c[(2, 2)]);
        }
    }
}
