//! Bisection on perforation for a ballistic limit, as a pure function of the probes so far: which
//! velocity to run next, or the bracket once it is narrow enough. The caller runs the probes (each a
//! normal run, reused when repeated) and calls again; the same probes always give the same next step.
//!
//! The bracket is `[lo, hi]` of **decided** outcomes only (issue 20, item 6): `hi` the lowest perforated
//! probe in the range, `lo` the highest probe below `hi` that stopped the ball (at rest or rebounding). A
//! probe whose ball was still moving into the plate when its run ended decides nothing: the caller
//! extends its run; one it could not extend and that lies inside the bracket ends the search with
//! [`RangeError::Undecided`]. Stopped when `hi − lo ≤ 2·tol`, or when the midpoint, rounded to
//! [`RESOLUTION_M_S`], is a velocity run already (so no tolerance can make it loop). Then, for the
//! Lambert–Jonas fit (three parameters), probes are added above `hi` at `hi + (HI − hi)·k/3`, k = 1, 2,
//! until three probes perforate.

use serde::{Deserialize, Serialize};

use super::outcome::End;

/// Velocities are rounded to this (m/s) so that midpoints make stable folder names; a tolerance below it
/// cannot be resolved (`ballistic-limit --tol` refuses one).
pub const RESOLUTION_M_S: f64 = 1e-6;

/// One probe: a run at an impact velocity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Probe {
    /// Impact velocity (m/s).
    pub velocity_m_s: f64,
    /// How the run left the ball.
    pub end: End,
    /// Final ball velocity along its travel (m/s; negative = rebounding).
    pub residual_velocity_m_s: f64,
}

impl Probe {
    fn perforated(&self) -> bool {
        self.end == End::Perforated
    }
}

/// What to do next.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Next {
    /// Run a probe at this velocity (m/s).
    Probe(f64),
    /// The bracket `[lo, hi]` (m/s) is final.
    Done {
        /// Highest velocity that did not perforate (m/s).
        lo: f64,
        /// Lowest velocity that perforated (m/s).
        hi: f64,
    },
}

/// Why the range cannot bracket the limit.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum RangeError {
    /// The lowest velocity of the range already perforates.
    #[error("the plate is perforated already at LO = {0} m/s: the ballistic limit is below the range; lower LO")]
    LoPerforates(f64),
    /// The highest velocity does not perforate.
    #[error("the plate is not perforated at HI = {0} m/s: the ballistic limit is above the range; raise HI")]
    HiHolds(f64),
    /// A probe inside the bracket ended with the ball still moving into the plate, and its run could
    /// not be made longer.
    #[error("the ball was still moving into the plate at the end of the run at {0} m/s, and the run cannot be made longer: perforation is undecided there")]
    Undecided(f64),
}

/// Rounds to [`RESOLUTION_M_S`] so that midpoints make stable folder names.
fn tidy(v: f64) -> f64 {
    (v / RESOLUTION_M_S).round() * RESOLUTION_M_S
}

fn probed(probes: &[Probe], v: f64) -> bool {
    probes.iter().any(|p| p.velocity_m_s == v)
}

/// The current bracket from the decided probes inside `[lo_range, hi_range]`: (highest stopped below
/// the lowest perforated, lowest perforated).
pub fn bracket(probes: &[Probe], lo_range: f64, hi_range: f64) -> (Option<f64>, Option<f64>) {
    let inside = || {
        probes
            .iter()
            .filter(move |p| p.velocity_m_s >= lo_range && p.velocity_m_s <= hi_range)
    };
    let hi = inside()
        .filter(|p| p.perforated())
        .map(|p| p.velocity_m_s)
        .min_by(f64::total_cmp);
    let lo = inside()
        .filter(|p| p.end == End::Stopped && hi.is_none_or(|h| p.velocity_m_s < h))
        .map(|p| p.velocity_m_s)
        .max_by(f64::total_cmp);
    (lo, hi)
}

/// Probes inside the range that contradict a monotone limit: stopped above `hi`.
pub fn non_monotone(probes: &[Probe], lo_range: f64, hi_range: f64) -> Vec<f64> {
    let (_, hi) = bracket(probes, lo_range, hi_range);
    let Some(hi) = hi else { return Vec::new() };
    probes
        .iter()
        .filter(|p| p.end == End::Stopped && p.velocity_m_s > hi && p.velocity_m_s <= hi_range)
        .map(|p| p.velocity_m_s)
        .collect()
}

/// The next step of the bisection over `[lo_range, hi_range]` with half-width `tol` (m/s), given
/// every probe run so far (probes outside the range are ignored).
pub fn next(probes: &[Probe], lo_range: f64, hi_range: f64, tol: f64) -> Result<Next, RangeError> {
    let (lo, hi) = bracket(probes, lo_range, hi_range);
    // An undecided probe where the limit may lie: nothing below it can be bracketed.
    let undecided = probes
        .iter()
        .filter(|p| {
            p.end == End::Moving && p.velocity_m_s >= lo_range && p.velocity_m_s <= hi_range
        })
        .filter(|p| lo.is_none_or(|l| p.velocity_m_s > l) && hi.is_none_or(|h| p.velocity_m_s < h))
        .map(|p| p.velocity_m_s)
        .min_by(f64::total_cmp);
    if let Some(v) = undecided {
        return Err(RangeError::Undecided(v));
    }
    let Some(hi) = hi else {
        return if probed(probes, hi_range) {
            Err(RangeError::HiHolds(hi_range))
        } else {
            Ok(Next::Probe(hi_range))
        };
    };
    let Some(lo) = lo else {
        return if probed(probes, lo_range) {
            Err(RangeError::LoPerforates(lo_range))
        } else {
            Ok(Next::Probe(lo_range))
        };
    };
    let mid = tidy(0.5 * (lo + hi));
    if hi - lo > 2.0 * tol && mid > lo && mid < hi && !probed(probes, mid) {
        return Ok(Next::Probe(mid));
    }
    let perforating = probes
        .iter()
        .filter(|p| p.perforated() && p.velocity_m_s >= hi && p.velocity_m_s <= hi_range)
        .count();
    if perforating < 3 {
        for k in 1..=2 {
            let v = tidy(hi + (hi_range - hi) * f64::from(k) / 3.0);
            if v > hi && v < hi_range && !probed(probes, v) {
                return Ok(Next::Probe(v));
            }
        }
        if !probed(probes, hi_range) {
            return Ok(Next::Probe(hi_range));
        }
    }
    Ok(Next::Done { lo, hi })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs the bisection against an oracle that perforates from `limit` on (residual √(v² − limit²)).
    fn solve(
        limit: f64,
        lo: f64,
        hi: f64,
        tol: f64,
        seed: &[f64],
    ) -> (Result<(f64, f64), RangeError>, Vec<Probe>) {
        let run = |v: f64| Probe {
            velocity_m_s: v,
            end: if v >= limit {
                End::Perforated
            } else {
                End::Stopped
            },
            residual_velocity_m_s: if v >= limit {
                (v * v - limit * limit).sqrt()
            } else {
                0.0
            },
        };
        let mut probes: Vec<Probe> = seed.iter().map(|&v| run(v)).collect();
        for _ in 0..100 {
            match next(&probes, lo, hi, tol) {
                Ok(Next::Probe(v)) => {
                    assert!(!probed(&probes, v), "probe {v} repeated");
                    probes.push(run(v));
                }
                Ok(Next::Done { lo, hi }) => return (Ok((lo, hi)), probes),
                Err(e) => return (Err(e), probes),
            }
        }
        panic!("no convergence");
    }

    #[test]
    fn the_bracket_holds_the_limit_and_is_consistent() {
        for limit in [12.3, 55.0, 73.2, 199.9] {
            let (r, probes) = solve(limit, 10.0, 400.0, 2.0, &[]);
            let (lo, hi) = r.expect("bracketed");
            assert!(lo < limit && limit <= hi, "{limit}: [{lo}, {hi}]");
            assert!(hi - lo <= 4.0);
            // Consistent: the probe at lo did not perforate, the one at hi did.
            let at = |v: f64| probes.iter().find(|p| p.velocity_m_s == v).expect("probe");
            assert!(at(lo).end == End::Stopped && at(hi).perforated());
            assert!(probes.iter().filter(|p| p.perforated()).count() >= 3);
        }
    }

    #[test]
    fn known_probes_shorten_the_search() {
        let (cold, p_cold) = solve(73.2, 10.0, 400.0, 5.0, &[]);
        let (warm, p_warm) = solve(73.2, 10.0, 400.0, 5.0, &[60.0, 100.0, 200.0]);
        let (cold, warm) = (cold.expect("cold"), warm.expect("warm"));
        assert!(warm.0 < 73.2 && 73.2 <= warm.1 && cold.0 < 73.2 && 73.2 <= cold.1);
        assert!(
            p_warm.len() - 3 < p_cold.len(),
            "{} vs {}",
            p_warm.len(),
            p_cold.len()
        );
    }

    #[test]
    fn a_range_that_does_not_bracket_is_refused() {
        assert_eq!(
            solve(5.0, 10.0, 400.0, 2.0, &[]).0,
            Err(RangeError::LoPerforates(10.0))
        );
        assert_eq!(
            solve(500.0, 10.0, 400.0, 2.0, &[]).0,
            Err(RangeError::HiHolds(400.0))
        );
    }

    #[test]
    fn non_monotone_probes_are_reported() {
        let p = |v, perforated| Probe {
            velocity_m_s: v,
            end: if perforated {
                End::Perforated
            } else {
                End::Stopped
            },
            residual_velocity_m_s: 0.0,
        };
        let probes = [p(50.0, false), p(60.0, true), p(70.0, false), p(80.0, true)];
        assert_eq!(bracket(&probes, 10.0, 100.0), (Some(50.0), Some(60.0)));
        assert_eq!(non_monotone(&probes, 10.0, 100.0), [70.0]);
    }

    #[test]
    fn only_decided_probes_bracket_and_an_undecided_one_inside_ends_the_search() {
        let p = |v, end| Probe {
            velocity_m_s: v,
            end,
            residual_velocity_m_s: 0.0,
        };
        // 40 stopped, 60 still moving, 100 perforated: 60 is inside the bracket and undecided.
        let probes = [
            p(40.0, End::Stopped),
            p(60.0, End::Moving),
            p(100.0, End::Perforated),
        ];
        assert_eq!(bracket(&probes, 10.0, 400.0), (Some(40.0), Some(100.0)));
        assert_eq!(
            next(&probes, 10.0, 400.0, 2.0),
            Err(RangeError::Undecided(60.0))
        );
        // A moving probe outside the bracket does not matter.
        let probes = [
            p(40.0, End::Stopped),
            p(50.0, End::Perforated),
            p(60.0, End::Moving),
        ];
        assert_eq!(next(&probes, 10.0, 400.0, 2.0), Ok(Next::Probe(45.0)));
    }

    #[test]
    fn a_tolerance_below_the_resolution_ends_instead_of_repeating_a_probe() {
        // Issue 19 item 1: at tol 1e-7 the rounded midpoint becomes a velocity run already, which
        // used to be asked for again forever.
        let (r, probes) = solve(73.2, 10.0, 400.0, 1e-7, &[]);
        let (lo, hi) = r.expect("bracketed");
        assert!(
            lo < 73.2 && 73.2 <= hi && hi - lo <= 2.0 * RESOLUTION_M_S,
            "[{lo}, {hi}]"
        );
        assert!(probes.len() < 60, "{}", probes.len());
    }
}
