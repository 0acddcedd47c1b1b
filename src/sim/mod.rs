//! The time loop: velocity Verlet over the body's state, the projectile and the contacts (docs/MODEL.md §6).
//! Compute only — no I/O, no channels, no printing.

pub mod contact;
mod disjoint;
pub mod force;
pub(crate) mod isa;
pub mod observe;
pub mod projectile;
pub mod resume;
mod schedule;
mod slabs;
pub mod stability;
pub mod state;

use std::ops::ControlFlow;
use std::sync::Arc;
use std::time::Instant;

use nalgebra::Vector3;

use crate::config::{Constitutive, ContactLaw, GeometryKind, Scenario};
use crate::model::{Body, ModelError};
use contact::{BondTable, ContactParams, NeighbourList, Topology, QUIET_STRETCH};
use disjoint::Disjoint;
use force::{BondInputs, BondOutputs};
use projectile::Sphere;
use schedule::{Schedule, Task};
use stability::Stability;
use state::State;

/// Why a run cannot start or go on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The body could not be built from the scenario.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// Δt above 0.8·Δt_crit without `allow_unstable_dt` (docs/MODEL.md §6).
    #[error(
        "dt_s = {dt_s:e} s exceeds 0.8 × the critical step: Δt_crit = {dt_crit_s:e} s (ω_max = {omega:.4e} rad/s, ζ = {zeta:.4}), Eq. 14 estimate {dt_eq14_s:e} s; allowed dt_s ≤ {limit:e} s, or set run.allow_unstable_dt = true"
    )]
    UnstableStep {
        /// The requested time step (s).
        dt_s: f64,
        /// Δt_crit = (2/ω_max)(√(1+ζ²) − ζ) (s).
        dt_crit_s: f64,
        /// The paper's Eq. 14 estimate (s), for comparison.
        dt_eq14_s: f64,
        /// ω_max of the linearised lattice (rad/s).
        omega: f64,
        /// Damping ratio ζ = χ·ω_max/2 at ω_max.
        zeta: f64,
        /// The largest accepted step, 0.8·Δt_crit (s).
        limit: f64,
    },
    /// A position or velocity became NaN or infinite.
    #[error(
        "non-finite state at step {step} (t = {time_s:e} s), node {node}: the run is unstable"
    )]
    NonFinite {
        /// Step at which it was found.
        step: u64,
        /// Simulated time of that step (s).
        time_s: f64,
        /// First node with a non-finite value.
        node: usize,
    },
    /// The rayon pool of `--threads N` could not be created (the OS's message).
    #[error("cannot build a thread pool: {0}")]
    Threads(String),
    /// The setup hook of [`Simulation::new_with`] asked to stop.
    #[error("setup cancelled")]
    Cancelled,
    /// A saved state ([`resume::SimState`]) does not fit the scenario it was to continue.
    #[error("the checkpoint does not fit this case: {0}")]
    Checkpoint(String),
}

/// The stages of a run's setup reported to [`Simulation::new_with`]'s hook.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SetupStage {
    /// Finding the bonds of every node.
    Bonds,
    /// ω_max and the stable time step (docs/MODEL.md §6).
    TimeStep,
    /// The first list of short-range contact candidates (docs/MODEL.md §5 [D11]).
    Contact,
}

/// Setup progress: the stage and the fraction (0–1) of it done; `Break` cancels the setup.
pub type SetupHook<'a> = dyn FnMut(SetupStage, f64) -> ControlFlow<()> + Send + 'a;

/// Per-group results of one force evaluation, reduced in group order (deterministic).
#[derive(Debug, Clone, Copy, Default)]
struct GroupPartial {
    sphere_force: [f64; 3],
    contact_nodes: u32,
    damping_power: f64,
    broken_energy: f64,
    broken_bonds: u64,
    /// Kinematic contact: momentum given to the nodes (kg·m/s).
    momentum_to_nodes: [f64; 3],
    max_drift_sq: f64,
    non_finite: bool,
    /// Time the group's tasks spent in each part of the force pass (s): bonds (with β and the
    /// sums), short-range contact, the projectile, the closing half kick.
    busy: [f64; 4],
}

/// Wall time spent in each phase of the time loop so far (s), for `pdimpact bench`: the bond kernel
/// (with β and the energy sums), short-range contact (forces and list rebuilds), the projectile
/// (penalty forces, or the kinematic projection inside the drift), and the velocity-Verlet updates.
/// The force pass runs its phases' tasks together (`sim::schedule`), so its wall time is shared among
/// them in proportion to the time its tasks spent in each.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct PhaseTimes {
    /// The bond kernel (s).
    pub bonds_s: f64,
    /// Short-range node contact (s): its forces and the list rebuilds.
    pub contact_s: f64,
    /// The part of `contact_s` spent rebuilding the candidate list (s).
    pub contact_rebuild_s: f64,
    /// The projectile's contact (s).
    pub projectile_s: f64,
    /// The velocity-Verlet updates (s).
    pub integration_s: f64,
}

/// Wall time since the last booking, for [`PhaseTimes`].
struct PhaseClock(Instant);

impl PhaseClock {
    fn start() -> PhaseClock {
        PhaseClock(Instant::now())
    }

    /// Add the time since the last booking (or skip) to `phase`; returns it (s).
    fn book(&mut self, phase: &mut f64) -> f64 {
        let now = Instant::now();
        let s = (now - self.0).as_secs_f64();
        *phase += s;
        self.0 = now;
        s
    }

    /// Start anew without booking (a stage that books its own time).
    fn skip(&mut self) {
        self.0 = Instant::now();
    }
}

/// A running simulation of one scenario.
///
/// Its body and state are private: the body is read through [`Simulation::body`] and the state changed
/// only through [`Simulation::state_mut`], so safe code cannot change the slabs the `unsafe` force
/// pass relies on, nor skip the reset of the contact lists:
///
/// ```compile_fail
/// fn reach(sim: &mut pdimpact::sim::Simulation) {
///     let _ = std::sync::Arc::get_mut(&mut sim.body); // error[E0616]: field `body` is private
/// }
/// ```
pub struct Simulation {
    /// Nodes, bonds and constants, fixed for the run (shared with the explorer's snapshots). Private:
    /// the unsafe force pass relies on the slabs' write ranges and colours (`sim::schedule`), so no
    /// safe code outside may reach a `&mut Body` (`Arc::get_mut`) while the run holds it.
    body: Arc<Body>,
    /// Positions, velocities, forces and bond state (structure of arrays); private so that every
    /// change goes through [`Simulation::state_mut`], which tells the observers that the quiet nodes
    /// and the open contact lists are stale.
    state: State,
    /// The projectile, `None` when `projectile.enabled = false`.
    pub sphere: Option<Sphere>,
    /// The validated case being run (the early stop and observers read its settings).
    pub scenario: Scenario,
    contact: Option<(ContactParams, NeighbourList, BondTable)>,
    /// Per node, from the last force evaluation: no bond lost since its contact list was made and the
    /// smallest stretch at least [`QUIET_STRETCH`], so no neighbour it is still bonded to can be in
    /// short-range contact (`sim::contact`).
    quiet: Vec<bool>,
    /// True while `quiet` describes the current positions: set by every force evaluation, cleared by
    /// [`Simulation::state_mut`] (the observers then visit every candidate).
    quiet_current: bool,
    /// ω_max and the critical time step the run was checked against.
    pub stability: Stability,
    dt: f64,
    chi: f64,
    step: u64,
    time: f64,
    end_time: f64,
    /// ∫ damping power dt (J).
    damping_j: f64,
    /// Damping power of the last force evaluation (W).
    damping_power_w: f64,
    /// Elastic energy of bonds at the moment they broke (J).
    broken_j: f64,
    initial_kinetic_j: f64,
    broken_total: u64,
    max_force_n: f64,
    last_contact_s: f64,
    had_contact: bool,
    last_break_s: f64,
    stopped_early: bool,
    partials: Vec<GroupPartial>,
    /// The order of the force pass's tasks (`sim::schedule`).
    schedule: Schedule,
    pool: Option<rayon::ThreadPool>,
    threads: usize,
    phases: PhaseTimes,
    /// The nodes the observers' damaged areas read, found at the first sample.
    regions: std::sync::OnceLock<observe::Regions>,
}

/// Quiet time after which the optional early stop ends a run (docs/MODEL.md §8).
pub const EARLY_STOP_QUIET_S: f64 = 20e-6;

/// Steps a run to `end_time_s` at `dt_s` takes: ⌈end/Δt⌉, less a 1e-9 slack so that an end time
/// that is a whole number of steps in decimal (4 µs at 0.2 µs: 20.000000000000004 in binary) does not
/// gain a step. The one copy of the rule, used by the solver, the figure captions and the sweep's
/// progress bars; a negative or NaN quotient gives 0.
pub fn total_steps(end_time_s: f64, dt_s: f64) -> u64 {
    (end_time_s / dt_s - 1e-9).ceil() as u64
}

impl Simulation {
    /// Build the body and the initial state; refuse an unstable time step. `threads = None` uses
    /// rayon's global pool.
    pub fn new(scenario: &Scenario, threads: Option<usize>) -> Result<Simulation, SimError> {
        Self::new_with(scenario, threads, &mut |_, _| ControlFlow::Continue(()))
    }

    /// [`Simulation::new`] with a hook that sees the setup's progress (large plates take many seconds
    /// to set up) and can cancel it ([`SimError::Cancelled`]).
    pub fn new_with(
        scenario: &Scenario,
        threads: Option<usize>,
        setup: &mut SetupHook,
    ) -> Result<Simulation, SimError> {
        let body = build_body(scenario, setup)?;
        Self::with_body_setup(Arc::new(body), None, scenario, threads, setup, None)
    }

    /// Start a run on a body built before together with its ω_max (`self.stability.omega_max_rad_s`
    /// of an earlier run on it): no bond search and no ω_max bound. The caller must pass the body
    /// of an equal [`crate::model::BodyInputs`]; the explorer does so when a restart changed only the
    /// projectile, the damping or the run settings.
    pub fn reusing(
        body: Arc<Body>,
        omega_max_rad_s: f64,
        scenario: &Scenario,
        threads: Option<usize>,
    ) -> Result<Simulation, SimError> {
        Self::with_body_setup(
            body,
            Some(omega_max_rad_s),
            scenario,
            threads,
            &mut |_, _| ControlFlow::Continue(()),
            None,
        )
    }

    /// The run on `body`, from rest or from a `restored` state (`sim::resume`, whose sizes the caller
    /// has checked against the body); the first contact list is made from that state.
    fn with_body_setup(
        body: Arc<Body>,
        omega_max_rad_s: Option<f64>,
        scenario: &Scenario,
        threads: Option<usize>,
        setup: &mut SetupHook,
        restored: Option<State>,
    ) -> Result<Simulation, SimError> {
        let spec = &scenario.spec;
        let chi = match spec.model.constitutive {
            Constitutive::Pmb => 0.0,
            Constitutive::Rate => spec.model.damping_s,
        };
        let pool = match threads {
            Some(n) => Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n.max(1))
                    .build()
                    .map_err(|e| SimError::Threads(e.to_string()))?,
            ),
            None => None,
        };
        let threads = threads.unwrap_or_else(rayon::current_num_threads).max(1);
        let mut hook = |f| setup(SetupStage::TimeStep, f);
        let stability = match (omega_max_rad_s, &pool) {
            (Some(omega), _) => Some(Stability::with_omega(&body, chi, omega)),
            (None, Some(p)) => p.install(|| Stability::of_with(&body, chi, &mut hook)),
            (None, None) => Stability::of_with(&body, chi, &mut hook),
        }
        .ok_or(SimError::Cancelled)?;
        // `run.dt_s = "auto"`: the largest step the check below allows (docs/MODEL.md §6).
        let dt = spec.run.dt_s.seconds().unwrap_or(0.8 * stability.dt_crit_s);
        if dt > 0.8 * stability.dt_crit_s && !spec.run.allow_unstable_dt {
            return Err(SimError::UnstableStep {
                dt_s: dt,
                dt_crit_s: stability.dt_crit_s,
                dt_eq14_s: stability.dt_eq14_s,
                omega: stability.omega_max_rad_s,
                zeta: stability.zeta,
                limit: 0.8 * stability.dt_crit_s,
            });
        }
        let state = restored.unwrap_or_else(|| State::new(&body));
        let sphere = spec.projectile.enabled.then(|| {
            let axis = match spec.geometry.kind {
                GeometryKind::Plate => [0.0, 0.0],
                GeometryKind::Block => [0.5 * spec.geometry.lx_m, 0.5 * spec.geometry.ly_m],
            };
            Sphere::new(&spec.projectile, axis, body.lattice.thickness_m())
        });
        let contact = match spec.model.short_range_contact {
            false => None,
            true => Some(first_contact_list(&body, &state, pool.as_ref(), setup)?),
        };
        let initial_kinetic_j = sphere.as_ref().map_or(0.0, Sphere::kinetic_energy);
        Ok(Simulation {
            partials: vec![GroupPartial::default(); body.bonds.groups.len()],
            schedule: Schedule::of(&body.bonds.groups),
            quiet: vec![false; body.nodes()],
            quiet_current: false,
            body,
            state,
            sphere,
            scenario: scenario.clone(),
            contact,
            stability,
            dt,
            chi,
            step: 0,
            time: 0.0,
            end_time: spec.run.end_time_s,
            damping_j: 0.0,
            damping_power_w: 0.0,
            broken_j: 0.0,
            initial_kinetic_j,
            broken_total: 0,
            max_force_n: 0.0,
            last_contact_s: 0.0,
            had_contact: false,
            last_break_s: 0.0,
            stopped_early: false,
            pool,
            threads,
            phases: PhaseTimes::default(),
            regions: std::sync::OnceLock::new(),
        })
    }

    /// The body being run: nodes, bonds and constants (an `Arc`, so that snapshots and restarts can
    /// share it).
    pub fn body(&self) -> &Arc<Body> {
        &self.body
    }

    /// The current state, read-only; [`Simulation::state_mut`] to change it.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// Heap bytes of the short-range contact list (0 without short-range contact).
    pub fn contact_list_bytes(&self) -> usize {
        self.contact
            .as_ref()
            .map_or(0, |(_, list, _)| list.heap_bytes())
    }

    /// Steps taken.
    pub fn step_count(&self) -> u64 {
        self.step
    }

    /// Simulated time (s).
    pub fn time_s(&self) -> f64 {
        self.time
    }

    /// Time step (s).
    pub fn dt_s(&self) -> f64 {
        self.dt
    }

    /// Planned end time (s).
    pub fn end_time_s(&self) -> f64 {
        self.end_time
    }

    /// Wall time per phase of the time loop so far (`pdimpact bench`).
    pub fn phase_times(&self) -> PhaseTimes {
        self.phases
    }

    /// Worker threads used.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Steps of the whole run ([`total_steps`]).
    pub fn total_steps(&self) -> u64 {
        total_steps(self.end_time, self.dt)
    }

    /// True when the end time is reached or the early stop fired.
    pub fn is_finished(&self) -> bool {
        self.step >= self.total_steps() || self.stopped_early
    }

    /// Whether the optional early stop ended the run.
    pub fn stopped_early(&self) -> bool {
        self.stopped_early
    }

    /// Directed bonds broken so far.
    pub fn broken_bonds(&self) -> u64 {
        self.broken_total
    }

    /// Let the user swap the state (verification tests prescribe displacements and velocities).
    pub fn state_mut(&mut self) -> &mut State {
        self.quiet_current = false;
        // The caller may change which bonds are intact: the open lists are made anew at the next step.
        if let Some((_, list, _)) = self.contact.as_mut() {
            list.forget_open_lists();
        }
        &mut self.state
    }

    /// Advance one velocity-Verlet step: half kick, drift, forces, half kick (Eq. 13).
    pub fn step(&mut self) -> Result<(), SimError> {
        match self.pool.take() {
            Some(pool) => {
                let r = pool.install(|| self.step_inner());
                self.pool = Some(pool);
                r
            }
            None => self.step_inner(),
        }
    }

    /// Advance up to `n` steps, stopping early at the end of the run.
    pub fn advance(&mut self, n: u64) -> Result<(), SimError> {
        for _ in 0..n {
            if self.is_finished() {
                break;
            }
            self.step()?;
        }
        Ok(())
    }

    /// Evaluate the forces of the current state without moving (used once before the first step and by
    /// verification tests).
    pub fn evaluate_forces(&mut self) {
        match self.pool.take() {
            Some(pool) => {
                pool.install(|| self.compute_forces(None, false));
                self.pool = Some(pool);
            }
            None => self.compute_forces(None, false),
        }
    }

    /// One velocity-Verlet step (Eq. 13) as its stages, each booked to its phase of
    /// [`PhaseTimes`] by the clock (the force pass books its own).
    fn step_inner(&mut self) -> Result<(), SimError> {
        let dt = self.dt;
        if self.step == 0 {
            self.compute_forces(None, false);
        }
        let mut clock = PhaseClock::start();
        // 1. Half kick and drift of the nodes and the sphere, the kinematic contact's projection; the
        //    per-node outputs are zeroed for the coming force pass.
        self.kick_drift(dt);
        clock.book(&mut self.phases.integration_s);
        self.check_finite()?;
        // 2. The short-range contact candidates, rebuilt when a node drifted far enough.
        self.maybe_rebuild_neighbours();
        let rebuild = clock.book(&mut self.phases.contact_s);
        self.phases.contact_rebuild_s += rebuild;
        // 3. Forces, with the nodes' closing half kick (each slab once its forces are final).
        self.compute_forces(Some(dt), true);
        // Midpoint rule: the power was evaluated with the half-step velocities [D7].
        self.damping_j += self.damping_power_w * dt;
        clock.skip();
        // 4. The sphere's closing half kick.
        self.kick_sphere(dt);
        clock.book(&mut self.phases.integration_s);
        self.check_finite()?;
        // 5. The clock, the contact history and the optional early stop.
        self.end_step(dt);
        Ok(())
    }

    /// `Err(NonFinite)` when a slab found a non-finite position or velocity in this step.
    fn check_finite(&self) -> Result<(), SimError> {
        match self.partials.iter().any(|p| p.non_finite) {
            true => Err(self.non_finite()),
            false => Ok(()),
        }
    }

    /// Count the step, note contact, and stop early once the projectile has been out of contact and
    /// no bond has broken for [`EARLY_STOP_QUIET_S`] (docs/MODEL.md §8) when the run asks for it.
    fn end_step(&mut self, dt: f64) {
        self.step += 1;
        self.time = self.step as f64 * dt;
        if let Some(s) = &self.sphere {
            if s.in_contact {
                self.last_contact_s = self.time;
                self.had_contact = true;
            }
        }
        // The quiet period counts only after the first contact (a slow ball may take longer than 20 µs
        // to cross the initial gap).
        if self.scenario.spec.run.early_stop
            && self.had_contact
            && self.sphere.as_ref().is_some_and(|s| !s.in_contact)
            && self.time - self.last_contact_s >= EARLY_STOP_QUIET_S
            && self.time - self.last_break_s >= EARLY_STOP_QUIET_S
        {
            self.stopped_early = true;
        }
    }

    fn non_finite(&self) -> SimError {
        let node = (0..self.body.nodes())
            .find(|&i| {
                (0..3)
                    .any(|c| !self.state.pos[c][i].is_finite() || !self.state.vel[c][i].is_finite())
            })
            .unwrap_or(0);
        SimError::NonFinite {
            step: self.step + 1,
            time_s: (self.step + 1) as f64 * self.dt,
            node,
        }
    }

    /// v += ½Δt f/ρ; x += Δt v for free nodes; the sphere likewise; kinematic contact projection.
    fn kick_drift(&mut self, dt: f64) {
        let rho = self.body.constants.density_kg_m3();
        let half = 0.5 * dt;
        if let Some(s) = self.sphere.as_mut() {
            if s.is_free() {
                s.vel += s.force.map(|f| half * f / s.mass);
            }
            s.center += s.vel * dt;
        }
        let kinematic = self
            .sphere
            .as_ref()
            .filter(|s| s.contact == ContactLaw::Kinematic)
            .cloned();
        let node_mass = rho * self.body.node_volume_m3;
        let body = &self.body;
        let st = &mut self.state;
        let neighbours = self.contact.as_ref().map(|c| &c.1);
        let arrays = (
            (as_slices(&mut st.pos), as_slices(&mut st.vel)),
            NodeOutputs::of(
                &mut st.force,
                &mut st.beta_next,
                &mut st.damping_power,
                &mut st.broken_energy,
            ),
        );
        let groups = &body.bonds.groups;
        slabs::for_each(groups, 0, arrays, &mut self.partials, &|g, arrays, part| {
            let (([px, py, pz], [vx, vy, vz]), out) = arrays;
            let n0 = g.nodes.0 as usize;
            let force = &out.force;
            let mut bad = false;
            let mut momentum = [0.0; 3];
            for t in 0..px.len() {
                let i = n0 + t;
                if body.lattice.clamped[i] {
                    continue;
                }
                let old = [px[t], py[t], pz[t]];
                vx[t] += half * force[0][t] / rho;
                vy[t] += half * force[1][t] / rho;
                vz[t] += half * force[2][t] / rho;
                px[t] += dt * vx[t];
                py[t] += dt * vy[t];
                pz[t] += dt * vz[t];
                if let Some(s) = &kinematic {
                    if let Some(q) = s.project_out([px[t], py[t], pz[t]]) {
                        let vnew = [
                            (q[0] - old[0]) / dt,
                            (q[1] - old[1]) / dt,
                            (q[2] - old[2]) / dt,
                        ];
                        momentum[0] += node_mass * (vnew[0] - vx[t]);
                        momentum[1] += node_mass * (vnew[1] - vy[t]);
                        momentum[2] += node_mass * (vnew[2] - vz[t]);
                        (px[t], py[t], pz[t]) = (q[0], q[1], q[2]);
                        (vx[t], vy[t], vz[t]) = (vnew[0], vnew[1], vnew[2]);
                    }
                }
                bad |= !(px[t].is_finite() & py[t].is_finite() & pz[t].is_finite());
            }
            part.non_finite = bad;
            part.momentum_to_nodes = momentum;
            part.max_drift_sq = neighbours.map_or(0.0, |l| l.max_drift_sq([&*px, &*py, &*pz], n0));
            // The forces are used; the coming evaluation starts from zero outputs.
            out.clear();
        });
        if let Some(s) = self
            .sphere
            .as_mut()
            .filter(|s| s.contact == ContactLaw::Kinematic)
        {
            let mut p = [0.0; 3];
            for part in &self.partials {
                for c in 0..3 {
                    p[c] += part.momentum_to_nodes[c];
                }
            }
            if s.is_free() {
                for c in 0..3 {
                    s.vel[c] -= p[c] / s.mass;
                }
            }
        }
    }

    fn maybe_rebuild_neighbours(&mut self) {
        let Some((params, list, table)) = self.contact.as_mut() else {
            return;
        };
        let drift = self
            .partials
            .iter()
            .map(|p| p.max_drift_sq)
            .fold(0.0, f64::max);
        if drift > params.rebuild_sq() || list.open_lists_forgotten() {
            let pos = [
                &self.state.pos[0][..],
                &self.state.pos[1][..],
                &self.state.pos[2][..],
            ];
            let topo = topology(&self.body, table, &self.state);
            list.update(params, pos, &topo);
        }
    }

    /// Bonds (with breaking and the β update), short-range contact and the projectile's penalty force:
    /// zero the per-node outputs (each slab its own nodes) unless the drift did (`zeroed`), then the
    /// task graph of `sim::schedule`: per slab its bond kernel, and per slab, once every kernel writing its nodes is done, β and the
    /// sums, short-range contact, the penalty force on its own nodes and, with `kick = Some(Δt)`, their
    /// closing half kick v += ½Δt·f/ρ; last the per-slab partials. The pass's wall time is shared
    /// among the phases in proportion to the time its tasks spent in each.
    fn compute_forces(&mut self, kick: Option<f64>, zeroed: bool) {
        let t0 = Instant::now();
        if !zeroed {
            self.zero_node_outputs();
        }
        let t1 = Instant::now();
        self.force_pass(kick);
        let pass = t1.elapsed().as_secs_f64();
        let mut busy = [0.0; 4];
        for p in &self.partials {
            for (b, x) in busy.iter_mut().zip(p.busy) {
                *b += x;
            }
        }
        let total: f64 = busy.iter().sum();
        let share = |k: usize| {
            if total > 0.0 {
                pass * busy[k] / total
            } else {
                0.0
            }
        };
        self.phases.bonds_s += (t1 - t0).as_secs_f64() + share(0);
        self.phases.contact_s += share(1);
        self.phases.projectile_s += share(2);
        self.phases.integration_s += share(3);
        std::mem::swap(&mut self.state.beta, &mut self.state.beta_next);
        self.quiet_current = true;
        self.gather_partials();
    }

    /// Forces, damping power and broken-bond energy to 0, and the next β to +∞, each slab its own nodes
    /// (the drift does the same for its nodes in a step).
    fn zero_node_outputs(&mut self) {
        let st = &mut self.state;
        let outputs = NodeOutputs::of(
            &mut st.force,
            &mut st.beta_next,
            &mut st.damping_power,
            &mut st.broken_energy,
        );
        // One zero-sized part per slab: nothing to gather.
        let mut parts = vec![(); self.body.bonds.groups.len()];
        slabs::for_each(
            &self.body.bonds.groups,
            0,
            outputs,
            &mut parts,
            &|_, out, _| out.clear(),
        );
    }

    /// The tasks of the force pass on the current pool (see [`Simulation::compute_forces`]).
    fn force_pass(&mut self, kick: Option<f64>) {
        let body = &self.body;
        let st = &mut self.state;
        let [v0, v1, v2] = &mut st.vel;
        let pass = ForcePass {
            body,
            pos: [&st.pos[0], &st.pos[1], &st.pos[2]],
            beta: &st.beta,
            chi: self.chi,
            box_m: st.box_m,
            contact: self.contact.as_ref(),
            penalty: self
                .sphere
                .as_ref()
                .filter(|s| s.contact == ContactLaw::Penalty),
            kick,
            out: NodeOutputs::of(
                &mut st.force,
                &mut st.beta_next,
                &mut st.damping_power,
                &mut st.broken_energy,
            )
            .disjoint(),
            vel: [Disjoint::new(v0), Disjoint::new(v1), Disjoint::new(v2)],
            intact: Disjoint::new(&mut st.intact),
            intact_count: Disjoint::new(&mut st.intact_count),
            quiet: Disjoint::new(&mut self.quiet),
            partials: Disjoint::new(&mut self.partials),
        };
        // The schedule runs each task once, a slab's bonds after every slab of an earlier colour writing
        // the same nodes and its finish after every slab writing its nodes (`sim::schedule`); slabs of
        // one colour write disjoint ranges (`BondSet::build`).
        self.schedule.run(&|task| match task {
            // SAFETY: as just said, no other task holds this group's write range or partial.
            Task::Bonds(g) => unsafe { pass.bonds(g) },
            // SAFETY: as just said, every kernel writing this group's nodes has ended.
            Task::Finish(g) => unsafe { pass.finish(g) },
        });
    }

    /// Sums the per-slab partials in slab order (the same order for any thread count): the sphere's
    /// force, damping power, broken-bond energy and count.
    fn gather_partials(&mut self) {
        let mut sphere_force = [0.0; 3];
        let mut contact_nodes = 0;
        let mut broken_now = 0;
        let mut power = 0.0;
        for p in &self.partials {
            for c in 0..3 {
                sphere_force[c] += p.sphere_force[c];
            }
            contact_nodes += p.contact_nodes;
            power += p.damping_power;
            self.broken_j += p.broken_energy;
            broken_now += p.broken_bonds;
        }
        self.damping_power_w = power;
        self.broken_total += broken_now;
        if broken_now > 0 {
            self.last_break_s = self.time + self.dt;
        }
        if let Some(s) = self.sphere.as_mut() {
            if s.contact == ContactLaw::Penalty {
                s.force = sphere_force.into();
                s.in_contact = contact_nodes > 0;
                self.max_force_n = self.max_force_n.max(sphere_force[2]);
            } else {
                s.in_contact = self
                    .partials
                    .iter()
                    .any(|p| p.momentum_to_nodes != [0.0; 3]);
                s.force = Vector3::zeros();
            }
        }
    }

    /// v += ½Δt f/ρ for the free sphere (the nodes' half kick is in the force pass).
    fn kick_sphere(&mut self, dt: f64) {
        if let Some(s) = self.sphere.as_mut() {
            if s.is_free() {
                s.vel += s.force.map(|f| 0.5 * dt * f / s.mass);
            }
        }
    }

    /// Energy given to the damping so far (J).
    pub fn damping_energy_j(&self) -> f64 {
        self.damping_j
    }

    /// Elastic energy of bonds at the moment they broke, so far (J).
    pub fn broken_energy_j(&self) -> f64 {
        self.broken_j
    }

    /// Largest upward contact force on the projectile so far (N; penalty contact only).
    pub fn max_force_n(&self) -> f64 {
        self.max_force_n
    }

    /// Projectile kinetic energy at t = 0 (J).
    pub fn initial_kinetic_j(&self) -> f64 {
        self.initial_kinetic_j
    }

    /// Which nodes the damaged areas read (`observe::Regions`), found once per run.
    pub fn regions(&self) -> &observe::Regions {
        self.regions
            .get_or_init(|| observe::Regions::of(&self.body))
    }

    /// The quiet nodes of the last force evaluation (`sim::contact`), when they describe the current
    /// positions (not after [`Simulation::state_mut`]).
    pub fn quiet_nodes(&self) -> Option<&[bool]> {
        self.quiet_current.then_some(&self.quiet[..])
    }

    /// The short-range contact parameters and neighbour list, when enabled.
    pub fn contact(&self) -> Option<(&ContactParams, &NeighbourList)> {
        self.contact.as_ref().map(|(p, l, _)| (p, l))
    }

    /// Run a closure on the simulation's thread pool (observers use it for parallel passes).
    pub fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        match &self.pool {
            Some(p) => p.install(f),
            None => f(),
        }
    }
}

/// The per-node outputs of a force evaluation: forces, the next β, damping power and broken-bond
/// energy, as slices (`slabs::Split` cuts them per slab) or, for the force pass, as [`Disjoint`]s.
struct NodeOutputs<S> {
    force: [S; 3],
    beta_next: S,
    power: S,
    broken: S,
}

impl<'a> NodeOutputs<&'a mut [f64]> {
    /// The state's output arrays (the fields, so that the caller may hold others).
    fn of(
        force: &'a mut [Vec<f64>; 3],
        beta_next: &'a mut [f64],
        power: &'a mut [f64],
        broken: &'a mut [f64],
    ) -> Self {
        NodeOutputs {
            force: as_slices(force),
            beta_next,
            power,
            broken,
        }
    }

    /// Zero the forces, damping power and broken-bond energy, and set the next β to +∞.
    fn clear(self) {
        for f in self.force {
            f.fill(0.0);
        }
        self.power.fill(0.0);
        self.broken.fill(0.0);
        self.beta_next.fill(f64::INFINITY);
    }

    /// The same arrays, for tasks that each take their own ranges.
    fn disjoint(self) -> NodeOutputs<Disjoint<'a, f64>> {
        NodeOutputs {
            force: self.force.map(Disjoint::new),
            beta_next: Disjoint::new(self.beta_next),
            power: Disjoint::new(self.power),
            broken: Disjoint::new(self.broken),
        }
    }
}

impl slabs::Split for NodeOutputs<&mut [f64]> {
    fn split_at(self, mid: usize) -> (Self, Self) {
        let (f0, f1) = self.force.split_at(mid);
        let (b0, b1) = self.beta_next.split_at_mut(mid);
        let (p0, p1) = self.power.split_at_mut(mid);
        let (e0, e1) = self.broken.split_at_mut(mid);
        (
            NodeOutputs {
                force: f0,
                beta_next: b0,
                power: p0,
                broken: e0,
            },
            NodeOutputs {
                force: f1,
                beta_next: b1,
                power: p1,
                broken: e1,
            },
        )
    }
}

impl<'a> NodeOutputs<Disjoint<'a, f64>> {
    /// The force densities of nodes `n0..n1`, one slice per component.
    ///
    /// # Safety
    /// As `Disjoint::range`: no other live range of these arrays may overlap `n0..n1`.
    unsafe fn force(&self, n0: usize, n1: usize) -> [&'a mut [f64]; 3] {
        let [f0, f1, f2] = &self.force;
        // SAFETY: the caller's contract.
        unsafe { [f0.range(n0, n1), f1.range(n0, n1), f2.range(n0, n1)] }
    }
}

/// The three components of a per-node vector field as slices.
fn as_slices([a, b, c]: &mut [Vec<f64>; 3]) -> [&mut [f64]; 3] {
    [a, b, c]
}

/// What the tasks of one force pass read, and the arrays they write, each task its own ranges.
struct ForcePass<'a> {
    body: &'a Body,
    pos: [&'a [f64]; 3],
    beta: &'a [f64],
    chi: f64,
    box_m: [f64; 3],
    contact: Option<&'a (ContactParams, NeighbourList, BondTable)>,
    penalty: Option<&'a Sphere>,
    /// Δt of the closing half kick, `None` for an evaluation without one.
    kick: Option<f64>,
    out: NodeOutputs<Disjoint<'a, f64>>,
    vel: [Disjoint<'a, f64>; 3],
    intact: Disjoint<'a, u8>,
    intact_count: Disjoint<'a, u32>,
    quiet: Disjoint<'a, bool>,
    partials: Disjoint<'a, GroupPartial>,
}

impl ForcePass<'_> {
    /// Group `gi`'s bond kernel (Eqs. 2–4, 6, 9–10) over its write range.
    ///
    /// # Safety
    /// No other task may hold group `gi`'s write range or partial: run only as `sim::schedule` orders.
    unsafe fn bonds(&self, gi: usize) {
        let t0 = Instant::now();
        let g = &self.body.bonds.groups[gi];
        let (w0, w1) = (g.writes.0 as usize, g.writes.1 as usize);
        let (b0, b1) = (g.bonds.0 as usize, g.bonds.1 as usize);
        let [v0, v1, v2] = &self.vel;
        let o = &self.out;
        // SAFETY: the caller's contract; one range per array. The velocities are only read, and only
        // inside the write range (both ends of every bond of the group lie in it).
        let (vel, out) = unsafe {
            let vel: [&[f64]; 3] = [v0.range(w0, w1), v1.range(w0, w1), v2.range(w0, w1)];
            let out = BondOutputs {
                force: o.force(w0, w1),
                min_stretch: o.beta_next.range(w0, w1),
                intact: self.intact.range(b0, b1),
                intact_count: self.intact_count.range(w0, w1),
                damping_power: o.power.range(w0, w1),
                broken_energy: o.broken.range(w0, w1),
            };
            (vel, out)
        };
        let inputs = BondInputs {
            bonds: &self.body.bonds,
            pos: self.pos,
            vel,
            beta: self.beta,
            chi: self.chi,
            volume: self.body.node_volume_m3,
            box_m: self.box_m,
        };
        let pairs_broken = force::bond_forces(&inputs, g, out);
        // SAFETY: the caller's contract.
        let part = unsafe { &mut self.partials.range(gi, gi + 1)[0] };
        part.broken_bonds = 2 * pairs_broken;
        part.busy = [t0.elapsed().as_secs_f64(), 0.0, 0.0, 0.0];
    }

    /// Group `gi`'s own nodes once their bond forces are final: β = −α·min s for the next evaluation
    /// (Eq. 6), the quiet flags, the slab's damping power and broken-bond energy, short-range contact
    /// (docs/MODEL.md §5 [D11]), the projectile's penalty force and its opposite sum for the sphere
    /// ([D10]), and the closing half kick v += ½Δt·f/ρ of the free nodes.
    ///
    /// # Safety
    /// Every bond task writing group `gi`'s nodes must have ended, and no other task may hold its node
    /// range or partial: run only as `sim::schedule` orders.
    unsafe fn finish(&self, gi: usize) {
        let t0 = Instant::now();
        let body = self.body;
        let g = &body.bonds.groups[gi];
        let (n0, n1) = (g.nodes.0 as usize, g.nodes.1 as usize);
        // SAFETY: the caller's contract; one range per array.
        let (b, q, pw, eb, count, part) = unsafe {
            (
                self.out.beta_next.range(n0, n1),
                self.quiet.range(n0, n1),
                self.out.power.range(n0, n1),
                self.out.broken.range(n0, n1),
                &*self.intact_count.range(n0, n1),
                &mut self.partials.range(gi, gi + 1)[0],
            )
        };
        // The intact bonds each node's open list was made with (without a list: all of them).
        let listed = self
            .contact
            .map_or(&body.bonds.initial_count[..], |c| c.1.listed_intact());
        let alpha = body.constants.alpha();
        for (t, (x, q)) in b.iter_mut().zip(q.iter_mut()).enumerate() {
            // Before β replaces it: the minimum stretch itself (`sim::contact`'s quiet nodes;
            // +∞ without intact bonds, NaN compares false).
            *q = count[t] == listed[n0 + t] && *x >= QUIET_STRETCH;
            // β = −α·min s over the bonds intact at the start (Eq. 6), +∞ without any.
            *x = if x.is_finite() {
                -alpha * *x
            } else {
                f64::INFINITY
            };
        }
        part.damping_power = pw.iter().sum::<f64>();
        part.broken_energy = eb.iter().sum::<f64>();
        let t1 = Instant::now();
        // SAFETY: the caller's contract.
        let mut f = unsafe { self.out.force(n0, n1) };
        if let Some((params, list, _)) = self.contact {
            let [a, b, c] = &mut f;
            list.add_forces(params, self.pos, n0, q, [&mut **a, &mut **b, &mut **c]);
        }
        let t2 = Instant::now();
        part.sphere_force = [0.0; 3];
        part.contact_nodes = 0;
        if let Some(s) = self.penalty {
            let volume = body.node_volume_m3;
            for t in 0..n1 - n0 {
                let i = n0 + t;
                let p = [self.pos[0][i], self.pos[1][i], self.pos[2][i]];
                if let Some((fnode, _)) = s.penalty_force(p) {
                    for c in 0..3 {
                        f[c][t] += fnode[c] / volume;
                        part.sphere_force[c] -= fnode[c];
                    }
                    part.contact_nodes += 1;
                }
            }
        }
        let t3 = Instant::now();
        if let Some(dt) = self.kick {
            let half = 0.5 * dt;
            let rho = body.constants.density_kg_m3();
            let [v0, v1, v2] = &self.vel;
            // SAFETY: the caller's contract, one range per component.
            let v = unsafe { [v0.range(n0, n1), v1.range(n0, n1), v2.range(n0, n1)] };
            let mut bad = false;
            for t in 0..n1 - n0 {
                if body.lattice.clamped[n0 + t] {
                    continue;
                }
                for c in 0..3 {
                    v[c][t] += half * f[c][t] / rho;
                    bad |= !v[c][t].is_finite();
                }
            }
            part.non_finite = bad;
        }
        part.busy[0] += (t1 - t0).as_secs_f64();
        part.busy[1] = (t2 - t1).as_secs_f64();
        part.busy[2] = (t3 - t2).as_secs_f64();
        part.busy[3] = t3.elapsed().as_secs_f64();
    }
}

/// The short-range contact's parameters (docs/MODEL.md §5 [D11]), the body's bond table and the first
/// candidate list, built on `pool` when given; the setup hook can cancel it.
fn first_contact_list(
    body: &Body,
    state: &State,
    pool: Option<&rayon::ThreadPool>,
    setup: &mut SetupHook,
) -> Result<(ContactParams, NeighbourList, BondTable), SimError> {
    let params = ContactParams {
        spacing_m: body.lattice.spacing_m,
        stiffness: 15.0 * body.constants.contact_micromodulus() / body.horizon_m
            * body.node_volume_m3,
    };
    let mut list = NeighbourList::default();
    let table = BondTable::of(body);
    let pos = [&state.pos[0][..], &state.pos[1][..], &state.pos[2][..]];
    let topo = topology(body, &table, state);
    let mut hook = |f| setup(SetupStage::Contact, f);
    let mut build = || list.build_with(&params, pos, &topo, &mut hook);
    match pool {
        Some(p) => p.install(build),
        None => build(),
    }
    .ok_or(SimError::Cancelled)?;
    Ok((params, list, table))
}

/// What the contact list needs of the body and its current damage.
fn topology<'a>(body: &'a Body, table: &'a BondTable, state: &'a State) -> Topology<'a> {
    Topology {
        x0: &body.lattice.position,
        ijk: &body.lattice.ijk,
        table,
        bonds: &body.bonds,
        intact: &state.intact,
        intact_count: &state.intact_count,
    }
}

/// The scenario's body, built with the setup hook seeing its progress; a cancel from the hook is
/// [`SimError::Cancelled`]. Shared by a fresh start and a resume.
pub(crate) fn build_body(scenario: &Scenario, setup: &mut SetupHook) -> Result<Body, SimError> {
    Body::build_with(scenario, &mut |f| setup(SetupStage::Bonds, f)).map_err(|e| {
        if e.is_cancelled() {
            SimError::Cancelled
        } else {
            e.into()
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small(overrides: &[&str]) -> Scenario {
        let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        crate::config::load_sets("small-plate", &overrides).expect("preset")
    }

    #[test]
    fn a_reused_body_and_omega_give_the_fresh_run_bit_for_bit() {
        // The explorer restarts on the previous body and ω_max when only the projectile, the damping
        // or the run settings changed: the run must be the one a fresh build gives.
        let first = Simulation::new(&small(&[]), Some(1)).unwrap();
        let changed = small(&[
            "projectile.velocity_m_s=150",
            "model.damping_s=2e-8",
            "run.end_time_s=1e-5",
        ]);
        assert_eq!(
            crate::model::BodyInputs::of(&changed),
            crate::model::BodyInputs::of(&first.scenario)
        );
        assert_ne!(
            crate::model::BodyInputs::of(&small(&["geometry.spacing_m=0.00025"])),
            crate::model::BodyInputs::of(&first.scenario)
        );
        let omega = first.stability.omega_max_rad_s;
        let mut reused = Simulation::reusing(first.body.clone(), omega, &changed, Some(1)).unwrap();
        let mut fresh = Simulation::new(&changed, Some(1)).unwrap();
        assert_eq!(reused.stability, fresh.stability);
        reused.advance(u64::MAX).unwrap();
        fresh.advance(u64::MAX).unwrap();
        assert!(fresh.step_count() > 10);
        assert_eq!(reused.step_count(), fresh.step_count());
        assert_eq!(reused.state.pos, fresh.state.pos);
        assert_eq!(reused.state.intact, fresh.state.intact);
        assert_eq!(
            reused.sphere.as_ref().map(|s| s.center),
            fresh.sphere.as_ref().map(|s| s.center)
        );
    }
}
