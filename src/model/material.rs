//! Engineering constants → bond micro-moduli and critical stretches (docs/MODEL.md §3–§4).
//!
//! Everything here is a pure function of the preset and the lattice geometry, so the numbers can be
//! printed (`presets show --derived`) and tested against docs/MODEL.md §10 V8.

use std::f64::consts::PI;

use crate::config::{IsotropicSpec, LaminateSpec};

/// What a bond family models; used for damage statistics and labels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FamilyKind {
    /// The single family of an isotropic material.
    Isotropic,
    /// In-ply matrix bond (Eq. 16, cm).
    Matrix,
    /// In-ply bond along the fibre: cm + cf (Eq. 16).
    Fibre,
    /// In-ply bond of the angular-blend option: cf cos²φ + cm sin²φ.
    Blend,
    /// Bond between adjacent plies (Eq. 22); broken ones are delamination.
    Interlayer,
}

impl FamilyKind {
    /// All kinds, in the order used for per-family counts.
    pub const ALL: [FamilyKind; 5] = [
        FamilyKind::Isotropic,
        FamilyKind::Matrix,
        FamilyKind::Fibre,
        FamilyKind::Blend,
        FamilyKind::Interlayer,
    ];

    /// Short name used in JSON and tables.
    pub fn name(self) -> &'static str {
        match self {
            FamilyKind::Isotropic => "isotropic",
            FamilyKind::Matrix => "matrix",
            FamilyKind::Fibre => "fibre",
            FamilyKind::Blend => "blend",
            FamilyKind::Interlayer => "interlayer",
        }
    }
}

/// One row of the bond family table: the kernel looks it up by a per-run index.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BondFamily {
    /// Which bonds the family is made of (isotropic, fibre, matrix, interlayer).
    pub kind: FamilyKind,
    /// Micromodulus c (N/m⁶).
    pub micromodulus: f64,
    /// Critical stretch of the family (s00 for isotropic; sf, sm, sin for laminates).
    pub critical_stretch: f64,
}

/// Derived constants of the isotropic material (docs/MODEL.md §3).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct IsotropicConstants {
    /// c = 18K/(πδ⁴) (N/m⁶).
    pub micromodulus: f64,
    /// s00 = √(5G0/(9Kδ)) (Eq. 5).
    pub critical_stretch: f64,
    /// α of Eq. 6.
    pub alpha: f64,
    /// Mass density ρ (kg/m³).
    pub density_kg_m3: f64,
}

impl IsotropicConstants {
    /// Derive c and s00 from K, G0 and δ unless given directly.
    pub fn derive(m: &IsotropicSpec, horizon_m: f64) -> Self {
        let micromodulus = m
            .micromodulus
            .unwrap_or(18.0 * m.bulk_modulus_pa / (PI * horizon_m.powi(4)));
        let critical_stretch = m.critical_stretch.unwrap_or(
            (5.0 * m.fracture_energy_j_m2 / (9.0 * m.bulk_modulus_pa * horizon_m)).sqrt(),
        );
        IsotropicConstants {
            micromodulus,
            critical_stretch,
            alpha: m.alpha,
            density_kg_m3: m.density_kg_m3,
        }
    }
}

/// Derived constants of the laminate (docs/MODEL.md §4), for the plies' lattice directions.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LaminateConstants {
    /// cm (Eq. 16), N/m⁶.
    pub matrix_micromodulus: f64,
    /// cf for 0°/90° plies (Eq. 16 with Σ‖ξ‖ along the fibre line, [D4]), N/m⁶.
    pub fiber_micromodulus_0: f64,
    /// cf for ±45° plies, N/m⁶.
    pub fiber_micromodulus_45: f64,
    /// cin (Eq. 22), N/m⁶.
    pub interlayer_micromodulus: f64,
    /// sf (Eq. 17 with cf(0°)), shared by every fibre orientation.
    pub fiber_critical_stretch: f64,
    /// sm (Eq. 17).
    pub matrix_critical_stretch: f64,
    /// sin (Eq. 23).
    pub interlayer_critical_stretch: f64,
    /// α of Eq. 6, applied to each family's critical stretch.
    pub alpha: f64,
    /// Mass density ρ (kg/m³).
    pub density_kg_m3: f64,
}

impl LaminateConstants {
    /// Derive the laminate constants. `a` is the lattice spacing (= ply thickness l), `delta` the horizon.
    pub fn derive(m: &LaminateSpec, a: f64, delta: f64) -> Self {
        let (e1, e2, kappa) = (m.e1_pa, m.e2_pa, m.fiber_volume_fraction);
        let volume = a.powi(3);
        let denom = e1 - e2 / 9.0;
        let cm = m
            .matrix_micromodulus
            .unwrap_or(8.0 * (1.0 - kappa) * e1 * e2 / (denom * PI * a * delta.powi(3)));
        let cf_for = |step: [i32; 2]| {
            2.0 * kappa * e1 * (e1 - e2) / (denom * fibre_line_length_sum(step, a, delta) * volume)
        };
        let cf0 = m.fiber_micromodulus.unwrap_or_else(|| cf_for([1, 0]));
        let cf45 = match m.fiber_micromodulus {
            // A direct override is the 0° value; keep the lattice ratio for the diagonal.
            Some(v) => {
                v * fibre_line_length_sum([1, 0], a, delta)
                    / fibre_line_length_sum([1, 1], a, delta)
            }
            None => cf_for([1, 1]),
        };
        let cin = m
            .interlayer_micromodulus
            .unwrap_or_else(|| m.matrix_modulus_pa * a * a / interlayer_cos3_sum(a, delta, volume));
        let griffith = |g: f64, c: f64| (10.0 * g / (PI * c * delta.powi(5))).sqrt();
        LaminateConstants {
            matrix_micromodulus: cm,
            fiber_micromodulus_0: cf0,
            fiber_micromodulus_45: cf45,
            interlayer_micromodulus: cin,
            fiber_critical_stretch: m
                .fiber_critical_stretch
                .unwrap_or_else(|| griffith(m.fiber_fracture_energy_j_m2, cf0)),
            matrix_critical_stretch: m
                .matrix_critical_stretch
                .unwrap_or_else(|| griffith(m.matrix_fracture_energy_j_m2, cm)),
            interlayer_critical_stretch: m
                .interlayer_critical_stretch
                .unwrap_or_else(|| griffith(m.matrix_fracture_energy_j_m2, cin)),
            alpha: m.alpha,
            density_kg_m3: m.density_kg_m3,
        }
    }

    /// cf of a ply whose fibre runs along the in-plane lattice step `step` ((1,0), (0,1), (1,±1)).
    pub fn fiber_micromodulus(&self, step: [i32; 2]) -> f64 {
        if step[0] != 0 && step[1] != 0 {
            self.fiber_micromodulus_45
        } else {
            self.fiber_micromodulus_0
        }
    }
}

/// Σ‖ξ_q‖ over the lattice nodes on the fibre line through a node, inside its horizon (Eq. 16, [D4]).
pub fn fibre_line_length_sum(step: [i32; 2], a: f64, delta: f64) -> f64 {
    let unit = a * f64::from(step[0] * step[0] + step[1] * step[1]).sqrt();
    let mut sum = 0.0;
    let mut n = 1.0;
    while n * unit <= delta * (1.0 + 1e-9) {
        sum += 2.0 * n * unit;
        n += 1.0;
    }
    sum
}

/// Σ cos³α V_i V_j over the bonds from an interior node to the next layer, per node (Eq. 22; the node
/// count × a² of the layer area cancels).
pub fn interlayer_cos3_sum(a: f64, delta: f64, volume: f64) -> f64 {
    let reach = (delta / a * (1.0 + 1e-9)).floor() as i32;
    let mut sum = 0.0;
    for di in -reach..=reach {
        for dj in -reach..=reach {
            let len = a * f64::from(di * di + dj * dj + 1).sqrt();
            if len <= delta * (1.0 + 1e-9) {
                sum += (a / len).powi(3) * volume * volume;
            }
        }
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn v8_isotropic_constants() {
        // docs/MODEL.md §10 V8: c = 2.86111e21, s0 = 0.018634 [1e-5 rel].
        let k = IsotropicConstants::derive(&IsotropicSpec::default(), 0.0015);
        assert!(rel(k.micromodulus, 2.86111e21) < 1e-5, "{}", k.micromodulus);
        assert!(
            rel(k.critical_stretch, 0.018634) < 1e-5,
            "{}",
            k.critical_stretch
        );
    }

    #[test]
    fn v8_laminate_constants() {
        // docs/MODEL.md §10 V8 [1e-5 rel]; critical stretches from docs/MODEL.md §4 and issue 3 [0.1%].
        let k = LaminateConstants::derive(&LaminateSpec::default(), 0.0005, 0.0015);
        assert!(rel(k.matrix_micromodulus, 1.19379e22) < 1e-5);
        assert!(rel(k.fiber_micromodulus_0, 3.58098e22) < 1e-5);
        assert!(rel(k.fiber_micromodulus_45, 5.06427e22) < 1e-5);
        assert!(rel(k.interlayer_micromodulus, 1.43288e22) < 1e-5);
        assert!(rel(k.fiber_critical_stretch, 0.01824) < 1e-3);
        assert!(rel(k.matrix_critical_stretch, 0.00912) < 1e-3);
        assert!(rel(k.interlayer_critical_stretch, 0.00833) < 1e-3);
    }

    #[test]
    fn fibre_line_sums() {
        // docs/MODEL.md §4: 0°: 2(a + 2a + 3a) = 6 mm; 45°: 6√2·a.
        let a = 0.0005;
        assert!((fibre_line_length_sum([1, 0], a, 3.0 * a) - 0.006).abs() < 1e-15);
        assert!((fibre_line_length_sum([1, 1], a, 3.0 * a) - 6.0 * 2f64.sqrt() * a).abs() < 1e-15);
    }
}
