//! `pdimpact paper` end to end on a hypothesis that shrinks every case to a 6 mm plate run for 10 µs
//! (the paper's cases themselves take an hour): a scorecard with all fifteen statements decided, the
//! ballistic limits, every run reused by a second call and by a hypothesis that only rescores, and
//! bad hypotheses refused with status 2.

use crate::common::pdimpact;
use std::path::Path;
use std::process::Output;

const TINY: &str = r#"description = "test: the paper's cases on a 6 mm plate for 10 µs"
set = ["geometry.radius_m=0.006", "projectile.radius_m=0.002", "run.end_time_s=1e-5"]
[iso]
set = ["geometry.thickness_m=0.0015"]
"#;

fn paper(hypothesis: &Path, out: &Path, runs: &Path) -> Output {
    pdimpact(&[
        "paper",
        "--quick",
        "-q",
        "--jobs",
        "2",
        "--hypothesis",
        hypothesis.to_str().expect("utf-8"),
        "--runs",
        runs.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
    ])
}

#[test]
fn a_quick_scorecard_decides_every_statement_and_reuses_its_runs() {
    let dir = tempfile::tempdir().expect("dir");
    let hyp = dir.path().join("tiny.toml");
    std::fs::write(&hyp, TINY).expect("write");
    let (out, runs) = (dir.path().join("card"), dir.path().join("runs"));
    let r = paper(&hyp, &out, &runs);
    let stdout = String::from_utf8_lossy(&r.stdout).into_owned();
    assert!(
        r.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&r.stderr)
    );
    let card: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("scorecard.json")).expect("json"))
            .expect("parse");
    assert_eq!(card["hypothesis"], "tiny");
    assert_eq!(card["quick"], true);
    let statements = card["statements"].as_array().expect("statements");
    assert_eq!(statements.len(), 15);
    for (k, s) in statements.iter().enumerate() {
        assert_eq!(s["id"], k + 1);
        assert!(s["reproduced"].is_boolean() && s["rule"].is_string() && s["text"].is_string());
        assert!(s.get("missing").is_none(), "{s}");
        assert!(
            !s["numbers"].as_object().expect("numbers").is_empty(),
            "{s}"
        );
    }
    let score = statements
        .iter()
        .filter(|s| s["reproduced"] == true)
        .count();
    assert_eq!(card["score"], score);
    for plate in ["iso", "lam0", "lam45"] {
        assert!(card["limits"][plate]["bracket_m_s"].is_array(), "{plate}");
        assert!(out.join("limits").join(plate).join("limit.json").is_file());
    }
    let md = std::fs::read_to_string(out.join("scorecard.md")).expect("md");
    assert!(md.contains(&format!("**{score} of 15 statements reproduced**")));
    assert!(md.contains("QUICK scorecard"));
    // Again, and rescored at another threshold: nothing runs.
    let again = paper(&hyp, &out, &runs);
    assert!(again.status.success());
    assert!(String::from_utf8_lossy(&again.stdout).contains(", 0 run now,"));
    let rescore = dir.path().join("phi.toml");
    std::fs::write(&rescore, format!("{TINY}[score]\ndamage_threshold = 0.5\n")).expect("write");
    let r = paper(&rescore, &dir.path().join("phi"), &runs);
    let text = String::from_utf8_lossy(&r.stdout).into_owned();
    assert!(
        r.status.success() && text.contains(", 0 run now,"),
        "{text}"
    );
}

#[test]
fn a_screen_runs_the_table_1_cases_and_a_later_scorecard_reuses_them() {
    let dir = tempfile::tempdir().expect("dir");
    let hyp = dir.path().join("tiny.toml");
    std::fs::write(&hyp, TINY).expect("write");
    let (out, runs) = (dir.path().join("screen"), dir.path().join("runs"));
    let arg = |p: &Path| p.to_str().expect("utf-8").to_string();
    let r = pdimpact(&[
        "paper",
        "--screen",
        "-q",
        "--hypothesis",
        &arg(&hyp),
        "--runs",
        &arg(&runs),
        "--out",
        &arg(&out),
    ]);
    let stdout = String::from_utf8_lossy(&r.stdout).into_owned();
    assert!(
        r.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&r.stderr)
    );
    assert!(stdout.contains(", 3 run now,"), "{stdout}");
    let card: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("scorecard.json")).expect("json"))
            .expect("parse");
    assert_eq!(card["screen"], true);
    let ids: Vec<u64> = card["statements"]
        .as_array()
        .expect("statements")
        .iter()
        .map(|s| s["id"].as_u64().expect("id"))
        .collect();
    assert_eq!(ids, [1, 2, 3, 4]);
    assert!(card["limits"].as_object().expect("limits").is_empty());
    let md = std::fs::read_to_string(out.join("scorecard.md")).expect("md");
    assert!(
        md.contains("SCREEN") && md.contains("of 4 statements reproduced"),
        "{md}"
    );
    assert!(!md.contains("## Ballistic limits"));
    // The three runs are the ones a quick scorecard needs first: it runs the other cases only.
    let full = paper(&hyp, &dir.path().join("card"), &runs);
    let text = String::from_utf8_lossy(&full.stdout).into_owned();
    assert!(full.status.success(), "{text}");
    let card: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("card").join("scorecard.json")).expect("json"),
    )
    .expect("parse");
    let total = card["runs"].as_array().expect("runs").len() as u64;
    assert_eq!(card["runs_run_now"].as_u64(), Some(total - 3), "{text}");
}

#[test]
fn emitted_jobs_are_the_cases_in_store_folders() {
    let dir = tempfile::tempdir().expect("dir");
    let hyp = dir.path().join("tiny.toml");
    std::fs::write(&hyp, TINY).expect("write");
    let jobs = dir.path().join("jobs");
    let r = pdimpact(&[
        "paper",
        "--quick",
        "--hypothesis",
        hyp.to_str().expect("utf-8"),
        "--emit-jobs",
        jobs.to_str().expect("utf-8"),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    // 9 table cases, 3 more Fig. 9 velocities, 3 PMB cases and lam45 at 140 m/s.
    let presets: Vec<String> = std::fs::read_dir(jobs.join("points"))
        .expect("points")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(presets.len(), 16, "{presets:?}");
    assert!(presets
        .iter()
        .any(|p| p.starts_with("lam45-pmb-140-") && p.ends_with(".toml")));
    assert!(jobs.join("sweep.slurm").is_file() && jobs.join("run-parallel.sh").is_file());
    assert!(String::from_utf8_lossy(&r.stdout).contains("--runs"));
}

#[test]
fn list_and_bad_hypotheses() {
    let r = pdimpact(&["paper", "--list"]);
    let text = String::from_utf8_lossy(&r.stdout);
    assert!(r.status.success());
    for name in [
        "defaults",
        "phi-0.1",
        "lammps-indent-1000",
        "alpha-0.25",
        "run-50us",
    ] {
        assert!(text.lines().any(|l| l.starts_with(name)), "{name}: {text}");
    }
    let dir = tempfile::tempdir().expect("dir");
    let out = dir.path().join("card");
    for (text, why) in [
        (
            "description = \"x\"\nset = [\"material.nope=1\"]",
            "set material.nope=1: material.nope: unknown field",
        ),
        (
            "description = \"x\"\n[score]\ndamage_threshold = 0",
            "score.damage_threshold = 0 is out of range",
        ),
        ("description = 1", "description"),
    ] {
        let hyp = dir.path().join("bad.toml");
        std::fs::write(&hyp, text).expect("write");
        let r = pdimpact(&[
            "paper",
            "--hypothesis",
            hyp.to_str().expect("utf-8"),
            "--out",
            out.to_str().expect("utf-8"),
        ]);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{err}");
        assert!(err.contains("bad.toml") && err.contains(why), "{err}");
        assert!(!out.exists());
    }
    let r = pdimpact(&[
        "paper",
        "--hypothesis",
        "no-such",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("not an embedded hypothesis"));
}
