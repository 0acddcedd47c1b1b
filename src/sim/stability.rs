//! Stable time step (docs/MODEL.md §6): the Eq. 14 estimate and the damped limit from ω_max, found by power
//! iteration on the linearised bond stiffness.

use std::ops::ControlFlow;

use rayon::prelude::*;

use super::disjoint::Disjoint;
use crate::model::Body;

/// Power iterations used for ω_max (enough for < 1% on the paper's lattices; the 0.8 safety factor of
/// the guard covers the rest, since power iteration approaches ω_max from below).
pub const POWER_ITERATIONS: usize = 80;

/// The stability figures of a body and time step.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Stability {
    /// Highest angular frequency of the undamaged lattice (rad/s).
    pub omega_max_rad_s: f64,
    /// ζ = χ·ω_max/2.
    pub zeta: f64,
    /// Δt_crit = (2/ω_max)(√(1+ζ²) − ζ) (s).
    pub dt_crit_s: f64,
    /// Eq. 14's estimate √(2ρ / Σ_j V c/‖ξ‖), minimised over nodes (s).
    pub dt_eq14_s: f64,
}

impl Stability {
    /// Compute the figures for `body` with damping χ (s).
    pub fn of(body: &Body, chi: f64) -> Stability {
        Self::of_with(body, chi, &mut |_| ControlFlow::Continue(()))
            .unwrap_or_else(|| unreachable!("a hook that never breaks"))
    }

    /// [`Stability::of`], calling `progress(fraction done)` every power iteration; `None` when it
    /// returned `Break`.
    pub fn of_with(
        body: &Body,
        chi: f64,
        progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
    ) -> Option<Stability> {
        let omega = omega_max_with(body, progress)?;
        Some(Self::with_omega(body, chi, omega))
    }

    /// The figures from an ω_max found before for the same body (it does not depend on χ).
    pub fn with_omega(body: &Body, chi: f64, omega: f64) -> Stability {
        let zeta = chi * omega / 2.0;
        Stability {
            omega_max_rad_s: omega,
            zeta,
            dt_crit_s: 2.0 / omega * ((1.0 + zeta * zeta).sqrt() - zeta),
            dt_eq14_s: eq14(body),
        }
    }
}

/// Eq. 14 (Silling & Askari 2005): Δt < √(2ρ / Σ_j V_j c_ij ν_ij/‖ξ_ij‖), the most restrictive node.
fn eq14(body: &Body) -> f64 {
    let b = &body.bonds;
    let mut sum = vec![0.0f64; body.nodes()];
    for run in &b.runs {
        let st = &b.stencils[run.stencil as usize];
        let c = b.families[run.family as usize].micromodulus * st.nu;
        for t in 0..run.len as usize {
            sum[run.node as usize + t] += body.node_volume_m3 * c / st.len;
            sum[run.nbr as usize + t] += body.node_volume_m3 * c / st.len;
        }
    }
    let rho = body.constants.density_kg_m3();
    sum.iter()
        .filter(|&&s| s > 0.0)
        .map(|&s| (2.0 * rho / s).sqrt())
        .fold(f64::INFINITY, f64::min)
}

/// ω_max = √λ_max of M⁻¹K, K the stiffness of the intact bonds linearised about the reference state,
/// clamped nodes removed. Deterministic start vector, fixed iteration count.
pub fn omega_max(body: &Body) -> f64 {
    omega_max_with(body, &mut |_| ControlFlow::Continue(())).unwrap_or(0.0)
}

/// [`omega_max`] with a progress hook called every iteration; `None` when it returned `Break`.
fn omega_max_with(body: &Body, progress: &mut dyn FnMut(f64) -> ControlFlow<()>) -> Option<f64> {
    let n = body.nodes();
    let clamped = &body.lattice.clamped;
    let mut x: [Vec<f64>; 3] = std::array::from_fn(|c| {
        (0..n)
            .map(|i| {
                if clamped[i] {
                    0.0
                } else {
                    pseudo_random((i * 3 + c) as u64)
                }
            })
            .collect()
    });
    let mut y: [Vec<f64>; 3] = std::array::from_fn(|_| vec![0.0; n]);
    let mut lambda = 0.0;
    for it in 0..POWER_ITERATIONS {
        if progress(it as f64 / POWER_ITERATIONS as f64).is_break() {
            return None;
        }
        apply_stiffness(body, &x, &mut y);
        let xy: f64 = (0..3).map(|c| dot(&x[c], &y[c])).sum();
        let xx: f64 = (0..3).map(|c| dot(&x[c], &x[c])).sum();
        lambda = xy / xx;
        let norm = (0..3).map(|c| dot(&y[c], &y[c])).sum::<f64>().sqrt();
        if norm == 0.0 {
            break;
        }
        for c in 0..3 {
            for (xi, yi) in x[c].iter_mut().zip(&y[c]) {
                *xi = yi / norm;
            }
        }
    }
    Some(lambda.max(0.0).sqrt())
}

/// y = M⁻¹K x: each bond once, colour by colour (slabs of one colour write disjoint nodes, see
/// `model::bonds`), then the clamped rows removed.
fn apply_stiffness(body: &Body, x: &[Vec<f64>; 3], y: &mut [Vec<f64>; 3]) {
    let b = &body.bonds;
    let rho = body.constants.density_kg_m3();
    let v = body.node_volume_m3;
    for o in y.iter_mut() {
        o.fill(0.0);
    }
    {
        let [y0, y1, y2] = &mut *y;
        let (d0, d1, d2) = (Disjoint::new(y0), Disjoint::new(y1), Disjoint::new(y2));
        for colour in &b.colours {
            colour.par_iter().for_each(|&gi| {
                let g = &b.groups[gi as usize];
                let (w0, w1) = (g.writes.0 as usize, g.writes.1 as usize);
                // SAFETY: groups of one colour have disjoint write ranges; colours run in turn.
                let [o0, o1, o2] =
                    unsafe { [d0.range(w0, w1), d1.range(w0, w1), d2.range(w0, w1)] };
                for run in &b.runs[g.runs.0 as usize..g.runs.1 as usize] {
                    let st = &b.stencils[run.stencil as usize];
                    let k = b.families[run.family as usize].micromodulus * st.nu * v / st.len / rho;
                    let e = st.xi.map(|c| c * st.inv_len);
                    let (i, j, n) = (run.node as usize, run.nbr as usize, run.len as usize);
                    for t in 0..n {
                        // f_i = k·e·(e·(x_i − x_j)), f_j = −f_i.
                        let proj = e[0] * (x[0][i + t] - x[0][j + t])
                            + e[1] * (x[1][i + t] - x[1][j + t])
                            + e[2] * (x[2][i + t] - x[2][j + t]);
                        let kp = k * proj;
                        let (li, lj) = (i + t - w0, j + t - w0);
                        o0[li] += kp * e[0];
                        o1[li] += kp * e[1];
                        o2[li] += kp * e[2];
                        o0[lj] -= kp * e[0];
                        o1[lj] -= kp * e[1];
                        o2[lj] -= kp * e[2];
                    }
                }
            });
        }
    }
    for yc in y.iter_mut() {
        for (o, clamped) in yc.iter_mut().zip(&body.lattice.clamped) {
            if *clamped {
                *o = 0.0;
            }
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// A deterministic value in (−1, 1) from an integer (splitmix64).
fn pseudo_random(seed: u64) -> f64 {
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}
