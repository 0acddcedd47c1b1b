#!/usr/bin/env python3
"""The rule changes of issue 20, old and new verdict, on every card (standard library only).

    python3 tools/paper_rule_changes.py docs/paper-study/NAME [docs/paper-study/NAME ...]

Each DIR holds a card's evidence.json and scorecard.json. The new verdicts are the card's own (the
current rules, src/study/rules.rs); the old ones apply the rules of commit b8eb85c to the same evidence:

  6  old: each area >= 1 mm2 at 60 or 100 m/s grows (area(100) > area(60)); new: or area(100) is the
     region's geometric maximum.
  8  old: mean phi(patch r < Rp/2) < mean phi(annulus Rp/2..Rp) at 100 m/s; new: patch mean < phi_c and
     annulus - patch >= 0.1.
  14 old: iso-60 onsets from the time series, t(edge) < t(bottom) < t(top); new: the abstract's velocity
     order over each plate's runs (cases and limit probes).
  2  unchanged (its symmetry half is now said to be a sanity check).

A statement a card cannot decide (a missing case) is shown as "-".
"""

import json
import sys

A_MIN = 1.0


def load(folder):
    with open(f"{folder}/evidence.json", encoding="utf-8") as f:
        ev = json.load(f)
    with open(f"{folder}/scorecard.json", encoding="utf-8") as f:
        card = json.load(f)
    return ev, card


def old6(cases):
    for p in ("iso", "lam0", "lam45"):
        lo, hi = cases.get(f"{p}-60"), cases.get(f"{p}-100")
        if lo is None or hi is None:
            return None
        for k in ("top_mm2", "bottom_mm2", "edge_mm2"):
            a, b = lo["areas"][k], hi["areas"][k]
            if max(a, b) >= A_MIN and not b > a:
                return False
    return True


def old8(cases):
    for p in ("iso", "lam0", "lam45"):
        o = cases.get(f"{p}-100")
        if o is None:
            return None
        if not o["ring"]["patch_mean"] < o["ring"]["annulus_mean"]:
            return False
    return True


def old14(cases):
    o = cases.get("iso-60")
    if o is None:
        return None
    t = o["onset"]
    e, b, top = t.get("edge_s"), t.get("bottom_s"), t.get("top_s")
    return e is not None and b is not None and top is not None and e < b < top


def mark(v):
    return "-" if v is None else ("**yes**" if v else "no")


def main(folders):
    print("| card | 6 old | 6 new | 8 old | 8 new | 14 old | 14 new |")
    print("|---|---|---|---|---|---|---|")
    for folder in folders:
        ev, card = load(folder)
        cases = ev["evidence"]["cases"]
        new = {s["id"]: (None if s.get("missing") else s["reproduced"]) for s in card["statements"]}
        name = folder.rstrip("/").split("/")[-1]
        print(
            f"| `{name}` | {mark(old6(cases))} | {mark(new.get(6))} | {mark(old8(cases))} | "
            f"{mark(new.get(8))} | {mark(old14(cases))} | {mark(new.get(14))} |"
        )


if __name__ == "__main__":
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    main(sys.argv[1:])
