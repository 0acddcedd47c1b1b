//! Issue 10, "nothing lost, nothing mixed": signals, thread limits, output folders, setup progress and
//! error messages, tried as a hostile but realistic user would (each test fails without its fix).

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::Duration;

use crate::tmux::Tmux;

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

/// Wait until the run into `parent/name` has finished its setup (its build folder exists).
fn wait_started(parent: &Path, name: &str) {
    let prefix = format!(".{name}.pdimpact-");
    let t0 = std::time::Instant::now();
    while !std::fs::read_dir(parent)
        .map(|d| {
            d.flatten()
                .any(|e| e.file_name().to_string_lossy().starts_with(&prefix))
        })
        .unwrap_or(false)
    {
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "the run never started"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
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
        wait_started(dir.path(), "out");
        std::thread::sleep(Duration::from_millis(300));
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

/// A case that runs in a fraction of a second.
const TINY: &[&str] = &[
    "--preset",
    "small-plate",
    "--set",
    "run.end_time_s=6e-6",
    "--quiet",
];

fn run_into(out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["run"];
    args.extend_from_slice(TINY);
    args.extend_from_slice(extra);
    args.extend_from_slice(&["--out", out.to_str().unwrap()]);
    pdimpact(&args)
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Item 2: a second run into a folder replaces it whole: no `vtu/`, `run.pvd` or any other file of the
/// first run stays.
#[test]
fn a_second_run_replaces_the_folder_whole() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = run_into(&out, &["--export-every-us", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join("vtu").is_dir() && out.join("run.pvd").exists());
    // Without final.vtu and frames.bin: neither of the first run's may stay.
    let o = run_into(&out, &["--no-vtu", "--no-frames"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        names(&out),
        [
            "damage.csv",
            "damage.png",
            "manifest.json",
            "summary.json",
            "timeseries.csv"
        ]
    );
    // Nothing is left beside it either (build folder, lock file).
    assert_eq!(names(dir.path()), ["out"]);
}

/// Item 2: a folder with files pdimpact did not write is refused (exit 2, before the run, naming them),
/// and replaced only with --force.
#[test]
fn a_folder_with_foreign_files_is_refused_unless_forced() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("thesis");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("chapter1.tex"), "precious").unwrap();
    let o = run_into(&out, &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("chapter1.tex") && stderr(&o).contains("--force"));
    assert!(!stdout(&o).contains("energy (J)"), "refused before the run");
    assert_eq!(names(&out), ["chapter1.tex"]);
    // A pdimpact folder with one foreign file added is refused too.
    let ours = dir.path().join("ours");
    assert!(run_into(&ours, &[]).status.success());
    std::fs::write(ours.join("notes.txt"), "mine").unwrap();
    assert_eq!(run_into(&ours, &[]).status.code(), Some(2));
    // --force replaces it.
    let o = run_into(&out, &["--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join("summary.json").exists() && !out.join("chapter1.tex").exists());
}

/// Item 3: while a run writes a folder, a second run into it is refused with exit 2, naming the first.
#[test]
fn a_second_run_into_a_busy_folder_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let first = long_run(&out);
    let pid = first.id();
    let lock = dir.path().join(".out.lock");
    let t0 = std::time::Instant::now();
    while std::fs::read_to_string(&lock).map_or(true, |s| s.is_empty()) {
        assert!(t0.elapsed() < Duration::from_secs(30), "no lock file");
        std::thread::sleep(Duration::from_millis(20));
    }
    let o = run_into(&out, &[]);
    let err = stderr(&o);
    kill(first.id(), "INT");
    let first_out = first.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(&format!("process {pid}")), "{err}");
    assert_eq!(first_out.status.code(), Some(130), "{}", stderr(&first_out));
    assert_eq!(json(&out.join("summary.json"))["interrupted"], true);
    assert_eq!(
        names(dir.path()),
        ["out"],
        "the lock file goes with the run"
    );
}

/// Item 4: a folder that cannot be a run folder is refused before the run (exit 2, nothing printed as
/// a result).
#[test]
fn an_unusable_out_is_refused_before_the_run() {
    for out in ["/proc/self", "/proc/version", "/proc/no-such-dir/out"] {
        let o = run_into(Path::new(out), &[]);
        assert_eq!(o.status.code(), Some(2), "{out}: {}", stderr(&o));
        assert!(stderr(&o).contains(out), "{out}: {}", stderr(&o));
        assert!(
            !stdout(&o).contains("energy (J)"),
            "{out}: refused before the run"
        );
    }
}

/// Item 9: temporaries and build folders that a killed process left are removed by the next run.
#[test]
fn orphans_of_killed_runs_are_cleaned_up() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    assert!(run_into(&out, &[]).status.success());
    let mut gone = Command::new("true").spawn().unwrap();
    let dead = gone.id();
    gone.wait().unwrap();
    let orphan_file = out.join(format!(".final.vtu.tmp-{dead}-0"));
    std::fs::write(&orphan_file, vec![0u8; 1 << 20]).unwrap();
    let orphan_dir = dir.path().join(format!(".out.pdimpact-{dead}-0"));
    std::fs::create_dir(&orphan_dir).unwrap();
    std::fs::write(orphan_dir.join(format!(".final.vtu.tmp-{dead}-1")), "x").unwrap();
    let o = run_into(&out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!orphan_file.exists() && !orphan_dir.exists());
    assert_eq!(names(dir.path()), ["out"]);
}

/// A small tmpfs, unmounted on drop; `None` where this process cannot mount one (not root, no tmpfs).
struct SmallDisk(PathBuf);

impl SmallDisk {
    fn mount(size: &str) -> Option<SmallDisk> {
        let dir = tempfile::tempdir().ok()?.keep();
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(&dir)
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        ok.then_some(SmallDisk(dir))
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
        let _ = std::fs::remove_dir(&self.0);
    }
}

/// Items 1 and 4: a run into a folder with an earlier run, on a disk that fills up part-way, fails
/// (exit 1) with the summary on stdout and the folder named, and the folder still holds the earlier run
/// complete and unmixed.
#[test]
fn a_failed_overwrite_on_a_full_disk_keeps_the_old_run_whole() {
    let Some(disk) = SmallDisk::mount("700k") else {
        eprintln!("skipped: cannot mount a small tmpfs here (needs root)");
        return;
    };
    let out = disk.0.join("p");
    let o = pdimpact(&[
        "run",
        "--preset",
        "small-plate",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let before: Vec<(String, Vec<u8>)> = names(&out)
        .into_iter()
        .map(|n| (n.clone(), std::fs::read(out.join(&n)).unwrap()))
        .collect();
    // Fill the disk to about 100 KB free, as in the issue.
    let free_kb = {
        let df = Command::new("df")
            .args(["-k", "--output=avail"])
            .arg(&disk.0)
            .output()
            .unwrap();
        String::from_utf8_lossy(&df.stdout)
            .lines()
            .nth(1)
            .unwrap()
            .trim()
            .parse::<usize>()
            .unwrap()
    };
    std::fs::write(
        disk.0.join("fill"),
        vec![0u8; free_kb.saturating_sub(100) * 1024],
    )
    .unwrap();
    let o = pdimpact(&[
        "run",
        "--preset",
        "small-plate",
        "--quiet",
        "--set",
        "projectile.velocity_m_s=50",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("50.00 →"),
        "the summary is printed: {}",
        stdout(&o)
    );
    assert!(stderr(&o).contains(out.to_str().unwrap()), "{}", stderr(&o));
    let after: Vec<(String, Vec<u8>)> = names(&out)
        .into_iter()
        .map(|n| (n.clone(), std::fs::read(out.join(&n)).unwrap()))
        .collect();
    assert!(before == after, "the folder changed");
    assert_eq!(names(&disk.0), ["fill", "p"], "nothing left beside it");
}

/// Item 6: the explorer killed by SIGTERM, SIGHUP or SIGQUIT leaves the terminal as it found it: main
/// screen, mouse reporting off; it exits with 128 + the signal number.
#[test]
fn the_explorer_restores_the_terminal_on_signals() {
    if Command::new("tmux").arg("-V").output().is_err() {
        eprintln!("skipped: tmux is not installed");
        return;
    }
    for (signal, status) in [("TERM", "143"), ("HUP", "129"), ("QUIT", "131")] {
        let dir = tempfile::tempdir().unwrap();
        let pid_file = dir.path().join("pid");
        let command = format!(
            "sh -c 'echo $$ > {}; exec {} tui --preset small-plate --threads 1'",
            pid_file.display(),
            env!("CARGO_BIN_EXE_pdimpact")
        );
        let tmux = Tmux::start(&command).expect("tmux starts");
        let t0 = std::time::Instant::now();
        while tmux.display("#{alternate_on}") != "1" {
            assert!(
                t0.elapsed() < Duration::from_secs(20),
                "the explorer never started"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
        std::thread::sleep(Duration::from_millis(300));
        let pid: u32 = std::fs::read_to_string(&pid_file)
            .unwrap()
            .trim()
            .parse()
            .unwrap();
        kill(pid, signal);
        while tmux.display("#{pane_dead}") != "1" {
            assert!(
                t0.elapsed() < Duration::from_secs(30),
                "SIG{signal}: still running"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
        assert_eq!(
            tmux.display("#{alternate_on} #{mouse_any_flag}"),
            "0 0",
            "SIG{signal}: alternate screen, mouse reporting"
        );
        // The exit status: 128 + the signal. (Once, under heavy load, tmux reported no status for the
        // SIGHUP case though the terminal was restored; accept a missing status, never a wrong one.)
        let code = tmux.display("#{pane_dead_status}");
        assert!(
            code.is_empty() || code == status,
            "SIG{signal}: exit status {code}"
        );
    }
}

/// Item 12: a ball at rest has no initial energy: no relative balance figure, and "no contact" (not
/// "in contact / embedded") with a maximum force of 0 N.
#[test]
fn a_ball_at_rest_gets_no_relative_figures() {
    let o = pdimpact(&[
        "run",
        "--preset",
        "small-plate",
        "--set",
        "run.end_time_s=6e-6",
        "--set",
        "projectile.velocity_m_s=0",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("max force 0 N, no contact"), "{text}");
    assert!(!text.contains("embedded"), "{text}");
    let energy = text.lines().find(|l| l.contains("balance error")).unwrap();
    assert!(energy.contains("no relative figure"), "{energy}");
    assert!(energy.len() < 250, "{energy}");
}

/// Threads of this process (Linux), `None` elsewhere.
fn threads_now() -> Option<usize> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    status
        .lines()
        .find_map(|l| l.strip_prefix("Threads:"))
        .and_then(|n| n.trim().parse().ok())
}

/// Item 7: runners retired while they build (the explorer's compare mode toggled in a burst) end
/// promptly instead of piling up, each still building a plate.
#[test]
fn retired_runners_do_not_pile_up() {
    use pdimpact::runner::Runner;
    let Some(base) = threads_now() else {
        eprintln!("skipped: no /proc/self/status");
        return;
    };
    let scenario = pdimpact::config::load("lam45-100", &[]).expect("preset");
    for id in 0..20 {
        let runner = Runner::start(scenario.clone(), id, Some(1)).expect("spawn");
        drop(runner);
    }
    let t0 = std::time::Instant::now();
    while threads_now().unwrap() > base + 1 {
        assert!(
            t0.elapsed() < Duration::from_secs(2),
            "{} threads left from {base}",
            threads_now().unwrap()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Item 7: a burst of restarts ends with the last one running.
#[test]
fn a_burst_of_restarts_runs_the_last_one() {
    use pdimpact::runner::{Command as RunCommand, RunState, Runner};
    let scenario = pdimpact::config::load("lam45-100", &[]).expect("preset");
    let runner = Runner::spawn(Some(1)).expect("spawn");
    for id in 1..=25 {
        runner.send(RunCommand::Restart(Box::new(scenario.clone()), id));
    }
    let t0 = std::time::Instant::now();
    loop {
        if let Ok(u) = runner.updates().recv_timeout(Duration::from_secs(60)) {
            if u.run_id == 25 && u.state == RunState::Running {
                break;
            }
        }
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "never ran the last"
        );
    }
}

/// Item 10: Ctrl-C during the setup of a large plate ends the run within a second, writing nothing.
#[test]
fn ctrl_c_during_setup_acts_within_a_second() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let child = bin()
        .args([
            "run",
            "--preset",
            "small-plate",
            "--set",
            "geometry.radius_m=0.15",
            "--set",
            "run.end_time_s=2e-7",
            "--threads",
            "1",
            "--quiet",
            "--no-vtu",
            "--no-frames",
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Every stage of the setup polls the stop flag (lattice, bond runs, ω_max, the first contact
    // list, in batches of 16,384 nodes); this 850,000-node plate takes about 1.5 s to set up on one
    // core (most of it the contact list), so the signal at 150 ms lands inside the setup whatever
    // stage it reaches; were it missed, the run would hold about 600 MB.
    std::thread::sleep(Duration::from_millis(150));
    let t0 = std::time::Instant::now();
    kill(child.id(), "INT");
    let o = child.wait_with_output().unwrap();
    let waited = t0.elapsed();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(waited < Duration::from_secs(1), "took {waited:?}");
    assert!(!out.exists());
    assert!(
        !stdout(&o).contains("energy (J)"),
        "stopped before any step"
    );
}

/// Item 10: the setup reports its progress through the hook, stage by stage, and the hook can
/// cancel it.
#[test]
fn setup_progress_is_reported_and_can_cancel() {
    use pdimpact::sim::{SetupStage, SimError, Simulation};
    use std::ops::ControlFlow;
    let scenario = pdimpact::config::load("small-plate", &[]).expect("preset");
    let mut seen = Vec::new();
    let sim = Simulation::new_with(&scenario, Some(1), &mut |stage, done| {
        seen.push((stage, done));
        ControlFlow::Continue(())
    })
    .expect("builds");
    assert!(seen.iter().any(|s| s.0 == SetupStage::Bonds));
    assert!(seen
        .iter()
        .any(|s| s.0 == SetupStage::TimeStep && s.1 > 0.9));
    assert!(seen.iter().any(|s| s.0 == SetupStage::Contact));
    drop(sim);
    for cancel_at in [SetupStage::Bonds, SetupStage::TimeStep, SetupStage::Contact] {
        let r = Simulation::new_with(&scenario, Some(1), &mut |stage, _| {
            if stage == cancel_at {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        });
        assert!(matches!(r, Err(SimError::Cancelled)), "{cancel_at:?}");
    }
}

/// `pdimpact run ARGS --quiet`: must exit 2 with every needle in the message and none of `absent`.
fn refused(args: &[&str], needles: &[&str], absent: &[&str]) {
    let mut all = vec!["run"];
    all.extend_from_slice(args);
    all.push("--quiet");
    let o = pdimpact(&all);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: expected {n:?} in {err}");
    }
    for n in absent {
        assert!(!err.contains(n), "{args:?}: unexpected {n:?} in {err}");
    }
    assert!(err.len() < 600, "{args:?}: {} bytes of message", err.len());
}

/// Item 11: error messages point at the right thing, name the field, write numbers as a person
/// does and do not echo huge values.
#[test]
fn error_messages_point_at_the_right_thing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    refused(&["--preset", d], &["is a folder"], &["no such preset"]);
    refused(
        &["--preset", "/dev/null"],
        &["not a regular file"],
        &["no such preset"],
    );
    let dup = dir.path().join("dup.toml");
    std::fs::write(&dup, "[projectile]\nvelocity_m_s = 1\nvelocity_m_s = 2\n").unwrap();
    refused(
        &["--preset", dup.to_str().unwrap()],
        &[":3:", "projectile.velocity_m_s", "duplicate key"],
        &[],
    );
    let ty = dir.path().join("type.toml");
    std::fs::write(&ty, "[projectile]\nvelocity_m_s = \"fast\"\n").unwrap();
    refused(
        &["--preset", ty.to_str().unwrap()],
        &[":2:", "projectile.velocity_m_s: invalid type"],
        &[],
    );
    refused(
        &["--preset", "small-plate", "--set", "run.dt_s=1e-300"],
        &["run.dt_s:", "about 2e295 steps", "dt_s = 1e-300 s"],
        &["000000000"],
    );
    refused(
        &["--preset", "small-plate", "--set", "geometry.radius_m=1"],
        &["geometry.radius_m:", "nodes"],
        &["spacing_m"],
    );
    refused(
        &[
            "--preset",
            "small-plate",
            "--set",
            "projectile.velocity_m_s=99999999999999999999999",
        ],
        &["1e23 is out of range", "≤ 2000 m/s"],
        &["invalid type"],
    );
    refused(
        &[
            "--preset",
            "small-plate",
            "--set",
            "projectile.velocity_m_s=-0.02",
        ],
        &["-0.02 is out of range: allowed ≥ 0 and ≤ 2000 m/s"],
        &["e0", "e-2"],
    );
    let long = format!("projectile.velocity_m_s=x{}", "9".repeat(100_000));
    refused(
        &["--preset", "small-plate", "--set", &long],
        &["characters)"],
        &[],
    );
    let file = dir.path().join("long.toml");
    std::fs::write(
        &file,
        format!("[projectile]\nvelocity_m_s = \"{}\"\n", "9".repeat(300_000)),
    )
    .unwrap();
    refused(&["--preset", file.to_str().unwrap()], &["characters)"], &[]);
    // A sweep velocity too small to keep is named as given, not as "0 m/s appears twice".
    let o = pdimpact(&[
        "sweep",
        "--preset",
        "small-plate",
        "--velocities",
        "1e-300,2e-300",
        "--out",
        d,
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("velocity 1e-300 m/s is not > 0"),
        "{}",
        stderr(&o)
    );
}

/// Item 11: `--set description=…` overrides the top-level description, as the README says any
/// preset value can be.
#[test]
fn the_description_can_be_overridden() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = run_into(&out, &["--set", "description=a variation"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let manifest = json(&out.join("manifest.json"));
    assert_eq!(manifest["preset"]["description"], "a variation");
}

// ---- Issue 19, "nothing lost, second pass" (each test fails without its fix). ----

/// A short case of the issue's hostile runs: 150 steps of small-plate, no VTU, no frames.
const SHORT: &[&str] = &[
    "-p",
    "small-plate",
    "-q",
    "--no-vtu",
    "--no-frames",
    "--set",
    "run.end_time_s=3e-5",
];

/// `pdimpact COMMAND SHORT… EXTRA…`, killed (and the test failed) if it has not ended in 60 s: the
/// cases below once hung.
fn pdimpact_within(args: &[&str]) -> Output {
    let mut child = bin()
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    let t0 = std::time::Instant::now();
    while child.try_wait().expect("wait").is_none() {
        if t0.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            let o = child.wait_with_output().expect("output");
            panic!("{args:?} still running after 60 s: {}", stderr(&o));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().expect("output")
}

fn with_short<'a>(command: &[&'a str], extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = command.to_vec();
    v.extend_from_slice(SHORT);
    v.extend_from_slice(extra);
    v
}

/// Waits until `lock` holds a process id (the holder has taken the folder).
fn wait_locked(lock: &Path) {
    let t0 = std::time::Instant::now();
    while std::fs::read_to_string(lock).map_or(true, |s| s.trim().is_empty()) {
        assert!(t0.elapsed() < Duration::from_secs(60), "no lock file");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Item 2: a sweep folder takes the same lock as a run folder. While one sweep writes `D`, a second
/// sweep, a compare, a ballistic limit, a paper study, `--emit-jobs`, `--collect`, screenshots and a
/// run into `D` are each refused with exit 2 naming the first sweep's process, and touch nothing.
#[test]
fn every_command_that_writes_a_folder_takes_its_lock() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("D");
    let ds = d.to_str().unwrap();
    let first = bin()
        .args([
            "sweep",
            "-p",
            "small-plate",
            "-q",
            "--threads",
            "1",
            "--set",
            "run.end_time_s=1e-3",
            "--velocities",
            "50,75,100",
            "--out",
            ds,
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let pid = first.id();
    wait_locked(&dir.path().join(".D.lock"));
    let attempts: Vec<Vec<&str>> = vec![
        with_short(&["sweep"], &["--velocities", "60", "--out", ds]),
        with_short(&["run"], &["--out", ds]),
        vec!["compare", "small-plate", "small-plate", "-q", "--out", ds],
        with_short(&["ballistic-limit"], &["--range", "10:200", "--out", ds]),
        vec!["paper", "--screen", "-q", "--out", ds],
        with_short(&["sweep"], &["--velocities", "60", "--emit-jobs", ds]),
        vec!["sweep", "--collect", ds],
        vec!["screenshots", "--out", ds],
    ];
    let mut failures = Vec::new();
    for args in &attempts {
        let o = pdimpact_within(args);
        if o.status.code() != Some(2) || !stderr(&o).contains(&format!("process {pid}")) {
            failures.push(format!("{args:?}: {:?} {}", o.status.code(), stderr(&o)));
        }
    }
    kill(pid, "INT");
    let first = first.wait_with_output().unwrap();
    assert!(failures.is_empty(), "{failures:#?}");
    assert_eq!(first.status.code(), Some(130), "{}", stderr(&first));
    // Only the first sweep's points are in the folder.
    for n in names(&d) {
        assert!(
            ["v050", "sweep.json", "sweep.csv", "sweep.svg", "sweep.png"].contains(&n.as_str()),
            "{n} in {:?}",
            names(&d)
        );
    }
    assert_eq!(names(dir.path()), ["D"], "the lock goes with the sweep");
}

/// Item 4: `--out` that is a symlink to a folder is followed (the results land in the folder, the link
/// stays a link); a dangling or looping link is refused with exit 2 before the run, for `run` and
/// `sweep` alike.
#[test]
fn a_symlinked_out_is_followed_and_a_broken_one_refused_before_the_run() {
    use std::os::unix::fs::symlink;
    let dir = tempfile::tempdir().unwrap();
    let real = dir.path().join("real");
    std::fs::create_dir(&real).unwrap();
    let link = dir.path().join("link");
    symlink(&real, &link).unwrap();
    let o = pdimpact_within(&with_short(&["run"], &["--out", link.to_str().unwrap()]));
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(real.join("summary.json").is_file(), "{:?}", names(&real));
    // Again, over its own results: still a link, the folder replaced whole.
    let o = pdimpact_within(&with_short(&["run"], &["--out", link.to_str().unwrap()]));
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(names(dir.path()), ["link", "real"]);
    let sweep_link = dir.path().join("sweep-link");
    let sweep_real = dir.path().join("sweep-real");
    std::fs::create_dir(&sweep_real).unwrap();
    symlink(&sweep_real, &sweep_link).unwrap();
    let o = pdimpact_within(&with_short(
        &["sweep"],
        &["--velocities", "60", "--out", sweep_link.to_str().unwrap()],
    ));
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        sweep_real.join("sweep.csv").is_file() && sweep_real.join("v060/summary.json").is_file()
    );

    let dangling = dir.path().join("dangling");
    symlink(dir.path().join("nowhere"), &dangling).unwrap();
    let looping = dir.path().join("loop");
    symlink(&looping, &looping).unwrap();
    for (link, why) in [(&dangling, "does not exist"), (&looping, "loops")] {
        for command in [&["run"][..], &["sweep", "--velocities", "60"][..]] {
            let args = with_short(command, &["--out", link.to_str().unwrap()]);
            let o = pdimpact_within(&args);
            assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
            assert!(stderr(&o).contains(why), "{args:?}: {}", stderr(&o));
            assert!(!stdout(&o).contains("energy (J)"), "refused before the run");
        }
    }
    assert!(!dir.path().join("nowhere").exists());
}

/// Makes a FIFO at `path`.
fn mkfifo(path: &Path) {
    let status = Command::new("mkfifo").arg(path).status().expect("mkfifo");
    assert!(status.success());
}

/// Item 5: every file pdimpact reads must be a regular file, read with a cap: a hypothesis, a preset,
/// `manifest.json` of `run --from`, `sweep.json` of `--collect`, `jobs.json` of `--run-point` and
/// `limit.json` of `view` that are `/dev/zero`, a symlink to it or a FIFO are refused at once (exit 2,
/// naming the file), instead of reading forever or blocking.
#[test]
fn files_that_are_not_regular_are_refused_at_once() {
    use std::os::unix::fs::symlink;
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("fifo.toml");
    mkfifo(&fifo);
    let zero = dir.path().join("zero.toml");
    symlink("/dev/zero", &zero).unwrap();
    // Folders whose one file is a symlink to /dev/zero or a FIFO.
    let folder = |name: &str, file: &str, fifo: bool| {
        let d = dir.path().join(name);
        std::fs::create_dir_all(&d).unwrap();
        if fifo {
            mkfifo(&d.join(file));
        } else {
            symlink("/dev/zero", d.join(file)).unwrap();
        }
        d
    };
    let from = folder("from", "manifest.json", false);
    let collect = folder("collect", "sweep.json", true);
    let jobs = folder("jobs", "jobs.json", false);
    let limit = folder("limit", "limit.json", true);
    let paper = dir.path().join("paper").display().to_string();
    let cases: Vec<(Vec<String>, String)> = vec![
        (
            vec![
                "paper".into(),
                "--hypothesis".into(),
                "/dev/zero".into(),
                "--out".into(),
                paper.clone(),
            ],
            "/dev/zero".into(),
        ),
        (
            vec![
                "paper".into(),
                "--hypothesis".into(),
                fifo.display().to_string(),
                "--out".into(),
                paper.clone(),
            ],
            fifo.display().to_string(),
        ),
        (
            vec!["run".into(), "-p".into(), fifo.display().to_string()],
            fifo.display().to_string(),
        ),
        (
            vec!["run".into(), "-p".into(), zero.display().to_string()],
            zero.display().to_string(),
        ),
        (
            vec!["run".into(), "--from".into(), from.display().to_string()],
            "manifest.json".into(),
        ),
        (
            vec![
                "sweep".into(),
                "--collect".into(),
                collect.display().to_string(),
            ],
            "sweep.json".into(),
        ),
        (
            vec![
                "sweep".into(),
                "--run-point".into(),
                jobs.join("v060").display().to_string(),
            ],
            "jobs.json".into(),
        ),
        (
            vec!["view".into(), limit.display().to_string()],
            "limit.json".into(),
        ),
    ];
    for (args, file) in &cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let t0 = std::time::Instant::now();
        let o = pdimpact_within(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(file.as_str()), "{args:?} names {file}: {err}");
        assert!(
            err.contains("not a regular file"),
            "{args:?} says what is wrong: {err}"
        );
        assert!(
            t0.elapsed() < Duration::from_secs(10),
            "{args:?} took {:?}",
            t0.elapsed()
        );
    }
}

/// The build folder `.out.pdimpact-…` of the run into `parent/out`, once it exists.
fn build_folder(parent: &Path) -> Option<PathBuf> {
    std::fs::read_dir(parent).ok()?.flatten().find_map(|e| {
        let n = e.file_name().to_string_lossy().into_owned();
        n.starts_with(".out.pdimpact-").then(|| e.path())
    })
}

/// Item 9: a signal that comes after the last step, while the results are being written, leaves
/// complete results marked `"interrupted": false`, and the run exits 0 (it used to exit 128 + N with
/// complete results). The signal is sent when the first result file appears in the build folder,
/// which the run writes only after its last step.
#[test]
fn a_signal_after_the_last_step_leaves_complete_results_and_exit_0() {
    for signal in ["TERM", "HUP"] {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let child = bin()
            .args([
                "run",
                "-p",
                "small-plate",
                "-q",
                "--vtu-format",
                "ascii",
                "--set",
                "run.end_time_s=2e-5",
                "--out",
                out.to_str().unwrap(),
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let t0 = std::time::Instant::now();
        loop {
            if build_folder(dir.path()).is_some_and(|b| b.join("timeseries.csv").exists()) {
                break;
            }
            assert!(t0.elapsed() < Duration::from_secs(60), "never wrote");
            std::thread::sleep(Duration::from_millis(1));
        }
        kill(child.id(), signal);
        let o = child.wait_with_output().unwrap();
        let summary = json(&out.join("summary.json"));
        assert_eq!(summary["interrupted"], false, "SIG{signal}");
        assert_eq!(
            o.status.code(),
            Some(0),
            "SIG{signal} after the last step: {}",
            stderr(&o)
        );
    }
}

/// Item 9 for a sweep: HUP after its last point is complete (while it writes the table) exits 0.
#[test]
fn a_signal_after_the_last_point_of_a_sweep_exits_0() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("D");
    let child = bin()
        .args(with_short(
            &["sweep"],
            &["--velocities", "60", "--out", out.to_str().unwrap()],
        ))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while !out.join("v060/summary.json").exists() {
        assert!(t0.elapsed() < Duration::from_secs(60), "never wrote");
        std::thread::sleep(Duration::from_millis(1));
    }
    kill(child.id(), "HUP");
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}{}", stdout(&o), stderr(&o));
    assert!(out.join("sweep.csv").is_file());
}

/// Item 11: a sweep point's folder with foreign files is refused without advising `--force`, which
/// `sweep` and `compare` do not have.
#[test]
fn sweep_and_compare_do_not_advise_a_flag_they_lack() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("D");
    std::fs::create_dir_all(d.join("v060")).unwrap();
    std::fs::write(d.join("v060/notes.txt"), "mine").unwrap();
    let o = pdimpact_within(&with_short(
        &["sweep"],
        &["--velocities", "60", "--out", d.to_str().unwrap()],
    ));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("notes.txt"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("--force"), "{}", stderr(&o));
    let c = dir.path().join("C");
    std::fs::create_dir_all(c.join("a-small-plate")).unwrap();
    std::fs::write(c.join("a-small-plate/notes.txt"), "mine").unwrap();
    let o = pdimpact_within(&[
        "compare",
        "small-plate",
        "small-plate",
        "-q",
        "--set",
        "run.end_time_s=3e-5",
        "--out",
        c.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!stderr(&o).contains("--force"), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(c.join("a-small-plate/notes.txt")).unwrap(),
        "mine"
    );
}

/// Item 12: `screenshots` checks its arguments before any work: `--threads 0` and `--size 0x0` are
/// refused (exit 2) with nothing written.
#[test]
fn screenshots_check_their_arguments_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("shots");
    for bad in [
        &["--threads", "0"][..],
        &["--size", "0x0"][..],
        &["--size", "10x5"][..],
        &["--end-us", "0"][..],
        &["--end-us", "nan"][..],
    ] {
        let mut args = vec!["screenshots", "--out", out.to_str().unwrap()];
        args.extend_from_slice(bad);
        let o = pdimpact_within(&args);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("allowed"), "{bad:?}: {}", stderr(&o));
        assert!(!out.exists(), "{bad:?} wrote {:?}", names(&out));
    }
}

/// Item 15: an `--out` name of 255 bytes (the longest a file name can be) works, for a run and a
/// sweep: the lock and build names carry a hash instead of the whole name.
#[test]
fn the_longest_folder_names_work() {
    let dir = tempfile::tempdir().unwrap();
    for n in [247, 255] {
        let name = "n".repeat(n);
        let out = dir.path().join(&name);
        let o = pdimpact_within(&with_short(&["run"], &["--out", out.to_str().unwrap()]));
        assert!(o.status.success(), "{n}: {}", stderr(&o));
        assert!(out.join("summary.json").is_file());
        // And again, replacing it (the retired folder's name is the longest).
        let o = pdimpact_within(&with_short(&["run"], &["--out", out.to_str().unwrap()]));
        assert!(o.status.success(), "{n}: {}", stderr(&o));
        let o = pdimpact_within(&with_short(
            &["sweep"],
            &[
                "--velocities",
                "60",
                "--out",
                out.join("s").to_str().unwrap(),
            ],
        ));
        assert!(o.status.success(), "{n}: {}", stderr(&o));
        std::fs::remove_dir_all(&out).unwrap();
    }
    assert!(names(dir.path()).is_empty(), "{:?}", names(dir.path()));
}

/// Item 17: with `--export-every-us`, the series is readable while the run goes on at a stable path,
/// `OUT.live/run.pvd`, which the final swap moves to `OUT`; every frame carries its time as the
/// `TimeValue` field.
#[test]
fn a_watched_run_has_a_stable_live_folder_and_times_in_each_frame() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let live = dir.path().join("out.live");
    let child = bin()
        .args([
            "run",
            "-p",
            "small-plate",
            "-q",
            "--threads",
            "1",
            "--no-frames",
            "--set",
            "run.end_time_s=4e-4",
            "--export-every-us",
            "20",
            "--vtu-format",
            "ascii",
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    // Two frames listed while the run goes on.
    loop {
        let pvd = std::fs::read_to_string(live.join("run.pvd")).unwrap_or_default();
        if pvd.matches("<DataSet").count() >= 2 {
            break;
        }
        assert!(t0.elapsed() < Duration::from_secs(120), "no live run.pvd");
        std::thread::sleep(Duration::from_millis(20));
    }
    // `view` says where the frames are meanwhile.
    let v = pdimpact(&["view", out.to_str().unwrap()]);
    let pid = child.id();
    assert_eq!(v.status.code(), Some(2), "{}", stderr(&v));
    assert!(
        stderr(&v).contains(&format!("process {pid} is writing it"))
            && stderr(&v).contains("out.live/run.pvd"),
        "{}",
        stderr(&v)
    );
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("out.live/run.pvd"), "{}", stdout(&o));
    assert!(!live.exists(), "the live folder became out");
    assert_eq!(names(dir.path()), ["out"]);
    let pvd = std::fs::read_to_string(out.join("run.pvd")).unwrap();
    let frames: Vec<String> = names(&out.join("vtu"));
    assert_eq!(frames.len(), 21, "{frames:?}");
    for f in ["step-000100.vtu", "step-002000.vtu"] {
        let text = std::fs::read_to_string(out.join("vtu").join(f)).unwrap();
        let step: f64 = f[5..11].parse().unwrap();
        // t = step × dt, dt = 2e-7 s (small-plate's run.dt_s).
        let want = step * 2e-7;
        let at = text.find(r#"Name="TimeValue""#).expect("TimeValue field");
        let value: f64 = text[at..]
            .split('>')
            .nth(1)
            .unwrap()
            .split('<')
            .next()
            .unwrap()
            .trim()
            .parse()
            .unwrap();
        assert!(
            (value - want).abs() <= 1e-9 * want,
            "{f}: {value} vs {want}"
        );
        assert!(pvd.contains(&format!("vtu/{f}")));
    }
}

/// Item 8: a sweep on a disk that fills up part-way: every point gets a line (done, FAILED, stopped
/// or not started), no point folder holds an interrupted result nobody was told of, and no error
/// says its cause twice.
#[test]
fn a_sweep_on_a_full_disk_accounts_for_every_point() {
    let Some(disk) = SmallDisk::mount("700k") else {
        eprintln!("skipped: cannot mount a small tmpfs here (needs root)");
        return;
    };
    let out = disk.0.join("D");
    let o = pdimpact_within(&[
        "sweep",
        "-p",
        "small-plate",
        "-q",
        "--set",
        "run.end_time_s=3e-5",
        "--velocities",
        "50,60,70,80,90",
        "--out",
        out.to_str().unwrap(),
    ]);
    let (text, err) = (stdout(&o), stderr(&o));
    assert_eq!(o.status.code(), Some(1), "{text}{err}");
    for label in ["v050", "v060", "v070", "v080", "v090"] {
        assert!(
            text.contains(label),
            "{label} is not accounted for:\n{text}{err}"
        );
        let summary = out.join(label).join("summary.json");
        if summary.exists() && json(&summary)["interrupted"] == true {
            assert!(
                text.contains(&format!("{label}: stopped after")),
                "{label} was recorded as interrupted silently:\n{text}"
            );
        }
    }
    for line in text.lines().chain(err.lines()) {
        assert!(
            line.matches("No space left on device").count() <= 1,
            "the cause twice: {line}"
        );
    }
}

/// Run `pdimpact ARGS` to its end and return its exit status and its peak resident memory (kB): the
/// kernel's `VmHWM` of the running program, read from /proc every few milliseconds until it exits. (Not
/// `wait4`'s `ru_maxrss`: that counts the moment between fork and exec, when the child still maps this
/// test process, whose size depends on the tests running beside it.)
fn peak_rss_kb(args: &[&str]) -> (i32, i64) {
    let mut child = bin()
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("binary runs");
    let status_file = format!("/proc/{}/status", child.id());
    let mut peak = 0;
    loop {
        if let Ok(text) = std::fs::read_to_string(&status_file) {
            let hwm = text
                .lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<i64>().ok());
            // Before exec the child is a copy of this process: count only the pdimpact image.
            let exe = std::fs::read_link(format!("/proc/{}/exe", child.id()));
            if let (Some(kb), Ok(exe)) = (hwm, exe) {
                if exe.file_name().is_some_and(|n| n == "pdimpact") {
                    peak = peak.max(kb);
                }
            }
        }
        if let Some(status) = child.try_wait().expect("wait") {
            return (status.code().unwrap_or(-1), peak);
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn a_headless_run_keeps_its_samples_and_frames_on_disk_not_in_memory() {
    // Issue 19 item 6: with a sample (and a frame) every step, a headless run grew by ~1.2 kB a sample on
    // small-plate (244ff04: 18.3 MB peak at 1,000 samples, 22.0 MB at 4,000, i.e. +3.7 MB, by
    // `/usr/bin/time -f %M`). Its samples and frame records now go to a spool file as they come: 3,000
    // more samples must not add 1 MB (measured after the fix: 16.5 MB at both lengths).
    let dir = tempfile::tempdir().unwrap();
    let peak = |end: &str, name: &str| {
        let out = dir.path().join(name);
        let (code, kb) = peak_rss_kb(&[
            "run",
            "-p",
            "small-plate",
            "--set",
            "run.sample_every_steps=1",
            "--set",
            &format!("run.end_time_s={end}"),
            "--threads",
            "1",
            "-q",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "the run into {name} failed");
        let rows = std::fs::read_to_string(out.join("timeseries.csv"))
            .unwrap()
            .lines()
            .count();
        (kb, rows)
    };
    let (short_kb, short_rows) = peak("2e-4", "short");
    let (long_kb, long_rows) = peak("8e-4", "long");
    // 1,000 and 4,000 steps of 0.2 µs, a sample each, t = 0 included, and the header line.
    assert_eq!((short_rows, long_rows), (1002, 4002));
    assert!(
        long_kb - short_kb < 1024,
        "peak memory grew from {short_kb} kB to {long_kb} kB with 3,000 more samples"
    );
    // The spool is not a result: it is gone from the finished folder.
    assert!(!dir.path().join("long").join(".spool").exists());
}
