//! The two job scripts of `sweep --emit-jobs`: a Slurm job array (`sweep.slurm`) and a GNU parallel
//! script (`run-parallel.sh`). Both run each point as `pdimpact sweep --run-point LABEL` from the
//! emit folder, which skips a point whose results are complete, so a user can simply resubmit after a
//! failure; each point's output goes to `logs/LABEL.log`.

/// What both scripts need to know.
#[derive(Debug, Clone)]
pub struct Jobs<'a> {
    /// Slurm job name of the array (`pdimpact-FOLDER`).
    pub name: &'a str,
    /// Absolute path of the emit folder (no whitespace, no `%`: Slurm's `#SBATCH` lines are not shell).
    pub dir: &'a str,
    /// Absolute path of the pdimpact binary that emitted the jobs.
    pub binary: &'a str,
    /// Point labels in array-index order.
    pub labels: &'a [&'a str],
    /// Threads per point (`--threads`, else [`super::DEFAULT_THREADS`]).
    pub threads: usize,
    /// Whether `--threads` was given (else run-parallel.sh shares the cores among its jobs).
    pub threads_given: bool,
    /// `--jobs` at emit time: the default of run-parallel.sh.
    pub jobs: usize,
    /// Slurm `--time` (`D-HH:MM:SS`) and `--mem` (`NNNM`) requests.
    pub time: String,
    pub mem: String,
    /// Comment lines (without `# `) that say how the requests were estimated.
    pub estimate_note: Vec<String>,
}

/// `s` quoted for a POSIX shell.
pub fn sh_quote(s: &str) -> String {
    if !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./+=:@,".contains(c))
    {
        return s.to_string();
    }
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// Chooses the binary: `$PDIMPACT` if set, else the emitting binary, else `pdimpact` on PATH. The
/// emitting binary's path is quoted in an assignment of its own: inside `"${PDIMPACT:-…}"` quotes
/// would be kept as part of the path.
fn binary_lines(binary: &str) -> String {
    format!(
        "EMITTED_BY={}\nPDIMPACT=\"${{PDIMPACT:-$EMITTED_BY}}\"\ncommand -v \"$PDIMPACT\" >/dev/null 2>&1 || PDIMPACT=pdimpact\n",
        sh_quote(binary)
    )
}

/// A Slurm job array with one task per point.
pub fn slurm_script(j: &Jobs) -> String {
    let quoted: Vec<String> = j.labels.iter().map(|l| sh_quote(l)).collect();
    let note: String = j.estimate_note.iter().map(|l| format!("# {l}\n")).collect();
    format!(
        r#"#!/bin/bash
# pdimpact sweep as a Slurm job array, one task per point: sbatch {dir}/sweep.slurm
# (from any folder). Resubmitting skips the points whose results are complete; to run only some
# points give their array indices: sbatch --array=1,3 sweep.slurm. Then merge the results with
# pdimpact sweep --collect {dir}
#
# CPUs per task: from `sweep --emit-jobs --threads N` ({threads} here); change it with
# sbatch --cpus-per-task=N (the task uses every CPU it gets). The requests below can be overridden the
# same way (sbatch --time=... --mem=...).
{note}# Binary: $PDIMPACT if set, else the one that wrote this file, else pdimpact on PATH.
# Output of each point: logs/LABEL.log (appended per attempt); logs/slurm-*.out only holds what
# happens before the task knows its point.
#SBATCH --job-name={name}
#SBATCH --array=0-{last}
#SBATCH --cpus-per-task={threads}
#SBATCH --time={time}
#SBATCH --mem={mem}
#SBATCH --chdir={dir}
#SBATCH --output={dir}/logs/slurm-%A_%a.out
set -euo pipefail
cd {qdir}
{binary}POINTS=({points})
P=${{POINTS[$SLURM_ARRAY_TASK_ID]}}
mkdir -p "$(dirname "logs/$P.log")"
exec >>"logs/$P.log" 2>&1
echo "== $P: Slurm job ${{SLURM_ARRAY_JOB_ID:-?}}_${{SLURM_ARRAY_TASK_ID}} on $(hostname) at $(date -u +%FT%TZ)"
"$PDIMPACT" sweep --run-point "$P" --quiet --threads "${{SLURM_CPUS_PER_TASK:-{threads}}}"
"#,
        name = j.name,
        dir = j.dir,
        qdir = sh_quote(j.dir),
        threads = j.threads,
        last = j.labels.len().saturating_sub(1),
        time = j.time,
        mem = j.mem,
        binary = binary_lines(j.binary),
        points = quoted.join(" "),
    )
}

/// A GNU parallel script over the points: `./run-parallel.sh [JOBS [POINT...]]`.
pub fn parallel_script(j: &Jobs) -> String {
    let quoted: Vec<String> = j.labels.iter().map(|l| sh_quote(l)).collect();
    let threads = if j.threads_given {
        j.threads.to_string()
    } else {
        "$(( $(nproc) / JOBS ))".to_string()
    };
    format!(
        r#"#!/bin/sh
# pdimpact sweep with GNU parallel: ./run-parallel.sh [JOBS [POINT...]]
# JOBS points at a time (default {jobs}, from `sweep --jobs`), all points or the ones named. Points
# whose results are complete are skipped, so run it again after a failure. Each point's output goes to
# logs/POINT.log, parallel's job log is appended to logs/parallel.log. Then merge the results with
# pdimpact sweep --collect {dir}
# Binary: $PDIMPACT if set, else the one that wrote this file, else pdimpact on PATH.
# Threads per point: $THREADS if set, else {threads_doc}.
set -eu
cd {qdir}
JOBS=${{1:-{jobs}}}
case $JOBS in
  ''|*[!0-9]*|0) echo "run-parallel.sh: JOBS must be a whole number >= 1, not '$JOBS'" >&2; exit 2 ;;
esac
[ $# -gt 0 ] && shift
[ $# -gt 0 ] || set -- {points}
{binary}THREADS=${{THREADS:-{threads}}}
[ "$THREADS" -ge 1 ] 2>/dev/null || THREADS=1
export PDIMPACT THREADS
parallel --jobs "$JOBS" --joblog +logs/parallel.log \
  '"$PDIMPACT" sweep --run-point {{}} --quiet --threads "$THREADS" >>logs/{{}}.log 2>&1' \
  ::: "$@"
"#,
        dir = j.dir,
        qdir = sh_quote(j.dir),
        jobs = j.jobs,
        threads_doc = if j.threads_given {
            format!("{} (`sweep --threads`)", j.threads)
        } else {
            "cores / JOBS".to_string()
        },
        binary = binary_lines(j.binary),
        points = quoted.join(" "),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn jobs<'a>(labels: &'a [&'a str]) -> Jobs<'a> {
        Jobs {
            name: "pdimpact-sw",
            dir: "/data/sw",
            binary: "/opt/pd/bin/pdimpact",
            labels,
            threads: 2,
            threads_given: true,
            jobs: 3,
            time: "0-00:10:00".into(),
            mem: "256M".into(),
            estimate_note: vec!["estimated".into()],
        }
    }

    #[test]
    fn slurm_array_covers_every_point_with_absolute_paths() {
        let s = slurm_script(&jobs(&["v030", "v040", "v050"]));
        for line in [
            "#SBATCH --array=0-2\n",
            "#SBATCH --cpus-per-task=2\n",
            "#SBATCH --chdir=/data/sw\n",
            "#SBATCH --output=/data/sw/logs/slurm-%A_%a.out\n",
            "#SBATCH --time=0-00:10:00\n",
            "#SBATCH --mem=256M\n",
            "POINTS=(v030 v040 v050)\n",
            "EMITTED_BY=/opt/pd/bin/pdimpact\nPDIMPACT=\"${PDIMPACT:-$EMITTED_BY}\"\n",
            "#SBATCH --job-name=pdimpact-sw\n",
            r#""$PDIMPACT" sweep --run-point "$P""#,
            "# estimated\n",
        ] {
            assert!(s.contains(line), "{line:?} missing from\n{s}");
        }
    }

    #[test]
    fn parallel_defaults_to_emit_jobs_and_refuses_zero() {
        let p = parallel_script(&jobs(&["v030", "v040"]));
        assert!(p.contains("set -- v030 v040\n"), "{p}");
        assert!(p.contains("JOBS=${1:-3}\n"), "{p}");
        assert!(p.contains("THREADS=${THREADS:-2}\n"), "{p}");
        assert!(p.contains("|0) echo"), "{p}");
        let shared = parallel_script(&Jobs {
            threads_given: false,
            ..jobs(&["v030"])
        });
        assert!(shared.contains("$(( $(nproc) / JOBS ))"), "{shared}");
    }

    #[test]
    fn a_binary_path_that_needs_quoting_is_assigned_on_its_own() {
        let lines = binary_lines("/p/bin x/it's");
        assert!(
            lines.starts_with(
                "EMITTED_BY='/p/bin x/it'\\''s'\nPDIMPACT=\"${PDIMPACT:-$EMITTED_BY}\"\n"
            ),
            "{lines}"
        );
        let out = std::process::Command::new("sh")
            .arg("-c")
            .arg(format!("{lines}printf %s \"$PDIMPACT\""))
            .env("PATH", "/usr/bin:/bin")
            .env_remove("PDIMPACT")
            .output()
            .expect("sh");
        // Not on this machine, so the script falls back to PATH; the assignment itself parsed.
        assert_eq!(String::from_utf8_lossy(&out.stdout), "pdimpact");
        assert!(out.status.success());
    }

    #[test]
    fn shell_quoting() {
        assert_eq!(sh_quote("v062p5"), "v062p5");
        assert_eq!(sh_quote("/a b/c"), "'/a b/c'");
        assert_eq!(sh_quote("it's"), r"'it'\''s'");
        assert_eq!(sh_quote(""), "''");
    }
}
