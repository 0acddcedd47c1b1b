//! A run's whole state between two steps ([`SimState`]), so that a run stopped at step k and rebuilt
//! from it ([`Simulation::resume`]) takes steps k+1, k+2, … bit for bit as the uninterrupted run does.
//! The file around it (header, digest, refusal of another binary or case) is `export::checkpoint`'s.
//!
//! What is kept: every array of [`State`] (positions, velocities, the forces of the last evaluation
//! that the next half kick uses, intact flags and counts, β of the last evaluation, the per-node
//! damping power and broken-bond energy the observers read), the sphere's position, velocity, force and
//! contact flag, the energy integrals and counters, the step, and ω_max (so that no bound is computed
//! again; [`Stability::with_omega`] gives the same Δt_crit bits as the bound did).
//!
//! What is not kept, because it is rebuilt to the same effect:
//! - the body (lattice, bonds, constants): built again from the scenario, deterministically;
//! - the short-range contact list: built afresh from the restored positions and intact flags. It is a
//!   superset of the pairs within their contact distance d_ij (`sim::contact`'s invariant, which holds for
//!   any binned positions), and the force adds only pairs with r < d_ij, each node's in ascending
//!   order, so the forces are the same bits whichever valid list is used; only the steps at which
//!   later list updates happen differ (tested by `resumed_runs_continue_bit_for_bit` below);
//! - the quiet flags and per-slab partials: rewritten by every step before they are read;
//! - the wall-time accounting (`phase_times`): not part of the results.

use std::ops::ControlFlow;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::{SetupHook, SimError, Simulation};
use crate::config::Scenario;
use crate::model::Body;
use crate::sim::state::State;

/// The sphere's changing part (the rest comes from the preset).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SphereState {
    /// Centre position (m).
    pub center: [f64; 3],
    /// Velocity (m/s).
    pub vel: [f64; 3],
    /// Force of the last evaluation (N), used by the next half kick.
    pub force: [f64; 3],
    /// Whether a node touched it in the last evaluation.
    pub in_contact: bool,
}

/// The integrals and counters of a run that later steps and the summary read.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Integrals {
    /// ∫ damping power dt (J).
    pub damping_j: f64,
    /// Damping power of the last evaluation (W).
    pub damping_power_w: f64,
    /// Elastic energy of bonds at the moment they broke (J).
    pub broken_j: f64,
    /// Directed bonds broken so far.
    pub broken_total: u64,
    /// Largest upward contact force so far (N).
    pub max_force_n: f64,
    /// Time of the last step in contact (s).
    pub last_contact_s: f64,
    /// Whether the sphere has touched the plate.
    pub had_contact: bool,
    /// Time of the last step that broke a bond (s).
    pub last_break_s: f64,
    /// The early stop ended the run.
    pub stopped_early: bool,
}

/// Everything of a [`Simulation`] between two steps that its later steps depend on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimState {
    /// Steps taken.
    pub step: u64,
    /// ω_max of the run (rad/s).
    pub omega_max_rad_s: f64,
    /// The node and bond arrays.
    pub state: State,
    /// The sphere, when the run has one.
    pub sphere: Option<SphereState>,
    /// Integrals and counters.
    pub integrals: Integrals,
}

impl Simulation {
    /// A copy of the state between two steps, for a checkpoint.
    pub fn capture(&self) -> SimState {
        SimState {
            step: self.step,
            omega_max_rad_s: self.stability.omega_max_rad_s,
            state: self.state.clone(),
            sphere: self.sphere.as_ref().map(|s| SphereState {
                center: s.center.into(),
                vel: s.vel.into(),
                force: s.force.into(),
                in_contact: s.in_contact,
            }),
            integrals: Integrals {
                damping_j: self.damping_j,
                damping_power_w: self.damping_power_w,
                broken_j: self.broken_j,
                broken_total: self.broken_total,
                max_force_n: self.max_force_n,
                last_contact_s: self.last_contact_s,
                had_contact: self.had_contact,
                last_break_s: self.last_break_s,
                stopped_early: self.stopped_early,
            },
        }
    }

    /// The run of `scenario` continued from `saved` (a [`Simulation::capture`] of a run of the same
    /// scenario): the body is built again, the contact list afresh from the saved positions. A state
    /// whose sizes do not fit the scenario's body is refused ([`SimError::Checkpoint`]).
    pub fn resume(
        scenario: &Scenario,
        threads: Option<usize>,
        saved: SimState,
        setup: &mut SetupHook,
    ) -> Result<Simulation, SimError> {
        let body = super::build_body(scenario, setup)?;
        let SimState {
            step,
            omega_max_rad_s,
            state,
            sphere,
            integrals: i,
        } = saved;
        check_sizes(&body, &state)?;
        let mut sim = Simulation::with_body_setup(
            Arc::new(body),
            Some(omega_max_rad_s),
            scenario,
            threads,
            setup,
            Some(state),
        )?;
        match (sim.sphere.as_mut(), sphere) {
            (Some(s), Some(saved)) => {
                s.center = saved.center.into();
                s.vel = saved.vel.into();
                s.force = saved.force.into();
                s.in_contact = saved.in_contact;
            }
            (None, None) => {}
            _ => {
                return Err(SimError::Checkpoint(
                    "the projectile is enabled in one and not in the other".into(),
                ))
            }
        }
        sim.step = step;
        sim.time = step as f64 * sim.dt;
        sim.damping_j = i.damping_j;
        sim.damping_power_w = i.damping_power_w;
        sim.broken_j = i.broken_j;
        sim.broken_total = i.broken_total;
        sim.max_force_n = i.max_force_n;
        sim.last_contact_s = i.last_contact_s;
        sim.had_contact = i.had_contact;
        sim.last_break_s = i.last_break_s;
        sim.stopped_early = i.stopped_early;
        Ok(sim)
    }

    /// [`Simulation::resume`] without a setup hook.
    pub fn resume_plain(
        scenario: &Scenario,
        threads: Option<usize>,
        saved: SimState,
    ) -> Result<Simulation, SimError> {
        Self::resume(scenario, threads, saved, &mut |_, _| {
            ControlFlow::Continue(())
        })
    }
}

/// Refuse a saved state whose arrays are not the body's sizes.
fn check_sizes(body: &Body, s: &State) -> Result<(), SimError> {
    let n = body.nodes();
    let per_node = [
        ("positions", s.pos.iter().map(Vec::len).min().unwrap_or(0)),
        ("positions", s.pos.iter().map(Vec::len).max().unwrap_or(0)),
        ("velocities", s.vel.iter().map(Vec::len).min().unwrap_or(0)),
        ("velocities", s.vel.iter().map(Vec::len).max().unwrap_or(0)),
        ("forces", s.force.iter().map(Vec::len).min().unwrap_or(0)),
        ("forces", s.force.iter().map(Vec::len).max().unwrap_or(0)),
        ("β", s.beta.len()),
        ("β", s.beta_next.len()),
        ("intact counts", s.intact_count.len()),
        ("damping powers", s.damping_power.len()),
        ("broken-bond energies", s.broken_energy.len()),
    ];
    if let Some((what, len)) = per_node.iter().find(|(_, len)| *len != n) {
        return Err(SimError::Checkpoint(format!(
            "it holds {len} {what} for a body of {n} nodes"
        )));
    }
    if s.intact.len() != body.bonds.pairs {
        return Err(SimError::Checkpoint(format!(
            "it holds {} bond flags for a body of {} bonds",
            s.intact.len(),
            body.bonds.pairs
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small(overrides: &[&str]) -> Scenario {
        let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        crate::config::load_sets("small-plate", &overrides).expect("preset")
    }

    /// Runs `sim` to its end, returning its final capture.
    fn finish(mut sim: Simulation) -> SimState {
        sim.advance(u64::MAX).expect("stable");
        sim.capture()
    }

    #[test]
    fn resumed_runs_continue_bit_for_bit() {
        // small-plate at 150 m/s perforates within its 20 µs: bonds break, the short-range contact
        // list is updated many times, and the sphere is in and out of contact. Stopping at several
        // steps (before contact, during it, after the first breaks) and resuming on another thread
        // count must give the uninterrupted run's final state, every bit (PartialEq on f64 arrays:
        // NaN never occurs in a stable run, so equality here is bit equality).
        let scenario = small(&["projectile.velocity_m_s=150", "run.end_time_s=2e-5"]);
        let whole = Simulation::new(&scenario, Some(2)).unwrap();
        let total = whole.total_steps();
        let reference = finish(whole);
        assert!(
            reference.integrals.broken_total > 0,
            "the case must break bonds"
        );
        assert!(reference.integrals.had_contact);
        for stop in [1, total / 3, total / 2, total - 1] {
            let mut first = Simulation::new(&scenario, Some(1)).unwrap();
            first.advance(stop).unwrap();
            let saved = first.capture();
            let resumed = Simulation::resume_plain(&scenario, Some(2), saved).unwrap();
            assert_eq!(resumed.step_count(), stop);
            assert_eq!(finish(resumed), reference, "resumed at step {stop}");
        }
    }

    #[test]
    fn a_state_of_another_body_is_refused() {
        let mut sim = Simulation::new(&small(&[]), Some(1)).unwrap();
        sim.advance(2).unwrap();
        let saved = sim.capture();
        let other = small(&["geometry.radius_m=0.005"]);
        let e = Simulation::resume_plain(&other, Some(1), saved)
            .err()
            .expect("refused");
        assert!(matches!(e, SimError::Checkpoint(_)), "{e}");
    }
}
