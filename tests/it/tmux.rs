//! A private `tmux` server for tests that drive a real terminal (the explorer, the browser): start a
//! command in a pane, type into it, read what the terminal's state is (alternate screen, mouse
//! reporting, pane dead and its exit status). The server is killed on drop.

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A tmux server with one session running a command.
pub struct Tmux(String);

impl Tmux {
    /// Whether tmux is installed (tests that need it say they are skipped otherwise).
    pub fn available() -> bool {
        Command::new("tmux").arg("-V").output().is_ok()
    }

    /// Start `command` in a 120×40 pane that stays after the command ends (to read its status).
    pub fn start(command: &str) -> Option<Tmux> {
        let tag = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos());
        let t = Tmux(format!("pdimpact-test-{}-{tag}", std::process::id()));
        let ok = Command::new("tmux")
            .args([
                "-L",
                &t.0,
                "new-session",
                "-d",
                "-x",
                "120",
                "-y",
                "40",
                command,
            ])
            .args([";", "set-option", "-g", "remain-on-exit", "on"])
            .status()
            .is_ok_and(|s| s.success());
        ok.then_some(t)
    }

    /// A tmux format (`#{alternate_on}`, `#{pane_dead}`…) evaluated for the pane.
    pub fn display(&self, format: &str) -> String {
        let o = Command::new("tmux")
            .args(["-L", &self.0, "display", "-p", format])
            .output()
            .expect("tmux display");
        String::from_utf8_lossy(&o.stdout).trim().to_string()
    }

    /// Type keys into the pane (tmux key names: `Enter`, `C-z`, or literal text).
    pub fn send_keys(&self, keys: &[&str]) {
        let status = Command::new("tmux")
            .args(["-L", &self.0, "send-keys"])
            .args(keys)
            .status()
            .expect("tmux send-keys");
        assert!(status.success());
    }

    /// The pane's text.
    pub fn capture(&self) -> String {
        let o = Command::new("tmux")
            .args(["-L", &self.0, "capture-pane", "-p"])
            .output()
            .expect("tmux capture-pane");
        String::from_utf8_lossy(&o.stdout).into_owned()
    }

    /// Wait until `format` evaluates to `want`, at most `limit`; panics with `what` otherwise.
    pub fn wait_for(&self, format: &str, want: &str, limit: Duration, what: &str) {
        let t0 = Instant::now();
        loop {
            let got = self.display(format);
            if got == want {
                return;
            }
            assert!(
                t0.elapsed() < limit,
                "{what}: {format} is {got:?}, not {want:?} (signal: {:?}); the pane shows:\n{}",
                self.display("#{pane_dead_signal}"),
                self.capture()
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

impl Tmux {
    /// Wait until the pane shows `needle` (lines joined, so that a wrapped message counts), at most
    /// `limit`; returns the pane's text, or panics with `what` and the pane.
    pub fn wait_for_text(&self, needle: &str, limit: Duration, what: &str) -> String {
        let t0 = Instant::now();
        loop {
            let text = self.capture();
            if text.contains(needle) || text.replace('\n', "").contains(needle) {
                return text;
            }
            assert!(
                t0.elapsed() < limit,
                "{what}: {needle:?} never shown; the pane shows:\n{text}"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

impl Drop for Tmux {
    fn drop(&mut self) {
        let _ = Command::new("tmux")
            .args(["-L", &self.0, "kill-server"])
            .stderr(Stdio::null())
            .status();
    }
}

/// The explorer as a person meets a run that cannot start (issue 23, items 3 and 4): a damping χ the
/// preset's Δt is too large for, given on the command line. The failure opens in a window with the
/// whole message and the value that differs from the preset; `a` sets Δt = "auto" and the run goes,
/// its status line saying the Δt chosen; an export after an edit (v₀ 110 m/s) is named after the case
/// run, goes into `--exports DIR` and the notice names the folder whole.
#[test]
fn a_failed_run_shows_why_a_fixes_dt_and_exports_are_named_after_the_case() {
    if !Tmux::available() {
        eprintln!("skipped: needs tmux");
        return;
    }
    let exports = tempfile::tempdir().expect("tempdir");
    let command = format!(
        "{} tui --preset small-plate --set model.damping_s=1e-6 --threads 1 --exports {}",
        env!("CARGO_BIN_EXE_pdimpact"),
        exports.path().display()
    );
    let tmux = Tmux::start(&command).expect("tmux starts");
    let long = Duration::from_secs(60);
    let shown = tmux.wait_for_text("The run could not start", long, "the failure window");
    for piece in [
        "or set run.allow_unstable_dt = true",
        "model.damping_s = 1e-6 (--set on the command line)",
        "set run.dt_s = \"auto\"",
    ] {
        assert!(
            shown.replace('\n', "").contains(piece) || shown.contains(piece),
            "{piece:?} not in the window:\n{shown}"
        );
    }
    tmux.send_keys(&["a"]);
    tmux.wait_for_text("= 0.8 Δt_crit (auto)", long, "the status line after a");
    // v₀ up one step (110 m/s): marked as edited until r runs it; once that run is done, e exports.
    tmux.send_keys(&["l"]);
    tmux.wait_for_text("110 m/s* was 100", long, "the edit is marked");
    tmux.send_keys(&["r"]);
    let t0 = Instant::now();
    loop {
        let text = tmux.capture();
        if !text.contains("was 100") && text.contains("DONE") {
            break;
        }
        assert!(t0.elapsed() < long, "the edited run never ended:\n{text}");
        std::thread::sleep(Duration::from_millis(100));
    }
    tmux.send_keys(&["e"]);
    let notice = tmux.wait_for_text("with state.vtu to", long, "the export notice");
    let folders: Vec<_> = std::fs::read_dir(exports.path())
        .expect("the exports folder")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(folders.len(), 1, "{folders:?}");
    assert!(
        folders[0].starts_with("small-plate-chi1e-6-v110-dtauto-"),
        "{folders:?}"
    );
    let full = exports.path().join(&folders[0]);
    assert!(
        notice
            .replace('\n', "")
            .contains(&full.display().to_string()),
        "the notice names {}:\n{notice}",
        full.display()
    );
    let preset = std::fs::read_to_string(full.join("preset.toml")).expect("preset.toml");
    assert!(
        preset.contains("ball 2 mm at 110 m/s"),
        "the description is of the case run:\n{preset}"
    );
    tmux.send_keys(&["q"]);
    tmux.wait_for("#{pane_dead}", "1", long, "q quits");
}

/// `pdimpact view RUN --exports DIR`: `e` on the recorded run writes its maps into DIR, in a folder
/// named after the run's case (its --set values included), and the notice names it whole.
#[test]
fn view_exports_a_recorded_run_into_the_exports_folder() {
    if !Tmux::available() {
        eprintln!("skipped: needs tmux");
        return;
    }
    let root = tempfile::tempdir().expect("tempdir");
    let run = root.path().join("run");
    let exports = root.path().join("exports");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_pdimpact"))
        .args([
            "run",
            "--preset",
            "small-plate",
            "--threads",
            "1",
            "--quiet",
        ])
        .args(["--set", "projectile.velocity_m_s=60", "--out"])
        .arg(&run)
        .status()
        .expect("pdimpact run");
    assert!(status.success());
    let command = format!(
        "{} view {} --exports {}",
        env!("CARGO_BIN_EXE_pdimpact"),
        run.display(),
        exports.display()
    );
    let tmux = Tmux::start(&command).expect("tmux starts");
    let long = Duration::from_secs(60);
    tmux.wait_for_text("recorded", long, "the run view");
    tmux.send_keys(&["e"]);
    // Not the notice at the key ("… can be exported"): the one when the folder is complete.
    let notice = tmux.wait_for_text("a past frame) to", long, "the export notice");
    let folders: Vec<String> = std::fs::read_dir(&exports)
        .expect("the exports folder")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(folders.len(), 1, "{folders:?}");
    assert!(folders[0].starts_with("small-plate-v60-"), "{folders:?}");
    let full = exports.join(&folders[0]);
    assert!(
        notice
            .replace('\n', "")
            .contains(&full.display().to_string()),
        "the notice names {}:\n{notice}",
        full.display()
    );
    assert!(full.join("faces.png").is_file());
    tmux.send_keys(&["q"]);
    tmux.wait_for("#{pane_dead}", "1", long, "q quits");
}
