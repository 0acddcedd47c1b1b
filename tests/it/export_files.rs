//! The files `pdimpact run` writes: `final.vtu` (well-formed, node-count arrays, values that round-trip),
//! VTU frames with their `.pvd`, `damage.png` and `delamination.png` (size, pixel colours of a known
//! map, axis labels and interface names in the figure's SVG),
//! `manifest.json`, and `run --from DIR` reproducing a run bit for bit. Runs are tiny (radius 4 mm,
//! 6 µs), so each takes a fraction of a second.

use std::path::Path;
use std::process::Output;

use pdimpact::config::layup::FibreDirection;
use pdimpact::export::maps::delamination_figure;
use pdimpact::export::{damage_figure, write_snapshot_pngs, ColorMap, VTU_ARRAYS};
use pdimpact::snapshot::{Grid, Sample, Snapshot};

use crate::common::pdimpact;
use crate::vtu_reader;
use vtu_reader::{Array, Vtu};

/// A tiny case that already breaks bonds: 591 nodes, 30 steps.
const TINY: [&str; 10] = [
    "--preset",
    "small-plate",
    "--set",
    "geometry.radius_m=0.004",
    "--set",
    "projectile.radius_m=0.002",
    "--set",
    "run.end_time_s=6e-6",
    "--set",
    "projectile.velocity_m_s=150",
];

fn run_ok(args: &[&str]) -> Output {
    let out = pdimpact(args);
    assert!(
        out.status.success(),
        "pdimpact {args:?} failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn tiny_run(dir: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["run", "-q", "--out", dir.to_str().expect("utf-8 path")];
    args.extend(TINY);
    args.extend(extra);
    run_ok(&args)
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("read json")).expect("parse json")
}

/// Columns of damage.csv by name.
fn damage_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).expect("damage.csv");
    let header = r
        .headers()
        .expect("header")
        .iter()
        .map(String::from)
        .collect();
    let rows = r
        .records()
        .map(|rec| rec.expect("row").iter().map(String::from).collect())
        .collect();
    (header, rows)
}

fn column<T: std::str::FromStr>(csv: &(Vec<String>, Vec<Vec<String>>), name: &str) -> Vec<T>
where
    T::Err: std::fmt::Debug,
{
    let i = csv.0.iter().position(|h| h == name).expect("column");
    csv.1
        .iter()
        .map(|r| r[i].parse().expect("number"))
        .collect()
}

/// The values of a VTU array converted to `T` (integers are exact in the reader's `f64`).
fn array_values<T: FromF64>(vtu: &Vtu, name: &str) -> Vec<T> {
    vtu.values(name).iter().map(|&v| T::from_f64(v)).collect()
}

trait FromF64 {
    fn from_f64(v: f64) -> Self;
}
impl FromF64 for f64 {
    fn from_f64(v: f64) -> Self {
        v
    }
}
impl FromF64 for i32 {
    fn from_f64(v: f64) -> Self {
        v as i32
    }
}
impl FromF64 for u8 {
    fn from_f64(v: f64) -> Self {
        v as u8
    }
}

#[test]
fn final_vtu_is_well_formed_with_node_count_arrays_that_round_trip() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("run");
    tiny_run(&out, &[]);
    let summary = json(&out.join("summary.json"));
    let n = summary["nodes"].as_u64().expect("nodes") as usize;
    assert_eq!(n, 591);
    // Binary by default; `--vtu-format ascii` holds the same values.
    let doc = Vtu::read(&out.join("final.vtu"));
    let ascii_out = dir.path().join("ascii");
    tiny_run(&ascii_out, &["--vtu-format", "ascii"]);
    let ascii = Vtu::read(&ascii_out.join("final.vtu"));
    assert_eq!((doc.points, doc.cells), (n, n));
    assert_eq!(doc.point_data_names(), VTU_ARRAYS);
    assert!(doc.arrays.iter().all(|a| a.format == "appended"));
    assert!(ascii.arrays.iter().all(|a| a.format == "ascii"));
    assert_eq!(doc.arrays.len(), ascii.arrays.len());
    // The run's time, as VTK's TimeValue field (issue 19 item 17): 30 steps × dt 2e-7 s (TINY's 6 µs).
    for d in [&doc, &ascii] {
        let t = d.array("TimeValue");
        assert_eq!((t.section.as_str(), t.values.len()), ("FieldData", 1));
        assert!((t.values[0] - 6e-6).abs() < 1e-15, "{}", t.values[0]);
    }
    let nodal = |d: &Vtu| -> Vec<Array> {
        d.arrays
            .iter()
            .filter(|a| a.section != "FieldData")
            .cloned()
            .collect()
    };
    for (b, a) in nodal(&doc).iter().zip(&nodal(&ascii)) {
        assert_eq!(b.values.len(), n * b.components, "{}", b.name);
        assert_eq!((&b.name, &b.vtk_type), (&a.name, &a.vtk_type));
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&b.values), bits(&a.values), "{}", b.name);
    }
    let binary_size = std::fs::metadata(out.join("final.vtu"))
        .expect("size")
        .len();
    let ascii_size = std::fs::metadata(ascii_out.join("final.vtu"))
        .expect("size")
        .len();
    assert!(
        binary_size * 2 < ascii_size,
        "{binary_size} vs {ascii_size}"
    );
    // Values round-trip: the VTU damage is damage.csv's, bit for bit; labels agree.
    let csv = damage_csv(&out.join("damage.csv"));
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let damage: Vec<f64> = array_values(&doc, "damage");
    assert_eq!(bits(&damage), bits(&column::<f64>(&csv, "damage")));
    assert!(
        damage.iter().any(|&d| d > 0.3),
        "the tiny case breaks bonds"
    );
    assert_eq!(
        array_values::<i32>(&doc, "layer"),
        column::<i32>(&csv, "layer")
    );
    assert_eq!(
        array_values::<u8>(&doc, "clamped"),
        column::<u8>(&csv, "clamped")
    );
    let below: Vec<f64> = array_values(&doc, "delamination_below");
    assert_eq!(
        bits(&below),
        bits(&column::<f64>(&csv, "delamination_below"))
    );
    assert!(
        array_values::<f64>(&doc, "ply_angle_deg")
            .iter()
            .all(|a| a.is_nan()),
        "isotropic: no ply angle"
    );
    // Points are the deformed positions: reference (damage.csv) + displacement.
    let points: Vec<f64> = array_values(&doc, "Points");
    let disp: Vec<f64> = array_values(&doc, "displacement");
    let reference = [
        column::<f64>(&csv, "x_m"),
        column::<f64>(&csv, "y_m"),
        column::<f64>(&csv, "z_m"),
    ];
    for (i, (p, u)) in points.chunks(3).zip(disp.chunks(3)).enumerate() {
        let x0 = reference.iter().map(|axis| axis[i]);
        for ((p, u), x0) in p.iter().zip(u).zip(x0) {
            assert!((p - (x0 + u)).abs() <= 1e-15, "node {i}: {p} vs {x0} + {u}");
        }
    }
    let clamped = column::<u8>(&csv, "clamped");
    let velocity: Vec<f64> = array_values(&doc, "velocity");
    for i in (0..n).filter(|&i| clamped[i] == 1) {
        assert_eq!(
            &velocity[3 * i..3 * i + 3],
            &[0.0, 0.0, 0.0],
            "clamped node {i} does not move"
        );
    }
}

#[test]
fn export_every_us_writes_frames_listed_in_the_pvd() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("run");
    let stdout = tiny_run(&out, &["--export-every-us", "2", "--no-vtu"]).stdout;
    assert!(String::from_utf8_lossy(&stdout).contains("wrote 4 VTU frames every 10 steps"));
    assert!(!out.join("final.vtu").exists(), "--no-vtu");
    let pvd = std::fs::read_to_string(out.join("run.pvd")).expect("run.pvd");
    let doc = roxmltree::Document::parse(&pvd).expect("well-formed pvd");
    let sets: Vec<(f64, String)> = doc
        .descendants()
        .filter(|x| x.has_tag_name("DataSet"))
        .map(|x| {
            (
                x.attribute("timestep").expect("t").parse().expect("time"),
                x.attribute("file").expect("file").to_string(),
            )
        })
        .collect();
    // Shortest form without the binary noise of step × dt (10 × 2e-7 s is 1.9999999999999998e-6).
    for t in ["0.0", "2e-6", "4e-6", "6e-6"] {
        assert!(pvd.contains(&format!(r#"timestep="{t}""#)), "{pvd}");
    }
    let files: Vec<&str> = sets.iter().map(|(_, f)| f.as_str()).collect();
    assert_eq!(
        files,
        [
            "vtu/step-000000.vtu",
            "vtu/step-000010.vtu",
            "vtu/step-000020.vtu",
            "vtu/step-000030.vtu"
        ]
    );
    for (i, (t, file)) in sets.iter().enumerate() {
        assert!((t - i as f64 * 2e-6).abs() < 1e-12, "{t}");
        let frame = Vtu::read(&out.join(file));
        assert_eq!(array_values::<f64>(&frame, "damage").len(), 591);
    }
    let first = Vtu::read(&out.join("vtu/step-000000.vtu"));
    assert!(
        array_values::<f64>(&first, "damage")
            .iter()
            .all(|&d| d == 0.0),
        "no damage at t = 0"
    );
}

/// A snapshot of a 4 × 3 plate whose every value is known.
fn known_snapshot() -> Snapshot {
    let mut top = Grid::empty(4, 3, 1e-3, 1e-3);
    top.values = vec![
        0.0,
        0.25,
        0.5,
        0.75,
        1.0,
        f32::NAN,
        0.1,
        0.2,
        0.3,
        0.4,
        0.6,
        0.9,
    ];
    let mut bottom = top.clone();
    bottom.values.reverse();
    let mut edge = Grid::empty(10, 2, 1e-3, 1e-3);
    edge.values = (0..20).map(|i| i as f32 / 19.0).collect();
    let current = Sample::default();
    Snapshot {
        run_id: 1,
        step: 10,
        time_s: 2e-6,
        end_time_s: 6e-6,
        dt_s: 2e-7,
        finished: false,
        current,
        history: vec![current],
        top,
        bottom,
        edge,
        cross_section: Grid::empty(4, 3, 1e-3, 1e-3),
        delamination: Vec::new(),
        delamination_mm2: Vec::new(),
    }
}

fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(path).expect("open png"),
    ));
    let mut reader = decoder.read_info().expect("png header");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("frame");
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

#[test]
fn damage_png_has_the_figure_size_and_the_colour_map_colours() {
    let s = known_snapshot();
    let figure = damage_figure(&s, "known", &[]);
    let img = figure.to_image().expect("rasterises");
    let places = &figure.placements;
    assert_eq!(places.len(), 3, "top, bottom, edge");
    let dir = tempfile::tempdir().expect("tempdir");
    let written = write_snapshot_pngs(dir.path(), &s, "known", &[]).expect("write pngs");
    assert_eq!(
        written,
        [dir.path().join("damage.png")],
        "no delamination.png for an isotropic plate"
    );
    let (w, h, pixels) = decode(&written[0]);
    assert_eq!((w, h), (img.width, img.height));
    assert_eq!((w, h), (figure.width, figure.height), "the SVG's own size");
    assert_eq!(pixels, img.pixels);
    let pixel = |x: u32, y: u32| {
        let i = ((y * w + x) * 3) as usize;
        [pixels[i], pixels[i + 1], pixels[i + 2]]
    };
    for (grid, place) in [
        (&s.top, places[0]),
        (&s.bottom, places[1]),
        (&s.edge, places[2]),
    ] {
        assert_eq!(
            (place.cols as usize, place.rows as usize),
            (grid.width, grid.height)
        );
        for row in 0..grid.height {
            for col in 0..grid.width {
                let v = grid.values[row * grid.width + col];
                let (x, y) = place.cell_pixel(col as u32, row as u32);
                let expected = if v.is_nan() {
                    [255, 255, 255]
                } else {
                    ColorMap::Damage.rgb(f64::from(v))
                };
                // Both corners of the cell's block: nearest-neighbour scaling keeps it one colour.
                assert_eq!(pixel(x, y), expected, "cell ({col}, {row}) = {v}");
                assert_eq!(
                    pixel(x + place.cell_w - 1, y + place.cell_h - 1),
                    expected,
                    "cell ({col}, {row}) = {v}"
                );
            }
        }
    }
    // Known corners: top-left of the top map is row 2 col 0 (0.3); bottom-right is row 0 col 3 (0.75).
    let (x, y) = places[0].cell_pixel(0, 2);
    assert_eq!(pixel(x, y), ColorMap::Damage.rgb(0.3));
    assert_eq!((x, y + places[0].cell_h * 2), places[0].cell_pixel(0, 0));
    // The thin edge ring is stretched across rows, the faces are square.
    assert_eq!(places[0].cell_w, places[0].cell_h);
    assert!(places[2].cell_h > places[2].cell_w);
}

#[test]
fn damage_figure_has_axes_in_mm_degrees_and_says_how_the_faces_are_seen() {
    let s = known_snapshot();
    let svg = damage_figure(&s, "known", &[]).svg;
    for label in [
        ">x (mm)<",
        ">y (mm)<",
        ">z (mm)<",
        ">θ (°) from +x towards +y<",
        ">Top face (impacted), seen from above<",
        ">Bottom face, seen from above (through the plate)<",
        "font-family=\"DejaVu Sans Mono\"",
    ] {
        assert!(svg.contains(label), "{label} in the SVG");
    }
    // The 4 × 3 face (1 mm cells, centres at 0..3 mm) is 32 px wide at 8 px per cell: ticks are at
    // least 48 px apart, so 0 is its only tick. The edge ring's 10 bins (80 px) span 0..360°, ticked
    // every 180°.
    for tick in [">0<", ">180<", ">360<"] {
        assert!(svg.contains(tick), "tick {tick}");
    }
    assert!(
        !svg.contains("0° fibre direction"),
        "no fibres on an isotropic plate"
    );
}

#[test]
fn laminate_snapshots_also_get_delamination_png_with_interfaces_named_by_ply_angles() {
    use FibreDirection::{Deg0, Minus45, Plus45};
    let mut s = known_snapshot();
    s.delamination = vec![s.top.clone(), s.bottom.clone()];
    s.delamination_mm2 = vec![1.0, 2.0];
    let plies = [Plus45, Minus45, Deg0];
    let dir = tempfile::tempdir().expect("tempdir");
    let written = write_snapshot_pngs(dir.path(), &s, "lam", &plies).expect("write pngs");
    assert_eq!(written.len(), 2);
    let figure = delamination_figure(&s, "lam", &plies).expect("a laminate");
    let (w, h, _) = decode(&dir.path().join("delamination.png"));
    assert_eq!((w, h), (figure.width, figure.height));
    assert!(w > 100 && h > 100, "{w} × {h}");
    for text in [
        ">+45|−45 (plies 1|2): 1.00 mm²<",
        ">−45|0 (plies 2|3): 2.00 mm²<",
        "interfaces bottom first",
        "0° fibre direction (+x)",
    ] {
        assert!(figure.svg.contains(text), "{text} in the SVG");
    }
    let damage = damage_figure(&s, "lam", &plies).svg;
    assert!(damage.contains("0° fibre direction (+x)"));
    assert!(damage.contains("plies bottom (1) to top (3): +45/−45/0"));
}

#[test]
fn run_writes_damage_png_and_a_complete_manifest() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("run");
    tiny_run(&out, &[]);
    let (w, h, _) = decode(&out.join("damage.png"));
    assert!(w > 200 && h > 150, "{w} × {h}");
    let m = json(&out.join("manifest.json"));
    assert_eq!(m["format"], "pdimpact-manifest/1");
    assert_eq!(m["program"]["version"], env!("CARGO_PKG_VERSION"));
    let commit = m["program"]["git_commit"].as_str().expect("commit");
    assert!(
        commit == "unknown"
            || commit
                .trim_end_matches("-dirty")
                .chars()
                .all(|c| c.is_ascii_hexdigit()),
        "{commit}"
    );
    assert_eq!(m["case"]["name"], "small-plate");
    assert_eq!(m["preset"]["geometry"]["radius_m"], 0.004);
    assert_eq!(
        m["preset"]["run"]["end_time_s"], 6e-6,
        "defaults are resolved"
    );
    assert_eq!(
        m["preset"]["geometry"]["clamp_width_m"], 0.0015,
        "defaults are resolved"
    );
    assert_eq!(m["constants"]["kind"], "isotropic");
    assert!(m["constants"]["micromodulus"].as_f64().expect("c") > 1e21);
    assert_eq!(m["time_step"]["dt_s"], 2e-7);
    assert!(m["time_step"]["dt_crit_s"].as_f64().expect("dt_crit") > 2e-7);
    assert!(m["run"]["wall_time_s"].as_f64().expect("wall") > 0.0);
    assert_eq!(m["run"]["steps"], 30);
    assert!(m["preset_toml"]
        .as_str()
        .expect("toml")
        .contains("radius_m = 0.004"));
    let files: Vec<&str> = m["files"]
        .as_array()
        .expect("files")
        .iter()
        .map(|f| f.as_str().expect("name"))
        .collect();
    for f in &files {
        assert!(out.join(f).is_file(), "{f}");
    }
    assert_eq!(files.last(), Some(&"summary.json"));
}

/// summary.json without the fields that measure the machine rather than the physics.
fn physics(summary: &Path) -> serde_json::Value {
    let mut v = json(summary);
    let o = v.as_object_mut().expect("object");
    for k in ["wall_time_s", "bond_updates_per_s", "threads"] {
        assert!(o.remove(k).is_some(), "{k}");
    }
    v
}

#[test]
fn from_reproduces_a_run_bit_for_bit() {
    let dir = tempfile::tempdir().expect("tempdir");
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    tiny_run(&a, &["--threads", "2"]);
    let b_str = b.to_str().expect("utf-8");
    run_ok(&[
        "run",
        "-q",
        "--threads",
        "1",
        "--from",
        a.to_str().expect("utf-8"),
        "--out",
        b_str,
    ]);
    let (da, db) = (
        std::fs::read(a.join("damage.csv")).expect("a"),
        std::fs::read(b.join("damage.csv")).expect("b"),
    );
    assert_eq!(da, db, "damage.csv differs");
    assert_eq!(
        physics(&a.join("summary.json")),
        physics(&b.join("summary.json"))
    );
    assert_eq!(
        std::fs::read(a.join("timeseries.csv")).expect("a"),
        std::fs::read(b.join("timeseries.csv")).expect("b")
    );
    let (ma, mb) = (
        json(&a.join("manifest.json")),
        json(&b.join("manifest.json")),
    );
    assert_eq!(ma["preset"], mb["preset"]);
    assert_eq!(ma["preset_toml"], mb["preset_toml"]);
    // With --set, --from makes a variation of the recorded case.
    let c = dir.path().join("c");
    run_ok(&[
        "run",
        "-q",
        "--from",
        a.to_str().expect("utf-8"),
        "--set",
        "projectile.velocity_m_s=100",
        "--out",
        c.to_str().expect("utf-8"),
    ]);
    assert_eq!(json(&c.join("summary.json"))["projectile"]["v0_m_s"], 100.0);
}

#[test]
fn bad_input_exits_2_and_writes_nothing() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("never");
    let o = out.to_str().expect("utf-8");
    let nowhere = dir.path().join("nowhere");
    let cases: [&[&str]; 5] = [
        &[
            "run",
            "--preset",
            "small-plate",
            "--set",
            "projectile.velocity_m_s=-5",
            "--out",
            o,
        ],
        &[
            "run",
            "--preset",
            "small-plate",
            "--set",
            "run.dt_s=1e-6",
            "--out",
            o,
        ],
        &[
            "run",
            "--preset",
            "small-plate",
            "--export-every-us",
            "0.01",
            "--out",
            o,
        ],
        &[
            "run",
            "--from",
            nowhere.to_str().expect("utf-8"),
            "--out",
            o,
        ],
        &["run", "--preset", "small-plate", "--export-every-us", "2"],
    ];
    for args in cases {
        let r = pdimpact(args);
        assert_eq!(
            r.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&r.stderr)
        );
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
    let r = pdimpact(&["run", "--from", "/nonexistent-dir", "--out", o]);
    assert!(String::from_utf8_lossy(&r.stderr).contains("--from /nonexistent-dir"));
    let r = pdimpact(&[
        "run",
        "--preset",
        "small-plate",
        "--export-every-us",
        "0.01",
        "--out",
        o,
    ]);
    assert!(String::from_utf8_lossy(&r.stderr).contains("--export-every-us 0.01"));
}

/// Decodes a PNG and returns its size, checking it is 8-bit RGB.
fn png_size(path: &Path) -> (u32, u32) {
    let (w, h, _) = decode(path);
    (w, h)
}

#[test]
fn explorer_export_of_a_laminate_writes_every_map_through_the_svg_pipeline() {
    use pdimpact::runner::{Command as RunnerCommand, Runner};
    use pdimpact::tui::app::ExportJob;
    use pdimpact::tui::export::write_export;
    use std::time::{Duration, Instant, UNIX_EPOCH};

    // The (±45/0)s laminate cut down to a 4 mm radius: six plies, so five interfaces.
    let overrides: Vec<String> = [
        "geometry.radius_m=0.004",
        "projectile.radius_m=0.002",
        "run.end_time_s=1e-2",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let scenario = pdimpact::config::load_sets("lam45-100", &overrides).expect("preset");
    let runner = Runner::start(scenario, 1, Some(1)).expect("spawn");
    let deadline = Instant::now() + Duration::from_secs(20);
    while Instant::now() < deadline {
        let step = runner
            .updates()
            .recv_timeout(Duration::from_millis(50))
            .ok()
            .and_then(|u| u.snapshot.map(|s| s.step));
        if step.is_some_and(|s| s > 2) {
            break;
        }
    }
    runner.send(RunnerCommand::Pause);
    runner.send(RunnerCommand::Report);
    let report = runner
        .reports()
        .recv_timeout(Duration::from_secs(20))
        .expect("an answer")
        .expect("a report");
    assert_eq!(report.snapshot.delamination.len(), 5);
    let dir = tempfile::tempdir().expect("tempdir");
    let job = ExportJob {
        name: "lam".to_owned(),
        parts: vec![(String::new(), report)],
        past: None,
    };
    let folder = write_export(
        dir.path(),
        &job,
        UNIX_EPOCH,
        &std::sync::atomic::AtomicBool::new(false),
    )
    .expect("export");
    for file in [
        "faces.png",
        "edge.png",
        "cross-section.png",
        "delamination.png",
    ] {
        let (w, h) = png_size(&folder.join(file));
        assert!(w > 100 && h > 50, "{file}: {w} × {h}");
    }
    // Five interfaces in rows of three: one row of five panels would be over three times as wide as
    // it is tall.
    let (w, h) = png_size(&folder.join("delamination.png"));
    assert!(w < 3 * h, "wrapped into two rows: {w} × {h}");
}
