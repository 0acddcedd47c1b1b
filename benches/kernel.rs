//! Criterion benchmarks on the paper's plate (30,150 nodes): the force evaluation (bond kernel with
//! short-range contact and the projectile) and a whole velocity-Verlet step, PMB and rate-dependent;
//! and the same PMB step on the refined plate (`iso-60-pmb-fine`: 0.25 mm, 240,972 nodes, 26.2 million
//! directed bonds), whose cost per directed bond should match the paper plate's (issue 9).
//! Throughput is reported in directed bond updates (elements) per second.

// `criterion_group!` defines an undocumented `pub fn`; the crate's missing_docs lint is for the library.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use pdimpact::config;
use pdimpact::sim::Simulation;

fn plate(preset: &str, constitutive: &str) -> Simulation {
    let scenario = config::load_sets(preset, &[format!("model.constitutive={constitutive}")])
        .expect("embedded preset");
    let mut sim = Simulation::new(&scenario, None).expect("stable preset");
    // Bring the ball into contact so the penalty and contact terms are exercised.
    sim.advance(40).expect("finite");
    sim
}

fn benches(c: &mut Criterion) {
    for (preset, model) in [
        ("iso-60", "pmb"),
        ("iso-60", "rate"),
        ("lam45-100", "rate"),
        ("iso-60-pmb-fine", "pmb"),
    ] {
        let mut sim = plate(preset, model);
        let mut group = c.benchmark_group(format!("{preset}-{model}"));
        group.throughput(Throughput::Elements(sim.body().bonds.directed() as u64));
        // The refined plate's step takes ~50 ms: fewer samples keep `cargo bench` short.
        group.sample_size(if preset == "iso-60-pmb-fine" { 10 } else { 20 });
        group.bench_function("force_evaluation", |b| b.iter(|| sim.evaluate_forces()));
        group.bench_function("whole_step", |b| b.iter(|| sim.step().expect("finite")));
        group.finish();
    }
}

criterion_group!(kernel, benches);
criterion_main!(kernel);
