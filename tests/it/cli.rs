//! The command line end to end, run as a user would: `pdimpact run`, `presets`, `bench`, and every class
//! of bad input (exit status 2, one message naming the file, position, field, value and range).

use std::path::Path;
use std::process::{Command, Output};

fn pdimpact(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pdimpact"))
        .args(args)
        .output()
        .expect("binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

/// A case that runs in a fraction of a second.
const TINY: &[&str] = &[
    "--preset",
    "small-plate",
    "--set",
    "run.end_time_s=6e-6",
    "--quiet",
];

#[test]
fn run_writes_summary_timeseries_and_damage() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let mut args = vec!["run"];
    args.extend_from_slice(TINY);
    args.extend_from_slice(&["--out", out.to_str().unwrap()]);
    let o = pdimpact(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("small-plate") && text.contains("energy (J)"),
        "{text}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "preset",
        "nodes",
        "bonds",
        "clamped_nodes",
        "dt_s",
        "dt_crit_s",
        "steps",
        "end_time_s",
        "threads",
        "wall_time_s",
        "bond_updates_per_s",
    ] {
        assert!(summary.get(key).is_some(), "summary.json lacks {key}");
    }
    for key in [
        "v0_m_s",
        "v_final_m_s",
        "max_force_n",
        "perforated",
        "rebounded",
    ] {
        assert!(summary["projectile"].get(key).is_some(), "projectile.{key}");
    }
    for key in [
        "threshold",
        "top_area_mm2",
        "bottom_area_mm2",
        "top_centre_area_mm2",
        "top_edge_area_mm2",
        "bottom_centre_area_mm2",
        "bottom_edge_area_mm2",
        "edge_area_mm2",
        "broken_bond_fraction",
    ] {
        assert!(summary["damage"].get(key).is_some(), "damage.{key}");
    }
    for key in [
        "projectile_kinetic_initial",
        "projectile_kinetic",
        "plate_kinetic",
        "strain",
        "broken_bonds",
        "damping",
        "contact",
        "balance_error",
    ] {
        assert!(summary["energy_j"].get(key).is_some(), "energy_j.{key}");
    }
    assert_eq!(summary["steps"], 30);
    assert_eq!(summary["nodes"], 1323);
    let ts = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let header = ts.lines().next().unwrap();
    assert_eq!(header, "t_s,projectile_z_m,projectile_vz_m_s,contact_force_n,broken_bond_fraction,top_area_mm2,bottom_area_mm2,edge_area_mm2,projectile_kinetic_j,plate_kinetic_j,strain_j,damping_j,broken_bonds_j,contact_j");
    // t = 0, every 5 steps to 30: 7 samples.
    assert_eq!(ts.lines().count(), 1 + 7);
    let damage = std::fs::read_to_string(out.join("damage.csv")).unwrap();
    assert!(damage.starts_with("x_m,y_m,z_m,layer,clamped,damage"));
    assert_eq!(damage.lines().count(), 1 + 1323);
    // No temporary files left behind.
    for e in std::fs::read_dir(&out).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.contains(".tmp"), "left {name}");
    }
}

fn physics_fields(summary: &str) -> serde_json::Value {
    let mut v: serde_json::Value = serde_json::from_str(summary).unwrap();
    for k in ["threads", "wall_time_s", "bond_updates_per_s"] {
        v.as_object_mut().unwrap().remove(k);
    }
    v
}

#[test]
fn one_and_two_threads_give_identical_files() {
    let dir = tempfile::tempdir().unwrap();
    let mut outputs = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.path().join(format!("t{threads}"));
        let mut args = vec!["run"];
        args.extend_from_slice(TINY);
        args.extend_from_slice(&["--threads", threads, "--out", out.to_str().unwrap()]);
        let o = pdimpact(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        outputs.push(out);
    }
    let read = |p: &Path, f: &str| std::fs::read_to_string(p.join(f)).unwrap();
    assert_eq!(
        read(&outputs[0], "damage.csv"),
        read(&outputs[1], "damage.csv")
    );
    assert_eq!(
        read(&outputs[0], "timeseries.csv"),
        read(&outputs[1], "timeseries.csv")
    );
    assert_eq!(
        physics_fields(&read(&outputs[0], "summary.json")),
        physics_fields(&read(&outputs[1], "summary.json"))
    );
}

#[test]
fn presets_list_and_show() {
    let o = pdimpact(&["presets"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    for name in [
        "iso-60",
        "iso-60-pmb",
        "iso-100",
        "iso-200",
        "lam45-100",
        "lam0-60",
        "lam45-pmb-140",
    ] {
        assert!(text.lines().any(|l| l.starts_with(name)), "missing {name}");
    }
    let o = pdimpact(&["presets", "show", "lam45-100", "--derived"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("layup = \"[+45/-45/0]s\""));
    assert!(
        text.contains("cin (Eq. 22)") && text.contains("1.432882e22"),
        "{text}"
    );
    assert!(text.contains("dt_crit"));
}

#[test]
fn bench_prints_json() {
    let o = pdimpact(&["bench", "--preset", "small-plate", "--steps", "5", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for k in ["bond_updates_per_s", "steps", "threads", "wall_time_s"] {
        assert!(v.get(k).is_some(), "{k}");
    }
}

/// Run a bad case; it must exit with status 2, write nothing and say `needles`.
fn rejects(args: &[&str], out: &Path, needles: &[&str]) {
    let mut all = args.to_vec();
    all.extend_from_slice(&["--quiet", "--out", out.to_str().unwrap()]);
    let o = pdimpact(&all);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{all:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{all:?}: expected {n:?} in {err}");
    }
    assert!(!out.exists(), "{all:?} wrote {}", out.display());
}

#[test]
fn bad_input_is_rejected_with_location_field_and_range() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("never");
    let base =
        "[geometry]\nradius_m = 0.005\nthickness_m = 0.0015\n[projectile]\nradius_m = 0.002\n";
    // Unknown key: file, line and column from toml.
    let f = write(dir.path(), "unknown.toml", &format!("{base}speed = 3.0\n"));
    rejects(
        &["run", "--preset", &f],
        &out,
        &[&format!("{f}:6:1"), "unknown field `speed`"],
    );
    // Wrong type.
    let f = write(
        dir.path(),
        "type.toml",
        &format!("{base}velocity_m_s = \"fast\"\n"),
    );
    rejects(
        &["run", "--preset", &f],
        &out,
        &[&format!("{f}:6:"), "invalid type"],
    );
    // Out of range: field, value, allowed range, located at its line.
    let f = write(
        dir.path(),
        "range.toml",
        &format!("{base}velocity_m_s = -5.0\n"),
    );
    rejects(
        &["run", "--preset", &f],
        &out,
        &[
            &format!("{f}:6:1"),
            "projectile.velocity_m_s",
            "-5 is out of range",
            "allowed",
        ],
    );
    // Non-positive size.
    let f = write(dir.path(), "size.toml", "[geometry]\nthickness_m = 0.0\n");
    rejects(
        &["run", "--preset", &f],
        &out,
        &["geometry.thickness_m", "allowed"],
    );
    // Horizon below the spacing.
    let f = write(
        dir.path(),
        "horizon.toml",
        "[geometry]\nhorizon_m = 0.0001\n",
    );
    rejects(
        &["run", "--preset", &f],
        &out,
        &[&format!("{f}:2:1"), "geometry.horizon_m", "a ≤ δ"],
    );
    // A ball wider than the plate.
    let f = write(
        dir.path(),
        "ball.toml",
        "[geometry]\nradius_m = 0.005\n[projectile]\nradius_m = 0.01\n",
    );
    rejects(
        &["run", "--preset", &f],
        &out,
        &["projectile.radius_m", "narrower than the plate"],
    );
    // An unstable time step: both numbers and the field.
    rejects(
        &["run", "--preset", "small-plate", "--set", "run.dt_s=1e-6"],
        &out,
        &["run.dt_s", "Δt_crit", "Eq. 14", "allow_unstable_dt"],
    );
    // Overrides: unknown key, bad syntax, bad value.
    rejects(
        &[
            "run",
            "--preset",
            "small-plate",
            "--set",
            "projectile.speed=3",
        ],
        &out,
        &["--set projectile.speed=3", "unknown field"],
    );
    rejects(
        &["run", "--preset", "small-plate", "--set", "velocity"],
        &out,
        &["SECTION.KEY=VALUE"],
    );
    rejects(
        &[
            "run",
            "--preset",
            "small-plate",
            "--set",
            "output.damage_threshold=2",
        ],
        &out,
        &["output.damage_threshold", "≤ 1 (0 < φ_c"],
    );
    // A ply stack with an angle that is not a lattice direction: the caret points at it.
    rejects(
        &[
            "run",
            "--preset",
            "lam45-100",
            "--set",
            "material.layup=[+45/-45/30]s",
        ],
        &out,
        &["material.layup", "30° is not a lattice direction", "^"],
    );
    // A stack with the wrong number of plies.
    rejects(
        &[
            "run",
            "--preset",
            "lam45-100",
            "--set",
            "material.layup=[0]5",
        ],
        &out,
        &["has 5 plies but the plate has 6 layers"],
    );
    // Unknown preset: the list of names.
    rejects(
        &["run", "--preset", "nope"],
        &out,
        &["no such preset or file", "iso-60"],
    );
}

#[test]
fn ctrl_c_writes_what_was_computed_marked_interrupted() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_pdimpact"))
        .args([
            "run",
            "--preset",
            "iso-60",
            "--quiet",
            "--threads",
            "1",
            "--out",
            out.to_str().unwrap(),
        ])
        .spawn()
        .unwrap();
    // Let it build the plate (its build folder appears beside --out once the setup is done) and take
    // some steps, then send SIGINT as Ctrl-C does.
    let t0 = std::time::Instant::now();
    while !std::fs::read_dir(dir.path()).unwrap().flatten().any(|e| {
        e.file_name()
            .to_string_lossy()
            .starts_with(".out.pdimpact-")
    }) {
        assert!(t0.elapsed().as_secs() < 60, "the run never started");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(500));
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["interrupted"], true);
    assert!(summary["steps"].as_u64().unwrap() < 1500);
    assert!(out.join("damage.csv").exists() && out.join("timeseries.csv").exists());
}
