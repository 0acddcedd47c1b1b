//! Which command wrote a folder, from the file it writes last; and where the runs a table names are.

use std::fs;
use std::path::{Path, PathBuf};

use crate::cli::CliError;
use crate::export::manifest::MANIFEST;

/// What a pdimpact command wrote.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// One run: `run --out`, a sweep point, a compare run, a probe (`manifest.json`).
    Run,
    /// `sweep --out` or `sweep --emit-jobs` (`sweep.json`).
    Sweep,
    /// `compare --out` (`compare.csv`).
    Compare,
    /// `ballistic-limit --out`, or a plate of `paper`'s `limits/` (`limit.json`).
    Limit,
    /// `paper --out` (`scorecard.json`).
    Scorecard,
}

/// The marker file of each kind, in the order they are looked for (a scorecard folder also holds
/// limits, a sweep's folder points with manifests, so the wider kinds come first).
pub const MARKERS: [(&str, Kind, &str); 5] = [
    ("scorecard.json", Kind::Scorecard, "paper --out"),
    ("limit.json", Kind::Limit, "ballistic-limit --out"),
    ("compare.csv", Kind::Compare, "compare --out"),
    ("sweep.json", Kind::Sweep, "sweep --out"),
    (MANIFEST, Kind::Run, "run --out, or a point of a sweep"),
];

/// The kind of `dir`, or the message that says why it cannot be viewed (exit status 2).
pub fn recognise(dir: &Path) -> Result<Kind, CliError> {
    let shown = dir.display();
    let meta = match fs::metadata(dir) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(CliError::Input(match being_written(dir) {
                Some(pid) => format!(
                    "{shown} does not exist yet: pdimpact process {pid} is writing it (a run's \
                     folder appears whole when it ends); view it then{}",
                    if crate::export::outdir::live_path(dir).is_dir() {
                        format!(
                            " (its VTU frames are in {}/run.pvd meanwhile)",
                            crate::export::outdir::live_path(dir).display()
                        )
                    } else {
                        String::new()
                    }
                ),
                None => format!("{shown}: no such folder"),
            }))
        }
        Err(e) => return Err(CliError::Input(format!("{shown}: cannot read: {e}"))),
    };
    if !meta.is_dir() {
        let hint = dir
            .parent()
            .filter(|p| MARKERS.iter().any(|(m, _, _)| p.join(m).is_file()))
            .map_or(String::new(), |p| {
                format!("; did you mean `pdimpact view {}`?", p.display())
            });
        return Err(CliError::Input(format!(
            "{shown} is a file, not a folder: give the folder a pdimpact command wrote{hint}"
        )));
    }
    if let Err(e) = fs::read_dir(dir) {
        return Err(CliError::Input(format!("{shown}: cannot list: {e}")));
    }
    if let Some((m, kind, _)) = MARKERS.iter().find(|(m, _, _)| dir.join(m).exists()) {
        // A marker that is a FIFO or a device would hang or flood the reader: say so now.
        let path = dir.join(m);
        return match crate::input_file::open_regular(&path) {
            Ok(_) => Ok(*kind),
            Err(e) => Err(CliError::Input(format!("{}: {e}", path.display()))),
        };
    }
    let looked: Vec<String> = MARKERS
        .iter()
        .map(|(m, _, by)| format!("{m} ({by})"))
        .collect();
    Err(CliError::Input(format!(
        "{shown} was not written by pdimpact: it has none of {}",
        looked.join(", ")
    )))
}

/// The process id of a live build folder `.NAME.pdimpact-PID-N` beside `dir`, if there is one.
fn being_written(dir: &Path) -> Option<u32> {
    use crate::export::outdir;
    dir.file_name()?;
    let alive = |pid: u32| (!crate::atomic::process_is_gone(pid)).then_some(pid);
    // A watched run builds in NAME.live, and its lock names it.
    if outdir::live_path(dir).is_dir() {
        let pid = crate::input_file::read_text(&outdir::lock_path(dir), 64).ok()?;
        return alive(pid.trim().parse().ok()?);
    }
    let (parent, prefix) = outdir::build_prefix(dir);
    fs::read_dir(parent).ok()?.flatten().find_map(|e| {
        let file = e.file_name().to_string_lossy().into_owned();
        let tail = file.strip_prefix(&prefix)?;
        alive(tail.split('-').next()?.parse().ok()?)
    })
}

/// Whether `dir` is a run folder (it has a `manifest.json`).
pub fn is_run(dir: &Path) -> bool {
    dir.join(MANIFEST).is_file()
}

/// Where a run recorded as `recorded` (a path as the command that ran it printed it, relative to
/// where it ran) is now: `runs/NAME` when `--runs` is given, else the path as recorded, relative to the
/// current folder or to `dir`, else `runs/NAME` in `dir` or one of its two parents (a scorecard's
/// store, seen from the scorecard or from one of its `limits/PLATE` folders). `None` if none is a run.
pub fn find_run(recorded: &Path, dir: &Path, runs: Option<&Path>) -> Option<PathBuf> {
    let name = recorded.file_name()?;
    let mut candidates = Vec::new();
    if let Some(r) = runs {
        candidates.push(r.join(name));
    }
    candidates.push(recorded.to_path_buf());
    candidates.push(dir.join(recorded));
    candidates.push(dir.join(name));
    for up in dir.ancestors().take(3) {
        candidates.push(up.join("runs").join(name));
    }
    candidates.into_iter().find(|c| is_run(c))
}

/// "not found" text for a run that [`find_run`] did not find.
pub fn not_found(label: &str, recorded: &Path, runs: Option<&Path>) -> String {
    match runs {
        Some(r) => format!(
            "{label}: no run folder {} (recorded as {})",
            r.join(recorded.file_name().unwrap_or_default()).display(),
            recorded.display()
        ),
        None => format!(
            "{label}: its run folder {} is not there; give --runs DIR if the runs were moved",
            recorded.display()
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_marker_names_its_kind_and_nothing_is_not_ours() {
        let root = tempfile::tempdir().expect("temp dir");
        for (marker, kind, _) in MARKERS {
            let d = root.path().join(marker.replace('.', "_"));
            fs::create_dir(&d).expect("mkdir");
            fs::write(d.join(marker), "{}").expect("write");
            assert_eq!(recognise(&d).expect("kind"), kind, "{marker}");
        }
        let foreign = root.path().join("foreign");
        fs::create_dir(&foreign).expect("mkdir");
        fs::write(foreign.join("notes.txt"), "hello").expect("write");
        let e = recognise(&foreign).expect_err("not ours").to_string();
        assert!(
            e.contains("was not written by pdimpact") && e.contains("sweep.json"),
            "{e}"
        );
    }

    #[test]
    fn a_file_points_to_its_folder_and_a_missing_folder_is_named() {
        let root = tempfile::tempdir().expect("temp dir");
        fs::write(root.path().join("sweep.json"), "{}").expect("write");
        let csv = root.path().join("sweep.csv");
        fs::write(&csv, "").expect("write");
        let e = recognise(&csv).expect_err("a file").to_string();
        assert!(
            e.contains("is a file, not a folder") && e.contains("did you mean"),
            "{e}"
        );
        let gone = root.path().join("gone");
        let e = recognise(&gone).expect_err("missing").to_string();
        assert!(e.ends_with("no such folder"), "{e}");
    }

    #[test]
    fn a_folder_being_built_names_the_process_writing_it() {
        let root = tempfile::tempdir().expect("temp dir");
        let me = std::process::id();
        fs::create_dir(root.path().join(format!(".out.pdimpact-{me}-0"))).expect("mkdir");
        let e = recognise(&root.path().join("out"))
            .expect_err("missing")
            .to_string();
        assert!(e.contains(&format!("process {me} is writing it")), "{e}");
    }

    #[test]
    fn runs_are_found_under_runs_or_where_recorded() {
        let root = tempfile::tempdir().expect("temp dir");
        let store = root.path().join("paper/runs/iso-60-abc");
        fs::create_dir_all(&store).expect("mkdir");
        fs::write(store.join(MANIFEST), "{}").expect("write");
        let recorded = Path::new("elsewhere/runs/iso-60-abc");
        let card = root.path().join("paper");
        assert_eq!(find_run(recorded, &card, None), Some(store.clone()));
        assert_eq!(
            find_run(recorded, &card.join("limits/iso"), None),
            Some(store.clone())
        );
        assert_eq!(find_run(recorded, root.path(), None), None);
        let moved = root.path().join("paper/runs");
        assert_eq!(find_run(recorded, root.path(), Some(&moved)), Some(store));
    }
}
