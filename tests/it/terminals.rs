//! `pdimpact tui` on terminals it cannot use, and its help text: `TERM=dumb` is refused with a message
//! and exit status 2 before anything is drawn; `--help` lists `--glyphs` and leaks no rustdoc links.

use std::process::Command;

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
