//! Helpers shared by the integration tests: building scenarios from TOML snippets and small probes.
#![allow(clippy::needless_range_loop)]

use std::process::{Command, Output};

use nalgebra::{Matrix3, Vector3};
use pdimpact::config::{self, Scenario};
use pdimpact::sim::Simulation;

/// A scenario from a TOML text (as a preset file would hold it), with `--set` style overrides.
pub fn scenario(text: &str, overrides: &[&str]) -> Scenario {
    let overrides = config::Override::parse_all(overrides).unwrap_or_else(|e| panic!("{e}"));
    config::parse("test.toml", "test", text, &overrides).unwrap_or_else(|e| panic!("{e}"))
}

/// A block of nx × ny × nz nodes (a = 0.5 mm), no projectile, no short-range contact.
pub fn block(n: [usize; 3], periodic: [bool; 3], horizon_m: f64, extra: &str) -> String {
    let a = 0.0005;
    format!(
        r#"
[geometry]
kind = "block"
lx_m = {lx:e}
ly_m = {ly:e}
lz_m = {lz:e}
periodic = [{px}, {py}, {pz}]
spacing_m = {a:e}
horizon_m = {horizon_m:e}

[model]
short_range_contact = false

[projectile]
enabled = false
{extra}
"#,
        lx = n[0] as f64 * a,
        ly = n[1] as f64 * a,
        lz = n[2] as f64 * a,
        px = periodic[0],
        py = periodic[1],
        pz = periodic[2],
    )
}

/// Relative difference |a − b| / |b|.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The diagonal deformation gradient diag(1 + ex, 1 + ey, 1 + ez): uniaxial, biaxial or uniform strain.
pub fn stretch(ex: f64, ey: f64, ez: f64) -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(1.0 + ex, 1.0 + ey, 1.0 + ez))
}

/// Impose x ↦ F·X (a homogeneous deformation gradient) on every node and on the periodic box. A
/// periodic box can only stretch along its axes, so F must not shear or rotate a periodic axis.
pub fn deform(sim: &mut Simulation, f: Matrix3<f64>) {
    let periods = sim.body().lattice.periods_m();
    for (c, period) in periods.iter().enumerate() {
        if period.is_some() {
            let off_axis = (0..3)
                .filter(|&r| r != c)
                .map(|r| f[(r, c)].abs())
                .sum::<f64>();
            assert!(off_axis == 0.0, "F moves periodic axis {c} off itself: {f}");
        }
    }
    place(sim, |x| f * x);
    let st = sim.state_mut();
    for c in 0..3 {
        st.box_m[c] = periods[c].unwrap_or(0.0) * f[(c, c)];
    }
}

/// Move every node to `map(X)` of its reference position X.
pub fn place(sim: &mut Simulation, map: impl Fn(Vector3<f64>) -> Vector3<f64>) {
    let x0 = sim.body().lattice.position.clone();
    let st = sim.state_mut();
    for (i, x) in x0.iter().enumerate() {
        let y = map(Vector3::from(*x));
        for c in 0..3 {
            st.pos[c][i] = y[c];
        }
    }
}

/// Give every node the velocity `field(x)` of its current position x.
pub fn set_velocity(sim: &mut Simulation, field: impl Fn(Vector3<f64>) -> Vector3<f64>) {
    let st = sim.state_mut();
    for i in 0..st.pos[0].len() {
        let v = field(Vector3::new(st.pos[0][i], st.pos[1][i], st.pos[2][i]));
        for c in 0..3 {
            st.vel[c][i] = v[c];
        }
    }
}

/// Strain energy density of one node (J/m³): ½ Σ_j ½ c ν s² ‖ξ‖ V_j over its intact bonds, computed
/// directly from the bond runs and the current positions (periodic shifts included).
pub fn node_energy_density(sim: &Simulation, node: usize) -> f64 {
    let b = &sim.body().bonds;
    let st = &sim.state();
    let v = sim.body().node_volume_m3;
    let mut w = 0.0;
    // Each bond is stored once, from its first node: the node may be either end.
    for run in b.runs() {
        let n = run.len as usize;
        let (i0, j0) = (run.node as usize, run.nbr as usize);
        for t in [node.wrapping_sub(i0), node.wrapping_sub(j0)] {
            if t >= n || st.intact[run.bond as usize + t] == 0 {
                continue;
            }
            let (i, j) = (i0 + t, j0 + t);
            let sten = &b.stencils()[run.stencil as usize];
            let c = b.families()[run.family as usize].micromodulus * sten.nu;
            let r: f64 = (0..3)
                .map(|k| {
                    (st.pos[k][j] - st.pos[k][i] + f64::from(run.wrap[k]) * st.box_m[k]).powi(2)
                })
                .sum::<f64>()
                .sqrt();
            let s = (r - sten.len) / sten.len;
            w += 0.25 * c * s * s * sten.len * v;
        }
    }
    w
}

/// Node index at lattice coordinates (i, j, k).
pub fn node(sim: &Simulation, ijk: [i32; 3]) -> usize {
    sim.body()
        .lattice
        .node_at(ijk[0], ijk[1], ijk[2])
        .expect("node exists")
}

/// The small-plate case shrunk to a few milliseconds of run time (R 4 mm, a 2 mm ball, 6 µs), for CLI
/// tests that need real runs but not real physics.
pub const TINY: [&str; 8] = [
    "--preset",
    "small-plate",
    "--set",
    "geometry.radius_m=0.004",
    "--set",
    "projectile.radius_m=0.002",
    "--set",
    "run.end_time_s=6e-6",
];

/// `pdimpact run -q --out OUT` on [`TINY`] with the `extra` flags.
pub fn run_tiny(out: &std::path::Path, extra: &[&str]) -> Output {
    let mut args = vec!["run", "-q", "--out", out.to_str().expect("utf-8")];
    args.extend(TINY);
    args.extend(extra);
    pdimpact(&args)
}

/// Runs the `pdimpact` binary built for these tests with `args`.
pub fn pdimpact(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pdimpact"))
        .args(args)
        .output()
        .expect("run pdimpact")
}
