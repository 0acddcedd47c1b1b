//! The rigid spherical projectile and its contact with the plate (docs/MODEL.md §5 [D10]).

use nalgebra::Vector3;

use crate::config::{ContactLaw, Motion, ProjectileSpec};

/// The projectile's state and parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Sphere {
    /// Centre position (m).
    pub center: Vector3<f64>,
    /// Velocity (m/s).
    pub vel: Vector3<f64>,
    /// Radius Rp (m).
    pub radius: f64,
    /// Mass ρp·4/3·π·Rp³ (kg).
    pub mass: f64,
    /// Free (momentum exchange) or prescribed constant velocity.
    pub motion: Motion,
    /// Penalty force or kinematic projection (docs/MODEL.md [D10]).
    pub contact: ContactLaw,
    /// K_p of the penalty law (N/m²).
    pub penalty: f64,
    /// Total force the plate exerted on the sphere in the last evaluation (N).
    pub force: Vector3<f64>,
    /// Whether any node touched the sphere in the last evaluation.
    pub in_contact: bool,
}

impl Sphere {
    /// The sphere of a preset, its lowest point `gap_m` above the top face `top_z` (m), on the axis.
    pub fn new(spec: &ProjectileSpec, axis_xy: [f64; 2], top_z: f64) -> Sphere {
        let mass = spec.density_kg_m3 * 4.0 / 3.0 * std::f64::consts::PI * spec.radius_m.powi(3);
        Sphere {
            center: Vector3::new(axis_xy[0], axis_xy[1], top_z + spec.gap_m + spec.radius_m),
            vel: Vector3::new(0.0, 0.0, -spec.velocity_m_s),
            radius: spec.radius_m,
            mass,
            motion: spec.motion,
            contact: spec.contact,
            penalty: spec.penalty_n_m2,
            force: Vector3::zeros(),
            in_contact: false,
        }
    }

    /// Penalty force on a node at `p` (N, `fix indent` law `K_p (Rp − r)²` along the outward normal) and
    /// the stored energy `K_p (Rp − r)³/3` (J); `None` outside the sphere.
    #[inline]
    pub fn penalty_force(&self, p: [f64; 3]) -> Option<([f64; 3], f64)> {
        let (d, r) = self.inside(p)?;
        let depth = self.radius - r;
        if r == 0.0 {
            return Some(([0.0; 3], self.penalty * depth.powi(3) / 3.0));
        }
        let mag = self.penalty * depth * depth / r;
        Some(((d * mag).into(), self.penalty * depth.powi(3) / 3.0))
    }

    /// Kinematic contact: the point on the sphere's surface radially outward of `p`, or `None` when
    /// `p` is outside.
    #[inline]
    pub fn project_out(&self, p: [f64; 3]) -> Option<[f64; 3]> {
        let (d, r) = self.inside(p)?;
        // A node exactly at the centre is pushed straight down, the direction of travel.
        let n = if r > 0.0 {
            d / r
        } else {
            Vector3::new(0.0, 0.0, -1.0)
        };
        Some((self.center + n * self.radius).into())
    }

    /// The offset of `p` from the centre and its length, when `p` is strictly inside the sphere.
    #[inline]
    fn inside(&self, p: [f64; 3]) -> Option<(Vector3<f64>, f64)> {
        let d = Vector3::from(p) - self.center;
        let r2 = d.norm_squared();
        (r2 < self.radius * self.radius).then(|| (d, r2.sqrt()))
    }

    /// Kinetic energy ½MV² (J).
    pub fn kinetic_energy(&self) -> f64 {
        0.5 * self.mass * self.vel.norm_squared()
    }

    /// Whether the sphere's velocity is integrated (free) or held (prescribed).
    pub fn is_free(&self) -> bool {
        self.motion == Motion::Free
    }
}
