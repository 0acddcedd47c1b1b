//! `tools/paraview_damage.py` and docs/PARAVIEW.md rely on what a run folder holds: `run.pvd` listing the
//! frames of `--export-every-us`, `final.vtu`, one vertex cell per node, and the point arrays they name
//! (`damage`, `displacement`, `layer`). ParaView itself is not needed for this check (the script was tried
//! with Debian's pvpython 5.11; see docs/PARAVIEW.md), so it runs in every `cargo test`.

use crate::common::run_tiny;
use crate::vtu_reader::Vtu;

/// The point arrays a ParaView script names as `["POINTS", "NAME"]` or `("POINTS", "NAME")`.
fn arrays_named(script: &str) -> Vec<String> {
    let mut names = Vec::new();
    let mut rest = script;
    while let Some(i) = rest.find("\"POINTS\", \"") {
        rest = &rest[i + "\"POINTS\", \"".len()..];
        let end = rest.find('"').expect("a closing quote");
        names.push(rest[..end].to_string());
    }
    names.sort();
    names.dedup();
    names
}

#[test]
fn a_run_folder_holds_what_the_paraview_script_reads() {
    let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let script = std::fs::read_to_string(repo.join("tools/paraview_damage.py")).expect("script");
    let guide = std::fs::read_to_string(repo.join("docs/PARAVIEW.md")).expect("guide");
    let names = arrays_named(&script);
    assert_eq!(names, ["damage", "displacement", "layer"], "{names:?}");
    for name in &names {
        assert!(
            guide.contains(&format!("`{name}`")),
            "docs/PARAVIEW.md does not name {name}"
        );
    }

    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("run");
    let r = run_tiny(&out, &["--export-every-us", "2"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let pvd = std::fs::read_to_string(out.join("run.pvd")).expect("run.pvd");
    let frames: Vec<&str> = pvd
        .split("file=\"")
        .skip(1)
        .map(|s| s.split('"').next().expect("file name"))
        .collect();
    assert!(frames.len() >= 3, "{pvd}");
    for file in frames
        .iter()
        .map(|f| out.join(f))
        .chain([out.join("final.vtu")])
    {
        let vtu = Vtu::read(&file);
        assert_eq!(
            vtu.cells,
            vtu.points,
            "{}: one vertex cell per node",
            file.display()
        );
        let present = vtu.point_data_names();
        for name in &names {
            assert!(
                present.contains(&name.as_str()),
                "{}: no point array {name}",
                file.display()
            );
        }
        // `layer` thresholds the plies: whole numbers from 0 (bottom face) up.
        let layers = vtu.values("layer");
        assert!(layers.iter().all(|l| l.fract() == 0.0 && *l >= 0.0));
        assert_eq!(layers.iter().cloned().fold(f64::INFINITY, f64::min), 0.0);
        assert_eq!(vtu.array("displacement").components, 3);
    }
}
