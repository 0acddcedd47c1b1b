//! Criterion benchmarks of the setup before the first step: building the body (lattice, bond runs,
//! families, slabs) and finding ω_max for the stable step, on the paper's plate (0.5 mm, 30,150 nodes),
//! the refined plate (`iso-60-pmb-fine`, 0.25 mm, 240,972 nodes) and the (±45/0)s laminate. The
//! 80-iteration power iteration the dispersion bound replaced is timed beside it on the paper plate.

// `criterion_group!` defines an undocumented `pub fn`; the crate's missing_docs lint is for the library.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use pdimpact::config;
use pdimpact::model::Body;
use pdimpact::sim::stability;

fn benches(c: &mut Criterion) {
    for preset in ["iso-60", "lam45-100", "iso-60-pmb-fine"] {
        let scenario = config::load(preset, &[]).expect("embedded preset");
        let body = Body::build(&scenario).expect("body");
        let mut group = c.benchmark_group(format!("setup-{preset}"));
        group.throughput(Throughput::Elements(body.bonds.directed() as u64));
        group.sample_size(10);
        group.bench_function("body_build", |b| {
            b.iter(|| Body::build(&scenario).expect("body"))
        });
        group.bench_function("omega_max_dispersion", |b| {
            b.iter(|| stability::omega_max(&body))
        });
        if preset == "iso-60" {
            group.bench_function("omega_max_power_80", |b| {
                b.iter(|| stability::omega_max_power(&body))
            });
        }
        group.finish();
    }
}

criterion_group!(setup, benches);
criterion_main!(setup);
