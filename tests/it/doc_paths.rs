//! No document cites a file the reader does not have, and none holds a path of the machine it was
//! written on (issue 23 item 2: the README once named measurement scripts that were never committed).
//!
//! A cited path is a word of README.md or docs/*.md that starts with one of the repository's folders
//! (`src/`, `tools/`, `docs/`, `presets/`, …) or is a relative Markdown link; it must exist, read from
//! the repository's root or, for a link, from the document's folder. A placeholder part (`NAME`,
//! `CASE-HASH`, `*`, `…`) ends the check at the folder before it.

use std::path::{Path, PathBuf};

/// The repository's top-level folders a document may cite files in.
const FOLDERS: &[&str] = &[
    "src/",
    "tests/",
    "benches/",
    "tools/",
    "docs/",
    "presets/",
    "crosscheck/",
    "screenshots/",
    "assets/",
    "python/",
    ".ci/",
];

/// Top-level files a document may cite by name.
const FILES: &[&str] = &[
    "Cargo.toml",
    "Cargo.lock",
    "LICENSE",
    "CITATION.cff",
    "build.rs",
];

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// README.md and every docs/*.md.
fn documents() -> Vec<PathBuf> {
    let mut docs = vec![repo().join("README.md")];
    let mut more: Vec<PathBuf> = std::fs::read_dir(repo().join("docs"))
        .expect("docs/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    more.sort();
    docs.extend(more);
    docs
}

/// A part of a path that stands for any name: one that starts with an upper-case word (`NAME`,
/// `CASE-HASH`, `LEVER-screen`, `P`), globs and ellipses, `<…>`, `{…}` and `$VAR`.
fn placeholder(part: &str) -> bool {
    let word = part.split(['-', '_', '.']).next().unwrap_or(part);
    part.contains(['*', '…', '<', '{', '$'])
        || part.contains("NNN")
        || (!word.is_empty()
            && word
                .chars()
                .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit())
            && word.chars().any(|c| c.is_ascii_uppercase())
            && !FILES.contains(&part))
}

/// Whether `path` exists under `base`, a placeholder part (`presets/hypotheses/NAME.toml`,
/// `vtu/step-NNNNNN.vtu`) standing for any name once the folders before it exist.
fn resolves(base: &Path, path: &str) -> bool {
    let mut cur = base.to_path_buf();
    for part in path.split('/').filter(|p| !p.is_empty()) {
        if cur.join(part).exists() {
            cur = cur.join(part);
            continue;
        }
        // `docs/MODEL.md` names a document, not any file: a missing `.md` is missing.
        return !part.ends_with(".md") && placeholder(part);
    }
    true
}

/// The paths a Markdown text cites: words starting with a repository folder or naming a top-level
/// file, and the targets of relative links `](target)`.
fn cited(text: &str) -> Vec<(String, bool)> {
    let mut found = Vec::new();
    let stops = |c: char| c.is_whitespace() || "`'\"()[],;|".contains(c);
    for word in text.split(stops) {
        let word = word.trim_end_matches(['.', ':', '§']);
        let word = word.split('#').next().unwrap_or("");
        if FOLDERS.iter().any(|f| word.starts_with(f)) || FILES.contains(&word) {
            found.push((word.to_string(), false));
        }
    }
    let mut rest = text;
    while let Some(i) = rest.find("](") {
        rest = &rest[i + 2..];
        let end = rest.find(')').unwrap_or(rest.len());
        let target = rest[..end].split('#').next().unwrap_or("");
        if !target.is_empty() && !target.contains("://") && !target.starts_with("mailto:") {
            found.push((target.to_string(), true));
        }
    }
    found
}

#[test]
fn every_cited_repository_path_exists() {
    let mut missing = Vec::new();
    for doc in documents() {
        let text = std::fs::read_to_string(&doc).expect("read");
        let name = doc
            .strip_prefix(repo())
            .expect("in repo")
            .display()
            .to_string();
        for (path, link) in cited(&text) {
            let here = doc.parent().expect("folder");
            // A link is read from the document's folder; a word from the root or, in docs/, from there.
            let exists = if link {
                resolves(here, &path)
            } else {
                resolves(repo(), &path) || resolves(here, &path)
            };
            if !exists {
                missing.push(format!("{name}: {path}"));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "documents cite paths the repository does not have:\n{}",
        missing.join("\n")
    );
}

/// Every file below `dir` (the repository without its build and output folders): its path.
fn files_below(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("read_dir") {
        let path = entry.expect("entry").path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if path.is_dir() {
            if !["target", "out", ".git"].contains(&name) && !name.contains("venv") {
                files_below(&path, out);
            }
        } else {
            out.push(path);
        }
    }
}

/// A script named without its folder (`measure2.sh`, as the README once did) must be a file of the
/// repository, or one pdimpact writes (its name is in the sources, like `run-parallel.sh`).
#[test]
fn every_script_named_without_a_folder_exists() {
    let mut files = Vec::new();
    files_below(repo(), &mut files);
    let names: Vec<&str> = files
        .iter()
        .filter_map(|p| p.file_name().and_then(|n| n.to_str()))
        .collect();
    let sources: String = files
        .iter()
        .filter(|p| p.starts_with(repo().join("src")))
        .filter_map(|p| std::fs::read_to_string(p).ok())
        .collect();
    let mut missing = Vec::new();
    for doc in documents() {
        let text = std::fs::read_to_string(&doc).expect("read");
        for word in text.split('`').skip(1).step_by(2) {
            let script = [".sh", ".py"].iter().any(|e| word.ends_with(e));
            let bare = !word.contains(['/', ' ']);
            if script && bare && !names.contains(&word) && !sources.contains(word) {
                let name = doc.strip_prefix(repo()).expect("in repo").display();
                missing.push(format!("{name}: {word}"));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "documents name scripts the repository does not have:\n{}",
        missing.join("\n")
    );
}

/// Every text file a reader gets that is not code: documents, committed results, presets.
fn committed_texts(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("read_dir") {
        let path = entry.expect("entry").path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if path.is_dir() {
            let skip = ["target", "out", "src", "tests", "benches", "node_modules"];
            if !name.starts_with('.') && !skip.contains(&name) && !name.contains("venv") {
                committed_texts(&path, out);
            }
        } else if ["md", "json", "csv", "toml", "cff", "txt", "svg"]
            .iter()
            .any(|e| path.extension().is_some_and(|x| x == *e))
        {
            out.push(path);
        }
    }
}

#[test]
fn no_document_holds_a_path_of_this_machine() {
    let mut files = Vec::new();
    committed_texts(repo(), &mut files);
    assert!(files.len() > 20, "found {} files", files.len());
    let mut hits = Vec::new();
    for file in files {
        let Ok(text) = std::fs::read_to_string(&file) else {
            continue;
        };
        for (n, line) in text.lines().enumerate() {
            for machine in ["/work/", "/tmp/", "/home/", "/root/"] {
                if line.contains(machine) {
                    let name = file.strip_prefix(repo()).expect("in repo").display();
                    hits.push(format!("{name}:{}: {}", n + 1, line.trim()));
                }
            }
        }
    }
    assert!(
        hits.is_empty(),
        "machine paths in committed files:\n{}",
        hits.join("\n")
    );
}

#[test]
fn the_path_finder_sees_citations_and_placeholders() {
    let text = "see tools/x.py, `docs/Y.md` and [a](FRAMES.md#top) or [b](https://x.org); \
                presets/hypotheses/NAME.toml and out/run";
    let paths: Vec<String> = cited(text).into_iter().map(|(p, _)| p).collect();
    assert_eq!(
        paths,
        [
            "tools/x.py",
            "docs/Y.md",
            "presets/hypotheses/NAME.toml",
            "FRAMES.md"
        ]
    );
    for (path, exists) in [
        ("presets/hypotheses/NAME.toml", true),
        ("docs/paper-study/CASE-HASH/", true),
        ("docs/paper-study/LEVER-screen", true),
        ("docs/MODEL.md", true),
        ("tools/paper_tables.py", true),
        ("tools/measure2.sh", false),
        ("docs/NOPE.md", false),
        ("nowhere/NAME.toml", false),
    ] {
        assert_eq!(resolves(repo(), path), exists, "{path}");
    }
}
