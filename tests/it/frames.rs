//! `frames.bin` (src/export/frames.rs, docs/FRAMES.md): a round trip gives bit-identical grids and the
//! same samples; a truncated, damaged or other-version file gets an error naming it; `run` writes the
//! file with one frame per time-series row, and `--no-frames` leaves it out.

use std::path::Path;

use pdimpact::batch::sample_due;
use pdimpact::config::{self, Scenario};
use pdimpact::export::frames::{write_frames, FramesWriter, KEY_EVERY};
use pdimpact::export::{Frames, FramesError, FRAMES_FILE};
use pdimpact::sim::{observe, Simulation};
use pdimpact::snapshot::{Grid, Snapshot};

use crate::common::{pdimpact, run_tiny, TINY};

/// A small laminate (radius 4 mm, 6 plies, so 5 delamination maps) hit hard enough to break bonds
/// within 4 µs; sampled every 4 steps, so 21 frames: more than one key-frame group ([`KEY_EVERY`] = 16).
fn laminate() -> Scenario {
    let sets: Vec<String> = [
        "geometry.radius_m=0.004",
        "projectile.radius_m=0.002",
        "projectile.velocity_m_s=200",
        "run.end_time_s=4e-6",
        "run.sample_every_steps=4",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    config::load_sets("lam45-100", &sets).expect("preset")
}

/// Every snapshot the run would publish at its sample steps, and the writer fed through `push_sim`.
fn run_with_frames(scenario: &Scenario) -> (Vec<Snapshot>, FramesWriter, Simulation) {
    let mut sim = Simulation::new(scenario, Some(2)).expect("build");
    let mut history = vec![observe::sample(&sim)];
    let mut snaps = vec![observe::snapshot(&sim, 0, &history)];
    let mut writer = FramesWriter::new();
    writer.push_sim(&sim).expect("push");
    while !sim.is_finished() {
        sim.step().expect("step");
        if sample_due(&sim) {
            history.push(observe::sample(&sim));
            snaps.push(observe::snapshot(&sim, 0, &history));
            writer.push_sim(&sim).expect("push");
        }
    }
    (snaps, writer, sim)
}

fn same_bits(a: &Grid, b: &Grid, what: &str) {
    assert_eq!((a.width, a.height), (b.width, b.height), "{what}: size");
    assert_eq!(
        (a.cell_width_m, a.cell_height_m, a.origin_x, a.origin_y),
        (b.cell_width_m, b.cell_height_m, b.origin_x, b.origin_y),
        "{what}: placement"
    );
    let bits = |g: &Grid| g.values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert!(bits(a) == bits(b), "{what}: values differ");
}

fn same_snapshot(got: &Snapshot, want: &Snapshot, i: usize) {
    assert_eq!(
        (got.step, got.time_s, got.finished),
        (want.step, want.time_s, want.finished),
        "frame {i}"
    );
    assert_eq!((got.end_time_s, got.dt_s), (want.end_time_s, want.dt_s));
    assert_eq!(got.current, want.current, "frame {i}: sample");
    assert_eq!(got.history, want.history, "frame {i}: history");
    same_bits(&got.top, &want.top, "top");
    same_bits(&got.bottom, &want.bottom, "bottom");
    same_bits(&got.edge, &want.edge, "edge");
    same_bits(&got.cross_section, &want.cross_section, "cross-section");
    assert_eq!(got.delamination.len(), want.delamination.len());
    for (k, (g, w)) in got.delamination.iter().zip(&want.delamination).enumerate() {
        same_bits(g, w, &format!("frame {i} delamination {k}"));
    }
    assert_eq!(got.delamination_mm2, want.delamination_mm2);
}

#[test]
fn a_round_trip_gives_bit_identical_grids_and_the_same_samples() {
    let (snaps, mut writer, sim) = run_with_frames(&laminate());
    assert!(snaps.len() > KEY_EVERY, "{} frames", snaps.len());
    let last = snaps.last().expect("frames");
    assert!(last.finished);
    assert!(last.top.max_finite() > 0.0, "the case breaks bonds");
    assert_eq!(last.delamination.len(), 5, "6 plies, 5 interfaces");
    assert!(
        last.top.values.iter().any(|v| v.is_nan()),
        "cells outside the plate are NaN"
    );
    let history = last.history.clone();
    let bytes = writer
        .finish(&history, sim.end_time_s(), sim.dt_s())
        .expect("finish");
    // The same file from the snapshots (the explorer's path) as from the simulation (the run's path).
    let mut from_snaps = FramesWriter::new();
    for s in &snaps {
        from_snaps.push_snapshot(s).expect("push");
    }
    assert!(
        from_snaps
            .finish(&history, sim.end_time_s(), sim.dt_s())
            .expect("finish")
            == bytes
    );

    let dir = tempfile::tempdir().expect("tempdir");
    write_frames(dir.path(), &bytes).expect("write");
    let frames = Frames::open(dir.path()).expect("open");
    assert_eq!(frames.len(), snaps.len());
    let times: Vec<f64> = snaps.iter().map(|s| s.time_s).collect();
    assert_eq!(frames.times_s(), &times[..]);
    // Every frame, in an order that crosses key frames both ways.
    let mut order: Vec<usize> = (0..snaps.len()).rev().collect();
    order.extend(0..snaps.len());
    for i in order {
        same_snapshot(&frames.snapshot(i).expect("frame"), &snaps[i], i);
    }
    // One pass in order gives the same frames.
    let mut n = 0;
    for (i, got) in frames.iter().enumerate() {
        same_snapshot(&got.expect("frame"), &snaps[i], i);
        n += 1;
    }
    assert_eq!(n, snaps.len());
    // So does the owning iterator (the Python package's), which outlives the reader it came from.
    let owned = frames.clone().into_iter_owned();
    let mut n = 0;
    for (i, got) in owned.enumerate() {
        same_snapshot(&got.expect("frame"), &snaps[i], i);
        n += 1;
    }
    assert_eq!(n, snaps.len());
    let past = frames.snapshot(snaps.len()).expect_err("one past the end");
    assert!(
        past.to_string().contains(&format!(
            "no frame {}: the file holds {}",
            snaps.len(),
            snaps.len()
        )),
        "{past}"
    );
}

#[test]
fn a_sample_list_that_does_not_match_the_frames_is_refused() {
    let (snaps, mut writer, sim) = run_with_frames(&laminate());
    let mut history = snaps.last().expect("frames").history.clone();
    history.pop();
    let e = writer
        .finish(&history, sim.end_time_s(), sim.dt_s())
        .expect_err("one sample short");
    assert!(e.to_string().contains("samples for"), "{e}");
}

/// A file written by a tiny `run`, as bytes.
fn tiny_frames(dir: &Path) -> Vec<u8> {
    let mut args = vec![
        "run",
        "-q",
        "--no-vtu",
        "--out",
        dir.to_str().expect("utf-8"),
    ];
    args.extend(TINY);
    let out = pdimpact(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::read(dir.join(FRAMES_FILE)).expect("frames.bin")
}

fn open_bytes(bytes: Vec<u8>) -> FramesError {
    Frames::from_bytes(Path::new("some/run/frames.bin"), bytes).expect_err("refused")
}

#[test]
fn run_writes_one_frame_per_time_series_row_and_no_frames_leaves_it_out() {
    let dir = tempfile::tempdir().expect("tempdir");
    let run = dir.path().join("run");
    tiny_frames(&run);
    let frames = Frames::open(&run).expect("open");
    let csv = std::fs::read_to_string(run.join("timeseries.csv")).expect("csv");
    let rows: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().expect("t").parse().expect("t_s"))
        .collect();
    assert_eq!(frames.len(), rows.len());
    for (t, r) in frames.times_s().iter().zip(&rows) {
        assert!((t - r).abs() <= 1e-12 * r.abs().max(1e-9), "{t} vs {r}");
    }
    let last = frames.snapshot(frames.len() - 1).expect("last frame");
    assert!(last.finished);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).expect("summary"))
            .expect("json");
    assert_eq!(
        last.current.damage.top_area_mm2,
        summary["damage"]["top_area_mm2"]
            .as_f64()
            .expect("top area"),
        "the last frame's sample is the run's final state"
    );
    let manifest = std::fs::read_to_string(run.join("manifest.json")).expect("manifest");
    assert!(
        manifest.contains("\"frames.bin\""),
        "listed in manifest.json"
    );

    let plain = dir.path().join("plain");
    let out = run_tiny(&plain, &["--no-frames"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(plain.join("summary.json").exists());
    assert!(!plain.join(FRAMES_FILE).exists(), "--no-frames writes none");
    let e = Frames::open(&plain).expect_err("no file");
    assert!(e.to_string().contains("plain/frames.bin"), "{e}");
}

#[test]
fn truncated_damaged_and_other_version_files_get_clear_errors() {
    let dir = tempfile::tempdir().expect("tempdir");
    let bytes = tiny_frames(&dir.path().join("run"));
    assert!(Frames::from_bytes(Path::new("x"), bytes.clone()).is_ok());

    for cut in [bytes.len() - 1, bytes.len() / 2, 20, 10, 0] {
        let e = open_bytes(bytes[..cut].to_vec()).to_string();
        assert!(e.starts_with("some/run/frames.bin: "), "{e}");
        assert!(
            e.contains("truncated") || e.contains("not a pdimpact frames file"),
            "cut at {cut}: {e}"
        );
    }
    let mut other = bytes.clone();
    other[8..12].copy_from_slice(&2u32.to_le_bytes());
    let e = open_bytes(other).to_string();
    assert!(
        e.contains("version 2") && e.contains("reads version 1"),
        "{e}"
    );

    let mut magic = bytes.clone();
    magic[0] = b'X';
    assert!(open_bytes(magic)
        .to_string()
        .contains("not a pdimpact frames file"));

    // A flipped byte in the compressed grids, just before the end marker (the last frame's record):
    // the file opens (the table is intact), and reading that frame names it as damaged.
    let mut damaged = bytes.clone();
    let at = damaged.len() - 8 - 3;
    damaged[at] ^= 0x5a;
    let frames = Frames::from_bytes(Path::new("some/run/frames.bin"), damaged).expect("opens");
    let last = frames.len() - 1;
    let e = frames.snapshot(last).expect_err("damaged").to_string();
    assert!(e.contains(&format!("frame {last} is damaged")), "{e}");
    assert!(frames.snapshot(0).is_ok(), "the other frames still read");
    assert!(frames.iter().any(|f| f.is_err()));

    // Issue 19 item 7: a padded file was called "truncated"; now it says what is wrong.
    let mut padded = bytes.clone();
    padded.extend_from_slice(&[0; 4096]);
    let e = open_bytes(padded).to_string();
    assert!(e.contains("4096 bytes follow the end marker"), "{e}");
}

#[test]
fn sweep_points_get_frames_unless_no_frames() {
    let dir = tempfile::tempdir().expect("tempdir");
    let sweep = |out: &Path, extra: &[&str]| {
        let mut args = vec![
            "sweep",
            "-q",
            "--jobs",
            "1",
            "--velocities",
            "80,120",
            "--out",
            out.to_str().expect("utf-8"),
            "--preset",
            "small-plate",
            "--set",
            "geometry.radius_m=0.004",
            "--set",
            "run.end_time_s=2e-6",
            "--no-vtu",
        ];
        args.extend(extra);
        let out = pdimpact(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    let with = dir.path().join("with");
    sweep(&with, &[]);
    let without = dir.path().join("without");
    sweep(&without, &["--no-frames"]);
    let points = |root: &Path| {
        let mut p: Vec<_> = std::fs::read_dir(root)
            .expect("ls")
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.join("summary.json").exists())
            .collect();
        p.sort();
        p
    };
    assert_eq!(points(&with).len(), 2);
    for p in points(&with) {
        let frames = Frames::open(&p).expect("each point has frames");
        assert!(frames.snapshot(frames.len() - 1).expect("last").finished);
    }
    assert_eq!(points(&without).len(), 2);
    for p in points(&without) {
        assert!(!p.join(FRAMES_FILE).exists(), "{}", p.display());
    }
}

/// Issue 19 item 7: `view` read the whole `frames.bin` into memory (a 2 GB file reached 1.78 GB). Now
/// only the header and the frame table are read: a 2 GB sparse file (no disk used) of a valid file
/// padded at its end is refused at once with a message saying it is padded, and a valid file's frames
/// are read from disk one at a time. A FIFO or a device is refused without being opened for reading
/// (which would block, or never end).
#[test]
fn large_padded_and_non_regular_files_are_refused_without_reading_them_whole() {
    let dir = tempfile::tempdir().expect("tempdir");
    let run = dir.path().join("run");
    let bytes = tiny_frames(&run);
    let big = dir.path().join("big");
    std::fs::create_dir(&big).expect("mkdir");
    let file = std::fs::File::create(big.join(FRAMES_FILE)).expect("create");
    std::io::Write::write_all(&mut &file, &bytes).expect("write");
    file.set_len(2 << 30).expect("sparse 2 GB");
    let e = Frames::open(&big).expect_err("padded").to_string();
    assert!(
        e.contains("follow the end marker") && e.contains("big/frames.bin"),
        "{e}"
    );

    #[cfg(unix)]
    {
        let fifo = dir.path().join("fifo");
        std::fs::create_dir(&fifo).expect("mkdir");
        let path = fifo.join(FRAMES_FILE);
        let c = std::ffi::CString::new(path.to_str().expect("utf-8")).expect("c path");
        // SAFETY: a valid NUL-terminated path; mkfifo only creates the node.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        let e = Frames::open(&fifo).expect_err("a FIFO").to_string();
        assert!(e.contains("not a regular file"), "{e}");
        let dev = dir.path().join("dev");
        std::fs::create_dir(&dev).expect("mkdir");
        std::os::unix::fs::symlink("/dev/zero", dev.join(FRAMES_FILE)).expect("symlink");
        let e = Frames::open(&dev).expect_err("/dev/zero").to_string();
        assert!(e.contains("not a regular file"), "{e}");
    }
}
