#!/usr/bin/env bash
# Optional cross-check against LAMMPS's PERI package (not part of CI). Installs LAMMPS from PyPI into a
# virtual environment, runs the same discrete model in both codes and compares the indenter force and
# the damage field. Usage: crosscheck/lammps/run.sh [work-dir]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
work=${1:-/tmp/pdimpact-lammps}
mkdir -p "$work" && cd "$work"
[ -x venv/bin/python ] || { python3 -m venv venv && venv/bin/pip install -q lammps mpich; }
lmp=$(ls venv/lib/python3*/site-packages/lammps/lmp)
export LD_LIBRARY_PATH="$work/venv/lib"
"$lmp" -in "$here/in.small-plate" -log log.small-plate > lammps.out
cargo run --release --manifest-path "$here/../../Cargo.toml" -- run --preset "$here/small-plate.toml" --out pdimpact --quiet > pdimpact.out
python3 "$here/compare.py" lammps.out dump.plate pdimpact
