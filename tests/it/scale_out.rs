//! `sweep --emit-jobs` job files end to end, with a fake `sbatch` and a fake GNU `parallel` on PATH
//! (shell scripts that run the job script the way Slurm / parallel would, on this machine): the
//! scripts parse (`bash -n`), run from any folder with the emitting binary, keep the sweep's flags,
//! skip finished points when resubmitted, log per point, record the base preset, and `--collect`
//! names missing points with the command that reruns them.
#![cfg(unix)]

use crate::common::TINY;
use std::os::unix::fs::PermissionsExt;
use std::path::Path;
use std::process::{Command, Output};

/// Runs each array index of the script as Slurm would: `--array` from the command line or the
/// `#SBATCH` line, `SLURM_CPUS_PER_TASK` from `--cpus-per-task`, from the current folder (the script
/// has to find its own).
const FAKE_SBATCH: &str = r#"#!/bin/bash
set -eu
array=""
for a in "$@"; do case $a in --array=*) array=${a#--array=} ;; esac; done
script=${!#}
[ -n "$array" ] || array=$(sed -n 's/^#SBATCH --array=//p' "$script")
cpus=$(sed -n 's/^#SBATCH --cpus-per-task=//p' "$script")
ids=()
IFS=, read -ra parts <<< "$array"
for p in "${parts[@]}"; do
  if [[ $p == *-* ]]; then ids+=($(seq "${p%-*}" "${p#*-}")); else ids+=("$p"); fi
done
for i in "${ids[@]}"; do
  SLURM_ARRAY_JOB_ID=77 SLURM_ARRAY_TASK_ID=$i SLURM_CPUS_PER_TASK=$cpus bash "$script" || echo "task $i failed"
done
echo "Submitted batch job 77"
"#;

/// `parallel --jobs N --joblog F 'CMD with {}' ::: ARGS...`, one argument after the other.
const FAKE_PARALLEL: &str = r#"#!/bin/bash
set -u
while [ "$1" != "${1#--}" ]; do shift 2; done
cmd=$1; shift; [ "$1" = ":::" ] && shift
for a in "$@"; do sh -c "${cmd//\{\}/$a}"; done
"#;

fn fake_bin(root: &Path) -> String {
    let bin = root.join("bin");
    std::fs::create_dir_all(&bin).expect("bin");
    for (name, text) in [("sbatch", FAKE_SBATCH), ("parallel", FAKE_PARALLEL)] {
        let path = bin.join(name);
        std::fs::write(&path, text).expect("write fake");
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).expect("chmod");
    }
    // No pdimpact on this PATH: the scripts must use the binary that emitted them.
    format!("{}:/usr/bin:/bin", bin.display())
}

fn run(cmd: &mut Command) -> Output {
    cmd.env_remove("PDIMPACT").output().expect("run")
}

fn pdimpact(args: &[&str]) -> Output {
    run(Command::new(env!("CARGO_BIN_EXE_pdimpact")).args(args))
}

fn text(out: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn emit(jobs: &Path, extra: &[&str]) -> String {
    let mut args = vec![
        "sweep",
        "--velocities",
        "60,150",
        "--emit-jobs",
        jobs.to_str().expect("utf-8"),
    ];
    args.extend(TINY);
    args.extend(extra);
    let out = pdimpact(&args);
    assert!(out.status.success(), "emit: {}", text(&out));
    text(&out)
}

#[test]
fn slurm_jobs_run_from_anywhere_skip_finished_points_and_collect_names_the_missing() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = fake_bin(dir.path());
    let jobs = dir.path().join("jobs");
    emit(&jobs, &["--threads", "2", "--no-vtu", "--no-frames"]);
    let script = jobs.join("sweep.slurm");
    let s = read(&script);
    let abs = std::fs::canonicalize(&jobs).expect("abs");
    for line in [
        "#SBATCH --array=0-1\n".to_string(),
        "#SBATCH --cpus-per-task=2\n".to_string(),
        format!("#SBATCH --chdir={}\n", abs.display()),
        format!("#SBATCH --output={}/logs/slurm-%A_%a.out\n", abs.display()),
        "#SBATCH --time=0-00:10:00\n".to_string(),
        "#SBATCH --mem=256M\n".to_string(),
    ] {
        assert!(s.contains(&line), "{line:?} missing:\n{s}");
    }
    let syntax = run(Command::new("bash").arg("-n").arg(&script));
    assert!(syntax.status.success(), "bash -n: {}", text(&syntax));

    // Submit from another folder, with no pdimpact on PATH.
    let submit = |extra: &[&str]| {
        let out = run(Command::new("sbatch")
            .args(extra)
            .arg(&script)
            .current_dir(dir.path())
            .env("PATH", &path));
        assert!(out.status.success(), "sbatch: {}", text(&out));
        assert!(!text(&out).contains("failed"), "{}", text(&out));
    };
    submit(&[]);
    for p in ["v060", "v150"] {
        let point = jobs.join(p);
        assert!(point.join("summary.json").is_file(), "{p} ran");
        assert!(
            !point.join("final.vtu").exists(),
            "--no-vtu reaches the jobs"
        );
        assert!(
            !point.join("frames.bin").exists(),
            "--no-frames reaches the jobs"
        );
        let log = read(&jobs.join(format!("logs/{p}.log")));
        assert!(log.contains(&format!("{p}: done in")), "{log}");
        // Provenance: the base preset and every override, as a direct sweep records them.
        let manifest = read(&point.join("manifest.json"));
        let m: serde_json::Value = serde_json::from_str(&manifest).expect("json");
        assert_eq!(m["case"]["name"], "small-plate");
        let overrides = m["case"]["overrides"].as_array().expect("overrides");
        assert!(overrides.contains(&serde_json::Value::from(format!(
            "projectile.velocity_m_s={}",
            &p[1..].trim_start_matches('0')
        ))));
        assert!(read(&point.join("summary.json")).contains(r#""preset": "small-plate""#));
    }

    // Resubmitting skips both points.
    submit(&[]);
    let log = read(&jobs.join("logs/v150.log"));
    assert!(log.contains("v150: complete in"), "{log}");
    assert_eq!(log.matches(": done in").count(), 1, "{log}");

    // A lost point: collect writes what it has, exits 1 and says how to rerun just that one.
    std::fs::remove_file(jobs.join("v150/summary.json")).expect("rm");
    let collect = || pdimpact(&["sweep", "--collect", jobs.to_str().expect("utf-8")]);
    let partial = collect();
    assert_eq!(partial.status.code(), Some(1), "{}", text(&partial));
    let msg = text(&partial);
    assert!(msg.contains("collected 1 of 2 points"), "{msg}");
    assert!(
        msg.contains("1 of 2 points has no finished results: v150"),
        "{msg}"
    );
    assert!(
        msg.contains(&format!("sbatch --array=1 {}/sweep.slurm", abs.display())),
        "{msg}"
    );
    assert!(msg.contains("run-parallel.sh 1 v150"), "{msg}");
    submit(&["--array=1"]);
    let full = collect();
    assert!(full.status.success(), "{}", text(&full));
    assert!(text(&full).contains("collected 2 of 2 points"));
}

#[test]
fn parallel_script_defaults_to_emit_jobs_refuses_zero_and_logs_per_point() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = fake_bin(dir.path());
    let jobs = dir.path().join("jobs");
    let printed = emit(&jobs, &["--jobs", "3"]);
    assert!(printed.contains("wrote 2 point presets"), "{printed}");
    let script = jobs.join("run-parallel.sh");
    let s = read(&script);
    assert!(s.contains("JOBS=${1:-3}\n"), "{s}");
    let syntax = run(Command::new("sh").arg("-n").arg(&script));
    assert!(syntax.status.success(), "sh -n: {}", text(&syntax));
    let parallel = |args: &[&str]| {
        run(Command::new(&script)
            .args(args)
            .current_dir(dir.path())
            .env("PATH", &path))
    };
    for bad in ["0", "x"] {
        let out = parallel(&[bad]);
        assert_eq!(out.status.code(), Some(2), "{}", text(&out));
        assert!(text(&out).contains("JOBS must be a whole number >= 1"));
    }
    let out = parallel(&["2", "v150"]);
    assert!(out.status.success(), "{}", text(&out));
    assert!(jobs.join("v150/final.vtu").is_file());
    assert!(jobs.join("v150/frames.bin").is_file(), "frames by default");
    assert!(!jobs.join("v060").exists(), "only the named point runs");
    assert!(read(&jobs.join("logs/v150.log")).contains("v150: done in"));
    assert!(parallel(&[]).status.success());
    assert!(read(&jobs.join("logs/v150.log")).contains("v150: complete in"));
    assert!(jobs.join("v060/summary.json").is_file());
}

#[test]
fn run_point_names_what_is_wrong() {
    let dir = tempfile::tempdir().expect("tempdir");
    let jobs = dir.path().join("jobs");
    emit(&jobs, &[]);
    let bad = jobs.join("v999");
    let out = pdimpact(&["sweep", "--run-point", bad.to_str().expect("utf-8")]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out).contains("no point \"v999\""), "{}", text(&out));
    assert!(text(&out).contains("v060, v150"), "{}", text(&out));
    let nowhere = dir.path().join("v060");
    let out = pdimpact(&["sweep", "--run-point", nowhere.to_str().expect("utf-8")]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out).contains("jobs.json"), "{}", text(&out));
}

// ---- Issue 19: job folders, quoting, one source of truth per point, what --collect reports. ----

/// Item 15: an `--emit-jobs` folder whose path the scripts cannot name is refused before anything is
/// written: no folder is left behind.
#[test]
fn an_emit_folder_the_scripts_cannot_name_is_refused_and_left_uncreated() {
    let dir = tempfile::tempdir().expect("tempdir");
    for name in ["j $(touch X) x", "it's", "a\"b", "cost$5", "50%"] {
        let jobs = dir.path().join(name);
        let mut args = vec![
            "sweep",
            "--velocities",
            "60",
            "--emit-jobs",
            jobs.to_str().expect("utf-8"),
        ];
        args.extend(TINY);
        let out = pdimpact(&args);
        assert_eq!(out.status.code(), Some(2), "{name}: {}", text(&out));
        assert!(text(&out).contains("#SBATCH"), "{name}: {}", text(&out));
        assert!(!jobs.exists(), "{name}: the folder was left behind");
    }
    assert!(!dir.path().join("X").exists(), "nothing was run");
    assert_eq!(std::fs::read_dir(dir.path()).expect("ls").count(), 0);
}

/// Item 16: a binary whose path needs quoting (a space, a quote) runs the jobs: the scripts quote it
/// for the shell in an assignment of its own, so `command -v` finds it and the job does not fall
/// back to PATH (exit 127). The printed commands are shell-quoted.
#[test]
fn a_binary_path_that_needs_quoting_runs_the_jobs() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = fake_bin(dir.path());
    let odd = dir.path().join("p bin 'x'");
    std::fs::create_dir_all(&odd).expect("mkdir");
    let binary = odd.join("pdimpact");
    std::fs::copy(env!("CARGO_BIN_EXE_pdimpact"), &binary).expect("copy the binary");
    let jobs = dir.path().join("jobs");
    let mut args = vec![
        "sweep",
        "--velocities",
        "60",
        "--no-vtu",
        "--no-frames",
        "--emit-jobs",
        jobs.to_str().expect("utf-8"),
    ];
    args.extend(TINY);
    let out = run(Command::new(&binary).args(&args));
    assert!(out.status.success(), "emit: {}", text(&out));
    assert!(text(&out).contains(r"'\''x'\''"), "quoted: {}", text(&out));
    let out = run(Command::new("sbatch")
        .arg(jobs.join("sweep.slurm"))
        .current_dir(dir.path())
        .env("PATH", &path));
    assert!(!text(&out).contains("failed"), "{}", text(&out));
    assert!(jobs.join("v060/summary.json").is_file(), "the job ran");
    let out = run(Command::new(jobs.join("run-parallel.sh"))
        .current_dir(dir.path())
        .env("PATH", &path));
    assert!(out.status.success(), "{}", text(&out));
    assert!(read(&jobs.join("logs/v060.log")).contains("v060: complete in"));
}

/// Item 20: `points/LABEL.toml` is the one source of truth of its point: an edited velocity runs as
/// edited (it used to be undone by the overrides in `jobs.json`), the job says so, and the manifest
/// names the file as the case's source. `run --from` a point records the overrides that made it.
#[test]
fn an_edited_point_runs_as_edited_and_reruns_record_what_ran() {
    let dir = tempfile::tempdir().expect("tempdir");
    let jobs = dir.path().join("jobs");
    emit(&jobs, &["--no-vtu", "--no-frames"]);
    let toml = jobs.join("points/v060.toml");
    let text_before = read(&toml);
    assert!(text_before.contains("velocity_m_s = 60.0"), "{text_before}");
    std::fs::write(
        &toml,
        text_before.replace("velocity_m_s = 60.0", "velocity_m_s = 40.0"),
    )
    .expect("edit");
    let point = jobs.join("v060");
    let out = pdimpact(&["sweep", "--run-point", point.to_str().expect("utf-8"), "-q"]);
    assert!(out.status.success(), "{}", text(&out));
    assert!(
        text(&out).contains("was edited after --emit-jobs"),
        "{}",
        text(&out)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&read(&point.join("summary.json"))).expect("json");
    assert_eq!(summary["projectile"]["v0_m_s"], 40.0, "the edit ran");
    let manifest: serde_json::Value =
        serde_json::from_str(&read(&point.join("manifest.json"))).expect("json");
    assert_eq!(manifest["case"]["source"], "points/v060.toml");
    // The unedited point records the base preset and its overrides; a rerun of it records them too.
    let other = jobs.join("v150");
    let out = pdimpact(&["sweep", "--run-point", other.to_str().expect("utf-8"), "-q"]);
    assert!(out.status.success(), "{}", text(&out));
    assert!(!text(&out).contains("edited"), "{}", text(&out));
    let again = dir.path().join("again");
    let out = pdimpact(&[
        "run",
        "-q",
        "--no-vtu",
        "--no-frames",
        "--from",
        other.to_str().expect("utf-8"),
        "--out",
        again.to_str().expect("utf-8"),
    ]);
    assert!(out.status.success(), "{}", text(&out));
    let m: serde_json::Value =
        serde_json::from_str(&read(&again.join("manifest.json"))).expect("json");
    let overrides = m["case"]["overrides"].as_array().expect("overrides");
    assert!(
        overrides.contains(&serde_json::Value::from("projectile.velocity_m_s=150")),
        "{overrides:?}"
    );
}

/// Item 21: `--collect` with no finished point removes a `sweep.csv` of an earlier sweep; a point
/// whose job refused it names the reason (not "not run"); rerun hints give index ranges; the array is
/// named after its folder; GNU parallel appends to its job log.
#[test]
fn collect_reports_reasons_and_ranges_and_leaves_no_stale_table() {
    let dir = tempfile::tempdir().expect("tempdir");
    let jobs = dir.path().join("fig9");
    let mut args = vec![
        "sweep",
        "--velocities",
        "40:110:10",
        "--no-vtu",
        "--no-frames",
        "--emit-jobs",
        jobs.to_str().expect("utf-8"),
    ];
    args.extend(TINY);
    let out = pdimpact(&args);
    assert!(out.status.success(), "{}", text(&out));
    let slurm = read(&jobs.join("sweep.slurm"));
    assert!(
        slurm.contains("#SBATCH --job-name=pdimpact-fig9\n"),
        "{slurm}"
    );
    let parallel = read(&jobs.join("run-parallel.sh"));
    assert!(
        parallel.contains("--joblog +logs/parallel.log"),
        "{parallel}"
    );
    // A stale table of another case, and no point finished.
    std::fs::write(jobs.join("sweep.csv"), "velocity_m_s\n999\n").expect("write");
    let collect = || pdimpact(&["sweep", "--collect", jobs.to_str().expect("utf-8")]);
    let none = collect();
    assert_eq!(none.status.code(), Some(2), "{}", text(&none));
    assert!(!jobs.join("sweep.csv").exists(), "the stale table is gone");
    // v040 refused on bad input; v060 finished; the rest not run.
    let toml = jobs.join("points/v040.toml");
    std::fs::write(
        &toml,
        read(&toml).replace("velocity_m_s = 40.0", "velocity_m_s = -5.0"),
    )
    .expect("edit");
    let bad = pdimpact(&[
        "sweep",
        "--run-point",
        jobs.join("v040").to_str().expect("utf-8"),
    ]);
    assert_eq!(bad.status.code(), Some(2), "{}", text(&bad));
    let good = pdimpact(&[
        "sweep",
        "--run-point",
        jobs.join("v060").to_str().expect("utf-8"),
        "-q",
    ]);
    assert!(good.status.success(), "{}", text(&good));
    let partial = collect();
    assert_eq!(partial.status.code(), Some(1), "{}", text(&partial));
    let msg = text(&partial);
    assert!(msg.contains("v040 (failed: "), "{msg}");
    assert!(msg.contains("velocity_m_s"), "{msg}");
    assert!(msg.contains("v050 (not run)"), "{msg}");
    assert!(msg.contains("sbatch --array=0-1,3-7 "), "{msg}");
    assert!(jobs.join("sweep.csv").is_file());
}
