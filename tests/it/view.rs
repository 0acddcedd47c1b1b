//! `pdimpact view`: the folders it recognises (real sweep, compare, ballistic-limit and paper
//! folders written by the binary on the small plate), the browser's navigation as pure state, insta
//! snapshots of its screens at 80×24 and 200×60, bad folders (exit 2 with what is missing), and that
//! viewing writes nothing into the folder.

use std::collections::BTreeMap;
use std::hash::{DefaultHasher, Hash, Hasher};
use std::path::{Path, PathBuf};

use ratatui::backend::TestBackend;
use ratatui::Terminal;

use pdimpact::cli::view::{self, last_frame, Opened};
use pdimpact::tui::browse::keys::Action;
use pdimpact::tui::browse::{self, render, Browser, Effect, Listing, Open, Screen};
use pdimpact::tui::theme::{ColorDepth, Glyphs, Theme};

use super::common::pdimpact;

/// Runs the binary and checks it succeeded.
fn ok(args: &[&str]) {
    let out = pdimpact(args);
    assert!(
        out.status.success(),
        "pdimpact {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A velocity sweep of the small plate: 40, 60, 80, 100 m/s (20 µs each, a fraction of a second).
fn sweep(root: &Path) -> PathBuf {
    let out = root.join("sweep");
    let o = out.to_str().expect("utf-8");
    ok(&[
        "sweep",
        "-p",
        "small-plate",
        "--velocities",
        "40:100:20",
        "-q",
        "--out",
        o,
    ]);
    out
}

/// `compare` of the small plate with rate-dependent (A) and PMB (B) bonds at its 100 m/s.
fn compare(root: &Path) -> PathBuf {
    let text = std::fs::read_to_string("presets/small-plate.toml").expect("preset");
    let pmb = root.join("small-pmb.toml");
    std::fs::write(
        &pmb,
        text.replace("constitutive = \"rate\"", "constitutive = \"pmb\""),
    )
    .expect("write");
    let out = root.join("compare");
    let o = out.to_str().expect("utf-8");
    ok(&[
        "compare",
        "small-plate",
        pmb.to_str().expect("utf-8"),
        "-q",
        "--out",
        o,
    ]);
    out
}

/// A quick paper scorecard on plates shrunk to R 4 mm and 3 µs runs (19 runs, a few seconds): real
/// files of the real command, not the paper's numbers.
fn scorecard(root: &Path) -> PathBuf {
    let out = root.join("paper");
    let o = out.to_str().expect("utf-8");
    ok(&[
        "paper",
        "--quick",
        "--set",
        "geometry.radius_m=0.004",
        "--set",
        "projectile.radius_m=0.002",
        "--set",
        "run.end_time_s=3e-6",
        "-q",
        "--jobs",
        "2",
        "--out",
        o,
    ]);
    out
}

/// What `view` opens of `dir`, as a table with its folder shown as `shown` (the temporary path
/// would make the snapshots differ from run to run).
fn listing(dir: &Path, shown: &str) -> Listing {
    match view::open(dir, None).expect("opens") {
        Opened::Browse(l) => Listing {
            folder: PathBuf::from(shown),
            ..*l
        },
        Opened::Run(d) => panic!("{} opened as a run", d.display()),
    }
}

/// Carry out effects as the event loop does; returns the runs it was asked to open.
fn execute(b: &mut Browser, effects: Vec<Effect>) -> Vec<PathBuf> {
    let mut opened = Vec::new();
    for e in effects {
        match e {
            Effect::OpenRun(dir) => opened.push(dir),
            Effect::LoadPair { names, dirs } => {
                b.show_pair(browse::load_pair(names, dirs, &last_frame))
            }
            Effect::Suspend => panic!("no test suspends the browser"),
        }
    }
    opened
}

fn press(b: &mut Browser, actions: &[Action]) -> Vec<PathBuf> {
    let mut opened = Vec::new();
    for &a in actions {
        let effects = b.apply(a);
        opened.extend(execute(b, effects));
    }
    opened
}

/// The screen as text.
fn screen(b: &Browser, width: u16, height: u16) -> String {
    let mut terminal = Terminal::new(TestBackend::new(width, height)).expect("terminal");
    terminal.draw(|f| render::draw(f, b)).expect("draw");
    let buf = terminal.backend().buffer().clone();
    let mut out = String::new();
    for y in 0..height {
        for x in 0..width {
            out.push_str(buf[(x, y)].symbol());
        }
        out.push('\n');
    }
    out
}

/// Every file under `dir` (hidden ones too) with its length, modification time and a hash of its
/// bytes, so that any write, touch, new or removed file changes the result.
fn fingerprint(dir: &Path) -> BTreeMap<PathBuf, (u64, std::time::SystemTime, u64)> {
    let mut out = BTreeMap::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).expect("list").flatten() {
            let p = e.path();
            let meta = e.metadata().expect("meta");
            if meta.is_dir() {
                todo.push(p.clone());
            }
            let mut h = DefaultHasher::new();
            if meta.is_file() {
                std::fs::read(&p).expect("read").hash(&mut h);
            }
            out.insert(p, (meta.len(), meta.modified().expect("mtime"), h.finish()));
        }
    }
    out
}

fn theme() -> Theme {
    Theme::new(ColorDepth::TrueColor)
}

#[test]
fn sweep_table_chart_and_two_points_side_by_side() {
    let root = tempfile::tempdir().expect("dir");
    let dir = sweep(root.path());
    let before = fingerprint(root.path());
    let l = listing(&dir, "sweep");
    // One row per point, each opening its own folder; the areas are the points' summary.json values.
    assert_eq!(l.entries.len(), 4);
    assert_eq!(l.entries[3].run_dir(), Some(&dir.join("v100")));
    let chart = l.chart.as_ref().expect("chart");
    assert_eq!(
        chart.entry_x,
        vec![Some(40.0), Some(60.0), Some(80.0), Some(100.0)]
    );
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("v100/summary.json")).expect("read"),
    )
    .expect("json");
    let top = summary["damage"]["top_area_mm2"].as_f64().expect("top");
    assert_eq!(chart.series[0].points[3], (100.0, top));
    assert_eq!(l.entries[3].cells[2], format!("{top:.2}"));

    let mut b = Browser::new(theme(), l.clone());
    insta::assert_snapshot!("sweep_80x24", screen(&b, 80, 24));
    insta::assert_snapshot!("sweep_120x40", screen(&b, 120, 40));
    insta::assert_snapshot!("sweep_200x60", screen(&b, 200, 60));
    // Every column keeps its whole heading at the usual widths (at 120 the chart takes 45 %, and
    // the headings go on two rows: name over unit), and none is dropped.
    for (width, height) in [(80, 24), (120, 40), (200, 60)] {
        let text = screen(&b, width, height);
        let heading: String = text.lines().skip(3).take(2).collect::<Vec<_>>().join("\n");
        for name in [
            "point",
            "v0",
            "top",
            "bottom",
            "edge",
            "v_res",
            "perforated",
            "state",
        ] {
            assert!(
                heading
                    .split(|c: char| !c.is_alphanumeric() && c != '_')
                    .any(|w| w == name),
                "{width}×{height}: no whole {name:?} heading in\n{heading}"
            );
        }
        assert!(
            !text.contains("hidden (too narrow)"),
            "{width}×{height}:\n{text}"
        );
    }
    let mono = Browser::new(
        Theme::new(ColorDepth::NoColor).with_glyphs(Glyphs::Ascii),
        l,
    );
    insta::assert_snapshot!("sweep_80x24_no_colour_ascii", screen(&mono, 80, 24));

    // Enter opens the selected point in the run view.
    assert_eq!(
        press(&mut b, &[Action::Down, Action::Open]),
        vec![dir.join("v060")]
    );
    // Mark v060 and v100, compare: side by side, the slower point first.
    press(
        &mut b,
        &[Action::Mark, Action::End, Action::Mark, Action::Compare],
    );
    let Screen::Pair(p) = b.screen() else {
        panic!("not side by side")
    };
    assert_eq!(p.names, ["v060".to_string(), "v100".to_string()]);
    let [a, c] = [&p.snapshots[0], &p.snapshots[1]].map(|s| s.as_ref().expect("frame"));
    assert_eq!(
        c.current.damage.top_area_mm2, top,
        "the last frame is the summary's state"
    );
    assert!(a.time_s > 0.0);
    insta::assert_snapshot!("sweep_pair_80x24", screen(&b, 80, 24));
    insta::assert_snapshot!("sweep_pair_200x60", screen(&b, 200, 60));
    press(&mut b, &[Action::Back]);
    assert!(b.table().is_some(), "Esc returns to the table");
    assert_eq!(
        before,
        fingerprint(root.path()),
        "viewing wrote into the folder"
    );
}

#[test]
fn compare_folder_opens_side_by_side() {
    let root = tempfile::tempdir().expect("dir");
    let dir = compare(root.path());
    let before = fingerprint(root.path());
    let mut b = Browser::new(theme(), listing(&dir, "compare"));
    let start = b.start();
    execute(&mut b, start);
    let Screen::Pair(p) = b.screen() else {
        panic!("a compare folder opens side by side")
    };
    assert_eq!(p.dirs, [dir.join("small-plate"), dir.join("small-pmb")]);
    insta::assert_snapshot!("compare_80x24", screen(&b, 80, 24));
    insta::assert_snapshot!("compare_200x60", screen(&b, 200, 60));
    press(&mut b, &[Action::Back]);
    insta::assert_snapshot!("compare_table_80x24", screen(&b, 80, 24));
    assert_eq!(
        before,
        fingerprint(root.path()),
        "viewing wrote into the folder"
    );
}

#[test]
fn scorecard_statements_open_their_cases_and_runs() {
    let root = tempfile::tempdir().expect("dir");
    let dir = scorecard(root.path());
    let before = fingerprint(root.path());
    let l = listing(&dir, "paper");
    assert_eq!(l.entries.len(), 15, "one row per statement");
    let mut b = Browser::new(theme(), l);
    insta::assert_snapshot!("scorecard_80x24", screen(&b, 80, 24));
    insta::assert_snapshot!("scorecard_200x60", screen(&b, 200, 60));
    // Statement 13 (PMB vs rate at 60, 100, 140 m/s) names six runs; Enter lists them.
    press(&mut b, &[Action::End, Action::Up, Action::Up, Action::Open]);
    let t = b.table().expect("a table");
    let cases: Vec<&str> = t.listing.entries.iter().map(|e| e.name.as_str()).collect();
    assert_eq!(
        cases,
        [
            "lam45-100",
            "lam45-140",
            "lam45-60",
            "lam45-pmb-100",
            "lam45-pmb-140",
            "lam45-pmb-60"
        ]
    );
    for e in &t.listing.entries {
        let d = e.run_dir().expect("found in OUT/runs");
        assert!(d.starts_with(dir.join("runs")), "{}", d.display());
    }
    insta::assert_snapshot!("scorecard_statement_80x24", screen(&b, 80, 24));
    // lam45-60 side by side with lam45-pmb-60.
    press(
        &mut b,
        &[
            Action::Down,
            Action::Down,
            Action::Mark,
            Action::End,
            Action::Compare,
        ],
    );
    let Screen::Pair(p) = b.screen() else {
        panic!("not side by side")
    };
    assert_eq!(
        p.names,
        ["lam45-60".to_string(), "lam45-pmb-60".to_string()]
    );
    assert!(p.snapshots.iter().all(Result::is_ok));
    // Back twice: the statements; statement 15 opens the limits' probes.
    press(
        &mut b,
        &[Action::Back, Action::Back, Action::End, Action::Open],
    );
    let t = b.table().expect("a table");
    assert!(
        matches!(t.listing.entries[0].open, Open::Listing(_)),
        "{:?}",
        t.listing.entries[0]
    );
    press(&mut b, &[Action::Open]);
    let t = b.table().expect("the probes");
    assert!(
        t.listing.title.starts_with("ballistic limit of iso-60"),
        "{}",
        t.listing.title
    );
    assert!(t.listing.entries.iter().all(|e| e.run_dir().is_some()));
    assert_eq!(
        before,
        fingerprint(root.path()),
        "viewing wrote into the folder"
    );
}

#[test]
fn ballistic_limit_probes_and_fit() {
    let root = tempfile::tempdir().expect("dir");
    let out = root.path().join("limit");
    let o = out.to_str().expect("utf-8");
    ok(&[
        "ballistic-limit",
        "-p",
        "small-plate",
        "--set",
        "run.end_time_s=2e-4",
        "--tol",
        "40",
        "-q",
        "--out",
        o,
    ]);
    let l = listing(&out, "limit");
    let limit: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("limit.json")).expect("read"))
            .expect("json");
    let probes = limit["probes"].as_array().expect("probes");
    assert_eq!(l.entries.len(), probes.len());
    assert!(l.entries.iter().all(|e| e.run_dir().is_some()));
    let series = &l.chart.as_ref().expect("chart").series;
    let perforated = probes.iter().filter(|p| p["perforated"] == true).count();
    assert_eq!(series[0].points.len(), perforated);
    insta::assert_snapshot!("limit_80x24", screen(&Browser::new(theme(), l), 80, 24));
}

#[test]
fn navigation_clamps_marks_at_most_two_and_says_what_cannot_open() {
    let root = tempfile::tempdir().expect("dir");
    let dir = sweep(root.path());
    // v080 as if never run: its folder gone.
    std::fs::remove_dir_all(dir.join("v080")).expect("remove");
    let l = listing(&dir, "sweep");
    assert!(
        l.notes
            .iter()
            .any(|(n, warn)| *warn && n.contains("not run: v080")),
        "{:?}",
        l.notes
    );
    let mut b = Browser::new(theme(), l);
    let selected = |b: &Browser| b.table().expect("table").selected;
    press(&mut b, &[Action::Up]);
    assert_eq!(selected(&b), 0, "no wrap above the first");
    press(&mut b, &[Action::PageDown]);
    assert_eq!(selected(&b), 3, "a page stops at the last");
    press(&mut b, &[Action::Home, Action::Down, Action::Down]);
    assert!(press(&mut b, &[Action::Open]).is_empty());
    let n = b.notice.clone().expect("notice");
    assert!(n.error && n.text.contains("v080 has not run"), "{}", n.text);
    press(&mut b, &[Action::Mark]);
    assert!(
        b.notice.as_ref().is_some_and(|n| n.error),
        "a missing point cannot be marked"
    );
    // Marks: v040, v060, then v100 drops v040.
    press(
        &mut b,
        &[
            Action::Home,
            Action::Mark,
            Action::Down,
            Action::Mark,
            Action::End,
            Action::Mark,
        ],
    );
    assert_eq!(b.table().expect("table").marked, vec![1, 3]);
    // Unmark v100; one mark and the selection make a pair too.
    press(&mut b, &[Action::Mark, Action::Home]);
    let effects = b.apply(Action::Compare);
    assert_eq!(
        effects,
        vec![Effect::LoadPair {
            names: ["v040".into(), "v060".into()],
            dirs: [dir.join("v040"), dir.join("v060")],
        }]
    );
    // Nothing marked: c says how.
    let mut fresh = Browser::new(theme(), listing(&dir, "sweep"));
    assert!(fresh.apply(Action::Compare).is_empty());
    assert!(fresh
        .notice
        .as_ref()
        .is_some_and(|n| n.text.contains("Space")));
    // Help: any key closes it; Esc at the first screen quits.
    press(&mut fresh, &[Action::Help]);
    assert!(fresh.help);
    press(&mut fresh, &[Action::Down]);
    assert!(!fresh.help && !fresh.quit);
    press(&mut fresh, &[Action::Back]);
    assert!(fresh.quit);
}

#[test]
fn an_interrupted_point_opens_with_the_interruption_shown() {
    let root = tempfile::tempdir().expect("dir");
    let dir = sweep(root.path());
    // What a SIGINT during v100 leaves: its summary marked interrupted at an earlier time.
    let path = dir.join("v100/summary.json");
    let mut s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).expect("read")).expect("json");
    s["interrupted"] = true.into();
    s["time_s"] = 1.2e-5.into();
    std::fs::write(&path, serde_json::to_string(&s).expect("json")).expect("write");
    let l = listing(&dir, "sweep");
    let e = &l.entries[3];
    assert!(e.warn && e.run_dir().is_some());
    assert_eq!(
        e.cells.last().map(String::as_str),
        Some("interrupted at 12.0 µs")
    );
    assert!(
        l.notes
            .iter()
            .any(|(n, w)| *w && n.contains("interrupted: v100")),
        "{:?}",
        l.notes
    );
}

#[test]
fn bad_folders_exit_2_naming_what_is_missing() {
    let root = tempfile::tempdir().expect("dir");
    let r = root.path();
    let run = |dir: &Path| {
        let out = pdimpact(&["view", dir.to_str().expect("utf-8")]);
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    // Not pdimpact's.
    let foreign = r.join("photos");
    std::fs::create_dir(&foreign).expect("mkdir");
    std::fs::write(foreign.join("cat.jpg"), b"jpeg").expect("write");
    let (code, err) = run(&foreign);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("was not written by pdimpact") && err.contains("manifest.json"),
        "{err}"
    );
    // A file instead of a folder.
    let (code, err) = run(&foreign.join("cat.jpg"));
    assert_eq!(code, Some(2));
    assert!(err.contains("is a file, not a folder"), "{err}");
    // Missing.
    let (code, err) = run(&r.join("nothing-here"));
    assert_eq!(code, Some(2));
    assert!(err.contains("no such folder"), "{err}");
    // A damaged sweep description.
    let broken = r.join("broken");
    std::fs::create_dir(&broken).expect("mkdir");
    std::fs::write(broken.join("sweep.json"), "{\"preset\": 3").expect("write");
    let (code, err) = run(&broken);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("sweep.json is not a pdimpact sweep description"),
        "{err}"
    );
    // A compare table without its columns.
    let cmp = r.join("cmp");
    std::fs::create_dir(&cmp).expect("mkdir");
    std::fs::write(cmp.join("compare.csv"), "a,b\n1,2\n").expect("write");
    let (code, err) = run(&cmp);
    assert_eq!(code, Some(2));
    assert!(err.contains("compare.csv: no case column"), "{err}");
    // A good folder without a terminal: exit 2 saying so (tests have no TTY), after the folder
    // was recognised.
    let dir = sweep(r);
    let (code, err) = run(&dir);
    assert_eq!(code, Some(2));
    assert!(err.contains("needs an interactive terminal"), "{err}");
}
