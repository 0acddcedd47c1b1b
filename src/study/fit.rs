//! The Lambert–Jonas fit of residual against impact velocity, as ballistics engineers report a
//! ballistic limit: `v_r = a·(v^p − v_bl^p)^(1/p)` for `v > v_bl`, 0 below (Lambert & Jonas, BRL
//! report 1852, 1976).
//!
//! Least squares over the perforating probes. For fixed `(v_bl, p)` the best `a` is linear,
//! `a = Σ v_r·g / Σ g²` with `g = (v^p − v_bl^p)^(1/p)`, so only `(v_bl, p)` are searched: on a grid over
//! `v_bl ∈ [lo, hi]` × `p ∈ [P_MIN, P_MAX]`, zoomed around the best cell a fixed number of times.
//! Deterministic (no random starts), so the same probes give bit-identical fits.

use serde::{Deserialize, Serialize};

/// Smallest exponent searched (p = 1: a linear law).
pub const P_MIN: f64 = 1.0;
/// Largest exponent searched.
pub const P_MAX: f64 = 10.0;
/// Grid points per axis and zoom rounds of the search.
const GRID: usize = 41;
const ROUNDS: usize = 30;

/// A fitted Lambert–Jonas law.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LambertJonas {
    /// Ballistic limit (m/s).
    pub v_bl_m_s: f64,
    /// Scale factor a (dimensionless; 1 for a plug-free, momentum-free target).
    pub a: f64,
    /// Exponent p.
    pub p: f64,
    /// Root-mean-square residual of the fit (m/s).
    pub rms_m_s: f64,
}

impl LambertJonas {
    /// Residual velocity predicted at impact velocity `v` (0 at or below the limit).
    pub fn residual(&self, v: f64) -> f64 {
        shape(v, self.v_bl_m_s, self.p) * self.a
    }
}

/// `(v^p − v_bl^p)^(1/p)`, 0 for `v ≤ v_bl`.
fn shape(v: f64, v_bl: f64, p: f64) -> f64 {
    if v <= v_bl {
        0.0
    } else {
        (v.powf(p) - v_bl.powf(p)).powf(1.0 / p)
    }
}

/// Best `a` and the sum of squared errors for fixed `(v_bl, p)`.
fn best_a(points: &[(f64, f64)], v_bl: f64, p: f64) -> (f64, f64) {
    let (mut gy, mut gg) = (0.0, 0.0);
    for &(v, vr) in points {
        let g = shape(v, v_bl, p);
        gy += g * vr;
        gg += g * g;
    }
    let a = if gg > 0.0 { gy / gg } else { 0.0 };
    let sse = points
        .iter()
        .map(|&(v, vr)| (a * shape(v, v_bl, p) - vr).powi(2))
        .sum();
    (a, sse)
}

/// Which bounds of its search a fit sits on (issue 20, item 6): `p` at [`P_MIN`] or [`P_MAX`], `v_bl` at
/// either end of the bracket `[lo, hi]` it was searched in. A fit at a bound is not a minimum of the
/// least squares but the edge of the box, and says so in `limit.json` and the scorecard.
pub fn at_bounds(f: &LambertJonas, lo: f64, hi: f64) -> Vec<String> {
    let near = |x: f64, b: f64, span: f64| (x - b).abs() <= 1e-6 * span.max(1e-12);
    let mut out = Vec::new();
    if near(f.p, P_MIN, P_MAX - P_MIN) {
        out.push(format!("p = {P_MIN} is the lowest exponent searched"));
    }
    if near(f.p, P_MAX, P_MAX - P_MIN) {
        out.push(format!("p = {P_MAX} is the highest exponent searched"));
    }
    if near(f.v_bl_m_s, lo, hi - lo) {
        out.push(format!("v_bl = {lo} m/s is the bracket's lower end"));
    } else if near(f.v_bl_m_s, hi, hi - lo) {
        out.push(format!("v_bl = {hi} m/s is the bracket's upper end"));
    }
    out
}

/// Fits `(v, v_r)` pairs of perforating probes with `v_bl` searched in `[lo, hi]` (the bracket of
/// the bisection, `hi` at most the slowest perforating probe). `None` with fewer than three points
/// (three parameters) or an empty interval.
pub fn fit(points: &[(f64, f64)], lo: f64, hi: f64) -> Option<LambertJonas> {
    if points.len() < 3 || !(lo.is_finite() && hi.is_finite()) || lo > hi || lo < 0.0 {
        return None;
    }
    let (mut b_lo, mut b_hi, mut p_lo, mut p_hi) = (lo, hi, P_MIN, P_MAX);
    let mut best = (f64::INFINITY, lo, P_MIN, 0.0);
    let at = |lo: f64, hi: f64, k: usize| lo + (hi - lo) * k as f64 / (GRID - 1) as f64;
    for _ in 0..ROUNDS {
        for i in 0..GRID {
            let v_bl = at(b_lo, b_hi, i);
            for j in 0..GRID {
                let p = at(p_lo, p_hi, j);
                let (a, sse) = best_a(points, v_bl, p);
                if sse < best.0 {
                    best = (sse, v_bl, p, a);
                }
            }
        }
        // Zoom to ±2 grid cells around the best point, inside the allowed box.
        let (db, dp) = (
            2.0 * (b_hi - b_lo) / (GRID - 1) as f64,
            2.0 * (p_hi - p_lo) / (GRID - 1) as f64,
        );
        b_lo = (best.1 - db).max(lo);
        b_hi = (best.1 + db).min(hi);
        p_lo = (best.2 - dp).max(P_MIN);
        p_hi = (best.2 + dp).min(P_MAX);
    }
    Some(LambertJonas {
        v_bl_m_s: best.1,
        a: best.3,
        p: best.2,
        rms_m_s: (best.0 / points.len() as f64).sqrt(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Synthetic probes from a known law (a = 0.85, p = 2.4, v_bl = 73 m/s: invented values in the
    /// range reported for plates and spheres) are fitted back to it.
    #[test]
    fn recovers_a_known_law() {
        let truth = LambertJonas {
            v_bl_m_s: 73.0,
            a: 0.85,
            p: 2.4,
            rms_m_s: 0.0,
        };
        let points: Vec<(f64, f64)> = [80.0, 95.0, 120.0, 160.0, 200.0, 260.0]
            .iter()
            .map(|&v| (v, truth.residual(v)))
            .collect();
        let f = fit(&points, 60.0, 80.0).expect("fit");
        assert!((f.v_bl_m_s - 73.0).abs() < 0.05, "{f:?}");
        assert!((f.a - 0.85).abs() < 2e-3, "{f:?}");
        assert!((f.p - 2.4).abs() < 0.02, "{f:?}");
        assert!(f.rms_m_s < 0.05, "{f:?}");
    }

    #[test]
    fn the_limit_stays_in_the_bracket() {
        // Data of a law with v_bl = 40 fitted with a bracket that excludes it.
        let truth = LambertJonas {
            v_bl_m_s: 40.0,
            a: 1.0,
            p: 2.0,
            rms_m_s: 0.0,
        };
        let points: Vec<(f64, f64)> = [60.0, 100.0, 200.0]
            .iter()
            .map(|&v| (v, truth.residual(v)))
            .collect();
        let f = fit(&points, 50.0, 60.0).expect("fit");
        assert!((50.0..=60.0).contains(&f.v_bl_m_s));
    }

    #[test]
    fn needs_three_points() {
        assert!(fit(&[(100.0, 50.0), (200.0, 170.0)], 50.0, 90.0).is_none());
        assert!(fit(&[(1.0, 0.5), (2.0, 1.5), (3.0, 2.5)], 2.0, 1.0).is_none());
        assert_eq!(
            LambertJonas {
                v_bl_m_s: 50.0,
                a: 1.0,
                p: 2.0,
                rms_m_s: 0.0
            }
            .residual(40.0),
            0.0
        );
    }

    #[test]
    fn a_fit_at_a_bound_is_flagged() {
        let f = LambertJonas {
            v_bl_m_s: 50.0,
            a: 1.0,
            p: P_MAX,
            rms_m_s: 0.0,
        };
        let b = at_bounds(&f, 50.0, 55.0);
        assert_eq!(b.len(), 2, "{b:?}");
        assert!(b[0].contains("highest exponent") && b[1].contains("lower end"));
        let inside = LambertJonas {
            v_bl_m_s: 52.0,
            p: 2.5,
            ..f
        };
        assert!(at_bounds(&inside, 50.0, 55.0).is_empty());
    }
}
