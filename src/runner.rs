//! A simulation on its own thread: takes [`Command`]s, publishes [`Update`]s carrying `Arc<Snapshot>`s.
//!
//! The terminal explorer must never wait for the solver, and the solver must not slow down because
//! somebody is watching. So a [`Runner`] owns one [`Simulation`] on a background thread that:
//!
//! - steps as fast as it can while running, checking the command channel with `try_recv` after every
//!   step (a step of the paper's plate takes tens of milliseconds, so `Stop` is honoured within one step);
//! - records a [`Sample`] every `run.sample_every_steps` steps, exactly like [`crate::batch`], so the
//!   time series is the same as a headless run's;
//! - builds a [`Snapshot`] only when it publishes one, at most [`MAX_PUBLISH_HZ`] times per second and
//!   only as often as keeps publishing below [`PUBLISH_BUDGET`] of the wall time (snapshots are taken
//!   right after a sample when possible, where they cost well under a millisecond);
//! - publishes over a bounded channel of capacity 1 where the latest update wins: a newer update evicts
//!   an unread older one, so a slow reader only ever sees the freshest state;
//! - tags every update with the run id given by [`Command::Restart`], so that after a restart the
//!   reader can drop frames of the old run still in flight.
//!
//! Every [`Update`] carries the whole status (state, failure, run info), so dropping older updates loses
//! nothing. Requests that must not be dropped ([`Command::Report`], [`Command::ReportState`]) are
//! answered on a separate unbounded channel.
//!
//! Besides, every sample step's maps go out on a third, unbounded channel ([`Runner::frames`]): one
//! [`Snapshot`] per time-series sample whose `history` holds only that sample, for the explorer's ring
//! of past frames (scrubbing). Building one costs about as much as the sample itself and is counted in
//! [`RunStats::publishing_s`]; the channel never blocks the simulation.

use std::collections::VecDeque;
use std::ops::ControlFlow;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crossbeam_channel::{bounded, unbounded, Receiver, Sender, TryRecvError, TrySendError};

use crate::batch::{sample_due, BatchResult};
use crate::config::Scenario;
use crate::model::{Body, BodyInputs, ModelError};
use crate::report::Summary;
use crate::sim::{observe, SimError, Simulation};
use crate::snapshot::{Sample, Snapshot};

/// Most snapshots published per second while running.
pub const MAX_PUBLISH_HZ: f64 = 20.0;

/// Largest share of wall time that building snapshots may take while running: the interval between
/// publishes grows when a snapshot is expensive, so that the simulation keeps ≥ 97 % of its speed.
pub const PUBLISH_BUDGET: f64 = 0.03;

/// Memory cap of a run's time series in the runner (bytes) for [`Runner::spawn`]: about 44,000
/// samples of 192 bytes, far more than a chart shows; [`Runner::spawn_capped`] sets another.
pub const DEFAULT_SERIES_CAP_BYTES: usize = 8 << 20;

/// How long [`Runner`]'s `Drop` waits for the thread to end before leaving it to finish on its own.
const JOIN_TIMEOUT: Duration = Duration::from_millis(250);

/// What the owner asks of the simulation thread.
#[derive(Debug, Clone)]
pub enum Command {
    /// Drop the current run and start a new one from this scenario, tagged with this run id. The
    /// simulation is rebuilt from the scenario (nothing is patched in place) and starts running.
    Restart(Box<Scenario>, u64),
    /// Stop stepping (publishes a fresh snapshot of where it stopped).
    Pause,
    /// Go on stepping after [`Command::Pause`] or [`Command::Step`].
    Resume,
    /// Take exactly one step and pause (pauses first if running).
    Step,
    /// End the thread.
    Stop,
    /// Answer with a [`Report`] of the current state on [`Runner::reports`] (for exporting results).
    Report,
    /// [`Command::Report`], plus the full node state captured by the given encoder from the runner's
    /// own simulation between two steps (a copy of the node arrays: the run is held for far less than
    /// a step); the encoding into a file's bytes happens later, on the reader's thread.
    ReportState(StateEncoder),
}

/// The second half of a state export: encodes what was captured into a file's bytes.
pub type EncodeState = Box<dyn FnOnce() -> std::io::Result<Vec<u8>> + Send>;

/// Captures the runner's simulation for a file of its full node state (the explorer passes the VTU
/// writer of `export`, a layer above this one, so the runner knows no file format).
#[derive(Clone)]
pub struct StateEncoder(pub Arc<dyn Fn(&Simulation) -> EncodeState + Send + Sync>);

impl std::fmt::Debug for StateEncoder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("StateEncoder")
    }
}

/// A node state captured by a [`StateEncoder`], encoded once on demand.
#[derive(Clone)]
pub struct CapturedState(Arc<std::sync::Mutex<Option<EncodeState>>>);

impl CapturedState {
    /// Encode the captured state (the first call only; later calls are an error).
    pub fn encode(&self) -> std::io::Result<Vec<u8>> {
        let taken = self.0.lock().ok().and_then(|mut slot| slot.take());
        match taken {
            Some(encode) => encode(),
            None => Err(std::io::Error::other(
                "the captured state was already written",
            )),
        }
    }
}

impl std::fmt::Debug for CapturedState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("CapturedState")
    }
}

/// Why a run could not start or go on, with the preset field to blame when there is one.
#[derive(Debug, Clone, PartialEq)]
pub struct RunFailure {
    /// Dotted preset field such as `run.dt_s`, when the failure is due to one value.
    pub field: Option<String>,
    /// A message for the user.
    pub message: String,
}

/// What the simulation thread is doing.
#[derive(Debug, Clone, PartialEq)]
pub enum RunState {
    /// No run yet (before the first [`Command::Restart`]).
    Idle,
    /// Building the lattice, bonds and stable step of a new run.
    Building,
    /// Stepping.
    Running,
    /// Waiting for [`Command::Resume`] or [`Command::Step`].
    Paused,
    /// The run reached its end time (or its early stop).
    Finished,
    /// The run could not be built or became unstable; the last good snapshot is kept.
    Failed(RunFailure),
}

/// Facts about a run that do not change while it goes on.
#[derive(Debug, Clone, PartialEq)]
pub struct RunInfo {
    /// Preset name (or file) of the scenario.
    pub preset: String,
    /// Plate nodes.
    pub nodes: usize,
    /// Bonds, each counted once.
    pub bonds: usize,
    /// Worker threads stepping it.
    pub threads: usize,
    /// Critical time step (s).
    pub dt_crit_s: f64,
    /// Steps of the whole run.
    pub total_steps: u64,
    /// Wall time to build the run (s).
    pub build_time_s: f64,
}

impl RunInfo {
    /// The facts of a built simulation that took `build_time_s` to build.
    pub fn of(sim: &Simulation, build_time_s: f64) -> RunInfo {
        RunInfo {
            preset: sim.scenario.name.clone(),
            nodes: sim.body().nodes(),
            bonds: sim.body().bonds.undirected(),
            threads: sim.threads(),
            dt_crit_s: sim.stability.dt_crit_s,
            total_steps: sim.total_steps(),
            build_time_s,
        }
    }
}

/// Where the thread's wall time went for the current run, to check that watching does not slow it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RunStats {
    /// Time inside `Simulation::step` (s).
    pub stepping_s: f64,
    /// Time taking time-series samples (s), as a headless run also does.
    pub sampling_s: f64,
    /// Time building snapshots for publishing (s): the runner's own overhead.
    pub publishing_s: f64,
    /// Snapshots published so far.
    pub published: u64,
}

/// One message of the latest-wins channel: the whole status of the thread.
#[derive(Debug, Clone)]
pub struct Update {
    /// The run this belongs to; the reader drops updates of runs it no longer shows.
    pub run_id: u64,
    /// What the thread is doing.
    pub state: RunState,
    /// The latest snapshot of this run (`None` until the run is built).
    pub snapshot: Option<Arc<Snapshot>>,
    /// Facts about the run (`None` until it is built).
    pub info: Option<Arc<RunInfo>>,
    /// Wall-time accounting of this run.
    pub stats: RunStats,
}

/// The answer to [`Command::Report`]: everything needed to export the current state of a run.
#[derive(Debug, Clone)]
pub struct Report {
    /// The run it describes.
    pub run_id: u64,
    /// The scenario being run (its `spec` reproduces the run as a preset file).
    pub scenario: Box<Scenario>,
    /// The run summary (`summary.json`) at the current state.
    pub summary: Box<Summary>,
    /// A snapshot taken at the same instant as the summary.
    pub snapshot: Arc<Snapshot>,
    /// For [`Command::ReportState`]: the node state at the same instant, to encode.
    pub state: Option<CapturedState>,
}

/// The answer to [`Command::Report`] when there is nothing to report (no run, or the build failed).
#[derive(Debug, Clone, PartialEq)]
pub struct NoReport {
    /// The run id the request reached.
    pub run_id: u64,
    /// Why there is nothing to report.
    pub reason: String,
}

/// Handle to a simulation thread. Dropping it stops the thread (waiting at most a quarter of a second
/// for it: a run being built cannot be interrupted, and the process need not wait for it).
#[derive(Debug)]
pub struct Runner {
    commands: Sender<Command>,
    updates: Receiver<Update>,
    reports: Receiver<Result<Report, NoReport>>,
    frames: Receiver<Arc<Snapshot>>,
    handle: Option<JoinHandle<()>>,
}

impl Runner {
    /// Start an idle simulation thread; `threads` is passed to [`Simulation::new`] (`None`: rayon's
    /// global pool). Send [`Command::Restart`] to start a run.
    pub fn spawn(threads: Option<usize>) -> std::io::Result<Runner> {
        Self::spawn_capped(threads, DEFAULT_SERIES_CAP_BYTES)
    }

    /// [`Runner::spawn`] with the run's time series held within `series_cap_bytes` ([`Series`]: past
    /// the cap every other sample is dropped, so memory stays bounded however long the run and
    /// however often it samples; the published snapshots carry that series).
    pub fn spawn_capped(
        threads: Option<usize>,
        series_cap_bytes: usize,
    ) -> std::io::Result<Runner> {
        let (commands, command_rx) = unbounded();
        let (update_tx, updates) = bounded(1);
        let (report_tx, reports) = unbounded();
        let (frames_tx, frames) = unbounded();
        let evict = updates.clone();
        let handle = std::thread::Builder::new()
            .name("pdimpact-runner".into())
            .spawn(move || {
                Worker {
                    commands: command_rx,
                    publisher: Publisher {
                        tx: update_tx,
                        evict,
                    },
                    reports: report_tx,
                    frames: frames_tx,
                    threads,
                    series_cap: Series::samples_in(series_cap_bytes),
                    run_id: 0,
                    state: RunState::Idle,
                    run: None,
                    pending: VecDeque::new(),
                    kept: None,
                }
                .main_loop();
            })?;
        Ok(Runner {
            commands,
            updates,
            reports,
            frames,
            handle: Some(handle),
        })
    }

    /// Start a thread and a run of `scenario` tagged `run_id` at once.
    pub fn start(
        scenario: Scenario,
        run_id: u64,
        threads: Option<usize>,
    ) -> std::io::Result<Runner> {
        let runner = Runner::spawn(threads)?;
        runner.send(Command::Restart(Box::new(scenario), run_id));
        Ok(runner)
    }

    /// Send a command; `false` when the thread has ended.
    pub fn send(&self, command: Command) -> bool {
        self.commands.send(command).is_ok()
    }

    /// The newest unread update, if any (never blocks).
    pub fn try_update(&self) -> Option<Update> {
        self.updates.try_recv().ok()
    }

    /// The update channel, for `select!` or blocking reads with a timeout.
    pub fn updates(&self) -> &Receiver<Update> {
        &self.updates
    }

    /// Answers to [`Command::Report`] and [`Command::ReportState`], in request order.
    pub fn reports(&self) -> &Receiver<Result<Report, NoReport>> {
        &self.reports
    }

    /// The maps of every sample step, oldest first: snapshots tagged with their run id whose `history`
    /// holds only their own sample (never dropped; read them all).
    pub fn frames(&self) -> &Receiver<Arc<Snapshot>> {
        &self.frames
    }

    /// Whether the thread has ended.
    pub fn is_finished(&self) -> bool {
        self.handle.as_ref().is_none_or(JoinHandle::is_finished)
    }

    /// Send [`Command::Stop`] and wait up to `timeout` for the thread to end; `true` if it did.
    pub fn stop(&mut self, timeout: Duration) -> bool {
        let _ = self.commands.send(Command::Stop);
        let deadline = Instant::now() + timeout;
        while !self.is_finished() {
            if Instant::now() >= deadline {
                return false;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        if let Some(handle) = self.handle.take() {
            let _ = handle.join();
        }
        true
    }
}

impl Drop for Runner {
    fn drop(&mut self) {
        // A thread still building a run is left to end by itself once it sees the command.
        self.stop(JOIN_TIMEOUT);
    }
}

/// Run `scenario` for `steps` steps on the calling thread, sampling like a [`Runner`], and return the
/// snapshot at that point. Deterministic: the rendering tests (`tests/it/tui_render.rs`) draw it.
pub fn snapshot_after(
    scenario: &Scenario,
    threads: Option<usize>,
    steps: u64,
    run_id: u64,
) -> Result<Snapshot, SimError> {
    let mut sim = Simulation::new(scenario, threads)?;
    let mut history = vec![observe::sample(&sim)];
    step_sampled(&mut sim, &mut history, steps)?;
    Ok(observe::snapshot(&sim, run_id, &history))
}

/// Take up to `steps` steps, sampling every `run.sample_every_steps` steps and at the end of the run.
/// Returns the simulation and history so that callers can take several snapshots of one run.
pub fn step_sampled(
    sim: &mut Simulation,
    history: &mut Vec<Sample>,
    steps: u64,
) -> Result<(), SimError> {
    for _ in 0..steps {
        if sim.is_finished() {
            break;
        }
        sim.step()?;
        if sample_due(sim) {
            history.push(observe::sample(sim));
        }
    }
    Ok(())
}

/// Give the memory of dropped runs back to the system (glibc keeps freed heap pages otherwise, and a
/// burst of restarts of a large plate would leave hundreds of MB resident).
fn release_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only returns free heap pages to the kernel; it has no other effect.
    unsafe {
        libc::malloc_trim(0);
    }
}

/// The sending half of the latest-wins channel.
struct Publisher {
    tx: Sender<Update>,
    /// A receiver of the same channel, to evict an unread update when a newer one comes.
    evict: Receiver<Update>,
}

impl Publisher {
    fn send(&self, update: Update) {
        let mut update = update;
        loop {
            match self.tx.try_send(update) {
                Ok(()) => return,
                Err(TrySendError::Full(back)) => {
                    let _ = self.evict.try_recv();
                    update = back;
                }
                Err(TrySendError::Disconnected(_)) => return,
            }
        }
    }
}

/// One run owned by the thread.
struct Run {
    sim: Simulation,
    history: Series,
    info: Arc<RunInfo>,
    stats: RunStats,
    last_snapshot: Option<Arc<Snapshot>>,
    last_publish: Instant,
    /// Cost of the last snapshot built right after a sample, and of one built between samples (which
    /// must compute the sample too).
    cost_at_sample: Duration,
    cost_between: Duration,
}

impl Run {
    /// Wall time to wait between two publishes costing `cost`, to stay within the budget and rate.
    fn interval(cost: Duration) -> Duration {
        Duration::from_secs_f64((1.0 / MAX_PUBLISH_HZ).max(cost.as_secs_f64() / PUBLISH_BUDGET))
    }

    /// Whether to publish now, right after a step.
    fn publish_due(&self, just_sampled: bool) -> bool {
        let since = self.last_publish.elapsed();
        if just_sampled {
            since >= Self::interval(self.cost_at_sample)
        } else {
            since >= Self::interval(self.cost_between)
        }
    }

    fn batch_result(&self) -> BatchResult {
        BatchResult {
            last_sample: self
                .history
                .samples()
                .last()
                .copied()
                .unwrap_or_else(|| observe::sample(&self.sim)),
            samples: self.history.pushed(),
            wall_time_s: self.stats.stepping_s + self.stats.sampling_s,
            sampling_time_s: self.stats.sampling_s,
            interrupted: !self.sim.is_finished(),
            failure: None,
            closing_sample: false,
        }
    }
}

/// The thread's state.
struct Worker {
    commands: Receiver<Command>,
    publisher: Publisher,
    reports: Sender<Result<Report, NoReport>>,
    frames: Sender<Arc<Snapshot>>,
    threads: Option<usize>,
    /// Samples a run's [`Series`] holds at most.
    series_cap: usize,
    run_id: u64,
    state: RunState,
    run: Option<Run>,
    /// Commands taken off the channel early (while coalescing restarts or building), in order.
    pending: VecDeque<Command>,
    /// The last run's body inputs, body and ω_max, for a restart that builds the same body.
    kept: Option<(BodyInputs, Arc<Body>, f64)>,
}

impl Worker {
    fn main_loop(&mut self) {
        loop {
            let command = if let Some(c) = self.pending.pop_front() {
                Some(c)
            } else if self.state == RunState::Running {
                match self.commands.try_recv() {
                    Ok(c) => Some(c),
                    Err(TryRecvError::Empty) => None,
                    Err(TryRecvError::Disconnected) => return,
                }
            } else {
                match self.commands.recv() {
                    Ok(c) => Some(c),
                    Err(_) => return,
                }
            };
            match command {
                Some(Command::Stop) => return,
                Some(c) => self.handle(c),
                None => self.step_once(true),
            }
        }
    }

    fn handle(&mut self, command: Command) {
        match command {
            Command::Restart(scenario, run_id) => self.restart(*scenario, run_id),
            Command::Pause => {
                if self.state == RunState::Running {
                    self.state = RunState::Paused;
                    self.publish(true);
                }
            }
            Command::Resume => {
                if self.state == RunState::Paused {
                    self.state = RunState::Running;
                    self.publish(false);
                }
            }
            Command::Step => {
                if matches!(self.state, RunState::Running | RunState::Paused) {
                    self.state = RunState::Paused;
                    self.step_once(false);
                    if self.state == RunState::Paused {
                        self.publish(true);
                    }
                }
            }
            Command::Report => self.report(None),
            Command::ReportState(encoder) => self.report(Some(&encoder)),
            Command::Stop => {}
        }
    }

    /// Move every command waiting on the channel to `pending`; `true` if one of them ends the current
    /// run (a newer restart, or stop).
    fn drain_commands(&mut self) -> bool {
        while let Ok(c) = self.commands.try_recv() {
            self.pending.push_back(c);
        }
        self.pending
            .iter()
            .any(|c| matches!(c, Command::Restart(..) | Command::Stop))
    }

    fn restart(&mut self, scenario: Scenario, run_id: u64) {
        // Free the old run's memory before building the new one (its body stays in `kept` only if
        // the new run can use it).
        self.run = None;
        if self
            .kept
            .as_ref()
            .is_some_and(|k| k.0 != BodyInputs::of(&scenario))
        {
            self.kept = None;
        }
        release_memory();
        self.run_id = run_id;
        // A burst of restarts builds only the last one: a newer restart (or a stop) already waiting
        // makes this one moot.
        if self.drain_commands() {
            self.state = RunState::Idle;
            return;
        }
        self.state = RunState::Building;
        self.publish(false);
        let start = Instant::now();
        let threads = self.threads;
        let (commands, pending) = (&self.commands, &mut self.pending);
        // A restart or stop arriving during the build cancels it (a large plate takes seconds);
        // other commands wait in `pending` for the built run.
        let mut setup = |_, _| {
            while let Ok(c) = commands.try_recv() {
                let ends = matches!(c, Command::Restart(..) | Command::Stop);
                pending.push_back(c);
                if ends {
                    return ControlFlow::Break(());
                }
            }
            ControlFlow::Continue(())
        };
        // The body (lattice, bonds) and its ω_max of the previous run serve again when only the
        // projectile, the damping or the run settings changed.
        let inputs = BodyInputs::of(&scenario);
        let kept = self.kept.take().filter(|k| k.0 == inputs);
        let built = catch_unwind(AssertUnwindSafe(|| match kept {
            Some((_, body, omega)) => Simulation::reusing(body, omega, &scenario, threads),
            None => Simulation::new_with(&scenario, threads, &mut setup),
        }));
        let sim = match built {
            Ok(Ok(sim)) => sim,
            Ok(Err(SimError::Cancelled)) => {
                self.state = RunState::Idle;
                release_memory();
                return;
            }
            Ok(Err(e)) => {
                self.state = RunState::Failed(failure(&scenario, &e));
                self.publish(false);
                return;
            }
            Err(panic) => {
                self.state = RunState::Failed(RunFailure {
                    field: None,
                    message: format!("building the run panicked: {}", panic_message(&panic)),
                });
                self.publish(false);
                return;
            }
        };
        self.kept = Some((inputs, sim.body().clone(), sim.stability.omega_max_rad_s));
        let info = Arc::new(RunInfo::of(&sim, start.elapsed().as_secs_f64()));
        let mut stats = RunStats::default();
        let t = Instant::now();
        let mut history = Series::new(self.series_cap);
        history.push(observe::sample(&sim));
        stats.sampling_s += t.elapsed().as_secs_f64();
        self.run = Some(Run {
            sim,
            history,
            info,
            stats,
            last_snapshot: None,
            last_publish: Instant::now(),
            cost_at_sample: Duration::ZERO,
            cost_between: Duration::ZERO,
        });
        if let Some(run) = self.run.as_mut() {
            send_frame(run, run_id, &self.frames);
        }
        self.state = if self.run.as_ref().is_some_and(|r| r.sim.is_finished()) {
            RunState::Finished
        } else {
            RunState::Running
        };
        self.publish(true);
    }

    /// One step with sampling; publishes when due (if `publish_when_due`), on the end and on failure.
    fn step_once(&mut self, publish_when_due: bool) {
        let Some(run) = self.run.as_mut() else {
            self.state = RunState::Idle;
            return;
        };
        if run.sim.is_finished() {
            self.state = RunState::Finished;
            self.publish(true);
            return;
        }
        let t = Instant::now();
        let result = catch_unwind(AssertUnwindSafe(|| run.sim.step()));
        run.stats.stepping_s += t.elapsed().as_secs_f64();
        let error = match result {
            Ok(Ok(())) => None,
            Ok(Err(e)) => Some(failure(&run.sim.scenario, &e)),
            Err(panic) => Some(RunFailure {
                field: None,
                message: format!("the step panicked: {}", panic_message(&panic)),
            }),
        };
        if let Some(error) = error {
            // The state is no longer meaningful: keep the last good snapshot, drop the run.
            self.state = RunState::Failed(error);
            self.publish(false);
            self.run = None;
            return;
        }
        let finished = run.sim.is_finished();
        let just_sampled = sample_due(&run.sim);
        if just_sampled {
            let t = Instant::now();
            run.history.push(observe::sample(&run.sim));
            run.stats.sampling_s += t.elapsed().as_secs_f64();
            send_frame(run, self.run_id, &self.frames);
        }
        if finished {
            self.state = RunState::Finished;
            self.publish(true);
        } else if publish_when_due && run.publish_due(just_sampled) {
            self.publish(true);
        }
    }

    /// Publish the status; with `fresh`, build a new snapshot of the current state first.
    fn publish(&mut self, fresh: bool) {
        let run_id = self.run_id;
        let (snapshot, info, stats) = match self.run.as_mut() {
            Some(run) => {
                if fresh || run.last_snapshot.is_none() {
                    let at_sample =
                        run.history.samples().last().map(|s| s.t_s) == Some(run.sim.time_s());
                    let t = Instant::now();
                    let snapshot = observe::snapshot(&run.sim, run_id, run.history.samples());
                    let cost = t.elapsed();
                    if at_sample {
                        run.cost_at_sample = cost;
                    } else {
                        run.cost_between = cost;
                    }
                    run.stats.publishing_s += cost.as_secs_f64();
                    run.stats.published += 1;
                    run.last_snapshot = Some(Arc::new(snapshot));
                    run.last_publish = Instant::now();
                }
                (run.last_snapshot.clone(), Some(run.info.clone()), run.stats)
            }
            None => (None, None, RunStats::default()),
        };
        self.publisher.send(Update {
            run_id,
            state: self.state.clone(),
            snapshot,
            info,
            stats,
        });
    }

    fn report(&mut self, encoder: Option<&StateEncoder>) {
        let run_id = self.run_id;
        let answer = match self.run.as_mut() {
            Some(run) => {
                let summary = Summary::new(&run.sim, &run.batch_result());
                let snapshot = Arc::new(observe::snapshot(&run.sim, run_id, run.history.samples()));
                let state = encoder.map(|e| {
                    let encode =
                        catch_unwind(AssertUnwindSafe(|| (e.0)(&run.sim))).unwrap_or_else(|p| {
                            let why =
                                format!("capturing the state panicked: {}", panic_message(&p));
                            Box::new(move || Err(std::io::Error::other(why)))
                        });
                    CapturedState(Arc::new(std::sync::Mutex::new(Some(encode))))
                });
                Ok(Report {
                    run_id,
                    scenario: Box::new(run.sim.scenario.clone()),
                    summary: Box::new(summary),
                    snapshot,
                    state,
                })
            }
            None => Err(NoReport {
                run_id,
                reason: match &self.state {
                    RunState::Failed(f) => format!("the run failed: {}", f.message),
                    _ => "no run has been built".to_string(),
                },
            }),
        };
        let _ = self.reports.send(answer);
    }
}

/// Send the maps of the sample `run` just took on the frames channel.
fn send_frame(run: &mut Run, run_id: u64, frames: &Sender<Arc<Snapshot>>) {
    let t = Instant::now();
    let samples = run.history.samples();
    let frame = observe::snapshot(
        &run.sim,
        run_id,
        &samples[samples.len().saturating_sub(1)..],
    );
    run.stats.publishing_s += t.elapsed().as_secs_f64();
    let _ = frames.send(Arc::new(frame));
}

/// A simulation error as a [`RunFailure`], blaming the preset field where one is at fault (the same
/// wording as `pdimpact run`).
fn failure(scenario: &Scenario, e: &SimError) -> RunFailure {
    match e {
        SimError::UnstableStep { .. } => RunFailure {
            field: Some("run.dt_s".into()),
            message: scenario.source.error("run.dt_s", e.to_string()).to_string(),
        },
        SimError::Model(ModelError::Invalid { field, message }) => RunFailure {
            field: Some(field.clone()),
            message: format!("{}: {field}: {message}", scenario.source.label),
        },
        SimError::Model(m) => RunFailure {
            field: None,
            message: format!("{}: {m}", scenario.source.label),
        },
        other => RunFailure {
            field: None,
            message: other.to_string(),
        },
    }
}

/// The text of a caught panic.
fn panic_message(panic: &Box<dyn std::any::Any + Send>) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| (*s).to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_string())
}

/// A run's time series within a cap of samples. It holds every `stride`-th sample of the run (the
/// stride starts at 1) and the newest one; when the cap is reached, every other held sample goes and
/// the stride doubles. So the series always spans the whole run at an even step, with its first and
/// newest samples, and its memory never exceeds the cap. A headless run never thins its series:
/// `timeseries.csv` holds every sample.
#[derive(Debug, Clone)]
pub struct Series {
    samples: Vec<Sample>,
    cap: usize,
    /// Samples pushed so far.
    pushed: u64,
    /// The held samples are those whose push index is a multiple of this.
    stride: u64,
    /// The last held sample is the newest but off the stride (it goes at the next push).
    tail: bool,
}

impl Series {
    /// An empty series of at most `cap` samples (at least 3).
    pub fn new(cap: usize) -> Series {
        Series {
            samples: Vec::new(),
            cap: cap.max(3),
            pushed: 0,
            stride: 1,
            tail: false,
        }
    }

    /// The number of samples that `bytes` hold.
    pub fn samples_in(bytes: usize) -> usize {
        bytes / std::mem::size_of::<Sample>()
    }

    /// Add the newest sample, thinning the series when it is full.
    pub fn push(&mut self, sample: Sample) {
        let n = self.pushed;
        self.pushed += 1;
        if self.tail {
            self.samples.pop();
            self.tail = false;
        }
        if n.is_multiple_of(self.stride) && self.samples.len() + 1 >= self.cap {
            let mut k = 0;
            self.samples.retain(|_| {
                k += 1;
                k % 2 == 1
            });
            self.stride *= 2;
        }
        self.tail = !n.is_multiple_of(self.stride);
        self.samples.push(sample);
    }

    /// Samples pushed so far (held or thinned out).
    pub fn pushed(&self) -> u64 {
        self.pushed
    }

    /// The samples held, oldest first.
    pub fn samples(&self) -> &[Sample] {
        &self.samples
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(t_s: f64) -> Sample {
        Sample {
            t_s,
            ..Sample::default()
        }
    }

    #[test]
    fn a_series_stays_within_its_cap_and_keeps_the_whole_span() {
        let mut s = Series::new(100);
        for k in 0..100_000 {
            s.push(at(k as f64));
            assert!(s.samples().len() <= 100);
        }
        let held = s.samples();
        assert_eq!(held[0].t_s, 0.0);
        assert_eq!(held[held.len() - 1].t_s, 99_999.0);
        assert!(held.windows(2).all(|w| w[0].t_s < w[1].t_s), "in order");
        // Halvings leave the samples evenly spread: 100,000 pushes into 100 give a stride of
        // 2^10 = 1024 (99 · 1024 > 100,000 > 99 · 512), between all but the newest sample.
        assert!(held.len() >= 50, "{}", held.len());
        let steps: Vec<f64> = held.windows(2).map(|w| w[1].t_s - w[0].t_s).collect();
        assert!(
            steps[..steps.len() - 1].iter().all(|&d| d == 1024.0),
            "{steps:?}"
        );
    }

    #[test]
    fn the_runner_bounds_the_series_it_publishes() {
        // Item 6 of issue 19: sampling every step, a series cap of 40 samples must hold however many
        // steps run (small-plate: 100 steps).
        let scenario = crate::config::load_sets(
            "small-plate",
            &["run.sample_every_steps=1", "run.end_time_s=2e-5"],
        )
        .unwrap();
        let cap_bytes = 40 * std::mem::size_of::<Sample>();
        let runner = Runner::spawn_capped(Some(1), cap_bytes).unwrap();
        runner.send(Command::Restart(Box::new(scenario), 1));
        let mut longest = 0;
        let deadline = Instant::now() + Duration::from_secs(60);
        loop {
            assert!(Instant::now() < deadline, "the run never finished");
            if let Ok(u) = runner.updates().recv_timeout(Duration::from_millis(100)) {
                if let Some(s) = &u.snapshot {
                    longest = longest.max(s.history.len());
                    if u.state == RunState::Finished {
                        assert_eq!(s.history.last().map(|x| x.t_s), Some(s.time_s));
                        assert_eq!(s.history[0].t_s, 0.0);
                        break;
                    }
                }
            }
        }
        assert!(longest <= 40, "{longest}");
        assert!(longest > 20, "{longest}");
    }
}
