//! Issue 19, "surviving a time limit": `run --checkpoint-every-us` stopped by SIGKILL and SIGTERM at
//! several moments and resumed by the same command ends with the files of a run never stopped, byte
//! for byte; checkpoints of another case, another binary or damaged ones are refused.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pdimpact"))
}

/// small-plate at 150 m/s for 200 µs: 1000 steps of 0.2 µs (perforation, broken bonds, contact-list
/// updates), a few seconds on one thread.
const CASE: [&str; 6] = [
    "--preset",
    "small-plate",
    "--set",
    "run.end_time_s=2e-4",
    "--set",
    "projectile.velocity_m_s=150",
];

fn run_args<'a>(out: &'a str, threads: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec!["run"];
    a.extend(CASE);
    a.extend(["--threads", threads, "--quiet", "--out", out]);
    a.extend(extra);
    a
}

fn spawn(args: &[&str]) -> Child {
    bin()
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn")
}

fn finish(child: Child) -> Output {
    child.wait_with_output().expect("wait")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// The step recorded in a checkpoint's JSON header (bytes 16.. after magic, format and length).
fn checkpoint_step(path: &Path) -> Option<u64> {
    let bytes = std::fs::read(path).ok()?;
    let len = u32::from_le_bytes(bytes.get(12..16)?.try_into().ok()?) as usize;
    let header: serde_json::Value = serde_json::from_slice(bytes.get(16..16 + len)?).ok()?;
    header["step"].as_u64()
}

/// Wait until the checkpoint holds a step of at least `step`.
fn wait_for_step(path: &Path, step: u64, child: &mut Child) {
    let t0 = Instant::now();
    while checkpoint_step(path).is_none_or(|s| s < step) {
        assert!(
            child.try_wait().expect("try_wait").is_none(),
            "the run ended before step {step}"
        );
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "no checkpoint of step {step}"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Start `args`, SIGKILL the run once its checkpoint `ckpt` holds a step of at least `step`, and reap it.
fn kill_at_step(args: &[&str], ckpt: &Path, step: u64) {
    let mut child = spawn(args);
    wait_for_step(ckpt, step, &mut child);
    kill(&child, "KILL");
    finish(child);
}

fn kill(child: &Child, signal: &str) {
    let ok = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(ok.success());
}

/// `summary.json` without the fields that measure wall time.
fn summary_without_wall_time(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).expect("summary.json");
    let mut v: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    let o = v.as_object_mut().expect("an object");
    assert!(o.remove("wall_time_s").is_some());
    assert!(o.remove("bond_updates_per_s").is_some());
    v
}

fn same_results(a: &Path, b: &Path) {
    for f in ["damage.csv", "timeseries.csv", "frames.bin", "final.vtu"] {
        let (x, y) = (std::fs::read(a.join(f)), std::fs::read(b.join(f)));
        assert!(
            x.as_ref().ok() == y.as_ref().ok() && x.is_ok(),
            "{f} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
    assert_eq!(summary_without_wall_time(a), summary_without_wall_time(b));
    // Every byte of summary.json but the two wall-time figures.
    let strip = |d: &Path| {
        std::fs::read_to_string(d.join("summary.json"))
            .unwrap()
            .lines()
            .filter(|l| !l.contains("wall_time_s") && !l.contains("bond_updates_per_s"))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(strip(a), strip(b));
}

fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().expect("tempdir")
}

fn path_str(p: &Path) -> &str {
    p.to_str().expect("UTF-8 path")
}

#[test]
fn killed_and_resumed_runs_end_with_the_same_bytes() {
    let dir = tmp();
    let reference: PathBuf = dir.path().join("ref");
    let o = bin()
        .args(run_args(path_str(&reference), "1", &[]))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o.stderr));

    let out = dir.path().join("run");
    let ckpt = dir.path().join(".run.checkpoint");
    let args = run_args(path_str(&out), "2", &["--checkpoint-every-us", "10"]);
    // SIGKILL after the checkpoint of step 150 (checkpoints every 50 steps).
    let mut child = spawn(&args);
    wait_for_step(&ckpt, 150, &mut child);
    kill(&child, "KILL");
    let o = finish(child);
    assert!(!o.status.success());
    let resumed_at = checkpoint_step(&ckpt).expect("a checkpoint survives SIGKILL");
    assert!(
        resumed_at >= 150 && resumed_at.is_multiple_of(50),
        "{resumed_at}"
    );
    // Resumed, then SIGTERM: the run writes its interrupted results and a checkpoint of the step it
    // stopped at (in general not a multiple of 50).
    let mut child = spawn(&args);
    wait_for_step(&ckpt, resumed_at + 250, &mut child);
    kill(&child, "TERM");
    let o = finish(child);
    assert_eq!(o.status.code(), Some(143), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    assert!(err.contains("resuming from"), "{err}");
    assert!(err.contains("the same command resumes it"), "{err}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["interrupted"], true);
    let stopped_at = checkpoint_step(&ckpt).expect("checkpoint at the stop");
    assert_eq!(summary["steps"].as_u64(), Some(stopped_at));
    // Resumed once more, SIGKILL again, and then to the end on one thread.
    kill_at_step(&args, &ckpt, stopped_at + 200);
    let last = run_args(path_str(&out), "1", &["--checkpoint-every-us", "10"]);
    let o = bin().args(&last).output().unwrap();
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("resuming from"));
    same_results(&reference, &out);
    assert!(!ckpt.exists(), "a finished run removes its checkpoint");
    // No temporaries of the killed writers, and no spool of samples and frames, are left beside the
    // folder or in it.
    let stray: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .chain(std::fs::read_dir(&out).unwrap())
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("checkpoint") || n.contains("spool"))
        .collect();
    assert!(stray.is_empty(), "{stray:?}");
}

#[test]
fn checkpoints_of_another_case_binary_or_damaged_are_refused() {
    let dir = tmp();
    let out = dir.path().join("run");
    let ckpt = dir.path().join(".run.checkpoint");
    let args = run_args(path_str(&out), "2", &["--checkpoint-every-us", "4"]);
    kill_at_step(&args, &ckpt, 20);
    let good = std::fs::read(&ckpt).unwrap();
    let refused = |extra: &[&str], needles: &[&str]| {
        let mut a = run_args(path_str(&out), "2", &["--checkpoint-every-us", "4"]);
        a.extend(extra);
        let o = bin().args(&a).output().unwrap();
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        for n in needles {
            assert!(err.contains(n), "{n:?} not in {err}");
        }
        assert!(ckpt.exists(), "a refused checkpoint is left as it was");
    };
    // Another case.
    refused(
        &["--set", "projectile.radius_m=0.0025"],
        &[
            ".run.checkpoint",
            "another case",
            "projectile.radius_m",
            "delete it",
        ],
    );
    // A damaged file: one flipped byte in the body.
    let mut bad = good.clone();
    let at = bad.len() / 2;
    bad[at] ^= 0x40;
    std::fs::write(&ckpt, &bad).unwrap();
    refused(&[], &["damaged", "CRC"]);
    // Another binary: the header names another commit (and a valid CRC).
    let len = u32::from_le_bytes(good[12..16].try_into().unwrap()) as usize;
    let mut header: serde_json::Value = serde_json::from_slice(&good[16..16 + len]).unwrap();
    header["program"]["git_commit"] = "0000000".into();
    let json = serde_json::to_vec(&header).unwrap();
    let mut other = good[..12].to_vec();
    other.extend((json.len() as u32).to_le_bytes());
    other.extend(&json);
    other.extend(&good[16 + len..good.len() - 4]);
    let crc = crc32fast::hash(&other);
    other.extend(crc.to_le_bytes());
    std::fs::write(&ckpt, &other).unwrap();
    refused(
        &[],
        &[
            "was written by pdimpact",
            "(0000000)",
            "the binary that wrote it",
        ],
    );
    // Another format version.
    let mut newer = good.clone();
    newer[8] = 99;
    std::fs::write(&ckpt, &newer).unwrap();
    refused(&[], &["format 99"]);
    // With --export-every-us.
    std::fs::write(&ckpt, &good).unwrap();
    refused(&["--export-every-us", "2"], &["--export-every-us"]);
    // The good one resumes.
    let o = bin().args(&args).output().unwrap();
    assert!(o.status.success(), "{}", text(&o.stderr));
}

#[test]
fn emitted_jobs_checkpoint_their_points_and_resume_them() {
    // `sweep --emit-jobs … --checkpoint-every-us T` records T in jobs.json; a `--run-point` stopped by
    // SIGTERM (Slurm at --time) keeps a checkpoint beside its folder and the next one resumes it.
    let dir = tmp();
    let jobs = dir.path().join("ej");
    let o = bin()
        .args([
            "sweep",
            "--preset",
            "small-plate",
            "--velocities",
            "150",
            "--set",
            "run.end_time_s=2e-4",
            "--emit-jobs",
            path_str(&jobs),
            "--checkpoint-every-us",
            "10",
            "-q",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o.stderr));
    let recorded: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(jobs.join("jobs.json")).unwrap()).unwrap();
    assert_eq!(recorded["checkpoint_every_us"], 10.0);
    let point = jobs.join("v150");
    let ckpt = jobs.join(".v150.checkpoint");
    let args = [
        "sweep",
        "--run-point",
        path_str(&point),
        "--threads",
        "1",
        "-q",
    ];
    let mut child = spawn(&args);
    wait_for_step(&ckpt, 100, &mut child);
    kill(&child, "TERM");
    let o = finish(child);
    assert_eq!(o.status.code(), Some(143), "{}", text(&o.stderr));
    assert!(ckpt.exists());
    let o = bin().args(args).output().unwrap();
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("resuming from"),
        "{}",
        text(&o.stderr)
    );
    assert!(!ckpt.exists());
}

#[test]
fn a_checkpoint_whose_spool_is_gone_is_refused_before_the_run() {
    // The samples and frame records of a run with checkpoints live in `.NAME.spool/` beside the
    // checkpoint, which records their lengths: without them the run cannot be resumed to the same
    // bytes, and the rerun says so (exit status 2) instead of writing a shorter time series.
    let dir = tmp();
    let out = dir.path().join("run");
    let ckpt = dir.path().join(".run.checkpoint");
    let spool = dir.path().join(".run.spool");
    let args = run_args(path_str(&out), "1", &["--checkpoint-every-us", "10"]);
    kill_at_step(&args, &ckpt, 100);
    assert!(
        spool.join("samples.f64").exists(),
        "the spool is beside the checkpoint"
    );
    std::fs::remove_dir_all(&spool).unwrap();
    let o = bin().args(&args).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    assert!(
        err.contains(".run.spool") && err.contains(".run.checkpoint"),
        "{err}"
    );
    assert!(err.contains("delete the checkpoint"), "{err}");
    assert!(!out.exists(), "nothing is written");
}

#[test]
fn the_checkpoint_follows_the_folder_not_the_path_that_names_it() {
    // `--out link` (a symlink to `real`) and `--out real` are one folder: one lock, one checkpoint.
    let dir = tmp();
    let real = dir.path().join("real");
    std::fs::create_dir(&real).unwrap();
    let link = dir.path().join("link");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    let via_link = run_args(path_str(&link), "1", &["--checkpoint-every-us", "10"]);
    kill_at_step(&via_link, &dir.path().join(".real.checkpoint"), 100);
    assert!(!dir.path().join(".link.checkpoint").exists());
    let via_real = run_args(path_str(&real), "1", &["--checkpoint-every-us", "10"]);
    let o = bin().args(&via_real).output().unwrap();
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("resuming from"),
        "{}",
        text(&o.stderr)
    );
    assert!(!dir.path().join(".real.spool").exists());
}

#[test]
fn a_spool_file_replaced_by_a_link_is_refused_and_its_target_left_alone() {
    let dir = tmp();
    let out = dir.path().join("run");
    let args = run_args(path_str(&out), "1", &["--checkpoint-every-us", "10"]);
    kill_at_step(&args, &dir.path().join(".run.checkpoint"), 100);
    let samples = dir.path().join(".run.spool").join("samples.f64");
    let victim = dir.path().join("victim.bin");
    std::fs::write(&victim, vec![7u8; 100_000]).unwrap();
    std::fs::remove_file(&samples).unwrap();
    std::os::unix::fs::symlink(&victim, &samples).unwrap();
    let o = bin().args(&args).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("not a regular file"),
        "{}",
        text(&o.stderr)
    );
    assert_eq!(std::fs::read(&victim).unwrap(), vec![7u8; 100_000]);
}

#[test]
fn a_live_folder_left_by_a_killed_run_with_its_spool_is_replaced() {
    // A run with --export-every-us builds OUT.live, its spool inside: after a SIGKILL the next run must
    // take the stale live folder back (the spool is pdimpact's), not refuse it as foreign.
    let dir = tmp();
    let out = dir.path().join("run");
    let args = run_args(path_str(&out), "1", &["--export-every-us", "50"]);
    let child = spawn(&args);
    let spool = dir
        .path()
        .join("run.live")
        .join(".spool")
        .join("samples.f64");
    let t0 = Instant::now();
    while !spool.exists() {
        assert!(t0.elapsed() < Duration::from_secs(60), "no live spool");
        std::thread::sleep(Duration::from_millis(10));
    }
    kill(&child, "KILL");
    finish(child);
    let o = bin().args(&args).output().unwrap();
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(out.join("summary.json").exists());
    assert!(!dir.path().join("run.live").exists());
}

#[test]
fn a_folder_name_longer_than_a_file_name_can_be_is_refused_before_the_run() {
    let dir = tmp();
    let out = dir.path().join("n".repeat(256));
    let o = bin()
        .args(run_args(
            path_str(&out),
            "1",
            &["--checkpoint-every-us", "10"],
        ))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("at most 255"),
        "{}",
        text(&o.stderr)
    );
    // A long name that fits works with checkpoints: its checkpoint and spool carry a hashed stem.
    let out = dir.path().join("n".repeat(240));
    let o = bin()
        .args(run_args(
            path_str(&out),
            "1",
            &["--checkpoint-every-us", "10"],
        ))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(!text(&o.stderr).contains("warning"), "{}", text(&o.stderr));
}
