//! Running a simulation to its end without a UI: sampling the time series, reporting progress, and
//! stopping cleanly on request. Used by `run`, `sweep` and `compare`.

use std::ops::ControlFlow;
use std::time::Instant;

use crate::sim::{observe, SimError, Simulation};
use crate::snapshot::Sample;

/// What a finished (or stopped) batch run produced.
#[derive(Debug, Clone)]
pub struct BatchResult {
    /// Samples every `run.sample_every_steps` steps, plus t = 0 and the final state.
    pub history: Vec<Sample>,
    /// Wall-clock time of the time loop (s), without set-up.
    pub wall_time_s: f64,
    /// Wall-clock time spent sampling observables (s), included in `wall_time_s`.
    pub sampling_time_s: f64,
    /// The run was stopped by the user before its end.
    pub interrupted: bool,
    /// The run failed (non-finite state); what was computed up to then is kept.
    pub failure: Option<SimError>,
    /// The last sample of `history` closes a run that stopped at a step not due for one (an
    /// interruption or a failure): an uninterrupted run does not have it.
    pub closing_sample: bool,
}

/// Whether the step just taken is one to record a [`Sample`] of: every `run.sample_every_steps`
/// steps, and the last step of the run, so that a history always ends at the final state. The one
/// copy of the rule, shared by headless runs here and the explorer's simulation thread (`runner`), so both
/// record the same time series.
pub fn sample_due(sim: &Simulation) -> bool {
    let every = sim.scenario.spec.run.sample_every_steps.max(1);
    sim.step_count().is_multiple_of(every) || sim.is_finished()
}

/// Step `sim` to its end. `stop()` is polled every step; `progress(sim)` is called every few steps.
pub fn run_to_end(
    sim: &mut Simulation,
    stop: &dyn Fn() -> bool,
    progress: &mut dyn FnMut(&Simulation),
) -> BatchResult {
    run_to_end_with(sim, stop, progress, &mut |_, _| ControlFlow::Continue(()))
}

/// [`run_to_end`] with a hook called after every step (and once before the first), for exports that
/// must see exact steps (VTU frames every N steps, checkpoints); it sees the samples so far. The hook
/// returning `Break` ends the run as an interruption; the caller keeps the reason (e.g. the I/O error).
pub fn run_to_end_with(
    sim: &mut Simulation,
    stop: &dyn Fn() -> bool,
    progress: &mut dyn FnMut(&Simulation),
    on_step: &mut dyn FnMut(&Simulation, &[Sample]) -> ControlFlow<()>,
) -> BatchResult {
    let start = Instant::now();
    let first = observe::sample(sim);
    let sampling = start.elapsed().as_secs_f64();
    let history = vec![first];
    if on_step(sim, &history).is_break() {
        progress(sim);
        return finish(sim, history, start, sampling, true, None);
    }
    drive(sim, history, (start, sampling), stop, progress, on_step)
}

/// The loop of [`run_to_end_with`] from a run already under way: `history` holds its samples so far
/// (a resumed checkpoint's), up to the current step; the hook is not called again for that step. The
/// wall times count this call only.
pub fn continue_to_end_with(
    sim: &mut Simulation,
    history: Vec<Sample>,
    stop: &dyn Fn() -> bool,
    progress: &mut dyn FnMut(&Simulation),
    on_step: &mut dyn FnMut(&Simulation, &[Sample]) -> ControlFlow<()>,
) -> BatchResult {
    drive(sim, history, (Instant::now(), 0.0), stop, progress, on_step)
}

/// The time loop of both: `clock` is when the call started and the sampling time so far (s).
fn drive(
    sim: &mut Simulation,
    mut history: Vec<Sample>,
    (start, mut sampling): (Instant, f64),
    stop: &dyn Fn() -> bool,
    progress: &mut dyn FnMut(&Simulation),
    on_step: &mut dyn FnMut(&Simulation, &[Sample]) -> ControlFlow<()>,
) -> BatchResult {
    let mut interrupted = false;
    let mut failure = None;
    while !sim.is_finished() {
        if stop() {
            interrupted = true;
            break;
        }
        if let Err(e) = sim.step() {
            failure = Some(e);
            break;
        }
        if sample_due(sim) {
            let t = Instant::now();
            history.push(observe::sample(sim));
            sampling += t.elapsed().as_secs_f64();
        }
        if sim.step_count().is_multiple_of(10) {
            progress(sim);
        }
        if on_step(sim, &history).is_break() {
            interrupted = true;
            break;
        }
    }
    progress(sim);
    finish(sim, history, start, sampling, interrupted, failure)
}

/// Close a history at the current state and make the result.
fn finish(
    sim: &Simulation,
    mut history: Vec<Sample>,
    start: Instant,
    mut sampling: f64,
    interrupted: bool,
    failure: Option<SimError>,
) -> BatchResult {
    let closing_sample = history.last().map(|s| s.t_s) != Some(sim.time_s());
    if closing_sample {
        let t = Instant::now();
        history.push(observe::sample(sim));
        sampling += t.elapsed().as_secs_f64();
    }
    BatchResult {
        history,
        wall_time_s: start.elapsed().as_secs_f64(),
        sampling_time_s: sampling,
        interrupted,
        failure,
        closing_sample,
    }
}
