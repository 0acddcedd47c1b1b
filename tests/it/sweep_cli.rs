//! `pdimpact sweep` and `pdimpact compare` end to end on a tiny plate (radius 4 mm, 6 µs): resuming
//! skips finished points, results do not depend on `--jobs`, bad `--velocities` are refused with exit
//! status 2, `--emit-jobs` + `--collect` give the same table as a local sweep, and `compare` writes its
//! pictures and tables.

use crate::common::TINY;
use std::path::Path;
use std::process::{Command, Output};

fn pdimpact_in(dir: Option<&Path>, args: &[&str]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_pdimpact"));
    cmd.args(args);
    if let Some(d) = dir {
        cmd.current_dir(d);
    }
    cmd.output().expect("run pdimpact")
}

fn ok(out: Output, what: &str) -> String {
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{what} failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

fn sweep(out: &Path, velocities: &str, extra: &[&str]) -> String {
    let mut args = vec![
        "sweep",
        "-q",
        "--velocities",
        velocities,
        "--out",
        out.to_str().expect("utf-8"),
    ];
    args.extend(TINY);
    args.extend(extra);
    ok(pdimpact_in(None, &args), "sweep")
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// sweep.csv without the wall-time column (the only one that measures the machine).
fn physics_columns(csv: &str) -> Vec<String> {
    csv.lines()
        .map(|l| {
            let mut cells: Vec<&str> = l.split(',').collect();
            assert_eq!(cells.pop().map(|c| c.is_empty()), Some(false));
            cells.join(",")
        })
        .collect()
}

#[test]
fn resume_skips_finished_points_and_reruns_changed_or_interrupted_ones() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("sw");
    let first = sweep(&out, "60,150", &[]);
    assert!(
        first.contains("v060: done") && first.contains("v150: done"),
        "{first}"
    );
    let csv = read(&out.join("sweep.csv"));
    assert_eq!(csv.lines().count(), 3, "{csv}");
    assert!(csv.starts_with(
        "velocity_m_s,top_area_mm2,bottom_area_mm2,edge_area_mm2,top_centre_area_mm2,"
    ));
    assert!(csv.lines().nth(1).expect("row").starts_with("60,"));
    for f in [
        "sweep.svg",
        "sweep.png",
        "sweep.json",
        "v060/summary.json",
        "v150/damage.png",
        "v150/final.vtu",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let summary_before = read(&out.join("v150/summary.json"));

    // Again: nothing runs, the table (wall times included) is unchanged.
    let second = sweep(&out, "60,150", &[]);
    assert!(
        second.contains("v060: complete") && second.contains("v150: complete"),
        "{second}"
    );
    assert!(second.contains("(0 run now, 2 skipped)"), "{second}");
    assert!(!second.contains("done in"), "{second}");
    assert_eq!(
        read(&out.join("sweep.csv")),
        csv,
        "a skipped point keeps its row"
    );
    assert_eq!(read(&out.join("v150/summary.json")), summary_before);

    // A point whose previous run was interrupted is run again; the other is kept.
    let path = out.join("v060/summary.json");
    std::fs::write(
        &path,
        read(&path).replace("\"interrupted\": false", "\"interrupted\": true"),
    )
    .expect("edit");
    let third = sweep(&out, "60,150", &[]);
    assert!(
        third.contains("v060: re-running") && third.contains("interrupted"),
        "{third}"
    );
    assert!(third.contains("v150: complete"), "{third}");
    assert!(third.contains("(1 run now, 1 skipped)"), "{third}");
    assert_eq!(
        physics_columns(&read(&out.join("sweep.csv"))),
        physics_columns(&csv)
    );

    // A different case in the same folder is not mistaken for a finished one.
    let fourth = sweep(&out, "60,150", &["--set", "output.damage_threshold=0.5"]);
    assert!(
        fourth.contains("different case (output.damage_threshold differ)"),
        "{fourth}"
    );
    assert!(fourth.contains("(2 run now, 0 skipped)"), "{fourth}");
}

#[test]
fn results_do_not_depend_on_jobs_or_threads() {
    let dir = tempfile::tempdir().expect("tempdir");
    let (one, two) = (dir.path().join("one"), dir.path().join("two"));
    sweep(&one, "100,150", &["--jobs", "1", "--threads", "2"]);
    sweep(&two, "100,150", &["--jobs", "2"]);
    let (a, b) = (read(&one.join("sweep.csv")), read(&two.join("sweep.csv")));
    assert_eq!(physics_columns(&a), physics_columns(&b));
    for p in ["v100", "v150"] {
        assert_eq!(
            std::fs::read(one.join(p).join("damage.csv")).expect("one"),
            std::fs::read(two.join(p).join("damage.csv")).expect("two"),
            "{p}"
        );
    }
}

#[test]
fn bad_velocity_ranges_are_refused_with_status_2() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("never");
    for (bad, why) in [
        ("200:30:10", "greater than STOP"),
        ("30:200:0", "STEP 0 m/s is not > 0"),
        ("abc", "is not a number"),
        ("-30:200:10", "START -30 m/s is not > 0"),
        ("60,-100", "is not > 0"),
        ("30:200", "not 3"),
    ] {
        let mut args = vec![
            "sweep",
            "--velocities",
            bad,
            "--out",
            out.to_str().expect("utf-8"),
        ];
        args.extend(TINY);
        let r = pdimpact_in(None, &args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{bad}: {err}");
        assert!(
            err.contains(&format!("--velocities {bad:?}")) && err.contains(why),
            "{bad}: {err}"
        );
        assert!(err.contains("START:STOP:STEP"), "{err}");
    }
    // Out of the preset's range, and a clashing override.
    let mut args = vec![
        "sweep",
        "--velocities",
        "3000",
        "--out",
        out.to_str().expect("utf-8"),
    ];
    args.extend(TINY);
    let r = pdimpact_in(None, &args);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("--velocities: 3000 m/s"));
    let mut args = vec![
        "sweep",
        "--velocities",
        "60",
        "--set",
        "projectile.velocity_m_s=5",
        "--out",
        out.to_str().expect("utf-8"),
    ];
    args.extend(TINY);
    assert_eq!(pdimpact_in(None, &args).status.code(), Some(2));
    assert!(!out.exists(), "nothing is written for bad input");
}

#[test]
fn emitted_jobs_collect_into_the_same_table_as_a_local_sweep() {
    let dir = tempfile::tempdir().expect("tempdir");
    let jobs = dir.path().join("jobs");
    let mut args = vec![
        "sweep",
        "--velocities",
        "60,150",
        "--emit-jobs",
        jobs.to_str().expect("utf-8"),
    ];
    args.extend(TINY);
    ok(pdimpact_in(None, &args), "emit");
    let slurm = read(&jobs.join("sweep.slurm"));
    assert!(slurm.contains("#SBATCH --array=0-1\n"), "{slurm}");
    assert!(slurm.contains("POINTS=(v060 v150)"), "{slurm}");
    let parallel = read(&jobs.join("run-parallel.sh"));
    assert!(parallel.contains("set -- v060 v150\n"), "{parallel}");
    assert!(read(&jobs.join("points/v150.toml")).contains("velocity_m_s = 150.0"));

    // Nothing finished yet: collect refuses.
    let r = pdimpact_in(None, &["sweep", "--collect", jobs.to_str().expect("utf-8")]);
    assert_eq!(r.status.code(), Some(2));

    // Run the tasks the way the scripts do, from the jobs folder.
    for p in ["v060", "v150"] {
        ok(
            pdimpact_in(Some(&jobs), &["sweep", "-q", "--run-point", p]),
            "task",
        );
    }
    let collected = ok(
        pdimpact_in(None, &["sweep", "--collect", jobs.to_str().expect("utf-8")]),
        "collect",
    );
    assert!(collected.contains("collected 2 of 2 points"), "{collected}");
    assert!(jobs.join("sweep.png").is_file());

    let local = dir.path().join("local");
    sweep(&local, "60,150", &[]);
    assert_eq!(
        physics_columns(&read(&jobs.join("sweep.csv"))),
        physics_columns(&read(&local.join("sweep.csv")))
    );
    // And a local sweep over the jobs folder recognises the finished tasks.
    let resumed = sweep(&jobs, "60,150", &[]);
    assert!(resumed.contains("(0 run now, 2 skipped)"), "{resumed}");
}

#[test]
fn compare_writes_side_by_side_pictures_and_tables() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("cmp");
    let args = [
        "compare",
        "-q",
        "small-plate",
        "iso-60-pmb",
        "--velocities",
        "150",
        "--set",
        "geometry.radius_m=0.004",
        "--set",
        "geometry.thickness_m=0.0015",
        "--set",
        "projectile.radius_m=0.002",
        "--set",
        "run.end_time_s=6e-6",
        "--no-vtu",
        "--out",
        out.to_str().expect("utf-8"),
    ];
    let stdout = ok(pdimpact_in(None, &args), "compare");
    assert!(
        stdout.contains("| quantity | A: small-plate | B: iso-60-pmb |"),
        "{stdout}"
    );
    for f in [
        "v150/top.png",
        "v150/bottom.png",
        "v150/edge.png",
        "v150/small-plate/summary.json",
        "v150/iso-60-pmb/damage.csv",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    assert!(!out.join("v150/small-plate/final.vtu").exists(), "--no-vtu");
    let csv = read(&out.join("compare.csv"));
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows.len(), 3, "{csv}");
    assert!(rows[0].starts_with("case,preset,velocity_m_s,top_area_mm2,"));
    assert!(rows[1].starts_with("A,small-plate,150,") && rows[2].starts_with("B,iso-60-pmb,150,"));
    assert!(read(&out.join("compare.md")).contains("## 150 m/s"));
    // The top picture has three panels side by side: wider than tall.
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(out.join("v150/top.png")).expect("png"),
    ));
    let info = decoder.read_info().expect("header").info().clone();
    assert!(
        info.width > 2 * info.height,
        "{} × {}",
        info.width,
        info.height
    );
    // Running it again reuses both runs.
    let again = ok(pdimpact_in(None, &args), "compare again");
    assert!(
        again.contains("v150/small-plate: complete") && again.contains("v150/iso-60-pmb: complete"),
        "{again}"
    );
}

#[test]
fn a_folder_written_with_the_old_node_order_is_run_again_not_reused() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("sw");
    sweep(&out, "60", &[]);
    let manifest = out.join("v060/manifest.json");
    let text = read(&manifest);
    assert!(text.contains("\"node_order\": \"x,z,y\""), "{text}");
    // v0.1 wrote no node_order (its nodes were stored x, then y, then z): drop the line.
    let old: String = text
        .lines()
        .filter(|l| !l.contains("\"node_order\""))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&manifest, old).expect("edit");
    let again = sweep(&out, "60", &[]);
    assert!(
        again.contains("v060: re-running") && again.contains("another order (x,y,z of v0.1"),
        "{again}"
    );
    assert!(again.contains("(1 run now, 0 skipped)"), "{again}");
    assert!(read(&manifest).contains("\"node_order\": \"x,z,y\""));
}
