//! Build script: records the git commit the binary was built from, for `manifest.json`.
//!
//! Sets `PDIMPACT_GIT_COMMIT` to `git rev-parse --short HEAD`, with `-dirty` appended when tracked files
//! differ from that commit (a build of uncommitted changes must not pass for the commit), or to "unknown"
//! when git is missing or the sources are not a git checkout (a release tarball, a vendored copy). A build
//! never fails for that.

use std::path::{Path, PathBuf};
use std::process::Command;

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let commit = git(&["rev-parse", "--short", "HEAD"])
        .filter(|c| !c.is_empty() && c.chars().all(|ch| ch.is_ascii_alphanumeric()))
        .map(|c| {
            let dirty = git(&["status", "--porcelain", "--untracked-files=no"])
                .is_some_and(|changes| !changes.is_empty());
            if dirty {
                format!("{c}-dirty")
            } else {
                c
            }
        })
        .unwrap_or_else(|| "unknown".to_string());
    println!("cargo:rustc-env=PDIMPACT_GIT_COMMIT={commit}");
    // Rerun when the sources change too, so that the dirty mark follows them.
    for dir in ["src", "presets", "Cargo.toml", "Cargo.lock"] {
        println!("cargo:rerun-if-changed={dir}");
    }
    // Rebuild when HEAD moves: the worktree's HEAD, the branch it points to, and packed refs. Only paths
    // that exist are watched (Cargo reruns the script on every build for a missing one).
    let mut watch = vec![git_path("HEAD"), git_path("packed-refs")];
    if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"]) {
        watch.push(git_path(&branch));
    }
    for path in watch.into_iter().flatten().filter(|p| p.exists()) {
        println!("cargo:rerun-if-changed={}", path.display());
    }
}

/// Output of a git command run in the package directory, trimmed; `None` on any failure.
fn git(args: &[&str]) -> Option<String> {
    let dir = std::env::var_os("CARGO_MANIFEST_DIR")?;
    let out = Command::new("git")
        .args(args)
        .current_dir(&dir)
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    Some(String::from_utf8(out.stdout).ok()?.trim().to_string())
}

/// Absolute path of a file inside the git directory (`git rev-parse --git-path`, worktree aware).
fn git_path(name: &str) -> Option<PathBuf> {
    let path = PathBuf::from(git(&["rev-parse", "--git-path", name])?);
    if path.is_absolute() {
        return Some(path);
    }
    let dir = std::env::var_os("CARGO_MANIFEST_DIR")?;
    Some(Path::new(&dir).join(path))
}
