#!/usr/bin/env python3
"""The tables of docs/PAPER-STUDY.md from `pdimpact paper` scorecards (standard library only).

    python3 tools/paper_tables.py cards   NAME=DIR [NAME=DIR ...]   # statements side by side, then limits
    python3 tools/paper_tables.py screens NAME=DIR [NAME=DIR ...]   # the Table 1 screens

DIR is an output folder of `pdimpact paper` (it holds scorecard.json); NAME is the column or row label.
`cards` wants full or quick scorecards (15 statements), `screens` wants any scorecard that has the three
Table 1 cases (a `--screen` one, or a full or quick one). The screens table reads each Table 1 run's
summary.json for its final velocity, so run it where the run folders named in the scorecard are.
"""

import json
import sys


def load(args):
    """(name, scorecard) for every NAME=DIR argument."""
    cards = []
    for a in args:
        name, sep, folder = a.partition("=")
        if not sep:
            raise SystemExit(f"{a}: expected NAME=DIR")
        path = f"{folder}/scorecard.json"
        try:
            with open(path, encoding="utf-8") as f:
                cards.append((name, json.load(f)))
        except (OSError, ValueError) as e:
            raise SystemExit(f"{path}: not a readable scorecard ({e})")
    return cards


def yes(flag):
    return "**yes**" if flag else "no"


def cards_table(cards):
    """Statements as rows, hypotheses as columns; then the ballistic limits and the cost."""
    for name, c in cards:
        if c.get("screen"):
            raise SystemExit(f"{name}: a screen has 4 statements; use `screens`")
    first = cards[0][1]["statements"]
    print("| # | statement | " + " | ".join(f"`{n}`" for n, _ in cards) + " |")
    print("|---|---|" + "---|" * len(cards))
    for i, st in enumerate(first):
        cells = [yes(c["statements"][i]["reproduced"]) for _, c in cards]
        print(f"| {st['id']} | {st['text']} | " + " | ".join(cells) + " |")
    print("| | **score** | " + " | ".join(f"**{c['score']}/15**" for _, c in cards) + " |")
    print()
    print("| hypothesis | iso bracket (m/s) | (0)6 bracket | (±45/0)s bracket | runs | total run time (s) "
          "| LJ v_bl iso / lam0 / lam45 |")
    print("|---|---|---|---|---|---|---|")

    def bracket(limit):
        lo, hi = limit["bracket_m_s"]
        text = lambda v: "∞" if v is None else f"{v:g}"
        return f"{text(lo)} – {text(hi)}"

    for name, c in cards:
        lim = c["limits"]
        plates = ["iso", "lam0", "lam45"]
        fit = " / ".join("–" if lim[p]["v_bl_fit_m_s"] is None else f"{lim[p]['v_bl_fit_m_s']:.1f}"
                         for p in plates)
        cost = sum(r["wall_time_s"] for r in c["runs"])
        print(f"| `{name}` | " + " | ".join(bracket(lim[p]) for p in plates)
              + f" | {len(c['runs'])} | {cost:.0f} | {fit} |")


def screens_table(cards):
    """One row per hypothesis: statements 1–4 and the Table 1 areas, perforation and cost."""
    print("| hypothesis | 1 | 2 | 3 | 4 | score | iso-60 edge / top-c / bottom-c (mm²) | lam0-60 | lam45-60 "
          "| perforated? (P/n) and final velocity (m/s), iso · lam0 · lam45 | run time (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for name, c in cards:
        st = {s["id"]: s for s in c["statements"]}
        runs = {r["label"]: r for r in c["runs"]}
        perf, cost = [], 0.0
        for label in ["iso-60", "lam0-60", "lam45-60"]:
            with open(runs[label]["dir"] + "/summary.json", encoding="utf-8") as f:
                p = json.load(f)["projectile"]
            cost += runs[label]["wall_time_s"]
            perf.append(f"{'P' if p['perforated'] else 'n'} {p['v_final_m_s']:.0f}")
        n = lambda i, k: f"{st[i]['numbers'][k]:g}"
        areas = lambda i, plate: " / ".join(n(i, f"{plate} {k}") for k in ("edge", "top-centre", "bottom-centre"))
        score = sum(st[i]["reproduced"] for i in (1, 2, 3, 4))
        print(f"| `{name}` | " + " | ".join(yes(st[i]["reproduced"]) for i in (1, 2, 3, 4))
              + f" | {score}/4 | {areas(1, 'iso-60')} | {areas(3, 'lam0-60')} | {areas(4, 'lam45-60')} | "
              + " · ".join(perf) + f" | {cost:.0f} |")


def main(argv):
    if len(argv) < 3 or argv[1] not in ("cards", "screens"):
        print(__doc__)
        return 2
    cards = load(argv[2:])
    (cards_table if argv[1] == "cards" else screens_table)(cards)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
