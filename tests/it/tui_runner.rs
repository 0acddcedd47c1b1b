//! The simulation runner thread: restarts discard the old run's frames, pause stops progress, Stop
//! ends the thread quickly, failures are published as a status, and reports answer export requests.

use std::time::{Duration, Instant};

use pdimpact::config::{self, Scenario};
use pdimpact::runner::{Command, RunState, Runner, Update};

fn small(overrides: &[&str]) -> Scenario {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    config::load_sets("small-plate", &overrides).expect("preset")
}

/// A long small-plate run, so that it is still running when the test looks.
fn long() -> Scenario {
    small(&["run.end_time_s=1e-2"])
}

/// Wait (up to 10 s) for an update satisfying `pred`; returns it and every update seen before it.
fn wait_for(runner: &Runner, pred: impl Fn(&Update) -> bool) -> (Update, Vec<Update>) {
    let deadline = Instant::now() + Duration::from_secs(10);
    let mut seen = Vec::new();
    while Instant::now() < deadline {
        if let Ok(u) = runner.updates().recv_timeout(Duration::from_millis(50)) {
            if pred(&u) {
                return (u, seen);
            }
            seen.push(u);
        }
    }
    panic!(
        "timed out; last updates: {:?}",
        seen.iter()
            .rev()
            .take(3)
            .map(|u| (&u.state, u.run_id))
            .collect::<Vec<_>>()
    );
}

fn step_of(u: &Update) -> u64 {
    u.snapshot.as_ref().map_or(0, |s| s.step)
}

#[test]
fn a_run_publishes_progress_tagged_with_its_id() {
    let runner = Runner::start(long(), 7, Some(1)).expect("spawn");
    let (u, _) = wait_for(&runner, |u| step_of(u) > 20);
    assert_eq!(u.run_id, 7);
    assert_eq!(u.state, RunState::Running);
    let s = u.snapshot.expect("snapshot");
    assert_eq!(s.run_id, 7);
    assert!(!s.history.is_empty());
    assert!(u.info.is_some_and(|i| i.nodes == 1323));
}

#[test]
fn restart_discards_the_old_run() {
    let runner = Runner::start(long(), 1, Some(1)).expect("spawn");
    wait_for(&runner, |u| step_of(u) > 10);
    runner.send(Command::Restart(
        Box::new(small(&[
            "projectile.velocity_m_s=50",
            "run.end_time_s=1e-2",
        ])),
        2,
    ));
    let (first, _) = wait_for(&runner, |u| u.run_id == 2);
    // After the first update of run 2, nothing of run 1 may come.
    let deadline = Instant::now() + Duration::from_millis(300);
    let mut later = vec![first];
    while Instant::now() < deadline {
        if let Ok(u) = runner.updates().recv_timeout(Duration::from_millis(20)) {
            later.push(u);
        }
    }
    assert!(later.iter().all(|u| u.run_id == 2));
    let s = later
        .iter()
        .rev()
        .find_map(|u| u.snapshot.clone())
        .expect("a snapshot of run 2");
    assert_eq!(s.run_id, 2);
    assert!(
        s.history
            .first()
            .is_some_and(|h| h.t_s == 0.0 && h.projectile.vz_m_s == -50.0),
        "a new simulation from t = 0 at the edited velocity"
    );
}

#[test]
fn pause_stops_progress_and_step_takes_one_step() {
    let runner = Runner::start(long(), 1, Some(1)).expect("spawn");
    wait_for(&runner, |u| step_of(u) > 5);
    runner.send(Command::Pause);
    let (paused, _) = wait_for(&runner, |u| u.state == RunState::Paused);
    let at = step_of(&paused);
    std::thread::sleep(Duration::from_millis(200));
    assert!(
        runner.try_update().is_none(),
        "nothing published while paused"
    );
    runner.send(Command::Step);
    let (stepped, _) = wait_for(&runner, |u| step_of(u) != at);
    assert_eq!(step_of(&stepped), at + 1);
    assert_eq!(stepped.state, RunState::Paused);
    runner.send(Command::Resume);
    wait_for(&runner, |u| {
        u.state == RunState::Running && step_of(u) > at + 3
    });
}

#[test]
fn stop_ends_the_thread_within_100_ms() {
    let mut runner = Runner::start(long(), 1, Some(1)).expect("spawn");
    wait_for(&runner, |u| step_of(u) > 5);
    let start = Instant::now();
    assert!(runner.stop(Duration::from_secs(2)));
    let took = start.elapsed();
    assert!(took < Duration::from_millis(100), "took {took:?}");
}

#[test]
fn a_run_reaches_its_end_and_says_so() {
    let runner = Runner::start(small(&[]), 1, Some(1)).expect("spawn");
    let (done, _) = wait_for(&runner, |u| u.state == RunState::Finished);
    let s = done.snapshot.expect("snapshot");
    assert!(s.finished);
    assert_eq!(s.step, 100);
    // Samples every 5 steps plus t = 0, exactly as a headless batch run takes them.
    assert_eq!(s.history.len(), 21);
}

#[test]
fn an_unstable_step_is_published_as_a_failure_naming_dt() {
    let runner = Runner::start(small(&["run.dt_s=1e-6"]), 3, Some(1)).expect("spawn");
    let (failed, _) = wait_for(&runner, |u| matches!(u.state, RunState::Failed(_)));
    let RunState::Failed(f) = failed.state else {
        unreachable!()
    };
    assert_eq!(f.field.as_deref(), Some("run.dt_s"));
    assert!(f.message.contains("critical"), "{}", f.message);
    assert_eq!(failed.run_id, 3);
}

#[test]
fn report_answers_with_summary_and_snapshot() {
    let runner = Runner::start(long(), 4, Some(1)).expect("spawn");
    wait_for(&runner, |u| step_of(u) > 5);
    runner.send(Command::Pause);
    runner.send(Command::Report);
    let report = runner
        .reports()
        .recv_timeout(Duration::from_secs(10))
        .expect("an answer")
        .expect("a report");
    assert_eq!(report.run_id, 4);
    assert_eq!(report.summary.nodes, 1323);
    assert_eq!(report.summary.steps, report.snapshot.step);
    assert_eq!(report.scenario.name, "small-plate");
}
