//! Issue 19 item 19: `damage.csv`'s `ply_angle_deg` is a number on every row (NaN where there is no
//! fibre), the same values as the VTU's array, so `numpy.loadtxt` reads the whole table.

use pdimpact::export::{write_vtu_for, VtuFormat};
use pdimpact::report::write_damage;
use pdimpact::sim::Simulation;

use crate::vtu_reader::Vtu;

/// The `ply_angle_deg` column of `damage.csv` and the VTU array of the same run, both as numbers.
fn columns(overrides: &[&str]) -> (Vec<String>, Vec<f64>, Vec<f64>) {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let scenario = pdimpact::config::load_sets("small-plate", &overrides).expect("preset");
    let sim = Simulation::new(&scenario, Some(1)).expect("build");
    let dir = tempfile::tempdir().unwrap();
    write_damage(&dir.path().join("damage.csv"), &sim).unwrap();
    write_vtu_for(&dir.path().join("final.vtu"), &sim, VtuFormat::Ascii).unwrap();
    let text = std::fs::read_to_string(dir.path().join("damage.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header
        .iter()
        .position(|h| *h == "ply_angle_deg")
        .expect("column");
    let mut cells = Vec::new();
    let mut csv = Vec::new();
    for line in lines {
        let row: Vec<&str> = line.split(',').collect();
        assert_eq!(row.len(), header.len(), "{line}");
        // Every cell is a number, as numpy.loadtxt needs (Rust's parser accepts what it does).
        for c in &row {
            c.parse::<f64>()
                .unwrap_or_else(|e| panic!("{c:?} in {line}: {e}"));
        }
        cells.push(row[col].to_string());
        csv.push(row[col].parse().unwrap());
    }
    let vtu = Vtu::read(&dir.path().join("final.vtu"));
    (cells, csv, vtu.values("ply_angle_deg").to_vec())
}

#[test]
fn isotropic_plates_write_nan_in_both_files() {
    let (cells, csv, vtu) = columns(&[]);
    assert!(!cells.is_empty());
    assert!(cells.iter().all(|c| c == "NaN"), "{:?}", &cells[..3]);
    assert_eq!(csv.len(), vtu.len());
    assert!(vtu.iter().all(|a| a.is_nan()));
}

#[test]
fn laminates_write_the_ply_angle_in_both_files() {
    // A laminate needs a shorter step than the epoxy plate (its Δt_crit is 1.6e-7 s here).
    let (_, csv, vtu) = columns(&[
        "material.kind=laminate",
        "material.layup=[0/90/45]",
        "run.dt_s=1e-7",
    ]);
    assert!(csv.iter().all(|a| a.is_finite()));
    assert_eq!(csv, vtu);
}
