//! Stable time step (docs/MODEL.md §6): the Eq. 14 estimate and the damped limit from ω_max.
//!
//! ω_max comes from the dispersion relation of the body's layer stack ([`dispersion`]): a certified upper
//! bound of the largest frequency of the linearised bond stiffness, found in milliseconds. The power
//! iteration on the body's own operator ([`omega_max_power`], 80 iterations) stays as the reference the
//! tests compare it with: it approaches the plate's ω_max from below, the dispersion bound lies above it.

use std::ops::ControlFlow;

use rayon::prelude::*;

use super::disjoint::Disjoint;
use crate::model::Body;

pub mod dispersion;

/// Power iterations of [`omega_max_power`] (within 0.4% of the 400-iteration value on the paper's
/// plates, from below).
pub const POWER_ITERATIONS: usize = 80;

/// How ω_max is found: the name `bench --json` reports.
pub const OMEGA_MAX_METHOD: &str = "dispersion";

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

    /// [`Stability::of`], calling `progress(fraction done)` before and after the search; `None` when
    /// it returned `Break`.
    pub fn of_with(
        body: &Body,
        chi: f64,
        progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
    ) -> Option<Stability> {
        if progress(0.0).is_break() {
            return None;
        }
        let omega = omega_max(body);
        if progress(1.0).is_break() {
            return None;
        }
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

/// ω_max (rad/s) the stable step uses: the dispersion relation's certified upper bound
/// ([`dispersion::omega_max`]).
pub fn omega_max(body: &Body) -> f64 {
    dispersion::omega_max(body).omega_max_rad_s
}

/// ω_max = √λ_max of M⁻¹K, K the stiffness of the intact bonds linearised about the reference state,
/// clamped nodes removed, by [`POWER_ITERATIONS`] power iterations (a lower estimate). Deterministic
/// start vector, fixed iteration count. The reference the dispersion bound is tested against.
pub fn omega_max_power(body: &Body) -> f64 {
    omega_max_power_n(body, POWER_ITERATIONS)
}

/// [`omega_max_power`] with `iterations` iterations.
pub fn omega_max_power_n(body: &Body, iterations: usize) -> f64 {
    power_iteration(body, iterations, &mut |_| ControlFlow::Continue(())).unwrap_or(0.0)
}

/// The power iteration with a progress hook called every iteration; `None` when it returned `Break`.
fn power_iteration(
    body: &Body,
    iterations: usize,
    progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Option<f64> {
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
    for it in 0..iterations {
        if progress(it as f64 / iterations as f64).is_break() {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config;

    fn plate(preset: &str, partial_volume: &str) -> Body {
        let set = vec![format!("model.partial_volume=\"{partial_volume}\"")];
        Body::build(&config::load_sets(preset, &set).expect("preset")).expect("body")
    }

    /// A block of `n` nodes (a = 0.5 mm, δ = `horizon`), epoxy, no projectile.
    fn block(n: [usize; 3], periodic: [bool; 3], horizon: f64) -> Body {
        block_with(n, periodic, horizon, &[])
    }

    /// [`block`] with preset overrides.
    fn block_with(n: [usize; 3], periodic: [bool; 3], horizon: f64, sets: &[&str]) -> Body {
        let a = 0.0005;
        let text = format!(
            "[geometry]\nkind = \"block\"\nlx_m = {:e}\nly_m = {:e}\nlz_m = {:e}\nperiodic = [{}, {}, {}]\n\
             spacing_m = {a:e}\nhorizon_m = {horizon:e}\n[model]\nshort_range_contact = false\n\
             [projectile]\nenabled = false\n",
            n[0] as f64 * a,
            n[1] as f64 * a,
            n[2] as f64 * a,
            periodic[0],
            periodic[1],
            periodic[2],
        );
        let sets = config::Override::parse_all(sets).expect("KEY=VALUE");
        let s = config::parse("test.toml", "test", &text, &sets).expect("block");
        Body::build(&s).expect("body")
    }

    /// k_b = c V / (ρ ‖ξ‖) of the epoxy for a bond of length `len` (no partial volume).
    fn k_bond(body: &Body, len: f64) -> f64 {
        let c = body.bonds.families[0].micromodulus;
        c * body.node_volume_m3 / (body.constants.density_kg_m3() * len)
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn dispersion_bounds_the_power_iteration_on_the_paper_plates() {
        // The paper's three plates, partial volumes off and on. The slab bound must lie above the power
        // iteration (it bounds the plate's ω_max, which the power iteration approaches from below) and
        // within 0.6% of it: the 80-iteration value sits 0.3–0.4% below the 400-iteration one
        // (docs/MODEL.md §6), and the slab's ω_max exceeds the plate's only by the confinement of the top
        // mode to a disk of ~37 spacings (measured 0.08–0.16% above the 400-iteration value).
        for preset in ["iso-60", "lam0-60", "lam45-100"] {
            for pv in ["none", "lammps"] {
                let b = plate(preset, pv);
                let d = dispersion::omega_max(&b);
                let p = omega_max_power(&b);
                let ratio = d.omega_max_rad_s / p;
                assert!(
                    (1.0..1.006).contains(&ratio),
                    "{preset} pv={pv}: dispersion {:e} vs power {p:e} ({ratio})",
                    d.omega_max_rad_s
                );
                // The certified bound and the best value found agree to the search's gap.
                let gap = d.omega_max_rad_s / d.omega_found_rad_s - 1.0;
                assert!((0.0..=dispersion::REL_GAP).contains(&gap), "gap {gap}");
                // Hence the stable step is never longer than the power iteration's, for any damping.
                for chi in [0.0, 1e-7] {
                    let (sd, sp) = (
                        Stability::with_omega(&b, chi, d.omega_max_rad_s),
                        Stability::with_omega(&b, chi, p),
                    );
                    // d ln Δt_crit / d ln ω = −1 − ζ/√(1+ζ²) lies in [−2, −1]: Δt_crit moves by at
                    // most twice ω's relative change.
                    assert!(sd.dt_crit_s <= sp.dt_crit_s);
                    assert!(sd.dt_crit_s > sp.dt_crit_s / 1.006f64.powi(2));
                }
            }
        }
    }

    #[test]
    fn dispersion_bounds_the_power_iteration_on_the_refined_lattice() {
        // The paper plate at a = 0.375 mm (δ = 3a, 8 layers, 71,560 nodes): the same bound and the same
        // tolerance as on the paper's lattice (the gap is mostly the 80 iterations' convergence, which
        // does not depend on the spacing; on the 0.25 mm plate the two differ by 0.42 %).
        let set: Vec<String> = [
            "geometry.spacing_m=0.375e-3",
            "geometry.horizon_m=1.125e-3",
            "run.dt_s=1.5e-7",
        ]
        .map(String::from)
        .to_vec();
        let b = Body::build(&config::load_sets("iso-60-pmb", &set).expect("preset")).expect("body");
        assert_eq!(b.lattice.n_layers, 8);
        let ratio = omega_max(&b) / omega_max_power(&b);
        assert!((1.0..1.006).contains(&ratio), "{ratio}");
    }

    #[test]
    fn dispersion_is_bit_identical_for_one_and_two_threads() {
        let b = plate("lam45-100", "lammps");
        let run = |n| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap();
            pool.install(|| dispersion::omega_max(&b))
        };
        assert_eq!(run(1), run(2));
    }

    #[test]
    fn dispersion_lies_within_0_2_percent_of_400_power_iterations_on_the_iso_plate() {
        // 400 iterations converge further (docs/MODEL.md §6): the bound stays above, and closer.
        let b = plate("iso-60", "none");
        let d = omega_max(&b);
        let p = omega_max_power_n(&b, 400);
        assert!(d >= p && d < 1.002 * p, "{d:e} vs {p:e}");
    }

    #[test]
    fn the_maximum_is_not_at_the_zone_corner() {
        // With δ = 3a, bonds with an even coordinate sum are silent at k = (π/a)(1, 1): the top branch
        // peaks near 0.54 π/a along an axis instead, more than 10% above the corner on the iso plate (so
        // the zone must be searched).
        let b = plate("iso-60", "none");
        let slab = dispersion::Slab::of(&b);
        let kc = std::f64::consts::PI / b.lattice.spacing_m;
        let corner = slab.lambda_max([kc, kc, 0.0]).sqrt();
        let d = slab.omega_max();
        assert!(
            d.omega_max_rad_s > 1.1 * corner,
            "{:e} vs corner {corner:e}",
            d.omega_max_rad_s
        );
        let kx = d.k_at_max[0].abs().max(d.k_at_max[1].abs()) / kc;
        assert!((0.5..0.6).contains(&kx), "k at max {:?}", d.k_at_max);
    }

    #[test]
    fn ring_of_nodes_has_the_closed_form_omega_max() {
        // 32 nodes along x, periodic, one node thick (δ = 3a): bonds only along x at a, 2a, 3a, each
        // k_m = cV/(ρ m a). ω²(θ) = Σ_m 2 k_m (1 − cos mθ), θ = k a; ω²' ∝ sin θ + sin 2θ + sin 3θ =
        // sin 2θ (2 cos θ + 1) vanishes at θ = π/2, 2π/3 and π, where ω² = (cV/ρa)·{11/3, 9/2, 16/3}:
        // the maximum is θ = π, ω² = (16/3) cV/(ρa), which the even ring contains as a mode.
        let b = block([32, 1, 1], [true, false, false], 0.0015);
        let a = b.lattice.spacing_m;
        let exact = (16.0 / 3.0 * k_bond(&b, a)).sqrt();
        let d = omega_max(&b);
        assert!(
            d >= exact && rel(d, exact) < dispersion::REL_GAP,
            "{d:e} vs {exact:e}"
        );
        // The ring's own operator: the power iteration converges to the same mode (an isolated top
        // eigenvalue of a 96-dimensional operator, 3000 iterations).
        let p = omega_max_power_n(&b, 3000);
        assert!(rel(p, exact) < 1e-3, "{p:e} vs {exact:e}");
    }

    #[test]
    fn v7_pair_is_bounded_by_the_chain_it_belongs_to() {
        // docs/MODEL.md §10 V7: two nodes, one bond of length a, c = 2.86111e21: ω² = 2 k_b
        // (1.0490e6 rad/s, what the power iteration gives for this body exactly). The slab
        // of that body is an infinite chain of such bonds, ω² = max 2 k_b (1 − cos θ) = 4 k_b: the
        // dispersion value is an upper bound, √2 above the pair's (the bound is tight only for bodies
        // large enough to hold a zone-boundary wave).
        let b = block_with(
            [2, 1, 1],
            [false; 3],
            0.0005,
            &["material.micromodulus=2.86111e21"],
        );
        let a = b.lattice.spacing_m;
        let pair = (2.0 * k_bond(&b, a)).sqrt();
        assert!(rel(pair, 1.0490e6) < 1e-4, "{pair:e}");
        let d = omega_max(&b);
        assert!(rel(d, 2f64.sqrt() * pair) < dispersion::REL_GAP, "{d:e}");
        assert!(rel(omega_max_power(&b), pair) < 1e-9);
    }

    #[test]
    fn periodic_block_modes_lie_below_the_bound_in_three_dimensions() {
        // The V3 block (32a × 8a × 8a, periodic in x, y, z): its modes are the slab's at the block's
        // wave vectors, so 400 power iterations stay below the bound, which here scans kz as well.
        let b = block([32, 8, 8], [true; 3], 0.0015);
        let d = dispersion::omega_max(&b);
        let p = omega_max_power_n(&b, 400);
        assert!(p <= d.omega_max_rad_s, "{p:e} vs {:e}", d.omega_max_rad_s);
        assert!(
            p > 0.99 * d.omega_max_rad_s,
            "{p:e} vs {:e}",
            d.omega_max_rad_s
        );
        // An unbounded body has the largest ω_max: the plate's slab lies below the bulk.
        let plate = omega_max(&plate("iso-60", "none"));
        assert!(plate <= d.omega_max_rad_s * (1.0 + dispersion::REL_GAP));
    }

    #[test]
    fn cancelling_the_stability_hook_gives_none() {
        let b = block([4, 4, 4], [false; 3], 0.0015);
        assert!(Stability::of_with(&b, 0.0, &mut |_| ControlFlow::Break(())).is_none());
        assert!(Stability::of_with(&b, 0.0, &mut |_| ControlFlow::Continue(())).is_some());
    }
}
