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
    assert_eq!(card["hypothesis"]["name"], "tiny");
    assert_eq!(card["hypothesis"]["source"], "tiny.toml");
    assert_eq!(card["depth"], "quick");
    assert_eq!(card["rules_version"].as_str().map(str::len), Some(16));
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
        assert!(card["limits"][plate].is_object(), "{plate}");
        assert!(out.join("limits").join(plate).join("limit.json").is_file());
    }
    // Every case says how its ball ended, and the card names its runs by store folder only.
    for (case, end) in card["outcomes"].as_object().expect("outcomes") {
        assert!(
            ["perforated", "stopped", "moving"].contains(&end.as_str().expect("str")),
            "{case}: {end}"
        );
    }
    let json = std::fs::read_to_string(out.join("scorecard.json")).expect("json");
    assert!(
        !json.contains(dir.path().to_str().expect("utf-8")),
        "a path in the card"
    );
    // The card is its evidence rescored: --rescore rewrites the same bytes.
    let before = std::fs::read(out.join("scorecard.md")).expect("md");
    std::fs::remove_file(out.join("scorecard.md")).expect("rm");
    let r = pdimpact(&["paper", "--rescore", out.to_str().expect("utf-8")]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(std::fs::read(out.join("scorecard.md")).expect("md"), before);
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
    assert_eq!(card["depth"], "screen");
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
    let total = card["runs"].as_array().expect("runs").len();
    assert!(
        text.contains(&format!(", {} run now,", total - 3)),
        "{text}"
    );
}

/// Issue 20 item 3: the runs of a card read at t from longer runs give the card of runs that end at
/// t, statement by statement and number by number.
#[test]
fn a_reading_from_longer_runs_is_the_card_of_runs_that_end_there() {
    let dir = tempfile::tempdir().expect("dir");
    let arg = |p: &Path| p.to_str().expect("utf-8").to_string();
    // 20 µs runs, read at 10 µs.
    let long = dir.path().join("long.toml");
    std::fs::write(
        &long,
        TINY.replace("run.end_time_s=1e-5", "run.end_time_s=2e-5"),
    )
    .expect("w");
    let runs = dir.path().join("runs");
    let full = paper(&long, &dir.path().join("long-card"), &runs);
    assert!(
        full.status.success(),
        "{}",
        String::from_utf8_lossy(&full.stderr)
    );
    let read = |hyp: &Path, out: &Path, runs: &Path| {
        pdimpact(&[
            "paper",
            "--quick",
            "-q",
            "--jobs",
            "2",
            "--run-length",
            "10us",
            "--hypothesis",
            &arg(hyp),
            "--runs",
            &arg(runs),
            "--out",
            &arg(out),
        ])
    };
    let a = read(&long, &dir.path().join("a"), &runs);
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    // 10 µs runs in a store of their own.
    let short = dir.path().join("short.toml");
    std::fs::write(&short, TINY).expect("w");
    let b = read(
        &short,
        &dir.path().join("b"),
        &dir.path().join("runs-short"),
    );
    assert!(b.status.success(), "{}", String::from_utf8_lossy(&b.stderr));
    let json = |d: &str| -> serde_json::Value {
        serde_json::from_str(
            &std::fs::read_to_string(dir.path().join(d).join("evidence.json")).expect("json"),
        )
        .expect("parse")
    };
    let (mut ea, mut eb) = (json("a"), json("b"));
    // The cases of `a` were read from the 20 µs runs: no case run of its own.
    for r in ea["runs"].as_array().expect("runs") {
        let role = r["role"].as_str().expect("role");
        if !role.contains("-v") {
            assert!(r["end_time_s"].as_f64().expect("end") > 1.5e-5, "{r}");
            assert!(
                (r["read_at_s"].as_f64().expect("t") - 1e-5).abs() < 1e-12,
                "{r}"
            );
        }
    }
    // The limit probes are other run folders (runs of another length have another digest); what they
    // measured must be the same.
    for e in [&mut ea, &mut eb] {
        for l in e["evidence"]["limits"]
            .as_object_mut()
            .expect("limits")
            .values_mut()
        {
            for p in l["probes"].as_array_mut().expect("probes") {
                p.as_object_mut().expect("probe").remove("run");
            }
        }
    }
    assert_eq!(ea["evidence"], eb["evidence"]);
    let card = |d: &str| -> serde_json::Value {
        serde_json::from_str(
            &std::fs::read_to_string(dir.path().join(d).join("scorecard.json")).expect("json"),
        )
        .expect("parse")
    };
    assert_eq!(card("a")["statements"], card("b")["statements"]);
    assert_eq!(card("a")["score"], card("b")["score"]);
}

/// Issue 20 item 4: a grid of two keys scores every combination into grid.csv and a heat map, and a
/// combination whose damping needs a smaller Δt than the preset's runs at 0.8 Δt_crit and says so.
#[test]
fn a_grid_scores_every_combination() {
    let dir = tempfile::tempdir().expect("dir");
    let hyp = dir.path().join("tiny.toml");
    std::fs::write(&hyp, TINY).expect("write");
    let out = dir.path().join("grid");
    let r = pdimpact(&[
        "paper",
        "--screen",
        "-q",
        "--hypothesis",
        hyp.to_str().expect("utf-8"),
        "--grid",
        "model.damping_s=1e-7,1e-6",
        "--grid",
        "projectile.radius_m=0.001,0.002",
        "--runs",
        dir.path().join("runs").to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    let text = String::from_utf8_lossy(&r.stdout).into_owned();
    assert!(
        r.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&r.stderr)
    );
    let csv = std::fs::read_to_string(out.join("grid.csv")).expect("csv");
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "model.damping_s,projectile.radius_m,score,of,reproduced,card"
    );
    assert_eq!(lines.len(), 5, "{csv}");
    for line in &lines[1..] {
        let cols: Vec<&str> = line.split(',').collect();
        assert_eq!(cols.len(), 6, "{line}");
        assert_eq!(cols[3], "4");
        let card = out.join(cols[5]);
        let c: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(card.join("scorecard.json")).expect("card"),
        )
        .expect("parse");
        assert_eq!(
            c["score"].as_u64().map(|s| s.to_string()),
            Some(cols[2].to_string())
        );
        // χ = 1e-6 s needs Δt below 0.8 Δt_crit ≈ 9.9e-8 s on the epoxy plate (2e-7 s in its preset).
        let auto = c["notes"].as_array().is_some_and(|notes| {
            notes
                .iter()
                .any(|n| n.as_str().is_some_and(|n| n.contains("0.8 × Δt_crit")))
        });
        assert_eq!(auto, cols[0] == "1e-6", "{line}: {c}");
        assert!(card.join("evidence.json").is_file());
    }
    for f in ["grid.svg", "grid.png"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    // The same grid as cluster jobs: every combination's cases, each once.
    let jobs = dir.path().join("jobs");
    let r = pdimpact(&[
        "paper",
        "--screen",
        "--hypothesis",
        hyp.to_str().expect("utf-8"),
        "--grid",
        "model.damping_s=1e-7,4e-7",
        "--emit-jobs",
        jobs.to_str().expect("utf-8"),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let n = std::fs::read_dir(jobs.join("points"))
        .expect("points")
        .count();
    assert_eq!(n, 6, "2 combinations × 3 Table 1 cases");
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
        (
            // Issue 19 item 13: a value that makes another field of the preset fail names the
            // hypothesis file and the key it set.
            "description = \"x\"\nset = [\"geometry.spacing_m=1e-9\"]",
            "set geometry.spacing_m=1e-9",
        ),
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
