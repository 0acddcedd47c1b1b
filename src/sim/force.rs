//! The bond force kernel: PMB and rate-dependent (Kelvin–Voigt) bonds, the break test and the
//! time-dependent critical stretch (docs/MODEL.md §2–§3, Eqs. 2–4, 6, 9–11).
//!
//! One call handles one group of rows. For each run of bonds it streams both ends from contiguous memory
//! and accumulates into the group's own nodes only, in run order, so every node sums its bonds in the
//! same fixed order whatever the thread count: results are bit-identical for 1 or N threads. The loop
//! body is branch-free so that the compiler vectorises it (AVX2/AVX-512 where the CPU has them, chosen at
//! run time; only IEEE add/mul/div/sqrt/min are used, so every code path gives the same bits).

use crate::model::bonds::{BondSet, Group};

/// Read-only inputs of one force evaluation.
pub struct BondInputs<'a> {
    pub bonds: &'a BondSet,
    pub pos: [&'a [f64]; 3],
    pub vel: [&'a [f64]; 3],
    /// β of the previous evaluation (see `State::beta`).
    pub beta: &'a [f64],
    /// Viscous coefficient χ (s); 0 for PMB.
    pub chi: f64,
    /// α of Eq. 6.
    pub alpha: f64,
    /// Node volume V (m³).
    pub volume: f64,
    /// Current periodic box lengths (m), used with `Run::wrap`; 0 on non-periodic axes.
    pub box_m: [f64; 3],
}

/// The group's slices of the arrays the kernel writes (node arrays indexed from the group's first node,
/// `intact` from its first bond).
pub struct BondOutputs<'a> {
    pub force: [&'a mut [f64]; 3],
    pub beta_next: &'a mut [f64],
    pub intact: &'a mut [u8],
    pub intact_count: &'a mut [u32],
    pub damping_power: &'a mut [f64],
    pub broken_energy: &'a mut [f64],
}

/// Evaluate all bonds of `group`: forces, breaks, new β, damping power and broken-bond energy.
pub fn bond_forces(input: &BondInputs, group: &Group, out: BondOutputs) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU supports the enabled features (checked just above).
            return unsafe { bond_forces_avx512(input, group, out) };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: as above.
            return unsafe { bond_forces_avx2(input, group, out) };
        }
    }
    bond_forces_generic(input, group, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2")]
unsafe fn bond_forces_avx512(input: &BondInputs, group: &Group, out: BondOutputs) {
    bond_forces_generic(input, group, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn bond_forces_avx2(input: &BondInputs, group: &Group, out: BondOutputs) {
    bond_forces_generic(input, group, out)
}

#[inline(always)]
fn bond_forces_generic(input: &BondInputs, group: &Group, out: BondOutputs) {
    if input.chi != 0.0 {
        kernel::<true>(input, group, out)
    } else {
        kernel::<false>(input, group, out)
    }
}

#[inline(always)]
fn kernel<const RATE: bool>(input: &BondInputs, group: &Group, out: BondOutputs) {
    let BondOutputs {
        force: [fx, fy, fz],
        beta_next,
        intact,
        intact_count,
        damping_power,
        broken_energy,
    } = out;
    fx.fill(0.0);
    fy.fill(0.0);
    fz.fill(0.0);
    damping_power.fill(0.0);
    broken_energy.fill(0.0);
    // beta_next first holds the minimum stretch over bonds intact at the start of this evaluation.
    beta_next.fill(f64::INFINITY);
    let [px, py, pz] = input.pos;
    let [vx, vy, vz] = input.vel;
    let v = input.volume;
    let chi = input.chi;
    let node0 = group.nodes.0 as usize;
    let bond0 = group.bonds.0 as usize;
    let runs = &input.bonds.runs[group.runs.0 as usize..group.runs.1 as usize];
    for run in runs {
        let st = &input.bonds.stencils[run.stencil as usize];
        let fam = &input.bonds.families[run.family as usize];
        let n = run.len as usize;
        let (i0, j0) = (run.node as usize, run.nbr as usize);
        let (l, inv_l) = (st.len, st.inv_len);
        // Force density per unit (s + χṡ): c·ν·V_j (Eq. 2/9 with V_j = V).
        let coef = fam.micromodulus * st.nu * v;
        // Energies per directed bond: half of the bond's share (each bond is stored twice).
        let damp_coef = 0.5 * fam.micromodulus * st.nu * chi * l * v * v;
        let break_coef = 0.25 * fam.micromodulus * st.nu * l * v * v;
        let s_crit = fam.critical_stretch;
        let (xi, yi, zi) = (&px[i0..i0 + n], &py[i0..i0 + n], &pz[i0..i0 + n]);
        let (xj, yj, zj) = (&px[j0..j0 + n], &py[j0..j0 + n], &pz[j0..j0 + n]);
        let (bi, bj) = (&input.beta[i0..i0 + n], &input.beta[j0..j0 + n]);
        let loc = i0 - node0;
        let (ax, ay, az) = (
            &mut fx[loc..loc + n],
            &mut fy[loc..loc + n],
            &mut fz[loc..loc + n],
        );
        let smin = &mut beta_next[loc..loc + n];
        let cnt = &mut intact_count[loc..loc + n];
        let pw = &mut damping_power[loc..loc + n];
        let eb = &mut broken_energy[loc..loc + n];
        let b = run.bond as usize - bond0;
        let ok = &mut intact[b..b + n];
        let (vxi, vyi, vzi, vxj, vyj, vzj) = if RATE {
            (
                &vx[i0..i0 + n],
                &vy[i0..i0 + n],
                &vz[i0..i0 + n],
                &vx[j0..j0 + n],
                &vy[j0..j0 + n],
                &vz[j0..j0 + n],
            )
        } else {
            (&vx[..0], &vy[..0], &vz[..0], &vx[..0], &vy[..0], &vz[..0])
        };
        let coefs = RunCoefs {
            shift: std::array::from_fn(|c| f64::from(run.wrap[c]) * input.box_m[c]),
            l,
            inv_l,
            coef,
            damp_coef,
            break_coef,
            s_crit,
            chi,
        };
        run_loop::<RATE>(
            &coefs,
            [xi, yi, zi, xj, yj, zj],
            [vxi, vyi, vzi, vxj, vyj, vzj],
            [bi, bj],
            [ax, ay, az],
            smin,
            cnt,
            pw,
            eb,
            ok,
        );
    }
    let alpha = input.alpha;
    for b in beta_next.iter_mut() {
        *b = if b.is_finite() {
            -alpha * *b
        } else {
            f64::INFINITY
        };
    }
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

/// The bonds of one run. Every slice is a separate reference parameter so that the compiler knows they
/// do not alias (which lets it vectorise without run-time overlap checks).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn run_loop<const RATE: bool>(
    k: &RunCoefs,
    [xi, yi, zi, xj, yj, zj]: [&[f64]; 6],
    [vxi, vyi, vzi, vxj, vyj, vzj]: [&[f64]; 6],
    [bi, bj]: [&[f64]; 2],
    [ax, ay, az]: [&mut [f64]; 3],
    smin: &mut [f64],
    cnt: &mut [u32],
    pw: &mut [f64],
    eb: &mut [f64],
    ok: &mut [u8],
) {
    let n = ok.len();
    let (xi, yi, zi, xj, yj, zj) = (&xi[..n], &yi[..n], &zi[..n], &xj[..n], &yj[..n], &zj[..n]);
    let (bi, bj) = (&bi[..n], &bj[..n]);
    let (ax, ay, az) = (&mut ax[..n], &mut ay[..n], &mut az[..n]);
    let (smin, cnt, pw, eb) = (&mut smin[..n], &mut cnt[..n], &mut pw[..n], &mut eb[..n]);
    let vn = if RATE { n } else { 0 };
    let (vxi, vyi, vzi) = (&vxi[..vn], &vyi[..vn], &vzi[..vn]);
    let (vxj, vyj, vzj) = (&vxj[..vn], &vyj[..vn], &vzj[..vn]);
    for t in 0..n {
        let dx = xj[t] - xi[t] + k.shift[0];
        let dy = yj[t] - yi[t] + k.shift[1];
        let dz = zj[t] - zi[t] + k.shift[2];
        let r = (dx * dx + dy * dy + dz * dz).sqrt();
        let inv_r = 1.0 / r;
        // Stretch s = (‖y‖ − ‖ξ‖)/‖ξ‖ (Eq. 4).
        let s = (r - k.l) * k.inv_l;
        let was = ok[t] != 0;
        let wasf = if was { 1.0 } else { 0.0 };
        // Break test (Eq. 6, LAMMPS semantics [D6]): strict, against the previous evaluation's β.
        let thr = k.s_crit + bi[t].min(bj[t]);
        let brk = was & (s > thr);
        let brkf = if brk { 1.0 } else { 0.0 };
        smin[t] = if was { smin[t].min(s) } else { smin[t] };
        ok[t] = (was & !brk) as u8;
        cnt[t] -= brk as u32;
        eb[t] += brkf * k.break_coef * s * s;
        let mut total = s;
        if RATE {
            // Stretch rate ṡ = (η̇·y)/(‖ξ‖‖y‖) with the half-step velocities [D7].
            let dvx = vxj[t] - vxi[t];
            let dvy = vyj[t] - vyi[t];
            let dvz = vzj[t] - vzi[t];
            let sdot = (dvx * dx + dvy * dy + dvz * dz) * k.inv_l * inv_r;
            total += k.chi * sdot;
            pw[t] += wasf * k.damp_coef * sdot * sdot;
        }
        // The bond's force still acts in the evaluation in which it breaks (Eq. 2/9).
        let f = k.coef * total * inv_r * wasf;
        ax[t] += f * dx;
        ay[t] += f * dy;
        az[t] += f * dz;
    }
}
