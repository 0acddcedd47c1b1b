//! Every shell command of README.md, docs/REPRODUCING.md, docs/CHOOSING-PARAMETERS.md and
//! docs/PARAVIEW.md runs as written (issue 23 item 2), so the documents cannot drift from the program.
//!
//! The fenced `sh` blocks are read from the documents themselves, in order, and run in one temporary
//! folder per document (holding a copy of the repository's `docs/` and `presets/`, which some commands
//! read or write), with the `pdimpact` these tests built first on `PATH`. A command that would run for
//! minutes is shortened by the table [`RULES`]: the command a user types is matched by its beginning,
//! and the rule says how it is run here: as written, with a few words replaced or appended (a shorter run
//! end, fewer points), in a terminal (the explorer and `view`, started in tmux and quit with `q`), or not
//! at all, with the reason. A command no rule knows fails the test, so a new README command needs a
//! rule, and a command that exits non-zero fails it too.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use crate::tmux::Tmux;

/// How a documented command is run by the test.
enum How {
    /// Exactly as written.
    AsWritten,
    /// With each `(from, to)` replaced (every `from` must occur), then `append` added at the end.
    Shortened(&'static [(&'static str, &'static str)], &'static str),
    /// In a terminal (tmux, 120×40): it must reach the alternate screen, quit on `q` and exit 0.
    Terminal,
    /// Not run, for the reason given (`sbatch SCRIPT`: only the script is checked to exist).
    NotRun(&'static str),
}

/// A command's beginning (words, single spaces; a trailing `$` means the whole command) and how it runs.
struct Rule(&'static str, How);

/// A paper case cut to 1 µs (5 steps of the epoxy plate, 20 of a laminate) on a plate of radius 6 mm
/// instead of 20 (the setup of the paper plate, seconds, would be most of the test's time).
const SHORT_RUN: &str = "--set run.end_time_s=1e-6 --set geometry.radius_m=0.006";

/// The paper's cases read after 10 steps, on the 6 mm plate.
const SHORT_PAPER: &str = "--run-length 10steps --set geometry.radius_m=0.006";

/// The rewrite table. The longest matching beginning wins.
const RULES: &[Rule] = &[
    // Set-up: the tests' own build stands for both.
    Rule("cargo test$", How::NotRun("this test is part of it")),
    Rule(
        "cargo build --release$",
        How::NotRun("`cargo test` built the binary these commands use"),
    ),
    Rule(
        "export PATH=\"$PWD/target/release:$PATH\"",
        How::NotRun("the test puts the binary it built on PATH"),
    ),
    // `cargo run --release [-- ARGS]` is `pdimpact [ARGS]` (see `as_pdimpact`).
    Rule("pdimpact$", How::Terminal),
    Rule("pdimpact view", How::Terminal),
    Rule("pdimpact run --preset", How::Shortened(&[], SHORT_RUN)),
    Rule(
        "pdimpact sweep -p small-plate --velocities 40:100:20",
        How::AsWritten,
    ),
    Rule(
        "pdimpact sweep --preset lam45-100 --velocities 30:200:10",
        How::Shortened(&[("30:200:10", "30:200:170")], SHORT_RUN),
    ),
    Rule("pdimpact sweep --collect", How::AsWritten),
    Rule(
        "pdimpact sweep -p lam45-60 --vary",
        How::Shortened(&[], SHORT_RUN),
    ),
    Rule(
        "pdimpact sweep -p iso-60 --velocities 60,100 --vary",
        How::Shortened(&[], SHORT_RUN),
    ),
    Rule("pdimpact compare", How::Shortened(&[], SHORT_RUN)),
    Rule("pdimpact presets show", How::AsWritten),
    Rule(
        "pdimpact bench",
        How::Shortened(
            &[("--steps 50", "--steps 5 --warmup 1")],
            "--set geometry.radius_m=0.006",
        ),
    ),
    // A bisection needs runs that end perforated or stopped: the small plate at 100 µs decides in a few
    // probes where the paper plate needs minutes each.
    Rule(
        "pdimpact ballistic-limit --preset lam45-60 --range 10:400 --tol 2",
        How::Shortened(
            &[(
                "--preset lam45-60 --range 10:400 --tol 2",
                "--preset small-plate --set run.end_time_s=1e-4 --range 20:400 --tol 50",
            )],
            "",
        ),
    ),
    // The paper's cases read after 10 steps; `--quick` (16 cases and three ballistic limits) becomes
    // `--screen` (the three Table 1 cases).
    Rule("pdimpact paper --list$", How::AsWritten),
    Rule("pdimpact paper --rescore", How::AsWritten),
    Rule(
        "pdimpact paper --quick --run-length 1000steps",
        How::Shortened(
            &[("--quick", "--screen"), ("1000steps", "10steps")],
            "--set geometry.radius_m=0.006",
        ),
    ),
    Rule(
        "pdimpact paper --quick",
        How::Shortened(&[("--quick", "--screen")], SHORT_PAPER),
    ),
    Rule("pdimpact paper --screen", How::Shortened(&[], SHORT_PAPER)),
    // One radius instead of two: the grid's second axis is still read, its cases are half as many.
    Rule(
        "pdimpact paper --screen --grid",
        How::Shortened(&[("radius_m=0.0025,0.005", "radius_m=0.005")], SHORT_PAPER),
    ),
    Rule(
        "pdimpact paper --hypothesis chi-x4 --screen",
        How::Shortened(&[], SHORT_PAPER),
    ),
    Rule(
        "pdimpact paper --hypothesis",
        How::Shortened(
            &[],
            "--screen --run-length 10steps --set geometry.radius_m=0.006",
        ),
    ),
    Rule(
        "python3 tools/results_table.py",
        How::NotRun(
            "it runs the fourteen paper cases, an hour; tools/test_results_table.py (pytest, .ci/run) \
             tests it on small-plate",
        ),
    ),
    Rule(
        "sbatch",
        How::NotRun("needs Slurm; the script it submits is checked to exist"),
    ),
];

/// Shell words a block may use around the commands (loops, copies): run as written.
const SHELL: &[&str] = &["for", "do", "done", "cp", "mkdir"];

/// A documented command: the text as written (continuation lines joined), its document and line.
#[derive(Debug, Clone)]
struct Doc {
    text: String,
    line: usize,
}

/// The commands of the fenced `sh` blocks of a Markdown text, block by block; `for … done` loops are
/// one statement.
fn shell_blocks(markdown: &str) -> Vec<Vec<Vec<Doc>>> {
    enum In {
        Text,
        Shell(Vec<Doc>),
        Other,
    }
    let mut blocks = Vec::new();
    let mut state = In::Text;
    let mut pending = String::new();
    let mut first_line = 0;
    for (i, line) in markdown.lines().enumerate() {
        let fence = line.trim_start().strip_prefix("```");
        state = match (state, fence) {
            (In::Text, Some(info)) => match info.split_whitespace().next() {
                Some("sh" | "bash" | "shell") => In::Shell(Vec::new()),
                _ => In::Other,
            },
            (In::Shell(cmds), Some(_)) => {
                blocks.push(group(cmds));
                In::Text
            }
            (In::Other, Some(_)) => In::Text,
            (In::Shell(mut cmds), None) => {
                let code = strip_comment(line);
                let code = code.trim_end();
                let (code, more) = match code.strip_suffix('\\') {
                    Some(c) => (c, true),
                    None => (code, false),
                };
                if pending.is_empty() {
                    first_line = i + 1;
                }
                pending.push_str(code);
                pending.push(' ');
                if !more {
                    let text = pending.split_whitespace().collect::<Vec<_>>().join(" ");
                    if !text.is_empty() {
                        cmds.push(Doc {
                            text,
                            line: first_line,
                        });
                    }
                    pending.clear();
                }
                In::Shell(cmds)
            }
            (state, None) => state,
        };
    }
    blocks
}

/// Group a block's commands into statements: a `for` line opens a loop that ends at its `done`.
fn group(cmds: Vec<Doc>) -> Vec<Vec<Doc>> {
    let mut out = Vec::new();
    let mut open = 0usize;
    let mut stmt = Vec::new();
    for c in cmds {
        let first = c.text.split_whitespace().next().unwrap_or("");
        if first == "for" {
            open += 1;
        }
        if first == "done" {
            open = open.saturating_sub(1);
        }
        stmt.push(c);
        if open == 0 {
            out.push(std::mem::take(&mut stmt));
        }
    }
    assert!(stmt.is_empty(), "an unclosed loop: {stmt:?}");
    out
}

/// The line without its `# comment` (a `#` at the start or after a space, outside quotes).
fn strip_comment(line: &str) -> String {
    let (mut single, mut double) = (false, false);
    let mut prev = ' ';
    for (i, ch) in line.char_indices() {
        match ch {
            '\'' if !double => single = !single,
            '"' if !single => double = !double,
            '#' if !single && !double && prev.is_whitespace() => return line[..i].to_string(),
            _ => {}
        }
        prev = ch;
    }
    line.to_string()
}

/// `cargo run --release [-- ARGS]` is the binary with ARGS.
fn as_pdimpact(text: &str) -> String {
    if text == "cargo run --release" {
        return "pdimpact".into();
    }
    match text.strip_prefix("cargo run --release -- ") {
        Some(args) => format!("pdimpact {args}"),
        None => text.to_string(),
    }
}

/// The rule for a command (trimmed, single spaces): the longest matching beginning.
fn rule_for(text: &str) -> Option<&'static Rule> {
    RULES
        .iter()
        .filter(|Rule(start, _)| match start.strip_suffix('$') {
            Some(whole) => text == whole,
            None => text == *start || text.starts_with(&format!("{start} ")),
        })
        .max_by_key(|Rule(start, _)| start.len())
}

/// What the test runs for one documented command.
enum Plan {
    Shell(String),
    Terminal(String),
    Skip(&'static str),
}

fn plan(doc: &Doc, file: &str) -> Plan {
    let text = as_pdimpact(&doc.text);
    let first = text.split_whitespace().next().unwrap_or("");
    if SHELL.contains(&first) {
        return Plan::Shell(text);
    }
    let Some(Rule(_, how)) = rule_for(&text) else {
        panic!(
            "{file}:{}: no rule says how to run `{}` in a test: add one to RULES in {}",
            doc.line,
            doc.text,
            file!()
        );
    };
    match how {
        How::AsWritten => Plan::Shell(text),
        How::Shortened(replace, append) => {
            let mut t = text.clone();
            for (from, to) in *replace {
                assert!(
                    t.contains(from),
                    "{file}:{}: the rule for `{text}` replaces `{from}`, which it lacks",
                    doc.line
                );
                t = t.replace(from, to);
            }
            if !append.is_empty() {
                t = format!("{t} {append}");
            }
            Plan::Shell(t)
        }
        How::Terminal => Plan::Terminal(text),
        How::NotRun(_) if first == "sbatch" => {
            let script = text.split_whitespace().nth(1).expect("sbatch SCRIPT");
            Plan::Shell(format!("test -f {script}"))
        }
        How::NotRun(why) => Plan::Skip(why),
    }
}

/// Copy a folder tree (the documents' inputs) into the test folder.
fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("mkdir");
    for entry in std::fs::read_dir(from).expect("read_dir") {
        let entry = entry.expect("entry");
        let target = to.join(entry.file_name());
        if entry.file_type().expect("file type").is_dir() {
            copy_tree(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).expect("copy");
        }
    }
}

/// A folder with the repository's `docs/` and `presets/`, and the PATH with this build's binary first.
fn workspace() -> (tempfile::TempDir, String) {
    let dir = tempfile::tempdir().expect("tempdir");
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    for sub in ["docs", "presets"] {
        copy_tree(&repo.join(sub), &dir.path().join(sub));
    }
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_pdimpact"));
    let path = format!(
        "{}:{}",
        bin.parent().expect("bin dir").display(),
        std::env::var("PATH").unwrap_or_default()
    );
    (dir, path)
}

/// Run a statement with `sh -e` in `dir`; panics with its output on a non-zero exit.
fn run_shell(script: &str, dir: &Path, path: &str, whence: &str) {
    let t0 = Instant::now();
    let out = Command::new("sh")
        .args(["-e", "-c", script])
        .current_dir(dir)
        .env("PATH", path)
        .output()
        .expect("sh");
    assert!(
        out.status.success(),
        "{whence}: `{script}` exited with {}:\n{}{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    eprintln!("{whence}: {:.1} s: {script}", t0.elapsed().as_secs_f64());
}

/// What the shell prints before the exit status of a terminal command.
const EXIT_MARK: &str = "pdimpact-exit-status=";

/// Start a command in a terminal, wait for its screen, quit with `q` and expect exit status 0.
fn run_terminal(command: &str, dir: &Path, path: &str, whence: &str) {
    // The shell prints the command's exit status after it: tmux's own `pane_dead_status` was seen empty
    // under load (a dead pane with neither status nor signal), so the status is read from the screen.
    let shell = format!(
        "cd '{}' && PATH='{path}' {command}; echo \"{EXIT_MARK}$?\"; sleep 600",
        dir.display()
    );
    let tmux = Tmux::start(&shell).expect("tmux starts");
    let limit = Duration::from_secs(60);
    let t0 = Instant::now();
    loop {
        let state = tmux.display("#{alternate_on} #{pane_dead} #{pane_dead_status}");
        if state.starts_with("1 0") {
            break;
        }
        let ended = tmux.capture().contains(EXIT_MARK);
        assert!(
            !ended && !state.starts_with("0 1") && t0.elapsed() < limit,
            "{whence}: `{command}` did not open its screen ({state}):\n{}",
            tmux.capture()
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    // A person reads the screen before quitting; a key sent in the first milliseconds can go unseen.
    std::thread::sleep(Duration::from_millis(300));
    tmux.send_keys(&["q"]);
    let screen = tmux.wait_for_text(
        EXIT_MARK,
        limit,
        &format!("{whence}: `{command}` quits on q"),
    );
    assert!(
        screen.contains(&format!("{EXIT_MARK}0")),
        "{whence}: `{command}` quit on q with another status than 0:\n{screen}"
    );
    eprintln!("{whence}: {:.1} s: {command}", t0.elapsed().as_secs_f64());
}

/// Run every shell command of `file` (a path in the repository) in order in one fresh folder.
fn run_document(file: &str) {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(repo.join(file)).expect("read document");
    let (dir, path) = workspace();
    let terminal = Tmux::available();
    let mut ran = 0;
    for block in shell_blocks(&text) {
        for stmt in block {
            let whence = format!("{file}:{}", stmt[0].line);
            let plans: Vec<Plan> = stmt.iter().map(|d| plan(d, file)).collect();
            if stmt.len() == 1 {
                match &plans[0] {
                    Plan::Shell(s) => run_shell(s, dir.path(), &path, &whence),
                    Plan::Terminal(c) if terminal => run_terminal(c, dir.path(), &path, &whence),
                    Plan::Terminal(c) => eprintln!("{whence}: skipped (needs tmux): {c}"),
                    Plan::Skip(why) => {
                        eprintln!("{whence}: not run ({why}): {}", stmt[0].text);
                        continue;
                    }
                }
            } else {
                // A loop: its lines joined into one script.
                let script: Vec<&str> = plans
                    .iter()
                    .map(|p| match p {
                        Plan::Shell(s) => s.as_str(),
                        _ => panic!("{whence}: a loop may hold only commands that run in sh"),
                    })
                    .collect();
                run_shell(&script.join("\n"), dir.path(), &path, &whence);
            }
            ran += 1;
        }
    }
    assert!(ran > 0, "{file} has no shell commands");
}

#[test]
fn readme_commands_run_as_written() {
    run_document("README.md");
}

#[test]
fn reproducing_commands_run_as_written() {
    run_document("docs/REPRODUCING.md");
}

#[test]
fn choosing_parameters_and_paraview_commands_run_as_written() {
    run_document("docs/CHOOSING-PARAMETERS.md");
    run_document("docs/PARAVIEW.md");
}

/// The README's examples write into folders of their own: no `--out` is used twice or lies inside
/// another (issue 23 item 2: `run --out out/` was refused after `sweep --out out/s`).
#[test]
fn readme_examples_write_into_their_own_folders() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(repo.join("README.md")).expect("README");
    let mut outs: Vec<(String, usize)> = Vec::new();
    for doc in shell_blocks(&text).into_iter().flatten().flatten() {
        let words: Vec<&str> = doc.text.split_whitespace().collect();
        for w in words.windows(2).filter(|w| w[0] == "--out") {
            outs.push((w[1].trim_end_matches('/').to_string(), doc.line));
        }
    }
    assert!(outs.len() >= 5, "the README's --out folders: {outs:?}");
    for (i, (a, la)) in outs.iter().enumerate() {
        for (b, lb) in &outs[i + 1..] {
            let nested =
                a == b || b.starts_with(&format!("{a}/")) || a.starts_with(&format!("{b}/"));
            assert!(
                !nested,
                "README.md:{la} and :{lb} write into the same folder: {a} and {b}"
            );
        }
    }
}

#[test]
fn the_command_reader_sees_what_a_shell_would() {
    let md = "text\n```sh\nfoo --x 'a # b' # comment\n# only a comment\nbar \\\n  --y 1\nfor a in 1 2; do\n  baz $a\ndone\n```\n```toml\nnot = \"shell\"\n```\n";
    let blocks = shell_blocks(md);
    let texts: Vec<Vec<Vec<String>>> = blocks
        .iter()
        .map(|b| {
            b.iter()
                .map(|s| s.iter().map(|d| d.text.clone()).collect())
                .collect()
        })
        .collect();
    assert_eq!(
        texts,
        vec![vec![
            vec!["foo --x 'a # b'".to_string()],
            vec!["bar --y 1".to_string()],
            vec![
                "for a in 1 2; do".to_string(),
                "baz $a".to_string(),
                "done".to_string()
            ],
        ]]
    );
    assert!(matches!(
        rule_for("pdimpact view out/s"),
        Some(Rule(_, How::Terminal))
    ));
    assert!(rule_for("pdimpact frobnicate").is_none());
    assert_eq!(
        as_pdimpact("cargo run --release -- run -p x"),
        "pdimpact run -p x"
    );
}
