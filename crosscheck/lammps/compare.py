"""Compare LAMMPS (thermo f_ind[3], dump c_dmg) with pdimpact (timeseries.csv, damage.csv)."""
import csv
import sys

thermo, dump, ours = sys.argv[1:4]
V = 1.25e-10  # node volume: LAMMPS PERI forces are force densities
lmp = {}
for line in open(thermo):
    parts = line.split()
    if len(parts) == 4 and parts[0].isdigit():
        lmp[int(parts[0])] = (-float(parts[2]) * V, float(parts[3]))
rows = {round(float(r["t_s"]) / 1e-7): r for r in csv.DictReader(open(f"{ours}/timeseries.csv"))}
worst = 0.0
print("step  force LAMMPS (N)   force pdimpact (N)")
for step, (force, _) in sorted(lmp.items()):
    if step in rows:
        mine = float(rows[step]["contact_force_n"])
        print(f"{step:4d}  {force:16.8e}  {mine:16.8e}")
        if abs(force) > 1:
            worst = max(worst, abs(mine - force) / abs(force))
atoms = open(dump).read().split("ITEM: ATOMS")[-1].strip().split("\n")[1:]
d_lmp = sorted(float(a.split()[4]) for a in atoms)
d_me = sorted(float(r["damage"]) for r in csv.DictReader(open(f"{ours}/damage.csv")))
diff = max(abs(a - b) for a, b in zip(d_lmp, d_me))
print(f"largest relative force difference {worst:.2e}; nodes {len(d_lmp)} vs {len(d_me)}; "
      f"total damage {sum(d_lmp):.8f} vs {sum(d_me):.8f}; largest difference of sorted damage {diff:.1e}")
