//! Issue 10, "nothing lost, nothing mixed": signals, thread limits, output folders, setup progress and
//! error messages, tried as a hostile but realistic user would (each test fails without its fix).

use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::Duration;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pdimpact"))
}

fn pdimpact(args: &[&str]) -> Output {
    bin().args(args).output().expect("binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn kill(pid: u32, signal: &str) {
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &pid.to_string()])
        .status()
        .expect("kill runs");
    assert!(status.success());
}

fn json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).expect("valid JSON")
}

/// A long `run` of small-plate (1 ms of simulated time: 5000 steps, tens of seconds).
fn long_run(out: &Path) -> Child {
    bin()
        .args([
            "run",
            "--preset",
            "small-plate",
            "--set",
            "run.end_time_s=1e-3",
            "--threads",
            "1",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn")
}

/// Item 5: SIGTERM (timeout, Slurm) and SIGHUP stop `run` like Ctrl-C: results written, marked
/// interrupted, exit status 128 + the signal number.
#[test]
fn sigterm_and_sighup_stop_a_run_like_ctrl_c() {
    for (signal, status) in [("TERM", 143), ("HUP", 129)] {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let child = long_run(&out);
        std::thread::sleep(Duration::from_millis(1500));
        kill(child.id(), signal);
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(status), "SIG{signal}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(&format!("SIG{signal}")),
            "{}",
            stderr(&o)
        );
        let summary = json(&out.join("summary.json"));
        assert_eq!(summary["interrupted"], true, "SIG{signal}");
        assert!(summary["steps"].as_u64().unwrap() < 5000);
        assert!(stdout(&o).contains("energy (J)"), "the summary is printed");
    }
}

/// Item 5 for `sweep`: SIGTERM ends the sweep with its finished points written and the rest resumable.
#[test]
fn sigterm_stops_a_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    let child = bin()
        .args([
            "sweep",
            "--preset",
            "small-plate",
            "--velocities",
            "50,60",
            "--set",
            "run.end_time_s=1e-3",
            "--threads",
            "1",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(2000));
    kill(child.id(), "TERM");
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(143), "{}", stderr(&o));
    assert!(stderr(&o).contains("resume"), "{}", stderr(&o));
}

/// Item 8: `--threads` is bounded (4 × the cores) and 0 is refused, with the allowed range.
#[test]
fn thread_counts_outside_the_range_are_refused() {
    let cores = std::thread::available_parallelism().unwrap().get();
    let too_many = (4 * cores + 1).to_string();
    for command in ["run", "tui"] {
        for bad in ["0", too_many.as_str(), "10000", "-1", "many"] {
            let arg = format!("--threads={bad}");
            let o = pdimpact(&[command, "--preset", "small-plate", &arg]);
            assert_eq!(o.status.code(), Some(2), "{command} --threads {bad}");
            let err = stderr(&o);
            assert!(
                err.contains(&format!("allowed 1 to {}", 4 * cores))
                    || err.contains(&format!("from 1 to {}", 4 * cores)),
                "{command} --threads {bad}: {err}"
            );
        }
    }
}
