#!/usr/bin/env python3
"""Where the projectile's energy went, for every run of a `pdimpact paper` scorecard (standard library only).

    python3 tools/paper_energy.py DIR/scorecard.json            # a Markdown table, one row per run
    python3 tools/paper_energy.py DIR/scorecard.json --csv      # the same as CSV

Each row is read from the run's own `summary.json` (its `energy_j`, `projectile`, `damage` and
`broken_bonds_by_family` fields; docs/MODEL.md §7 defines them): the ball's kinetic energy before and
after, the energy carried away by broken bonds, the damping dissipation, the plate's kinetic and strain
energy at the end, the fraction of bonds broken, and the plate's breaking capacity (`breaking_capacity_j`:
what breaking every bond that can stretch would absorb; "–" in runs written before pdimpact reported it).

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
    ("capacity_j", "breaking capacity (J)"),
    ("perforated", "perforated"),
]


def row(label, folder):
    """One run's energy row from its summary.json."""
    with open(f"{folder}/summary.json", encoding="utf-8") as f:
        s = json.load(f)
    e, p = s["energy_j"], s["projectile"]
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
        "capacity_j": s.get("breaking_capacity_j", "–"),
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
