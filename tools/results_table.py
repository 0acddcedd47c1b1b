#!/usr/bin/env python3
"""The README's table "Results: the paper's cases", from the run folders of the fourteen paper presets.

    python3 tools/results_table.py --runs out/results                        # table from existing runs
    python3 tools/results_table.py --runs out/results --bin target/release/pdimpact --threads 1

With --bin, every preset whose folder RUNS/PRESET is missing or incomplete is first run as
`BIN run --preset PRESET --out RUNS/PRESET --threads N -q --no-vtu --no-frames` (the preset as shipped, to
its docs/MODEL.md §8 end time). The table is printed on stdout, followed by a line naming the commit of the
binary that made the runs (`program.git_commit` of every manifest.json; the script refuses runs of two
commits, runs with --set overrides, and interrupted or failed runs). Standard library only.
"""

import argparse
import json
import subprocess
import sys
from pathlib import Path

PRESETS = [
    "iso-60",
    "iso-60-pmb",
    "iso-100",
    "iso-200",
    "lam0-60",
    "lam0-100",
    "lam0-200",
    "lam45-60",
    "lam45-100",
    "lam45-200",
    "lam45-pmb-60",
    "lam45-pmb-100",
    "lam45-pmb-140",
    "lam45-rate-140",
]

HEADER = (
    "| preset | steps | wall (s) | v0 → v_final (m/s) | outcome | top (centre/edge) mm² "
    "| bottom (centre/edge) mm² | edge slice mm² | delamination per interface mm² | balance error |\n"
    "|---|---|---|---|---|---|---|---|---|---|"
)


class RunError(Exception):
    """A run folder that cannot go into the table (missing, incomplete, another case or commit)."""


def area(x):
    """An area in mm²: damaged areas are whole multiples of a node's face (0.25 mm²), shown exactly."""
    return f"{x:.2f}".rstrip("0").rstrip(".")


def load(folder, preset):
    """summary.json and manifest.json of one complete run of `preset` as shipped."""
    try:
        summary = json.loads((folder / "summary.json").read_text())
        manifest = json.loads((folder / "manifest.json").read_text())
    except (OSError, ValueError) as e:
        raise RunError(f"{folder}: no complete run ({e})") from e
    if summary.get("interrupted") or summary.get("failure"):
        raise RunError(f"{folder}: the run was interrupted or failed")
    case = manifest.get("case", {})
    if summary.get("preset") != preset or case.get("overrides"):
        raise RunError(
            f"{folder}: a run of {summary.get('preset')!r} with overrides {case.get('overrides')}, "
            f"not the preset {preset} as shipped"
        )
    return summary, manifest


def row(summary):
    """One Markdown row of the table."""
    d, p, e = summary["damage"], summary["projectile"], summary["energy_j"]
    delam = summary.get("delamination_mm2") or []
    balance = abs(e["balance_error"]) / e["projectile_kinetic_initial"]
    cells = [
        f"`{summary['preset']}`",
        str(summary["steps"]),
        f"{summary['wall_time_s']:.0f}",
        f"{p['v0_m_s']:g} → {p['v_final_m_s']:.1f}",
        p["outcome"],
        f"{area(d['top_area_mm2'])} ({area(d['top_centre_area_mm2'])}/{area(d['top_edge_area_mm2'])})",
        f"{area(d['bottom_area_mm2'])} ({area(d['bottom_centre_area_mm2'])}/"
        f"{area(d['bottom_edge_area_mm2'])})",
        area(d["edge_area_mm2"]),
        ", ".join(f"{x:.0f}" for x in delam) if delam else "–",
        f"{100 * balance:.2f}%",
    ]
    return "| " + " | ".join(cells) + " |"


def table(runs, presets=PRESETS):
    """The table and the provenance line, from RUNS/PRESET for each preset."""
    rows, commits, threads = [], set(), set()
    for preset in presets:
        summary, manifest = load(runs / preset, preset)
        commits.add(manifest["program"]["git_commit"])
        threads.add(summary["threads"])
        rows.append(row(summary))
    if len(commits) != 1:
        raise RunError(f"the runs were made by different binaries: {sorted(commits)}")
    (commit,) = commits
    note = (
        f"Made by `tools/results_table.py` from runs of pdimpact `{commit}` (`git_commit` in each "
        f"`manifest.json`), {'/'.join(str(t) for t in sorted(threads))} thread(s) per run."
    )
    return "\n".join([HEADER, *rows]), note


def run_missing(runs, binary, threads, presets=PRESETS):
    """Run every preset whose folder is not a complete run of it."""
    for preset in presets:
        try:
            load(runs / preset, preset)
            continue
        except RunError:
            pass
        cmd = [str(binary), "run", "--preset", preset, "--out", str(runs / preset), "-q", "--no-vtu",
               "--no-frames"]
        if threads:
            cmd += ["--threads", str(threads)]
        print("running:", " ".join(cmd), file=sys.stderr)
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=Path, required=True, help="folder holding one run folder per preset")
    ap.add_argument("--bin", type=Path, help="pdimpact binary: run the presets that are missing first")
    ap.add_argument("--threads", type=int, help="--threads of those runs (default: all cores)")
    args = ap.parse_args(argv)
    try:
        if args.bin:
            args.runs.mkdir(parents=True, exist_ok=True)
            run_missing(args.runs, args.bin, args.threads)
        text, note = table(args.runs)
    except (RunError, subprocess.CalledProcessError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(text)
    print()
    print(note)
    return 0


if __name__ == "__main__":
    sys.exit(main())
