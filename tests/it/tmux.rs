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
                "{what}: {format} is {got:?}, not {want:?}; the pane shows:\n{}",
                self.capture()
            );
            std::thread::sleep(Duration::from_millis(50));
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
