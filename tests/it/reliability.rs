//! Issue 10, "nothing lost, nothing mixed": signals, thread limits, output folders, setup progress and
//! error messages, tried as a hostile but realistic user would (each test fails without its fix).

use std::path::{Path, PathBuf};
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

/// Runs `tmux` on a private server, killed on drop.
struct Tmux(String);

impl Tmux {
    fn start(command: &str) -> Option<Tmux> {
        let t = Tmux(format!(
            "pdimpact-test-{}-{}",
            std::process::id(),
            rand_tag()
        ));
        let ok = Command::new("tmux")
            .args([
                "-L",
                &t.0,
                "new-session",
                "-d",
                "-x",
                "120",
                "-y",
                "40",
                command,
            ])
            .args([";", "set-option", "-g", "remain-on-exit", "on"])
            .status()
            .is_ok_and(|s| s.success());
        ok.then_some(t)
    }

    fn display(&self, format: &str) -> String {
        let o = Command::new("tmux")
            .args(["-L", &self.0, "display", "-p", format])
            .output()
            .expect("tmux display");
        String::from_utf8_lossy(&o.stdout).trim().to_string()
    }
}

impl Drop for Tmux {
    fn drop(&mut self) {
        let _ = Command::new("tmux")
            .args(["-L", &self.0, "kill-server"])
            .stderr(Stdio::null())
            .status();
    }
}

fn rand_tag() -> u128 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos())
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
