//! Running a simulation to its end without a UI: sampling the time series, reporting progress, and
//! stopping cleanly on request. Used by `run`, `sweep` and `compare`.

use std::ops::ControlFlow;
use std::time::Instant;

use crate::sim::{observe, SimError, Simulation};
use crate::snapshot::Sample;

/// What a finished (or stopped) batch run produced. The samples themselves went to the caller's hook
/// as they were taken (a headless run appends them to its spool, `export::spool`): only the last is
/// kept, so that a run's memory does not grow with its length.
#[derive(Debug, Clone)]
pub struct BatchResult {
    /// The last sample: of the final state.
    pub last_sample: Sample,
    /// Samples taken over the whole run (every `run.sample_every_steps` steps, t = 0 and the final
    /// state), the closing one included.
    pub samples: u64,
    /// Wall-clock time of the time loop (s), without set-up.
    pub wall_time_s: f64,
    /// Wall-clock time spent sampling observables (s), included in `wall_time_s`.
    pub sampling_time_s: f64,
    /// The run was stopped by the user before its end.
    pub interrupted: bool,
    /// The run failed (non-finite state); what was computed up to then is kept.
    pub failure: Option<SimError>,
    /// `last_sample` closes a run that stopped at a step not due for one (an interruption or a
    /// failure): an uninterrupted run does not have it. It was not given to the hook.
    pub closing_sample: bool,
}

/// The hook of [`run_to_end_with`]: called after every step (and once before the first) with the
/// sample taken at that step, if one was due.
pub type OnStep<'a> = dyn FnMut(&Simulation, Option<&Sample>) -> ControlFlow<()> + 'a;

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

/// [`run_to_end`] with a hook called after every step (and once before the first, with the sample of
/// t = 0), for what must see exact steps (the samples and frames of a run folder, VTU frames every N
/// steps, checkpoints). The hook returning `Break` ends the run as an interruption; the caller keeps
/// the reason (e.g. the I/O error).
pub fn run_to_end_with(
    sim: &mut Simulation,
    stop: &dyn Fn() -> bool,
    progress: &mut dyn FnMut(&Simulation),
    on_step: &mut OnStep,
) -> BatchResult {
    let start = Instant::now();
    let first = observe::sample(sim);
    let sampling = start.elapsed().as_secs_f64();
    let so_far = Taken {
        last: first,
        count: 1,
    };
    if on_step(sim, Some(&first)).is_break() {
        progress(sim);
        return finish(sim, so_far, start, sampling, true, None);
    }
    drive(sim, so_far, (start, sampling), stop, progress, on_step)
}

/// The loop of [`run_to_end_with`] from a run already under way (a resumed checkpoint's): `last` is
/// its last sample and `samples` how many it has taken, up to the current step; the hook is not called
/// again for that step. The wall times count this call only.
pub fn continue_to_end_with(
    sim: &mut Simulation,
    (last, samples): (Sample, u64),
    stop: &dyn Fn() -> bool,
    progress: &mut dyn FnMut(&Simulation),
    on_step: &mut OnStep,
) -> BatchResult {
    let so_far = Taken {
        last,
        count: samples,
    };
    drive(sim, so_far, (Instant::now(), 0.0), stop, progress, on_step)
}

/// The samples taken so far: the last, and how many.
struct Taken {
    last: Sample,
    count: u64,
}

/// The time loop of both: `clock` is when the call started and the sampling time so far (s).
fn drive(
    sim: &mut Simulation,
    mut taken: Taken,
    (start, mut sampling): (Instant, f64),
    stop: &dyn Fn() -> bool,
    progress: &mut dyn FnMut(&Simulation),
    on_step: &mut OnStep,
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
        let due = sample_due(sim);
        if due {
            let t = Instant::now();
            taken.last = observe::sample(sim);
            taken.count += 1;
            sampling += t.elapsed().as_secs_f64();
        }
        if sim.step_count().is_multiple_of(10) {
            progress(sim);
        }
        if on_step(sim, due.then_some(&taken.last)).is_break() {
            interrupted = true;
            break;
        }
    }
    progress(sim);
    finish(sim, taken, start, sampling, interrupted, failure)
}

/// Close the samples at the current state and make the result.
fn finish(
    sim: &Simulation,
    mut taken: Taken,
    start: Instant,
    mut sampling: f64,
    interrupted: bool,
    failure: Option<SimError>,
) -> BatchResult {
    let closing_sample = taken.last.t_s != sim.time_s();
    if closing_sample {
        let t = Instant::now();
        taken.last = observe::sample(sim);
        taken.count += 1;
        sampling += t.elapsed().as_secs_f64();
    }
    BatchResult {
        last_sample: taken.last,
        samples: taken.count,
        wall_time_s: start.elapsed().as_secs_f64(),
        sampling_time_s: sampling,
        interrupted,
        failure,
        closing_sample,
    }
}
