#!/usr/bin/env python3
"""Independent value of the breaking capacity of the paper's three plates (standard library only).

    python3 crosscheck/breaking_capacity.py

The breaking capacity is the energy the plate would absorb if every bond that can stretch broke at its
family's critical stretch: the sum over bonds (each once) of ½·c·s_c²·‖ξ‖·V², leaving out the bonds whose
two ends are both clamped (docs/MODEL.md §7: the energy a bond carries away when it breaks). This script
builds the lattice, the bond families and the constants from the formulas of docs/MODEL.md §1–§4 and the
paper's inputs, without any of pdimpact's code; `tests/it/verification.rs` compares pdimpact's
`Body::breaking_capacity_j` with the numbers it prints.
"""

import math

A = 0.5e-3  # lattice spacing (m), §1
R = 20e-3  # plate radius (m)
LAYERS = 6  # h = 3 mm
DELTA = 1.5e-3  # horizon (m)
V = A**3
CLAMP = DELTA  # clamp width w = δ [D9]

# Isotropic epoxy (§3).
K, G0 = 2.528e9, 2370.0
C_ISO = 18 * K / (math.pi * DELTA**4)
S_ISO = math.sqrt(5 * G0 / (9 * K * DELTA))

# Carbon/epoxy laminate (§4, Eqs. 16, 17, 22, 23).
E1, E2, KAPPA, EM = 142.1e9, 8.73e9, 0.10, 3.792e9
GF, GM = 2.842e4, 2370.0
CM = 8 * (1 - KAPPA) * E1 * E2 / ((E1 - E2 / 9) * math.pi * A * DELTA**3)
CF0 = 2 * KAPPA * E1 * (E1 - E2) / ((E1 - E2 / 9) * 2 * (A + 2 * A + 3 * A) * V)
CF45 = math.sqrt(2) * CF0  # [D4]: Σ‖ξ‖ along the diagonal is 6√2·a
SF = math.sqrt(10 * GF / (math.pi * CF0 * DELTA**5))
SM = math.sqrt(10 * GM / (math.pi * CM * DELTA**5))


def offsets(max_dk):
    """Forward lattice offsets inside the horizon (each bond once), |dz| ≤ max_dk."""
    out = []
    for dk in range(0, max_dk + 1):
        for di in range(-3, 4):
            for dj in range(-3, 4):
                if (dk, di, dj) > (0, 0, 0) and di * di + dj * dj + dk * dk <= 9 * (1 + 1e-9):
                    out.append((di, dj, dk))
    return out


# Eq. 22: c_in = Em·A / Σ_i Σ_j cos³α V_i V_j; per node the sum runs over its 25 bonds to one adjacent
# layer, and the area per node is a², so c_in = Em·a² / (V² Σ_j cos³α_j).
COS3 = sum((1 / math.sqrt(di * di + dj * dj + 1)) ** 3 for di, dj, dk in offsets(1) if dk == 1)
CIN = EM * A * A / (V * V * COS3)
SIN = math.sqrt(10 * GM / (math.pi * CIN * DELTA**5))

N = round(R / A)
COLUMNS = [(i, j) for i in range(-N, N + 1) for j in range(-N, N + 1) if i * i + j * j <= N * N]
INDEX = {p: k for k, p in enumerate(COLUMNS)}
CLAMPED = [math.hypot(i, j) > (R - CLAMP) / A + 1e-9 for i, j in COLUMNS]


def pairs_per_layer_pair(di, dj):
    """Column pairs (p, p + (di, dj)) inside the plate, not both clamped."""
    n = 0
    for k, (i, j) in enumerate(COLUMNS):
        q = INDEX.get((i + di, j + dj))
        if q is not None and not (CLAMPED[k] and CLAMPED[q]):
            n += 1
    return n


def capacity(family_of, max_dk):
    total = 0.0
    for di, dj, dk in offsets(max_dk):
        length = math.sqrt(di * di + dj * dj + dk * dk) * A
        n = pairs_per_layer_pair(di, dj)
        for layer in range(LAYERS - dk):
            c, s = family_of(di, dj, dk, layer)
            total += 0.5 * c * s * s * length * V * V * n
    return total


def laminate(stack):
    steps = {0: (1, 0), 90: (0, 1), 45: (1, 1), -45: (1, -1)}

    def family(di, dj, dk, layer):
        if dk == 1:
            return CIN, SIN
        theta = stack[layer]
        sx, sy = steps[theta]
        if di * sy - dj * sx == 0:  # parallel to the fibre: matrix + fibre, breaks at sf
            return CM + (CF0 if theta in (0, 90) else CF45), SF
        return CM, SM

    return family


if __name__ == "__main__":
    print(f"iso   {capacity(lambda *_: (C_ISO, S_ISO), 3):.15e} J")
    print(f"lam0  {capacity(laminate([0] * 6), 1):.15e} J")
    print(f"lam45 {capacity(laminate([45, -45, 0, 0, -45, 45]), 1):.15e} J")
