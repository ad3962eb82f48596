//! Criterion benchmarks (issues 3 and 11): one sample and the full default walk in f64 (at
//! 100 Hz and 1 kHz), at 256 and 1024 bits, and the drift report. `cargo bench --bench walk`.

use criterion::{criterion_group, criterion_main, Criterion};
use impactless::certify::drift_report;
use impactless::config::WalkInput;
use impactless::inverse_dynamics::evaluate;
use impactless::model::ModelSpec;
use impactless::program::GaitSpec;
use impactless::reference::{with_precision, Mp};
use impactless::scalar::Real;
use impactless::walk::{nominal_walk, WalkPlan};
use rug::Rational;
use std::hint::black_box;

fn per_sample<S: Real>(c: &mut Criterion, name: &str) {
    let plan = WalkPlan::<S>::new(&ModelSpec::default(), &GaitSpec::default()).unwrap();
    // DS1 at mid-phase: every term of Eqs. (6), (9), (19) is active.
    let t = S::from_rational(&Rational::from((1, 10)));
    c.bench_function(name, |b| {
        b.iter(|| {
            evaluate(
                &plan.model,
                &plan.programs[1],
                plan.managed(1),
                black_box(&t),
            )
            .unwrap()
        })
    });
}

fn benches(c: &mut Criterion) {
    per_sample::<f64>(c, "sample_f64");
    with_precision(256, || per_sample::<Mp>(c, "sample_256bit"));
    let dt = Rational::from((1, 100));
    c.bench_function("walk_default_f64", |b| {
        b.iter(|| nominal_walk::<f64>(&ModelSpec::default(), &GaitSpec::default(), &dt).unwrap())
    });
    // The default walk at 1 kHz (3 411 samples), no output.
    let khz = Rational::from((1, 1000));
    c.bench_function("walk_default_1khz_f64", |b| {
        b.iter(|| nominal_walk::<f64>(&ModelSpec::default(), &GaitSpec::default(), &khz).unwrap())
    });
    c.bench_function("walk_default_256bit", |b| {
        b.iter(|| {
            with_precision(256, || {
                nominal_walk::<Mp>(&ModelSpec::default(), &GaitSpec::default(), &dt).unwrap()
            })
        })
    });
    let mut g = c.benchmark_group("reference");
    g.sample_size(10);
    g.bench_function("walk_default_1024bit", |b| {
        b.iter(|| {
            with_precision(1024, || {
                nominal_walk::<Mp>(&ModelSpec::default(), &GaitSpec::default(), &dt).unwrap()
            })
        })
    });
    g.finish();
    let input = WalkInput::default();
    let mut g = c.benchmark_group("report");
    g.sample_size(10);
    g.bench_function("drift_default", |b| {
        b.iter(|| drift_report(&input, 256, false).unwrap())
    });
    g.finish();
}

criterion_group!(walk, benches);
criterion_main!(walk);
