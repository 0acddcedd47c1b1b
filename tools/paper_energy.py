#!/usr/bin/env python3
"""Where the projectile's energy went, for every case of a card (standard library only).

    python3 tools/paper_energy.py docs/paper-study/NAME          # a Markdown table, one row per case
    python3 tools/paper_energy.py docs/paper-study/NAME --csv    # the same as CSV

Read from the card's committed evidence.json (each case's `energy_j` at the time it was read: the ball's
kinetic energy before and after, the energy carried away by broken bonds, the damping dissipation, the
plate's kinetic and strain energy; docs/MODEL.md §7 defines them) and its outcome. No run folder is needed.
"""

import csv
import json
import sys

COLUMNS = ["case", "read at (µs)", "ball before (J)", "ball after (J)", "broken bonds (J)",
           "damping (J)", "plate kinetic (J)", "strain (J)", "outcome", "velocity (m/s)"]


def rows(folder):
    with open(f"{folder}/evidence.json", encoding="utf-8") as f:
        ev = json.load(f)
    out = []
    for label, o in ev["evidence"]["cases"].items():
        e = o["energy_j"]
        out.append([label, f"{o['time_s'] * 1e6:g}", f"{e['projectile_kinetic_initial']:.3g}",
                    f"{e['projectile_kinetic']:.3g}", f"{e['broken_bonds']:.3g}", f"{e['damping']:.3g}",
                    f"{e['plate_kinetic']:.3g}", f"{e['strain']:.3g}", o["end"], f"{o['residual_m_s']:.1f}"])
    return out


def main(argv):
    if not argv:
        raise SystemExit(__doc__)
    table = rows(argv[0])
    if "--csv" in argv[1:]:
        w = csv.writer(sys.stdout)
        w.writerow(COLUMNS)
        w.writerows(table)
        return
    print("| " + " | ".join(COLUMNS) + " |")
    print("|" + "---|" * len(COLUMNS))
    for r in table:
        print("| " + " | ".join(r) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])
