//! Physics verification against docs/MODEL.md §10 (targets V1–V7, V9–V12; V8 is in `model::material`'s unit
//! tests). Every expected number is the independent value of docs/MODEL.md §10 unless a comment derives it.

use crate::common;

use common::{
    block, deform, node, node_energy_density, place, rel, scenario, set_velocity, stretch,
};
use nalgebra::{Matrix3, Rotation3, Vector3};
use pdimpact::sim::{observe, Simulation};

/// Bulk modulus of the epoxy (docs/MODEL.md §3).
const K_EPOXY: f64 = 2.528e9;
const A: f64 = 0.0005;

fn iso_block(n: [usize; 3], periodic: [bool; 3], extra: &str) -> Simulation {
    let text = block(n, periodic, 0.0015, extra);
    Simulation::new(&scenario(&text, &["model.constitutive=pmb"]), Some(1)).unwrap()
}

#[test]
fn v1_micromodulus_uniform_expansion() {
    // W / (9/2 K ε²) = Σ‖ξ‖V/(πδ⁴) = 1.12085 for an interior node [1e-9].
    let eps = 1e-4;
    let mut sim = iso_block([8, 8, 8], [true; 3], "");
    deform(&mut sim, stretch(eps, eps, eps));
    let w = node_energy_density(&sim, 0);
    let ratio = w / (4.5 * K_EPOXY * eps * eps);
    assert!(rel(ratio, 1.12085) < 1e-5, "ratio {ratio}");
    // The same number from the stencil alone, Σ‖ξ‖V/(πδ⁴), to the stated 1e-9.
    let sum_len: f64 = sim.body().bonds.stencils().iter().map(|s| s.len).sum();
    let exact = sum_len * A.powi(3) / (std::f64::consts::PI * 0.0015f64.powi(4));
    assert!(rel(ratio, exact) < 1e-9, "{ratio} vs {exact}");
    // Every node of the periodic block is interior: the total energy is N times the node's.
    let total = observe::strain_energy(&sim);
    let per_node = total / (sim.body().nodes() as f64 * sim.body().node_volume_m3);
    assert!(rel(per_node, w) < 1e-9);
}

#[test]
fn v1_partial_volume_lammps() {
    // docs/MODEL.md §10 V1 with partial volumes (δ = 0.0015001): 0.900062.
    let eps = 1e-4;
    let text = block([8, 8, 8], [true; 3], 0.0015001, "");
    let s = scenario(
        &text,
        &["model.constitutive=pmb", "model.partial_volume=lammps"],
    );
    let mut sim = Simulation::new(&s, Some(1)).unwrap();
    deform(&mut sim, stretch(eps, eps, eps));
    let w = node_energy_density(&sim, 0);
    let c = 18.0 * K_EPOXY / (std::f64::consts::PI * 0.0015001f64.powi(4));
    let k_equiv = c * std::f64::consts::PI * 0.0015001f64.powi(4) / 18.0;
    let ratio = w / (4.5 * k_equiv * eps * eps);
    // Independent value: Σ ν‖ξ‖V/(πδ⁴) with docs/MODEL.md [D8]'s ν = (δ + a/2 − ‖ξ‖)/a for |‖ξ‖ − δ| ≤ a/2.
    let delta = 0.0015001;
    let mut sum = 0.0;
    for (i, j, k) in
        (-3i32..=3).flat_map(|i| (-3i32..=3).flat_map(move |j| (-3i32..=3).map(move |k| (i, j, k))))
    {
        let len = A * f64::from(i * i + j * j + k * k).sqrt();
        if len == 0.0 || len > delta * (1.0 + 1e-9) {
            continue;
        }
        let nu = if (len - delta).abs() <= A / 2.0 {
            (delta + A / 2.0 - len) / A
        } else {
            1.0
        };
        sum += nu * len;
    }
    let expected = sum * A.powi(3) / (std::f64::consts::PI * delta.powi(4));
    assert!(rel(ratio, expected) < 1e-9, "ratio {ratio} vs {expected}");
    // An earlier specification quoted 0.90025; the ν formula gives 0.900062 (2.1e-4 lower) — the same
    // difference as its ν(√8·a) = 0.6723 against the formula's 0.671773 (docs/MODEL.md §10).
    assert!(rel(ratio, 0.90025) < 3e-4, "ratio {ratio}");
}

#[test]
fn v2_elastic_constants() {
    // C11 = 4.8071 GPa, C12 = 1.8467 GPa [1e-6 rel]. ε = 1e-7 keeps the geometric non-linearity
    // (relative O(ε)) and round-off (relative ~1e-9) below the tolerance.
    let eps = 1e-7;
    let mut sim = iso_block([8, 8, 8], [true; 3], "");
    deform(&mut sim, stretch(eps, 0.0, 0.0));
    let c11 = 2.0 * node_energy_density(&sim, 0) / (eps * eps);
    deform(&mut sim, stretch(eps, eps, 0.0));
    // Biaxial: W = (C11 + C12) ε².
    let c12 = node_energy_density(&sim, 0) / (eps * eps) - c11;
    assert!(rel(c11, 4.8071e9) < 1e-5, "C11 {c11}");
    assert!(rel(c12, 1.8467e9) < 1e-4, "C12 {c12}");
}

/// Modal amplitude Σ u_x sin(2πX/λ) of the periodic block.
fn modal_amplitude(sim: &Simulation, wavelength: f64) -> f64 {
    let x0 = &sim.body().lattice.position;
    (0..sim.body().nodes())
        .map(|i| {
            (sim.state().pos[0][i] - x0[i][0])
                * (2.0 * std::f64::consts::PI * x0[i][0] / wavelength).sin()
        })
        .sum()
}

fn wave(dt: f64, constitutive: &str) -> Simulation {
    let text = block([32, 8, 8], [true; 3], 0.0015, "");
    let s = scenario(
        &text,
        &[
            &format!("model.constitutive={constitutive}"),
            "model.damping_s=1e-7",
            &format!("run.dt_s={dt:e}"),
        ],
    );
    let mut sim = Simulation::new(&s, Some(2)).unwrap();
    let lambda = 32.0 * A;
    let x0 = sim.body().lattice.position.clone();
    for (i, x) in x0.iter().enumerate() {
        sim.state_mut().pos[0][i] =
            x[0] + 1e-7 * (2.0 * std::f64::consts::PI * x[0] / lambda).sin();
    }
    sim
}

#[test]
fn v3_longitudinal_wave_period() {
    // ω = 7.50204e5 rad/s; velocity Verlet observes (2/Δt)·asin(ωΔt/2): T = 8.367434 µs at 2e-7 [1e-5].
    let dt = 2e-7;
    let mut sim = wave(dt, "pmb");
    let lambda = 32.0 * A;
    let mut prev = modal_amplitude(&sim, lambda);
    let mut crossings = Vec::new();
    while crossings.len() < 21 {
        let t0 = sim.time_s();
        sim.step().unwrap();
        let q = modal_amplitude(&sim, lambda);
        if prev > 0.0 && q <= 0.0 {
            crossings.push(t0 + dt * prev / (prev - q));
        }
        prev = q;
    }
    let period = (crossings[20] - crossings[0]) / 20.0;
    let omega = 7.50204e5;
    let expected = 2.0 * std::f64::consts::PI / ((2.0 / dt) * (omega * dt / 2.0).asin());
    assert!(rel(expected, 8.367434e-6) < 1e-6);
    assert!(
        rel(period, expected) < 1e-5,
        "period {period:e} vs {expected:e}"
    );
}

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

#[test]
fn v4_energy_conservation_without_drift() {
    // Undamaged, undamped PMB with random small velocities: total energy oscillates (velocity Verlet's
    // shadow energy) but does not drift: the mean over the last 200 steps equals the mean over the
    // first 200 to 1e-4, and no sample departs from E0 by more than 1%.
    let text = block([8, 8, 8], [true; 3], 0.0015, "");
    let s = scenario(&text, &["model.constitutive=pmb", "run.dt_s=5e-8"]);
    let mut sim = Simulation::new(&s, Some(2)).unwrap();
    let mut seed = 7;
    for c in 0..3 {
        for i in 0..sim.body().nodes() {
            sim.state_mut().vel[c][i] = 1e-3 * lcg(&mut seed);
        }
    }
    let energy =
        |sim: &Simulation| observe::plate_kinetic_energy(sim) + observe::strain_energy(sim);
    let e0 = energy(&sim);
    let mut series = Vec::new();
    for _ in 0..2000 {
        sim.step().unwrap();
        series.push(energy(&sim));
    }
    let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
    let first = mean(&series[..200]);
    let last = mean(&series[series.len() - 200..]);
    assert!(rel(last, first) < 1e-4, "drift {first:e} → {last:e}");
    assert!(series.iter().all(|e| rel(*e, e0) < 1e-2));
    assert_eq!(sim.broken_bonds(), 0);
}

fn stretch_until_break(alpha: f64) -> (f64, f64) {
    // Two nodes, horizon a: one bond of length a. Node 1 is moved so that s grows by 1e-5 per
    // evaluation (constant stretch rate).
    let text = block([2, 1, 1], [false; 3], A, "");
    let s = scenario(
        &text,
        &[
            "model.constitutive=pmb",
            "run.dt_s=1e-8",
            "material.critical_stretch=0.0186",
            &format!("material.alpha={alpha}"),
        ],
    );
    let mut sim = Simulation::new(&s, Some(1)).unwrap();
    assert_eq!(sim.body().bonds.directed(), 2);
    let x1 = sim.body().lattice.position[1][0];
    let ds = 1e-5;
    let mut n = 0;
    loop {
        let stretch = ds * f64::from(n);
        sim.state_mut().pos[0][1] = x1 + stretch * A;
        sim.evaluate_forces();
        if sim.state().intact[0] == 0 {
            // The bond is stored once: both nodes lose it in the same evaluation.
            assert_eq!(sim.state().intact_count, [0, 0]);
            return (stretch, ds);
        }
        n += 1;
        assert!(n < 10_000);
    }
}

#[test]
fn v5_bond_breaking_threshold() {
    // α = 0.25: breaks at the first evaluation with s > s00/(1+α) = 0.014880 [one step]; α = 0: 0.0186.
    let (s, ds) = stretch_until_break(0.25);
    assert!(
        s > 0.0186 / 1.25 && s <= 0.0186 / 1.25 + 2.0 * ds,
        "broke at {s}"
    );
    let (s, ds) = stretch_until_break(0.0);
    assert!(s > 0.0186 && s <= 0.0186 + 1.5 * ds, "broke at {s}");
}

#[test]
fn v6_fracture_energy_of_a_plane() {
    // Σ over bonds crossing a lattice plane per unit area of ½ c s0² ‖ξ‖ V² = 1.1477 G0 (no PV).
    let sim = iso_block([8, 8, 8], [true; 3], "");
    let (c, s0) = match sim.body().constants {
        pdimpact::model::Constants::Isotropic(k) => (k.micromodulus, k.critical_stretch),
        _ => unreachable!(),
    };
    let v = A.powi(3);
    let per_area: f64 = sim
        .body()
        .bonds
        .stencils()
        .iter()
        .filter(|s| s.d[0] > 0)
        .map(|s| f64::from(s.d[0]) * 0.5 * c * s0 * s0 * s.len * v * v / (A * A))
        .sum();
    // 1.1477 is docs/MODEL.md §10's value to 5 digits; the 1e-9 tolerance applies to the unrounded ratio,
    // whose first five digits are checked here.
    assert!(
        rel(per_area / 2370.0, 1.1477) < 5e-5,
        "{}",
        per_area / 2370.0
    );
}

#[test]
fn v7_damped_pair() {
    // Two nodes, one bond of length a, χ = 1e-7 s: ω = √(2cV/(ρa)) = 1.0490e6 rad/s, ζ = 0.05245
    // [1% at Δt = 2e-8]. Measured from successive maxima of the relative displacement.
    let text = block([2, 1, 1], [false; 3], A, "");
    let s = scenario(
        &text,
        &[
            "model.constitutive=rate",
            "material.micromodulus=2.86111e21",
            "run.dt_s=2e-8",
        ],
    );
    let mut sim = Simulation::new(&s, Some(1)).unwrap();
    let x1 = sim.body().lattice.position[1][0];
    sim.state_mut().pos[0][1] = x1 + 1e-3 * A;
    let gap = |sim: &Simulation| sim.state().pos[0][1] - sim.state().pos[0][0] - A;
    let mut samples = vec![(0.0, gap(&sim))];
    for _ in 0..3000 {
        sim.step().unwrap();
        samples.push((sim.time_s(), gap(&sim)));
    }
    // Local maxima, refined by a parabola through three samples.
    let mut peaks = Vec::new();
    for w in samples.windows(3) {
        let ((_, a), (t, b), (_, c)) = (w[0], w[1], w[2]);
        if b > a && b >= c {
            let denom = a - 2.0 * b + c;
            let shift = 0.5 * (a - c) / denom;
            peaks.push((t + shift * 2e-8, b - 0.25 * (a - c) * shift));
        }
    }
    assert!(peaks.len() >= 5, "{} peaks", peaks.len());
    let (t0, y0) = peaks[0];
    let (t4, y4) = peaks[4];
    let omega_d = 2.0 * std::f64::consts::PI * 4.0 / (t4 - t0);
    let delta = (y0 / y4).ln() / 4.0;
    let zeta = delta / (4.0 * std::f64::consts::PI.powi(2) + delta * delta).sqrt();
    let omega = omega_d / (1.0 - zeta * zeta).sqrt();
    assert!(rel(omega, 1.0490e6) < 1e-2, "ω {omega:e}");
    assert!(rel(zeta, 0.05245) < 1e-2, "ζ {zeta}");
}

fn single_ply(layers: usize, layup: &str) -> Simulation {
    let text = format!(
        r#"
[geometry]
kind = "plate"
radius_m = 0.004
thickness_m = {:e}
spacing_m = 0.0005
horizon_m = 0.0015
clamp_width_m = 0.0

[material]
kind = "laminate"
layup = "{layup}"

[model]
constitutive = "pmb"
short_range_contact = false

[projectile]
enabled = false

[run]
dt_s = 5e-8
"#,
        layers as f64 * A
    );
    Simulation::new(&scenario(&text, &[]), Some(1)).unwrap()
}

#[test]
fn v9_single_zero_ply_stiffness() {
    // In-ply bonds only (one layer), fibre-line model, interior node: C11 = 21.759, C22 = 8.330,
    // C12 = C66 = 2.651 GPa (plane stress per unit ply thickness) [1e-4 rel].
    let eps = 1e-7;
    let mut sim = single_ply(1, "[0]");
    let centre = node(&sim, [0, 0, 0]);
    let mut energy = |f: Matrix3<f64>| {
        deform(&mut sim, f);
        node_energy_density(&sim, centre)
    };
    let c11 = 2.0 * energy(stretch(eps, 0.0, 0.0)) / (eps * eps);
    let c22 = 2.0 * energy(stretch(0.0, eps, 0.0)) / (eps * eps);
    let biax = energy(stretch(eps, eps, 0.0)) / (eps * eps);
    let c12 = biax - 0.5 * (c11 + c22);
    // Engineering shear γ: u_x = γ y → W = ½ C66 γ².
    let shear = Matrix3::new(1.0, eps, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
    let c66 = 2.0 * energy(shear) / (eps * eps);
    // The quoted C22, C12, C66 scale with cm and match the rounded cm = 1.194e22: rescaled to the exact
    // Eq. 16 value cm = 1.193790e22 they are 8.328536, 2.650534 GPa. C11 − C22 = ½ cf V Σ‖ξ‖ (fibre).
    let cm_ratio = 1.1937897e22 / 1.194e22;
    assert!(rel(c11, 21.759e9) < 1e-4, "C11 {c11:e}");
    assert!(rel(c22, 8.330e9 * cm_ratio) < 1e-4, "C22 {c22:e}");
    assert!(rel(c12, 2.651e9 * cm_ratio) < 1e-4, "C12 {c12:e}");
    assert!(rel(c66, 2.651e9 * cm_ratio) < 1e-4, "C66 {c66:e}");
    assert!(rel(c22, 8.330e9) < 3e-4 && rel(c12, 2.651e9) < 3e-4);
}

#[test]
fn v10_interlayer_traction() {
    // Through-thickness traction / ε_z between two adjacent plies = Em = 3.792 GPa [1e-6 rel].
    let eps = 1e-8;
    let mut sim = single_ply(2, "[0]2");
    let top = node(&sim, [0, 0, 1]);
    for i in 0..sim.body().nodes() {
        if sim.body().lattice.layer(i) == 1 {
            sim.state_mut().pos[2][i] += eps * A;
        }
    }
    sim.evaluate_forces();
    let traction = -sim.state().force[2][top] * sim.body().node_volume_m3 / (A * A);
    assert!(rel(traction / eps, 3.792e9) < 1e-6, "{:e}", traction / eps);
}

#[test]
fn v11_momentum_conservation() {
    // Free plate (no clamp) + free projectile, breaking and damping on: total linear momentum is
    // conserved to 1e-12 of M·v0.
    let text = r#"
[geometry]
radius_m = 0.004
thickness_m = 0.0015
clamp_width_m = 0.0
[projectile]
radius_m = 0.0015
velocity_m_s = 150.0
[run]
dt_s = 1e-7
"#;
    let mut sim = Simulation::new(&scenario(text, &[]), Some(2)).unwrap();
    let m = sim.body().constants.density_kg_m3() * sim.body().node_volume_m3;
    let momentum = |sim: &Simulation| -> [f64; 3] {
        let s = sim.sphere.as_ref().unwrap();
        std::array::from_fn(|c| {
            s.mass * s.vel[c] + sim.state().vel[c].iter().map(|v| m * v).sum::<f64>()
        })
    };
    let p0 = momentum(&sim);
    let scale = sim.sphere.as_ref().unwrap().mass * 150.0;
    for _ in 0..300 {
        sim.step().unwrap();
    }
    assert!(sim.broken_bonds() > 0, "the test must break bonds");
    assert!(sim.damping_energy_j() > 0.0);
    let p = momentum(&sim);
    for c in 0..3 {
        assert!(
            (p[c] - p0[c]).abs() / scale < 1e-12,
            "component {c}: {:e}",
            (p[c] - p0[c]) / scale
        );
    }
}

fn damped_wave_ratio(dt: f64) -> (f64, f64, f64) {
    let mut sim = wave(dt, "rate");
    let energy =
        |sim: &Simulation| observe::plate_kinetic_energy(sim) + observe::strain_energy(sim);
    let e0 = energy(&sim);
    let steps = (20e-6 / dt).round() as u64;
    sim.advance(steps).unwrap();
    (e0, energy(&sim), sim.damping_energy_j())
}

#[test]
fn v12_damped_wave() {
    // V3's wave with χ = 1e-7 s for 20 µs: E/E0 = 0.31279 [1e-3 at Δt = 2e-8, 1% at 2e-7]; the
    // damping integral equals E0 − E [1e-3].
    let (e0, e, damping) = damped_wave_ratio(2e-8);
    assert!(rel(e / e0, 0.31279) < 1e-3, "E/E0 = {}", e / e0);
    assert!(rel(damping, e0 - e) < 1e-3, "{damping:e} vs {:e}", e0 - e);
    let (e0, e, _) = damped_wave_ratio(2e-7);
    assert!(rel(e / e0, 0.31279) < 1e-2, "E/E0 = {} at 2e-7", e / e0);
}

/// A small clamped plate of `material` (a TOML `[material]` body) with rate-dependent bonds, α and
/// short-range contact as in the paper's cases, and no projectile.
fn rate_plate(material: &str) -> Simulation {
    let text = format!(
        r#"
[geometry]
kind = "plate"
radius_m = 0.004
thickness_m = 0.003
spacing_m = 0.0005
horizon_m = 0.0015

[material]
{material}

[model]
constitutive = "rate"
damping_s = 1e-7
short_range_contact = true

[projectile]
enabled = false

[run]
dt_s = 5e-8
"#
    );
    Simulation::new(&scenario(&text, &[]), Some(1)).unwrap()
}

/// Largest force density on any node (N/m³).
fn max_force(sim: &Simulation) -> f64 {
    (0..sim.body().nodes())
        .map(|i| {
            Vector3::new(
                sim.state().force[0][i],
                sim.state().force[1][i],
                sim.state().force[2][i],
            )
        })
        .map(|f| f.norm())
        .fold(0.0, f64::max)
}

#[test]
fn a_rigid_rotation_gives_no_bond_force_and_breaks_no_bond() {
    // Objectivity: x = c + R(X − c) with a large rotation (0.84 rad about an oblique axis) and the
    // rigid-body velocity v = ω × (x − c) leave every bond length unchanged (s = 0) and every stretch
    // rate zero (ṡ ∝ (ω × y)·y = 0), so bonds, damping and short-range contact all give zero force and
    // nothing breaks. "Zero" is round-off: below the force density of a stretch of 1e-9 on one bond,
    // c·V·1e-9; the control below shows that a real strain of 1e-6 exceeds it by far.
    let materials = [
        "kind = \"isotropic\"\nalpha = 0.25",
        "kind = \"laminate\"\nlayup = \"[+45/-45/0]s\"\nalpha = 0.25",
    ];
    for material in materials {
        let mut sim = rate_plate(material);
        let c = sim.body().constants.contact_micromodulus();
        let tolerance = c * sim.body().node_volume_m3 * 1e-9;
        let centre = Vector3::new(0.0, 0.0, 0.0015);
        let rotation = Rotation3::new(Vector3::new(0.3, -0.5, 0.6));
        let omega = Vector3::new(2e3, 1e3, -3e3);
        place(&mut sim, |x| centre + rotation * (x - centre));
        set_velocity(&mut sim, |x| omega.cross(&(x - centre)));
        sim.evaluate_forces();
        let f = max_force(&sim);
        assert!(
            f < tolerance,
            "{material}: |f| = {f:e} N/m³ ≥ {tolerance:e}"
        );
        assert_eq!(sim.broken_bonds(), 0, "{material}");
        assert!(sim.state().intact.iter().all(|&b| b == 1), "{material}");

        // Control: the same body stretched by 1e-6 along x (its rim is then out of balance).
        let mut strained = rate_plate(material);
        deform(&mut strained, stretch(1e-6, 0.0, 0.0));
        strained.evaluate_forces();
        assert!(
            max_force(&strained) > 1e3 * tolerance,
            "{material}: the control shows no force"
        );
    }
}

#[test]
fn breaking_capacity_of_a_periodic_block_and_of_the_paper_plates() {
    // A periodic block has no clamp and every node is interior: the capacity is N/2 bonds per node ×
    // ½ c s0² ‖ξ‖ V², i.e. N/4 · c s0² V² Σ‖ξ‖ with Σ‖ξ‖ = 1.12085 πδ⁴/V (V1), c = 18K/(πδ⁴) and
    // s0 = √(5G0/(9Kδ)) (docs/MODEL.md §3, Eq. 5).
    let sim = iso_block([8, 8, 8], [true; 3], "");
    let n = sim.body().nodes() as f64;
    let (v, delta) = (A.powi(3), 0.0015f64);
    let sum_len = 1.12085 * std::f64::consts::PI * delta.powi(4) / v;
    let c = 18.0 * K_EPOXY / (std::f64::consts::PI * delta.powi(4));
    let s0_sq = 5.0 * 2370.0 / (9.0 * K_EPOXY * delta);
    let expected = n / 4.0 * c * s0_sq * v * v * sum_len;
    let got = sim.body().breaking_capacity_j();
    // 1e-5: V1 is given to six digits.
    assert!(rel(got, expected) < 1e-5, "{got} vs {expected}");
    // The paper's plates against an independent enumeration of their lattices, families and
    // constants (crosscheck/breaking_capacity.py, which uses none of pdimpact's code). 1e-9: the
    // two sum the same terms in other orders.
    for (preset, independent) in [
        ("iso-60", 1.172620377381622e1),
        ("lam0-60", 1.70774981239298e1),
        ("lam45-60", 1.671586750863914e1),
    ] {
        let scenario = pdimpact::config::load(preset, &[]).unwrap();
        let body = pdimpact::model::Body::build(&scenario).unwrap();
        let got = body.breaking_capacity_j();
        assert!(
            rel(got, independent) < 1e-9,
            "{preset}: {got} vs {independent}"
        );
    }
}
