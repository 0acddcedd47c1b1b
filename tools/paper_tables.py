#!/usr/bin/env python3
"""The tables of docs/PAPER-STUDY.md from committed cards (standard library only).

    python3 tools/paper_tables.py cards       DIR [DIR ...]        # statements side by side, score, cost
    python3 tools/paper_tables.py table1      DIR [DIR ...]        # 60 m/s areas and how each ball ended
    python3 tools/paper_tables.py sensitivity BASE DIR [DIR ...]   # statements each card flips against BASE
    python3 tools/paper_tables.py limits      DIR [DIR ...]        # ballistic-limit brackets
    python3 tools/paper_tables.py readings    ROOT LEVER [LEVER ...]  # each lever's quick card at every reading

For `readings`, the cards are ROOT/LEVER-quick and ROOT/LEVER-run-T-quick (T = 50us, 100us, 200us,
1000steps); the lever `defaults` has ROOT/defaults-quick and ROOT/run-T-quick. A missing card is left blank.

DIR is a card folder (evidence.json + scorecard.json, e.g. docs/paper-study/chi-x2-screen). Everything is
read from the committed files: no run folder is needed.
"""

import json
import sys


def load(folder):
    with open(f"{folder}/scorecard.json", encoding="utf-8") as f:
        card = json.load(f)
    with open(f"{folder}/evidence.json", encoding="utf-8") as f:
        ev = json.load(f)
    return folder.rstrip("/").split("/")[-1], card, ev


def yes(flag):
    return "**yes**" if flag else "no"


def verdicts(card):
    return {s["id"]: s["reproduced"] for s in card["statements"]}


def cards_table(folders):
    loaded = [load(f) for f in folders]
    ids = sorted({s["id"] for _, c, _ in loaded for s in c["statements"]})
    print("| # | " + " | ".join(f"`{n}`" for n, _, _ in loaded) + " |")
    print("|---|" + "---|" * len(loaded))
    for i in ids:
        row = []
        for _, c, _ in loaded:
            v = verdicts(c)
            row.append(yes(v[i]) if i in v else "")
        print(f"| {i} | " + " | ".join(row) + " |")
    print("| score | " + " | ".join(f"**{c['score']}/{c['of']}**" for _, c, _ in loaded) + " |")
    print("| runs | " + " | ".join(str(len(c["runs"])) for _, c, _ in loaded) + " |")
    print("| run time (s) | " + " | ".join(f"{c['run_time_s']:.0f}" for _, c, _ in loaded) + " |")


def short(end, v):
    return {"perforated": f"P {v:.0f}", "stopped": f"stopped {v:.0f}", "moving": f"moving {v:.0f}"}[end]


def table1(folders):
    print("| card | iso-60 edge / top-c / bottom-c (mm²) | lam0-60 | lam45-60 | iso · lam0 · lam45: outcome, velocity (m/s) | energy: damping / broken bonds at lam45-60 (J) |")
    print("|---|---|---|---|---|---|")
    for f in folders:
        name, _, ev = load(f)
        cases = ev["evidence"]["cases"]
        cells, ends = [], []
        for p in ("iso", "lam0", "lam45"):
            o = cases.get(f"{p}-60")
            if o is None:
                cells.append("–")
                ends.append("–")
                continue
            a = o["areas"]
            cells.append(f"{a['edge_mm2']:g} / {a['top_centre_mm2']:g} / {a['bottom_centre_mm2']:g}")
            ends.append(short(o["end"], o["residual_m_s"]))
        o = cases.get("lam45-60")
        energy = "–" if o is None else f"{o['energy_j']['damping']:.2f} / {o['energy_j']['broken_bonds']:.2f}"
        print(f"| `{name}` | " + " | ".join(cells) + " | " + " · ".join(ends) + f" | {energy} |")


def sensitivity(base, folders):
    bname, bcard, _ = load(base)
    bv = verdicts(bcard)
    print(f"| lever (against `{bname}`) | score | gained (no → yes) | lost (yes → no) |")
    print("|---|---|---|---|")
    for f in folders:
        name, c, _ = load(f)
        v = verdicts(c)
        common = sorted(set(v) & set(bv))
        gained = [str(i) for i in common if v[i] and not bv[i]]
        lost = [str(i) for i in common if bv[i] and not v[i]]
        base_score = sum(1 for i in common if bv[i])
        print(
            f"| `{name}` | {base_score} → {sum(1 for i in common if v[i])} of {len(common)} | "
            f"{', '.join(gained) or '–'} | {', '.join(lost) or '–'} |"
        )


def limits(folders):
    print("| card | iso bracket (m/s) | (0)6 | (±45/0)s | notes |")
    print("|---|---|---|---|---|")
    for f in folders:
        name, c, _ = load(f)
        cells, notes = [], []
        for p in ("iso", "lam0", "lam45"):
            l = c["limits"].get(p)
            if l is None:
                cells.append("–")
                continue
            b = l.get("bracket_m_s")
            cells.append(f"{b[0]:g} – {b[1]:g}" if b else "open")
            if l.get("range_error"):
                notes.append(f"{p}: {l['range_error']}")
            if l.get("fit_at_bounds"):
                notes.append(f"{p} fit at a bound: {'; '.join(l['fit_at_bounds'])}")
            if l.get("extended"):
                notes.append(f"{p}: {l['extended']} probes extended")
        print(f"| `{name}` | " + " | ".join(cells) + f" | {'; '.join(notes) or '–'} |")


READINGS = ("50us", "100us", "200us", "1000steps")


def readings(root, levers):
    print("| lever | preset run lengths | 50 µs | 100 µs | 200 µs | 1,000 steps |")
    print("|---|---|---|---|---|---|")
    for lever in levers:
        names = [f"{lever}-quick"] + [
            f"run-{r}-quick" if lever == "defaults" else f"{lever}-run-{r}-quick" for r in READINGS
        ]
        cells = []
        for n in names:
            try:
                _, c, _ = load(f"{root}/{n}")
            except FileNotFoundError:
                cells.append("")
                continue
            won = ", ".join(str(s["id"]) for s in c["statements"] if s["reproduced"])
            cells.append(f"**{c['score']}** ({won})")
        print(f"| `{lever}` | " + " | ".join(cells) + " |")


def main(argv):
    if len(argv) < 2:
        raise SystemExit(__doc__)
    what, rest = argv[0], argv[1:]
    if what == "cards":
        cards_table(rest)
    elif what == "table1":
        table1(rest)
    elif what == "sensitivity":
        sensitivity(rest[0], rest[1:])
    elif what == "limits":
        limits(rest)
    elif what == "readings":
        readings(rest[0], rest[1:])
    else:
        raise SystemExit(__doc__)


if __name__ == "__main__":
    main(sys.argv[1:])
