//! The bond force kernel: PMB and rate-dependent (Kelvin–Voigt) bonds, the break test and the
//! time-dependent critical stretch (docs/MODEL.md §2–§3, Eqs. 2–4, 6, 9–11).
//!
//! One call handles one slab (`model::bonds::Group`). Each bond is stored once; its pair force f is
//! computed once and applied as +f to the node and −f to the neighbour, both streamed from contiguous
//! memory. The slab writes only inside its `writes` range, and slabs of one colour have disjoint ranges;
//! the caller (`sim::schedule`) starts a slab only after the slabs of earlier colours whose ranges
//! overlap its own, so every node sums its terms in one fixed order whatever the thread count, and
//! results are bit-identical for 1 or N threads.
//! The loop body is branch-free so that the compiler vectorises it (AVX2/AVX-512 where the CPU has
//! them, chosen at run time; only IEEE add/mul/div/sqrt/min are used, so every code path gives the same
//! bits). Breaking is rare, so the loop of a run whose two ends do not overlap only marks the bonds
//! breaking now; the intact counts and broken-bond energies of those few are booked in a second, scalar
//! pass that runs only when one broke (every other bond would add 0 to them). Runs along x whose ends
//! overlap (a few stencils) book them in their loop.

use super::isa;
use crate::model::bonds::{BondSet, Group};

/// Read-only inputs of one slab's force evaluation.
pub struct BondInputs<'a> {
    /// The bond runs, slabs and families of the body.
    pub bonds: &'a BondSet,
    /// Current node positions x, y, z (m), one slice per component.
    pub pos: [&'a [f64]; 3],
    /// Current velocities (m/s) of the slab's write range, indexed from `writes.0`, one slice per
    /// component (for the rate term, Eq. 9): only this range, because the slabs whose bonds are done
    /// may be giving their own nodes the closing half kick meanwhile (`sim::schedule`).
    pub vel: [&'a [f64]; 3],
    /// β of the previous evaluation (see `State::beta`).
    pub beta: &'a [f64],
    /// Viscous coefficient χ (s); 0 for PMB.
    pub chi: f64,
    /// Node volume V (m³).
    pub volume: f64,
    /// Current periodic box lengths (m), used with `Run::wrap`; 0 on non-periodic axes.
    pub box_m: [f64; 3],
}

/// The slab's slices of the arrays the kernel writes: node arrays cover the slab's `writes` range and
/// are indexed from `writes.0`, `intact` covers its bonds and is indexed from `bonds.0`. The node
/// arrays must be zeroed (`min_stretch` set to +∞) before the first slab of an evaluation.
pub struct BondOutputs<'a> {
    /// Bond force density summed per node (N/m³), one slice per component.
    pub force: [&'a mut [f64]; 3],
    /// Minimum stretch over the bonds intact at the start of the evaluation (becomes β).
    pub min_stretch: &'a mut [f64],
    /// 1 for an intact bond, 0 once broken (irreversible, Eq. 7), per bond.
    pub intact: &'a mut [u8],
    /// Intact directed bonds per node (numerator of the damage, Eq. 8).
    pub intact_count: &'a mut [u32],
    /// Damping power of each bond, booked to the bond's first node (W).
    pub damping_power: &'a mut [f64],
    /// Elastic energy of each bond breaking now, booked to its first node (J).
    pub broken_energy: &'a mut [f64],
}

isa::dispatch! {
    /// Evaluate all bonds of `group`: forces, breaks, minimum stretches, damping power and broken-bond
    /// energy, with the widest instructions the CPU has (`sim::isa`). Returns the number of bonds that
    /// broke (each counted once).
    pub fn bond_forces(input: &BondInputs, group: &Group, out: BondOutputs) -> u64 => bond_forces_isa
}

/// `ISA`: the instruction set the CPU was found to have (`sim::isa`).
#[inline(always)]
fn bond_forces_isa<const ISA: u8>(input: &BondInputs, group: &Group, out: BondOutputs) -> u64 {
    if input.chi != 0.0 {
        kernel::<true, ISA>(input, group, out)
    } else {
        kernel::<false, ISA>(input, group, out)
    }
}

/// Pairs per block of an overlapping run (scratch arrays on the stack, in L1).
const BLOCK: usize = 128;

#[inline(always)]
fn kernel<const RATE: bool, const ISA: u8>(
    input: &BondInputs,
    group: &Group,
    out: BondOutputs,
) -> u64 {
    let BondOutputs {
        force: [fx, fy, fz],
        min_stretch,
        intact,
        intact_count,
        damping_power,
        broken_energy,
    } = out;
    let [px, py, pz] = input.pos;
    let [vx, vy, vz] = input.vel;
    let v = input.volume;
    let chi = input.chi;
    let w0 = group.writes.0 as usize;
    let bond0 = group.bonds.0 as usize;
    let mut broken = 0u64;
    let mut scratch = Scratch {
        g: [[0.0; BLOCK]; 6],
        b: [0; BLOCK],
        o: [0; BLOCK],
    };
    let runs = &input.bonds.runs[group.runs.0 as usize..group.runs.1 as usize];
    for run in runs {
        let st = &input.bonds.stencils[run.stencil as usize];
        let fam = &input.bonds.families[run.family as usize];
        let n = run.len as usize;
        let (i0, j0) = (run.node as usize, run.nbr as usize);
        let coefs = RunCoefs {
            shift: std::array::from_fn(|c| f64::from(run.wrap[c]) * input.box_m[c]),
            l: st.len,
            inv_l: st.inv_len,
            // Force density per unit (s + χṡ): c·ν·V_j (Eq. 2/9 with V_j = V).
            coef: fam.micromodulus * st.nu * v,
            // Energies per bond: ½cνχṡ²‖ξ‖V² damping power, ½cνs²‖ξ‖V² at the break (each pair once).
            damp_coef: fam.micromodulus * st.nu * chi * st.len * v * v,
            break_coef: 0.5 * fam.micromodulus * st.nu * st.len * v * v,
            s_crit: fam.critical_stretch,
            chi,
        };
        let ends = Ends {
            x: [&px[i0..i0 + n], &py[i0..i0 + n], &pz[i0..i0 + n]],
            y: [&px[j0..j0 + n], &py[j0..j0 + n], &pz[j0..j0 + n]],
            vx: if RATE {
                let i = i0 - w0;
                [&vx[i..i + n], &vy[i..i + n], &vz[i..i + n]]
            } else {
                [&[], &[], &[]]
            },
            vy: if RATE {
                let j = j0 - w0;
                [&vx[j..j + n], &vy[j..j + n], &vz[j..j + n]]
            } else {
                [&[], &[], &[]]
            },
            beta: [&input.beta[i0..i0 + n], &input.beta[j0..j0 + n]],
        };
        let b = run.bond as usize - bond0;
        let (li, lj) = (i0 - w0, j0 - w0);
        if !run.overlaps() {
            let [axi, axj] = split_ends(fx, li, lj, n);
            let [ayi, ayj] = split_ends(fy, li, lj, n);
            let [azi, azj] = split_ends(fz, li, lj, n);
            let [smi, smj] = split_ends(min_stretch, li, lj, n);
            let [ci, cj] = split_ends(intact_count, li, lj, n);
            let slices = RunSlices {
                x: (
                    ends.x[0], ends.x[1], ends.x[2], ends.y[0], ends.y[1], ends.y[2],
                ),
                v: (
                    ends.vx[0], ends.vx[1], ends.vx[2], ends.vy[0], ends.vy[1], ends.vy[2],
                ),
                beta: (ends.beta[0], ends.beta[1]),
                force: [[axi, ayi, azi], [axj, ayj, azj]],
                min_stretch: [smi, smj],
                intact_count: [ci, cj],
                power: &mut damping_power[li..li + n],
                energy: &mut broken_energy[li..li + n],
                intact: &mut intact[b..b + n],
            };
            broken += disjoint_run::<RATE, ISA>(&coefs, slices);
            continue;
        }
        broken += pair_run::<RATE>(
            &coefs,
            &ends,
            [&mut *fx, &mut *fy, &mut *fz],
            &mut *min_stretch,
            &mut *intact_count,
            (i0 - w0, j0 - w0),
            [
                &mut damping_power[i0 - w0..i0 - w0 + n],
                &mut broken_energy[i0 - w0..i0 - w0 + n],
            ],
            &mut intact[b..b + n],
            &mut scratch,
        );
    }
    broken
}

/// Per-run constants of the inner loop.
struct RunCoefs {
    /// Periodic image shift added to x_j − x_i (m).
    shift: [f64; 3],
    l: f64,
    inv_l: f64,
    coef: f64,
    damp_coef: f64,
    break_coef: f64,
    s_crit: f64,
    chi: f64,
}

/// The two ends of a run's bonds: positions, velocities (empty for PMB) and β.
#[derive(Clone, Copy)]
struct Ends<'a> {
    x: [&'a [f64]; 3],
    y: [&'a [f64]; 3],
    vx: [&'a [f64]; 3],
    vy: [&'a [f64]; 3],
    beta: [&'a [f64]; 2],
}

impl<'a> Ends<'a> {
    /// Every slice cut to `n` (`vn` for the velocities), so that the loops index without bounds checks.
    #[inline(always)]
    fn cut(self, n: usize, vn: usize) -> Ends<'a> {
        Ends {
            x: self.x.map(|a| &a[..n]),
            y: self.y.map(|a| &a[..n]),
            vx: self.vx.map(|a| &a[..vn]),
            vy: self.vy.map(|a| &a[..vn]),
            beta: self.beta.map(|a| &a[..n]),
        }
    }
}

/// One bond's results: force density on the first node per unit of y (f·y is the force), its stretch
/// if it was intact (+∞ otherwise), whether it broke now, its damping power and broken energy.
struct PairOut {
    f: f64,
    d: [f64; 3],
    stretch: f64,
    brk: bool,
    /// Intact flag after the evaluation.
    ok: u8,
    power: f64,
    energy: f64,
}

/// The physics of one bond (t-th of the run) with intact flag `ok` at the start of the evaluation.
#[inline(always)]
fn pair<const RATE: bool>(k: &RunCoefs, e: &Ends, t: usize, ok: u8) -> PairOut {
    let (bi, bj) = (e.beta[0][t], e.beta[1][t]);
    let x = [
        e.x[0][t], e.x[1][t], e.x[2][t], e.y[0][t], e.y[1][t], e.y[2][t],
    ];
    let v = if RATE {
        [
            e.vx[0][t], e.vx[1][t], e.vx[2][t], e.vy[0][t], e.vy[1][t], e.vy[2][t],
        ]
    } else {
        [0.0; 6]
    };
    pair_of::<RATE>(k, x, v, [bi, bj], ok)
}

/// One bond's vector y = x_j − x_i (with the periodic shift), its length ‖y‖ and its stretch
/// s = (‖y‖ − ‖ξ‖)/‖ξ‖ (Eq. 4), from its ends' positions (x_i, y_i, z_i, x_j, y_j, z_j). The one
/// copy of these operations, so that the break bookkeeping recomputes the kernel's stretch bit for bit.
#[inline(always)]
fn geometry(k: &RunCoefs, p: [f64; 6]) -> ([f64; 3], f64, f64) {
    let dx = p[3] - p[0] + k.shift[0];
    let dy = p[4] - p[1] + k.shift[1];
    let dz = p[5] - p[2] + k.shift[2];
    let r = (dx * dx + dy * dy + dz * dz).sqrt();
    ([dx, dy, dz], r, (r - k.l) * k.inv_l)
}

/// The physics of one bond from its ends' positions and velocities (x_i, y_i, z_i, x_j, y_j, z_j),
/// β of both ends and its intact flag at the start of the evaluation.
#[inline(always)]
fn pair_of<const RATE: bool>(
    k: &RunCoefs,
    p: [f64; 6],
    v: [f64; 6],
    beta: [f64; 2],
    ok: u8,
) -> PairOut {
    let ([dx, dy, dz], r, s) = geometry(k, p);
    let inv_r = 1.0 / r;
    let was = ok != 0;
    let wasf = if was { 1.0 } else { 0.0 };
    // Break test (Eq. 6, LAMMPS semantics [D6]): strict, against the previous evaluation's β.
    let thr = k.s_crit + beta[0].min(beta[1]);
    let brk = was & (s > thr);
    let brkf = if brk { 1.0 } else { 0.0 };
    let mut total = s;
    let mut power = 0.0;
    if RATE {
        // Stretch rate ṡ = (η̇·y)/(‖ξ‖‖y‖) with the half-step velocities [D7].
        let dvx = v[3] - v[0];
        let dvy = v[4] - v[1];
        let dvz = v[5] - v[2];
        let sdot = (dvx * dx + dvy * dy + dvz * dz) * k.inv_l * inv_r;
        total += k.chi * sdot;
        power = wasf * k.damp_coef * sdot * sdot;
    }
    PairOut {
        // The bond's force still acts in the evaluation in which it breaks (Eq. 2/9).
        f: k.coef * total * inv_r * wasf,
        d: [dx, dy, dz],
        stretch: if was { s } else { f64::INFINITY },
        brk,
        ok: (was & !brk) as u8,
        power,
        energy: brkf * k.break_coef * s * s,
    }
}

/// The slices of one run whose node and neighbour ranges are disjoint, `n` entries each (the
/// velocities empty for PMB): what its bonds read and, per end, what they write.
struct RunSlices<'a> {
    /// Positions x, y, z of the first ends, then of the second ends.
    x: Six<'a>,
    /// Velocities likewise (for the rate term, Eq. 9).
    v: Six<'a>,
    /// β of the first and of the second ends.
    beta: (&'a [f64], &'a [f64]),
    /// Force density x, y, z of the first ends, then of the second ends.
    force: [[&'a mut [f64]; 3]; 2],
    /// Minimum stretch of the first and of the second ends.
    min_stretch: [&'a mut [f64]; 2],
    /// Intact directed bonds of the first and of the second ends.
    intact_count: [&'a mut [u32]; 2],
    /// Damping power, booked to the first ends.
    power: &'a mut [f64],
    /// Broken-bond energy, booked to the first ends.
    energy: &'a mut [f64],
    /// The bonds' intact flags.
    intact: &'a mut [u8],
}

/// A run whose node and neighbour ranges are disjoint: both ends updated in the same pass, without
/// scratch (`disjoint_run` calls it through an out-of-line copy per instruction set).
#[inline(always)]
fn pair_run_disjoint<const RATE: bool>(k: &RunCoefs, s: RunSlices) -> u64 {
    let RunSlices {
        x: (xi, yi, zi, xj, yj, zj),
        v: (vxi, vyi, vzi, vxj, vyj, vzj),
        beta: (bi, bj),
        force: [[axi, ayi, azi], [axj, ayj, azj]],
        min_stretch: [smi, smj],
        intact_count: [ci, cj],
        power: pw,
        energy: eb,
        intact: ok,
    } = s;
    let n = ok.len();
    let (xi, yi, zi, xj, yj, zj) = (&xi[..n], &yi[..n], &zi[..n], &xj[..n], &yj[..n], &zj[..n]);
    let (bi, bj) = (&bi[..n], &bj[..n]);
    let (axi, ayi, azi) = (&mut axi[..n], &mut ayi[..n], &mut azi[..n]);
    let (axj, ayj, azj) = (&mut axj[..n], &mut ayj[..n], &mut azj[..n]);
    let (smi, smj, ci, cj) = (&mut smi[..n], &mut smj[..n], &mut ci[..n], &mut cj[..n]);
    let (pw, eb) = (&mut pw[..n], &mut eb[..n]);
    let vn = if RATE { n } else { 0 };
    let (vxi, vyi, vzi) = (&vxi[..vn], &vyi[..vn], &vzi[..vn]);
    let (vxj, vyj, vzj) = (&vxj[..vn], &vyj[..vn], &vzj[..vn]);
    let mut broken = 0u32;
    for t in 0..n {
        let v = if RATE {
            [vxi[t], vyi[t], vzi[t], vxj[t], vyj[t], vzj[t]]
        } else {
            [0.0; 6]
        };
        let p = pair_of::<RATE>(
            k,
            [xi[t], yi[t], zi[t], xj[t], yj[t], zj[t]],
            v,
            [bi[t], bj[t]],
            ok[t],
        );
        // 2 marks a bond breaking now (its bookkeeping follows below); 1 intact, 0 broken.
        ok[t] = p.ok + 2 * p.brk as u8;
        let (fx, fy, fz) = (p.f * p.d[0], p.f * p.d[1], p.f * p.d[2]);
        axi[t] += fx;
        ayi[t] += fy;
        azi[t] += fz;
        axj[t] -= fx;
        ayj[t] -= fy;
        azj[t] -= fz;
        smi[t] = smi[t].min(p.stretch);
        smj[t] = smj[t].min(p.stretch);
        broken += p.brk as u32;
        if RATE {
            pw[t] += p.power;
        }
    }
    if broken > 0 {
        // Rare: the counts and the broken-bond energy of the bonds that broke now (every other bond
        // would add 0 to them), with the stretch computed by the same operations as above.
        for t in 0..n {
            if ok[t] == 2 {
                ok[t] = 0;
                ci[t] -= 1;
                cj[t] -= 1;
                let (_, _, s) = geometry(k, [xi[t], yi[t], zi[t], xj[t], yj[t], zj[t]]);
                eb[t] += 1.0 * k.break_coef * s * s;
            }
        }
    }
    u64::from(broken)
}

/// Six read-only slices: x, y, z of the first ends, then of the second ends.
type Six<'a> = (
    &'a [f64],
    &'a [f64],
    &'a [f64],
    &'a [f64],
    &'a [f64],
    &'a [f64],
);

/// Out-of-line copies of `pair_run_disjoint` per instruction set, each slice of [`RunSlices`] its
/// own parameter: a `&mut` slice parameter of a function that is not inlined is what tells the
/// compiler that the written slices do not alias one another (fields of a struct, or slices in an
/// array, are passed by pointer and carry no such promise: with the forces as two arrays the step
/// took 15 % more CPU time, `pdimpact bench`), so that it
/// vectorises the loop without run-time overlap checks. This is the one place the slices are
/// listed one by one; `disjoint_run` chooses the copy.
macro_rules! disjoint_copies {
    ($($(#[$feature:meta])* $name:ident;)*) => {
        $(
            $(#[$feature])*
            #[inline(never)]
            #[allow(clippy::too_many_arguments)]
            unsafe fn $name<const RATE: bool>(
                k: &RunCoefs,
                x: Six,
                v: Six,
                beta: (&[f64], &[f64]),
                axi: &mut [f64],
                ayi: &mut [f64],
                azi: &mut [f64],
                axj: &mut [f64],
                ayj: &mut [f64],
                azj: &mut [f64],
                smi: &mut [f64],
                smj: &mut [f64],
                ci: &mut [u32],
                cj: &mut [u32],
                power: &mut [f64],
                energy: &mut [f64],
                intact: &mut [u8],
            ) -> u64 {
                let s = RunSlices {
                    x,
                    v,
                    beta,
                    force: [[axi, ayi, azi], [axj, ayj, azj]],
                    min_stretch: [smi, smj],
                    intact_count: [ci, cj],
                    power,
                    energy,
                    intact,
                };
                pair_run_disjoint::<RATE>(k, s)
            }
        )*
        /// The run through the copy of `pair_run_disjoint` for instruction set `ISA` (`sim::isa`).
        #[inline(always)]
        fn disjoint_run<const RATE: bool, const ISA: u8>(k: &RunCoefs, s: RunSlices) -> u64 {
            let RunSlices {
                x,
                v,
                beta,
                force: [[axi, ayi, azi], [axj, ayj, azj]],
                min_stretch: [smi, smj],
                intact_count: [ci, cj],
                power,
                energy,
                intact,
            } = s;
            macro_rules! call {
                ($copy:ident) => {
                    $copy::<RATE>(
                        k, x, v, beta, axi, ayi, azi, axj, ayj, azj, smi, smj, ci, cj, power, energy,
                        intact,
                    )
                };
            }
            match ISA {
                #[cfg(target_arch = "x86_64")]
                // SAFETY: ISA 2 is only chosen after detecting AVX-512 (`isa::detected`).
                isa::AVX512 => unsafe { call!(disjoint_avx512) },
                #[cfg(target_arch = "x86_64")]
                // SAFETY: ISA 1 is only chosen after detecting AVX2 (`isa::detected`).
                isa::AVX2 => unsafe { call!(disjoint_avx2) },
                // SAFETY: the portable copy enables no target feature: nothing to uphold.
                _ => unsafe { call!(disjoint_portable) },
            }
        }
    };
}
#[cfg(target_arch = "x86_64")]
disjoint_copies! {
    #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2")] disjoint_avx512;
    #[target_feature(enable = "avx2")] disjoint_avx2;
    disjoint_portable;
}
#[cfg(not(target_arch = "x86_64"))]
disjoint_copies! {
    disjoint_portable;
}

/// The disjoint sub-slices `li..li + n` and `lj..lj + n` of `a`, in that order.
#[inline(always)]
fn split_ends<T>(a: &mut [T], li: usize, lj: usize, n: usize) -> [&mut [T]; 2] {
    let (lo, hi) = (li.min(lj), li.max(lj));
    let (x, y) = a.split_at_mut(hi);
    let (x, y) = (&mut x[lo..lo + n], &mut y[..n]);
    if li < lj {
        [x, y]
    } else {
        [y, x]
    }
}

/// Per-block scratch of `pair_run`: forces, stretch, energy, power; break flags; new intact flags.
struct Scratch {
    g: [[f64; BLOCK]; 6],
    b: [u32; BLOCK],
    o: [u8; BLOCK],
}

/// The bonds of one run, in blocks: each block is first computed into scratch arrays on the stack
/// (which alias nothing, so the loop vectorises without run-time overlap checks), then added to the
/// first ends and subtracted from the second ends. The neighbour range may overlap the node range
/// (bonds along x within a row); the order of the updates is fixed either way.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn pair_run<const RATE: bool>(
    k: &RunCoefs,
    e: &Ends,
    [ax, ay, az]: [&mut [f64]; 3],
    sm: &mut [f64],
    cnt: &mut [u32],
    (li, lj): (usize, usize),
    [pw, eb]: [&mut [f64]; 2],
    ok: &mut [u8],
    scratch: &mut Scratch,
) -> u64 {
    let n = ok.len();
    let e = &e.cut(n, if RATE { n } else { 0 });
    let (pw, eb) = (&mut pw[..n], &mut eb[..n]);
    let Scratch { g, b, o } = scratch;
    let mut broken = 0u64;
    for start in (0..n).step_by(BLOCK) {
        let m = BLOCK.min(n - start);
        let was = &ok[start..start + m];
        for u in 0..m {
            let p = pair::<RATE>(k, e, start + u, was[u]);
            g[0][u] = p.f * p.d[0];
            g[1][u] = p.f * p.d[1];
            g[2][u] = p.f * p.d[2];
            g[3][u] = p.stretch;
            g[4][u] = p.energy;
            g[5][u] = p.power;
            b[u] = p.brk as u32;
            o[u] = p.ok;
        }
        ok[start..start + m].copy_from_slice(&o[..m]);
        for (x, v) in eb[start..start + m].iter_mut().zip(&g[4][..m]) {
            *x += v;
        }
        if RATE {
            for (x, v) in pw[start..start + m].iter_mut().zip(&g[5][..m]) {
                *x += v;
            }
        }
        for (c, a) in [&mut *ax, &mut *ay, &mut *az].into_iter().enumerate() {
            for (x, v) in a[li + start..li + start + m].iter_mut().zip(&g[c][..m]) {
                *x += v;
            }
            for (x, v) in a[lj + start..lj + start + m].iter_mut().zip(&g[c][..m]) {
                *x -= v;
            }
        }
        for base in [li + start, lj + start] {
            for (x, s) in sm[base..base + m].iter_mut().zip(&g[3][..m]) {
                *x = x.min(*s);
            }
            for (x, bv) in cnt[base..base + m].iter_mut().zip(&b[..m]) {
                *x -= bv;
            }
        }
        broken += b[..m].iter().map(|&x| u64::from(x)).sum::<u64>();
    }
    broken
}
