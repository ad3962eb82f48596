//! Criterion benchmarks (issue 3 targets): one sample and the full default walk, in f64 and
//! at 256 bits, and the drift report. `cargo bench --bench walk`.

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
                plan.lambda_b0[1].as_ref(),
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
    c.bench_function("walk_default_256bit", |b| {
        b.iter(|| {
            with_precision(256, || {
                nominal_walk::<Mp>(&ModelSpec::default(), &GaitSpec::default(), &dt).unwrap()
            })
        })
    });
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
