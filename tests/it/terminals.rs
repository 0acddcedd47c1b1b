//! `pdimpact tui` on terminals it cannot use, and its help text: `TERM=dumb` is refused with a message
//! and exit status 2 before anything is drawn; `--help` lists `--glyphs` and leaks no rustdoc links.
//! Job control in a real terminal (tmux): SIGTSTP and Ctrl-Z give the terminal back, `fg` takes it
//! again.

use std::process::Command;
use std::time::Duration;

use crate::tmux::Tmux;

fn tui(env: &[(&str, &str)], args: &[&str]) -> std::process::Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_pdimpact"));
    cmd.arg("tui").args(args).env_remove("NO_COLOR");
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd.output().expect("run pdimpact")
}

#[test]
fn a_dumb_terminal_is_refused_with_a_message() {
    let out = tui(&[("TERM", "dumb")], &["--preset", "small-plate"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("TERM=dumb"), "{err}");
    assert!(err.contains("pdimpact run"), "{err}");
    assert!(out.stdout.is_empty(), "nothing drawn");
    // Any other terminal name gets past that check (and here stops at the missing TTY).
    let other = tui(&[("TERM", "linux")], &["--preset", "small-plate"]);
    assert_eq!(other.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&other.stderr).contains("interactive terminal"));
}

#[test]
fn help_lists_glyphs_and_leaks_no_doc_links() {
    let out = tui(&[], &["--help"]);
    assert!(out.status.success());
    let help = String::from_utf8_lossy(&out.stdout);
    assert!(help.contains("--glyphs <GLYPHS>"), "{help}");
    assert!(help.contains("terminfo"), "{help}");
    assert!(!help.contains("[`"), "a rustdoc link leaks into:\n{help}");
}

/// The state letter of process `pid` in /proc (`T` stopped, `S` sleeping, `R` running…).
fn process_state(pid: u32) -> String {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap_or_default();
    // The state follows the command name, which is in parentheses.
    stat.rsplit_once(") ")
        .and_then(|(_, rest)| rest.split_whitespace().next())
        .unwrap_or("?")
        .to_string()
}

/// Issue 19 item 14: `kill -TSTP` used to stop the explorer on the alternate screen with the mouse
/// captured. Now SIGTSTP (and the Ctrl-Z key, which raw mode delivers as a key) restore the terminal
/// and stop the process; `fg` continues it on the alternate screen with the mouse captured again.
#[test]
fn sigtstp_and_ctrl_z_give_the_terminal_back_and_fg_takes_it_again() {
    if !Tmux::available() || !std::path::Path::new("/proc/self/stat").exists() {
        eprintln!("skipped: needs tmux and /proc");
        return;
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let pid_file = dir.path().join("pid");
    let tmux = Tmux::start("bash --norc --noprofile").expect("tmux starts");
    let command = format!(
        "sh -c 'echo $$ > {}; exec {} tui --preset small-plate --threads 1'",
        pid_file.display(),
        env!("CARGO_BIN_EXE_pdimpact")
    );
    tmux.send_keys(&[&command, "Enter"]);
    let long = Duration::from_secs(30);
    tmux.wait_for("#{alternate_on} #{mouse_any_flag}", "1 1", long, "started");
    let pid: u32 = std::fs::read_to_string(&pid_file)
        .expect("pid")
        .trim()
        .parse()
        .expect("a pid");
    for (how, stop) in [("SIGTSTP", None), ("Ctrl-Z", Some("C-z"))] {
        match stop {
            None => {
                let status = Command::new("kill")
                    .args(["-TSTP", &pid.to_string()])
                    .status()
                    .expect("kill");
                assert!(status.success());
            }
            Some(key) => tmux.send_keys(&[key]),
        }
        tmux.wait_for("#{alternate_on} #{mouse_any_flag}", "0 0", long, how);
        let t0 = std::time::Instant::now();
        while process_state(pid) != "T" {
            assert!(
                t0.elapsed() < long,
                "{how}: not stopped ({})",
                process_state(pid)
            );
            std::thread::sleep(Duration::from_millis(50));
        }
        tmux.send_keys(&["fg", "Enter"]);
        tmux.wait_for("#{alternate_on} #{mouse_any_flag}", "1 1", long, "fg");
        assert_ne!(process_state(pid), "T", "{how}: continued");
        // A key sent within milliseconds of the screen coming back was once not seen on a loaded
        // machine (1 run in 3); a person types far later than that. Give it the time a person would.
        std::thread::sleep(Duration::from_millis(500));
    }
    tmux.send_keys(&["q"]);
    tmux.wait_for("#{alternate_on} #{mouse_any_flag}", "0 0", long, "quit");
}
