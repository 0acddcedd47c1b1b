//! Properties of the engine on real plates: node and bond counts of the paper's plate, bond breaking
//! symmetry, and bit-identical results for any thread count.

use crate::common;

use common::scenario;
use pdimpact::config;
use pdimpact::model::material::FamilyKind;
use pdimpact::model::Body;
use pdimpact::sim::{observe, Simulation};

#[test]
fn paper_plate_node_and_bond_counts() {
    // Independent brute-force count (every node pair with 0 < |d|² ≤ 9 in lattice units, plate of 5,025
    // nodes per layer × 6 layers): 2,886,248 directed bonds = 1,443,124 bonds.
    let body = Body::build(&config::load("iso-60", &[]).unwrap()).unwrap();
    assert_eq!(body.nodes(), 30_150);
    assert_eq!(body.lattice.clamped_count(), 4_392);
    assert_eq!(body.bonds.directed(), 2_886_248);
    assert_eq!(body.bonds.undirected(), 1_443_124);
}

fn family_bonds(body: &Body, kind: FamilyKind) -> usize {
    body.bonds
        .runs()
        .iter()
        .filter(|r| body.bonds.families()[r.family as usize].kind == kind)
        .map(|r| r.len as usize)
        .sum::<usize>()
}

#[test]
fn laminate_bond_counts_per_family() {
    // Independent brute-force counts on the paper plate (adjacent layers only for interlayer bonds;
    // fibre = in-ply bonds parallel to the ply's lattice direction):
    // [+45/-45/0]s: fibre 68,034, matrix 339,942, interlayer 609,365 (total 1,017,341);
    // [0]6: fibre 87,570, matrix 320,406, interlayer 609,365.
    let body = Body::build(&config::load("lam45-100", &[]).unwrap()).unwrap();
    assert_eq!(family_bonds(&body, FamilyKind::Fibre), 68_034);
    assert_eq!(family_bonds(&body, FamilyKind::Matrix), 339_942);
    assert_eq!(family_bonds(&body, FamilyKind::Interlayer), 609_365);
    assert_eq!(body.bonds.undirected(), 1_017_341);
    let body = Body::build(&config::load("lam0-100", &[]).unwrap()).unwrap();
    assert_eq!(family_bonds(&body, FamilyKind::Fibre), 87_570);
    assert_eq!(family_bonds(&body, FamilyKind::Matrix), 320_406);
    assert_eq!(family_bonds(&body, FamilyKind::Interlayer), 609_365);
}

const SMALL: &str = r#"
[geometry]
radius_m = 0.005
thickness_m = 0.0015
[projectile]
radius_m = 0.002
velocity_m_s = 150.0
[run]
dt_s = 1e-7
end_time_s = 1.5e-5
"#;

#[test]
fn both_halves_of_a_bond_break_together() {
    let mut sim = Simulation::new(&scenario(SMALL, &[]), Some(2)).unwrap();
    sim.advance(150).unwrap();
    assert!(sim.broken_bonds() > 100, "the impact must break bonds");
    let b = &sim.body().bonds;
    // Each bond is stored once (one intact byte for both halves): the damage counts of both ends
    // must agree with the intact bytes, i.e. a broken bond lowers both ends' counts.
    let mut count = b.initial_count().to_vec();
    for r in b.runs() {
        for t in 0..r.len {
            assert!(r.node + t < r.nbr + t || r.wrap != [0; 3]);
            if sim.state().intact[(r.bond + t) as usize] == 0 {
                count[(r.node + t) as usize] -= 1;
                count[(r.nbr + t) as usize] -= 1;
            }
        }
    }
    assert_eq!(count, sim.state().intact_count);
}

#[test]
fn damage_is_symmetric_under_the_lattice_symmetries() {
    // The plate, the clamp and the load are invariant under x → −x, y → −y and x ↔ y. Floating-point
    // sums run in different orders at mirrored nodes, so marginal bonds may break a step apart; allow
    // 2% of the damaged nodes to differ by more than 0.05 at the end.
    let mut sim = Simulation::new(&scenario(SMALL, &[]), Some(2)).unwrap();
    sim.advance(150).unwrap();
    let phi = observe::damage(&sim);
    let lat = &sim.body().lattice;
    let damaged = phi.iter().filter(|&&f| f > 0.0).count();
    assert!(damaged > 50);
    for map in [
        |[i, j, k]: [i32; 3]| [-i, j, k],
        |[i, j, k]: [i32; 3]| [i, -j, k],
        |[i, j, k]: [i32; 3]| [j, i, k],
    ] {
        let mismatched = (0..lat.len())
            .filter(|&n| {
                let [i, j, k] = map(lat.ijk[n]);
                let m = lat.node_at(i, j, k).expect("symmetric lattice");
                (phi[n] - phi[m]).abs() > 0.05
            })
            .count();
        assert!(
            mismatched * 50 <= damaged,
            "{mismatched} of {damaged} damaged nodes differ"
        );
    }
}

#[test]
fn bit_identical_for_one_two_and_three_threads() {
    let run = |threads| {
        let mut sim = Simulation::new(&scenario(SMALL, &[]), Some(threads)).unwrap();
        sim.advance(120).unwrap();
        sim
    };
    let a = run(1);
    assert!(a.broken_bonds() > 0);
    // Three threads: the two colours of slabs split unevenly, yet the sums keep their order.
    for b in [run(2), run(3)] {
        for c in 0..3 {
            assert!(a.state().pos[c]
                .iter()
                .zip(&b.state().pos[c])
                .all(|(x, y)| x.to_bits() == y.to_bits()));
            assert!(a.state().vel[c]
                .iter()
                .zip(&b.state().vel[c])
                .all(|(x, y)| x.to_bits() == y.to_bits()));
        }
        assert_eq!(a.state().intact, b.state().intact);
        assert_eq!(
            a.damping_energy_j().to_bits(),
            b.damping_energy_j().to_bits()
        );
        let (sa, sb) = (a.sphere.as_ref().unwrap(), b.sphere.as_ref().unwrap());
        assert_eq!(sa.center[2].to_bits(), sb.center[2].to_bits());
    }
}

#[test]
fn unstable_time_step_is_refused_with_both_numbers() {
    let s = scenario(SMALL, &["run.dt_s=1e-6"]);
    let err = Simulation::new(&s, Some(1)).err().expect("must refuse");
    let msg = err.to_string();
    assert!(msg.contains("Δt_crit") && msg.contains("Eq. 14"), "{msg}");
    let s = scenario(SMALL, &["run.dt_s=1e-6", "run.allow_unstable_dt=true"]);
    assert!(Simulation::new(&s, Some(1)).is_ok());
}

#[test]
fn kinematic_contact_and_prescribed_motion_run() {
    // The alternative contact law pushes nodes out of the sphere and slows the ball; prescribed motion
    // keeps its velocity.
    let mut sim =
        Simulation::new(&scenario(SMALL, &["projectile.contact=kinematic"]), Some(2)).unwrap();
    sim.advance(100).unwrap();
    let s = sim.sphere.as_ref().unwrap();
    assert!(
        s.vel[2] > -150.0,
        "kinematic contact must slow the ball: {}",
        s.vel[2]
    );
    let centre = s.center;
    for i in 0..sim.body().nodes() {
        let d: f64 = (0..3)
            .map(|c| (sim.state().pos[c][i] - centre[c]).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(
            d >= s.radius * (1.0 - 1e-9) || sim.body().lattice.clamped[i],
            "node {i} inside the ball"
        );
    }
    let mut sim =
        Simulation::new(&scenario(SMALL, &["projectile.motion=prescribed"]), Some(2)).unwrap();
    sim.advance(100).unwrap();
    assert_eq!(sim.sphere.as_ref().unwrap().vel[2], -150.0);
}

#[test]
fn zero_degree_laminate_damage_is_mirror_symmetric() {
    // A (0)3 plate is invariant under x → −x and y → −y (not x ↔ y: the fibres run along x). Same
    // tolerance and reason as the isotropic symmetry test.
    let text = r#"
[geometry]
radius_m = 0.005
thickness_m = 0.0015
[material]
kind = "laminate"
layup = "[0]3"
[projectile]
radius_m = 0.002
velocity_m_s = 150.0
[run]
dt_s = 5e-8
"#;
    let mut sim = Simulation::new(&scenario(text, &[]), Some(2)).unwrap();
    sim.advance(300).unwrap();
    let phi = observe::damage(&sim);
    let lat = &sim.body().lattice;
    let damaged = phi.iter().filter(|&&f| f > 0.0).count();
    assert!(damaged > 50, "{damaged}");
    for map in [
        |[i, j, k]: [i32; 3]| [-i, j, k],
        |[i, j, k]: [i32; 3]| [i, -j, k],
    ] {
        let mismatched = (0..lat.len())
            .filter(|&n| {
                let [i, j, k] = map(lat.ijk[n]);
                (phi[n] - phi[lat.node_at(i, j, k).unwrap()]).abs() > 0.05
            })
            .count();
        assert!(mismatched * 50 <= damaged, "{mismatched} of {damaged}");
    }
    assert!(!observe::delamination_maps(&sim, 0.3).0.is_empty());
}

#[test]
fn early_stop_after_a_rebound() {
    // A slow ball rebounds without breaking bonds; with early_stop the run ends 20 µs after the
    // contact ends instead of at 300 µs.
    let mut sim = Simulation::new(
        &scenario(
            SMALL,
            &[
                "projectile.velocity_m_s=3",
                "run.early_stop=true",
                "run.end_time_s=3e-4",
            ],
        ),
        Some(2),
    )
    .unwrap();
    while !sim.is_finished() {
        sim.step().unwrap();
    }
    assert!(sim.stopped_early(), "t = {}", sim.time_s());
    assert!(sim.time_s() < 2.9e-4);
    let p = observe::projectile_sample(&sim);
    assert!(p.rebounded && p.vz_m_s > 0.0, "{p:?}");
}
