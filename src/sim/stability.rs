//! Stable time step (MODEL.md §6): the Eq. 14 estimate and the damped limit from ω_max, found by power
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
        let zeta = chi * omega / 2.0;
        Some(Stability {
            omega_max_rad_s: omega,
            zeta,
            dt_crit_s: 2.0 / omega * ((1.0 + zeta * zeta).sqrt() - zeta),
            dt_eq14_s: eq14(body),
        })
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

/// y = M⁻¹K x over groups in parallel.
fn apply_stiffness(body: &Body, x: &[Vec<f64>; 3], y: &mut [Vec<f64>; 3]) {
    let b = &body.bonds;
    let rho = body.constants.density_kg_m3();
    let v = body.node_volume_m3;
    let [y0, y1, y2] = y;
    let (d0, d1, d2) = (Disjoint::new(y0), Disjoint::new(y1), Disjoint::new(y2));
    b.groups.par_iter().for_each(|g| {
        let (n0, n1) = (g.nodes.0 as usize, g.nodes.1 as usize);
        // SAFETY: group node ranges are disjoint.
        let mut out = unsafe { [d0.range(n0, n1), d1.range(n0, n1), d2.range(n0, n1)] };
        for o in out.iter_mut() {
            o.fill(0.0);
        }
        let [o0, o1, o2] = &mut out;
        for run in &b.runs[g.runs.0 as usize..g.runs.1 as usize] {
            let st = &b.stencils[run.stencil as usize];
            let k = b.families[run.family as usize].micromodulus * st.nu * v / st.len / rho;
            let e = st.xi.map(|c| c * st.inv_len);
            let (i, j, n) = (run.node as usize, run.nbr as usize, run.len as usize);
            let l = i - n0;
            stiffness_run(
                k,
                e,
                [&x[0][i..i + n], &x[1][i..i + n], &x[2][i..i + n]],
                [&x[0][j..j + n], &x[1][j..j + n], &x[2][j..j + n]],
                [&mut o0[l..l + n], &mut o1[l..l + n], &mut o2[l..l + n]],
            );
        }
        for (t, clamped) in body.lattice.clamped[n0..n1].iter().enumerate() {
            if *clamped {
                for o in out.iter_mut() {
                    o[t] = 0.0;
                }
            }
        }
    });
}

/// One run of the linearised stiffness: out_i += k·e·(e·(x_i − x_j)). Separate slice parameters let
/// the compiler vectorise.
#[inline]
fn stiffness_run(k: f64, e: [f64; 3], xi: [&[f64]; 3], xj: [&[f64]; 3], out: [&mut [f64]; 3]) {
    let [o0, o1, o2] = out;
    let n = o0.len();
    let (xi0, xi1, xi2) = (&xi[0][..n], &xi[1][..n], &xi[2][..n]);
    let (xj0, xj1, xj2) = (&xj[0][..n], &xj[1][..n], &xj[2][..n]);
    let (o1, o2) = (&mut o1[..n], &mut o2[..n]);
    for t in 0..n {
        let proj = e[0] * (xi0[t] - xj0[t]) + e[1] * (xi1[t] - xj1[t]) + e[2] * (xi2[t] - xj2[t]);
        let kp = k * proj;
        o0[t] += kp * e[0];
        o1[t] += kp * e[1];
        o2[t] += kp * e[2];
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
