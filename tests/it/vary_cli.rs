//! `pdimpact sweep --vary` end to end on a tiny plate (radius 4 mm, 6 µs): one key gives a line with a
//! column per key, two keys a grid with a heat map, finished points are reused (also by
//! `--velocities`, which is the short form of `--vary projectile.velocity_m_s=…`), and bad keys,
//! values and lists exit with status 2 before anything is written.

use crate::common::{pdimpact, TINY};
use std::path::Path;
use std::process::Output;

fn sweep(out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "sweep",
        "-q",
        "--no-vtu",
        "--out",
        out.to_str().expect("utf-8"),
    ];
    args.extend(TINY);
    args.extend(extra);
    pdimpact(&args)
}

fn ok(out: Output) -> String {
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn one_key_is_a_line_with_its_own_column() {
    let dir = tempfile::tempdir().expect("dir");
    let out = dir.path().join("alpha");
    ok(sweep(&out, &["--vary", "material.alpha=0:0.5:0.25"]));
    let csv = read(&out.join("sweep.csv"));
    let lines: Vec<&str> = csv.lines().collect();
    assert!(
        lines[0].starts_with("material.alpha,velocity_m_s,top_area_mm2,"),
        "{}",
        lines[0]
    );
    assert_eq!(lines.len(), 4);
    for (line, alpha) in lines[1..].iter().zip(["0,", "0.25,", "0.5,"]) {
        assert!(line.starts_with(alpha), "{line}");
    }
    assert!(read(&out.join("alpha-0.25/manifest.json")).contains("\"alpha\": 0.25"));
    assert!(read(&out.join("alpha-0.5/manifest.json")).contains("\"alpha\": 0.5"));
    assert!(read(&out.join("sweep.svg")).contains("material.alpha"));
    assert!(out.join("sweep.png").is_file());
    // Run again: every point is reused.
    let again = ok(sweep(&out, &["--vary", "material.alpha=0:0.5:0.25"]));
    assert!(again.contains("(0 run now, 3 skipped)"), "{again}");
}

#[test]
fn two_keys_are_a_grid_and_velocities_is_the_short_form() {
    let dir = tempfile::tempdir().expect("dir");
    let out = dir.path().join("grid");
    let grid = [
        "--vary",
        "projectile.velocity_m_s=60,100",
        "--vary",
        "model.constitutive=pmb,rate",
        "--jobs",
        "2",
    ];
    ok(sweep(&out, &grid));
    let csv = read(&out.join("sweep.csv"));
    let lines: Vec<&str> = csv.lines().collect();
    assert!(
        lines[0].starts_with("model.constitutive,velocity_m_s,"),
        "{}",
        lines[0]
    );
    let keys: Vec<String> = lines[1..]
        .iter()
        .map(|l| l.split(',').take(2).collect::<Vec<_>>().join(","))
        .collect();
    assert_eq!(keys, ["pmb,60", "rate,60", "pmb,100", "rate,100"]);
    for label in ["v060_constitutive-pmb", "v100_constitutive-rate"] {
        assert!(out.join(label).join("summary.json").is_file(), "{label}");
    }
    // The heat map names both keys.
    let svg = read(&out.join("sweep.svg"));
    assert!(svg.contains("impact velocity (m/s)") && svg.contains("model.constitutive"));
    // Rate-dependent bonds are the preset's own, so a velocity sweep of the same preset in a folder
    // holding these runs under its own labels runs them again, but --velocities and the long form
    // give identical tables.
    let a = dir.path().join("short");
    let b = dir.path().join("long");
    ok(sweep(&a, &["--velocities", "60,100"]));
    ok(sweep(&b, &["--vary", "projectile.velocity_m_s=60,100"]));
    let strip = |t: String| -> Vec<String> {
        t.lines()
            .map(|l| l.rsplit_once(',').map_or(l, |x| x.0).to_string())
            .collect()
    };
    assert_eq!(
        strip(read(&a.join("sweep.csv"))),
        strip(read(&b.join("sweep.csv")))
    );
    assert!(read(&a.join("sweep.csv")).starts_with("velocity_m_s,"));
}

#[test]
fn bad_vary_input_exits_2_and_writes_nothing() {
    let dir = tempfile::tempdir().expect("dir");
    let out = dir.path().join("bad");
    for (args, why) in [
        (
            vec!["--vary", "material.nope=1,2"],
            "--vary material.nope: value 1: material.nope: unknown field `nope`",
        ),
        (
            vec!["--vary", "material.alpha=0,2"],
            "--vary material.alpha: value 2: material.alpha: 2 is out of range",
        ),
        (
            vec!["--vary", "material.alpha=0.5:0:0.1"],
            "greater than STOP",
        ),
        (vec!["--vary", "material.alpha=0,,1"], "an empty value"),
        (vec!["--vary", "alpha=0,1"], "not a dotted preset key"),
        (
            vec![
                "--vary",
                "material.alpha=0,1",
                "--set",
                "material.alpha=0.1",
            ],
            "comes from --vary",
        ),
        (
            vec![
                "--vary",
                "material.alpha=0,1",
                "--vary",
                "material.alpha=0,1",
            ],
            "varied twice",
        ),
        (
            vec![
                "--vary",
                "material.alpha=0,1",
                "--vary",
                "projectile.gap_m=0,1e-5",
                "--vary",
                "run.dt_s=1e-7",
            ],
            "not 3",
        ),
        (
            vec!["--velocities", "60", "--vary", "projectile.velocity_m_s=70"],
            "already varied by --velocities",
        ),
    ] {
        let r = sweep(&out, &args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(why), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?}: nothing is written for bad input");
    }
}
