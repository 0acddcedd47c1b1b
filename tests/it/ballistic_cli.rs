//! `pdimpact ballistic-limit` end to end on the small plate run for 100 µs (so that every probe near the limit ends
//! perforated or stopped): the bracket is consistent with its probes, the files are written, a second call reuses
//! every probe, and bad ranges exit with status 2.

use crate::common::pdimpact;
use std::path::Path;
use std::process::Output;

const CASE: [&str; 4] = ["--preset", "small-plate", "--set", "run.end_time_s=1e-4"];

fn limit(out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "ballistic-limit",
        "-q",
        "--no-vtu",
        "--out",
        out.to_str().expect("utf-8"),
    ];
    args.extend(CASE);
    args.extend(extra);
    pdimpact(&args)
}

#[test]
fn the_bracket_is_consistent_and_probes_are_reused() {
    let dir = tempfile::tempdir().expect("dir");
    let out = dir.path().join("bl");
    let r = limit(&out, &["--range", "20:400", "--tol", "5"]);
    let stdout = String::from_utf8_lossy(&r.stdout).into_owned();
    assert!(
        r.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&r.stderr)
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("limit.json")).expect("json"))
            .expect("parse");
    let bracket: Vec<f64> = json["bracket_m_s"]
        .as_array()
        .expect("bracket")
        .iter()
        .map(|v| v.as_f64().expect("number"))
        .collect();
    let (lo, hi) = (bracket[0], bracket[1]);
    assert!(lo < hi && hi - lo <= 10.0, "{bracket:?}");
    let probes = json["probes"].as_array().expect("probes");
    let at = |v: f64| {
        probes
            .iter()
            .find(|p| p["velocity_m_s"].as_f64() == Some(v))
            .unwrap_or_else(|| panic!("no probe at {v}"))
    };
    // Consistent: the run just below the bracket did not perforate, the one just above did, and so
    // did (not) every probe above (below) it.
    assert_eq!(at(lo)["outcome"], "stopped");
    assert_eq!(at(hi)["outcome"], "perforated");
    for p in probes {
        let v = p["velocity_m_s"].as_f64().expect("v");
        assert_eq!(p["perforated"].as_bool(), Some(v >= hi), "{p}");
    }
    // The fit: v_bl inside the bracket, at least three perforating probes behind it.
    let v_bl = json["v_bl_fit_m_s"].as_f64().expect("fit");
    assert!((lo..=hi).contains(&v_bl), "{v_bl}");
    assert!(json["lambert_jonas"]["a"].as_f64().expect("a") > 0.0);
    assert!(json["lambert_jonas"]["p"].as_f64().expect("p") >= 1.0);
    assert!(probes.iter().filter(|p| p["perforated"] == true).count() >= 3);
    let csv = std::fs::read_to_string(out.join("limit.csv")).expect("csv");
    assert_eq!(csv.lines().count(), probes.len() + 1);
    assert!(csv.starts_with("velocity_m_s,outcome,perforated,residual_velocity_m_s,end_time_s,"));
    assert!(std::fs::read(out.join("limit.png"))
        .expect("png")
        .starts_with(b"\x89PNG"));
    // Again: nothing runs, the same answer.
    let again = limit(&out, &["--range", "20:400", "--tol", "5"]);
    let text = String::from_utf8_lossy(&again.stdout).into_owned();
    assert!(again.status.success());
    assert!(!text.contains("done in"), "{text}");
    assert_eq!(text.lines().last(), stdout.lines().last());
}

#[test]
fn bad_ranges_exit_2() {
    let dir = tempfile::tempdir().expect("dir");
    let out = dir.path().join("bad");
    for (args, why) in [
        (vec!["--range", "400:20"], "LO = 400 is not below HI = 20"),
        (vec!["--range", "50:50"], "is not below HI"),
        (vec!["--range", "0:100"], "LO = 0 is not > 0"),
        (vec!["--range", "x"], "expected LO:HI"),
        (vec!["--tol", "0"], "--tol 0: allowed 1e-6"),
        (
            vec!["--set", "projectile.velocity_m_s=50"],
            "comes from the search",
        ),
        (vec!["--set", "material.alpha=3"], "material.alpha"),
    ] {
        let r = limit(&out, &args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(why), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?}: nothing written");
    }
    // A range whose LO already perforates (the small plate perforates from about 60 m/s in 100 µs): the
    // probe at LO is run and kept, the message says where the limit is.
    let r = limit(&out, &["--range", "200:400"]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(
        err.contains("perforated already at LO = 200 m/s") && err.contains("lower LO"),
        "{err}"
    );
    assert!(!out.join("limit.json").exists());
}

/// Issue 20 item 6: a probe whose ball is still moving when its 20 µs run ends is run again for
/// 40 µs and, still moving, leaves the limit undecided (status 2) instead of counting as "not
/// perforated" (which used to give v_bl = 192 m/s from probes still moving at 110–158 m/s).
#[test]
fn a_ball_still_moving_at_the_end_decides_nothing() {
    let dir = tempfile::tempdir().expect("dir");
    let out = dir.path().join("bl");
    let r = limit(
        &out,
        &[
            "--set",
            "run.end_time_s=2e-5",
            "--range",
            "10:400",
            "--tol",
            "5",
        ],
    );
    let err = String::from_utf8_lossy(&r.stderr).into_owned();
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(err.contains("undecided"), "{err}");
    for probe in ["v010", "v010-t40us"] {
        let s: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(probe).join("summary.json")).expect("summary"),
        )
        .expect("parse");
        assert_eq!(s["projectile"]["outcome"], "moving", "{probe}: {s}");
    }
    // Issue 19 item 1: a tolerance finer than the velocities can be is refused before any run.
    let fine = dir.path().join("fine");
    let r = limit(&fine, &["--range", "10:200", "--tol", "1e-7"]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("--tol 1e-7"));
    assert!(!fine.join("v200").exists());
}
