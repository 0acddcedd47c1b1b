#!/usr/bin/env python3
"""The paper's Fig. 9 from Python: damaged area of the top and bottom faces against impact velocity.

    python examples/fig9.py                       # a short velocity sweep of small-plate, run here
    python examples/fig9.py --preset iso-60 --velocities 40,60,80,100,120 --threads 2
    python examples/fig9.py SWEEP_DIR             # or the folder of `pdimpact sweep --out SWEEP_DIR`

Writes fig9.png (--png PATH to choose). Needs matplotlib (`pip install matplotlib`); without a display
set MPLBACKEND=Agg. The areas are the nodes with damage φ ≥ φ_c (the preset's output.damage_threshold)
times a², as in summary.json and sweep.csv (docs/MODEL.md §7).
"""

import argparse
import sys

import matplotlib.pyplot as plt
import numpy as np

import pdimpact


def sweep_here(preset, velocities, threads, overrides):
    """Run the preset at each velocity; the columns Fig. 9 needs, as a sweep's table has them."""
    rows = []
    for v in velocities:
        run = pdimpact.run(preset, set={**overrides, "projectile.velocity_m_s": v}, threads=threads)
        d = run.summary["damage"]
        rows.append((v, d["top_area_mm2"], d["bottom_area_mm2"], run.summary["projectile"]["perforated"]))
        print(f"  {v:7.1f} m/s: top {d['top_area_mm2']:8.2f} mm², bottom {d['bottom_area_mm2']:8.2f} mm²")
    v, top, bottom, perforated = (np.array(c) for c in zip(*rows))
    threshold = run.summary["damage"]["threshold"]
    return {"velocity_m_s": v, "top_area_mm2": top, "bottom_area_mm2": bottom, "perforated": perforated}, threshold


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("sweep", nargs="?", help="a sweep folder (pdimpact sweep --out); else run one here")
    parser.add_argument("--preset", default="small-plate", help="preset to sweep (default: small-plate)")
    parser.add_argument("--velocities", default="60,100,140,180", help="m/s, comma-separated")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override (repeatable)")
    parser.add_argument("--threads", type=int, default=None, help="worker threads (default: all cores)")
    parser.add_argument("--png", default="fig9.png", help="output picture (default: fig9.png)")
    args = parser.parse_args(argv)

    if args.sweep:
        sweep = pdimpact.open(args.sweep)
        if not isinstance(sweep, pdimpact.Sweep):
            parser.error(f"{args.sweep} is a {type(sweep).__name__} folder, not a sweep")
        table = sweep.table
        if "velocity_m_s" not in table or not len(table["velocity_m_s"]):
            parser.error(f"{args.sweep}: no finished point yet (its sweep.csv is empty)")
        title = f"{sweep.info['preset']} (sweep {args.sweep})"
        threshold = sweep.info["damage_threshold"]
    else:
        velocities = [float(v) for v in args.velocities.split(",")]
        overrides = dict(kv.split("=", 1) for kv in args.set)
        print(f"{args.preset} at {', '.join(f'{v:g}' for v in velocities)} m/s:")
        table, threshold = sweep_here(args.preset, velocities, args.threads, overrides)
        title = args.preset

    v = table["velocity_m_s"]
    order = np.argsort(v)
    fig, ax = plt.subplots(figsize=(6.4, 4.4), dpi=120)
    ax.plot(v[order], table["top_area_mm2"][order], "o-", label="top (impacted) face")
    ax.plot(v[order], table["bottom_area_mm2"][order], "s--", label="bottom face")
    perforated = np.asarray(table["perforated"], dtype=bool)
    if perforated.any():
        ax.plot(v[perforated], table["bottom_area_mm2"][perforated], "kx", ms=9, label="perforated")
    ax.set_xlabel("impact velocity (m/s)")
    ax.set_ylabel(f"damaged area, φ ≥ {threshold:g} (mm²)")
    ax.set_title(f"Fig. 9: damaged area vs impact velocity — {title}", fontsize=10)
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.png)
    print(f"wrote {args.png}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
