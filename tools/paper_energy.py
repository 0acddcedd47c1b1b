#!/usr/bin/env python3
"""Where the projectile's energy went, for every run of a `pdimpact paper` scorecard (standard library only).

    python3 tools/paper_energy.py DIR/scorecard.json            # a Markdown table, one row per run
    python3 tools/paper_energy.py DIR/scorecard.json --csv      # the same as CSV

Each row is read from the run's own `summary.json` (its `energy_j`, `projectile`, `damage` and
`broken_bonds_by_family` fields; docs/MODEL.md §7 defines them): the ball's kinetic energy before and
after, the energy carried away by broken bonds, the damping dissipation, the plate's kinetic and strain
energy at the end, the fraction of bonds broken, and the energy per broken bond. The last column
extrapolates that energy to every bond of the plate: the energy the plate would absorb if all its bonds
broke at the same mean energy, a scale for "how much can breaking alone take".

The scorecard names its runs by absolute folder; run this where those folders are.
"""

import csv
import json
import sys

COLUMNS = [
    ("run", "run"),
    ("v0_m_s", "v0 (m/s)"),
    ("ke0_j", "ball KE before (J)"),
    ("ke_end_j", "ball KE after (J)"),
    ("broken_j", "broken bonds (J)"),
    ("damping_j", "damping (J)"),
    ("plate_kinetic_j", "plate KE (J)"),
    ("strain_j", "strain (J)"),
    ("broken_fraction", "bonds broken"),
    ("uj_per_broken_bond", "µJ per broken bond"),
    ("all_bonds_j", "all bonds at that energy (J)"),
    ("perforated", "perforated"),
]


def row(label, folder):
    """One run's energy row from its summary.json."""
    with open(f"{folder}/summary.json", encoding="utf-8") as f:
        s = json.load(f)
    e, p = s["energy_j"], s["projectile"]
    broken = s["damage"]["broken_bond_fraction"] * s["bonds"]
    per_bond = e["broken_bonds"] / broken if broken > 0 else float("nan")
    return {
        "run": label,
        "v0_m_s": p["v0_m_s"],
        "ke0_j": e["projectile_kinetic_initial"],
        "ke_end_j": e["projectile_kinetic"],
        "broken_j": e["broken_bonds"],
        "damping_j": e["damping"],
        "plate_kinetic_j": e["plate_kinetic"],
        "strain_j": e["strain"],
        "broken_fraction": s["damage"]["broken_bond_fraction"],
        "uj_per_broken_bond": per_bond * 1e6,
        "all_bonds_j": per_bond * s["bonds"],
        "perforated": "yes" if p["perforated"] else "no",
    }


def main(argv):
    if len(argv) < 2 or argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0 if len(argv) >= 2 else 2
    try:
        with open(argv[1], encoding="utf-8") as f:
            card = json.load(f)
        runs = card["runs"]
    except (OSError, ValueError, KeyError) as e:
        print(f"{argv[1]}: not a readable scorecard.json ({e})", file=sys.stderr)
        return 2
    rows = []
    for r in runs:
        try:
            rows.append(row(r["label"], r["dir"]))
        except (OSError, ValueError, KeyError) as e:
            print(f"{r.get('dir', '?')}: skipped, no readable summary.json ({e})", file=sys.stderr)
    plate = lambda r: (r["run"].split("-")[0], r["v0_m_s"], r["run"])
    rows.sort(key=plate)
    if "--csv" in argv[2:]:
        w = csv.DictWriter(sys.stdout, fieldnames=[k for k, _ in COLUMNS])
        w.writeheader()
        w.writerows(rows)
        return 0
    print("| " + " | ".join(h for _, h in COLUMNS) + " |")
    print("|" + "---|" * len(COLUMNS))
    for r in rows:
        cells = []
        for k, _ in COLUMNS:
            v = r[k]
            cells.append(f"{v:.3g}" if isinstance(v, float) else str(v))
        print("| " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
