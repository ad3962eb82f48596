//! Criterion benchmarks of one sample of the nominal walk (issue 11, item 5): f64 at mid
//! single support and mid double support, and the reference at 256 and 1024 bits (mid DS, where
//! every term of Eqs. (6), (9), (19) is active). `cargo bench --bench sample`.

use criterion::{criterion_group, Criterion};
use impactless::inverse_dynamics::evaluate;
use impactless::model::ModelSpec;
use impactless::program::{
    configuration_algebraic, configuration_transcendental, program_targets, GaitSpec,
};
use impactless::reference::{with_precision, Mp};
use impactless::scalar::Real;
use impactless::walk::WalkPlan;
use rug::Rational;
use std::hint::black_box;

/// One sample `t_local` (exact rational, s) into phase `phase` of the default walk.
fn one_sample<S: Real>(c: &mut Criterion, name: &str, phase: usize, t_local: (i32, i32)) {
    let plan = WalkPlan::<S>::new(&ModelSpec::default(), &GaitSpec::default()).unwrap();
    let t = S::from_rational(&Rational::from(t_local));
    c.bench_function(name, |b| {
        b.iter(|| {
            evaluate(
                &plan.model,
                &plan.programs[phase],
                plan.managed(phase),
                black_box(&t),
            )
            .unwrap()
        })
    });
}

fn benches(c: &mut Criterion) {
    // Phase 1 is DS1 (T_d = 0.2 s), phase 2 SS1 (T_s = 0.3 s): mid-phase instants.
    one_sample::<f64>(c, "sample_f64_mid_ss", 2, (3, 20));
    one_sample::<f64>(c, "sample_f64_mid_ds", 1, (1, 10));
    with_precision(256, || {
        one_sample::<Mp>(c, "sample_256bit_mid_ds", 1, (1, 10))
    });
    with_precision(1024, || {
        one_sample::<Mp>(c, "sample_1024bit_mid_ds", 1, (1, 10))
    });
}

/// The configuration and its trigonometry at mid DS (spec/04 §4.6), both forms, both scalars:
/// the algebraic one is taken at the reference precisions, the transcendental one in f64.
fn trig_benches(c: &mut Criterion) {
    fn both<S: Real>(c: &mut Criterion, label: &str) {
        let plan = WalkPlan::<S>::new(&ModelSpec::default(), &GaitSpec::default()).unwrap();
        let t = S::from_rational(&Rational::from((1, 10)));
        let targets = program_targets(&plan.programs[1], &t);
        c.bench_function(&format!("configuration_{label}_algebraic"), |b| {
            b.iter(|| configuration_algebraic(&plan.model, black_box(&targets)).unwrap())
        });
        c.bench_function(&format!("configuration_{label}_transcendental"), |b| {
            b.iter(|| configuration_transcendental(&plan.model, black_box(&targets)).unwrap())
        });
    }
    both::<f64>(c, "f64");
    with_precision(256, || both::<Mp>(c, "256bit"));
}

criterion_group!(sample, benches, trig_benches);

/// n configurations (mid DS) in the form `TRIG_FORM` (`algebraic` or `transcendental`).
fn trig_loop<S: Real>(n: u64, algebraic: bool) {
    let plan = WalkPlan::<S>::new(&ModelSpec::default(), &GaitSpec::default()).unwrap();
    let t = S::from_rational(&Rational::from((1, 10)));
    let targets = program_targets(&plan.programs[1], &t);
    for _ in 0..n {
        if algebraic {
            black_box(configuration_algebraic(&plan.model, black_box(&targets)).unwrap());
        } else {
            black_box(configuration_transcendental(&plan.model, black_box(&targets)).unwrap());
        }
    }
}

/// n mid-DS samples of the default walk.
fn sample_loop<S: Real>(n: u64) {
    let plan = WalkPlan::<S>::new(&ModelSpec::default(), &GaitSpec::default()).unwrap();
    let t = S::from_rational(&Rational::from((1, 10)));
    for _ in 0..n {
        black_box(
            evaluate(
                &plan.model,
                &plan.programs[1],
                plan.managed(1),
                black_box(&t),
            )
            .unwrap(),
        );
    }
}

/// `SAMPLE_LOOP=n` runs n f64 mid-DS samples and nothing else, for a load-independent count
/// of cycles and instructions under `perf stat` (the machine is shared; wall time is noisy).
fn main() {
    let bits = || {
        std::env::var("SAMPLE_BITS")
            .ok()
            .and_then(|v| v.parse::<u32>().ok())
    };
    // TRIG_LOOP=n [TRIG_FORM=transcendental] [SAMPLE_BITS=p]: n configurations only.
    if let Some(n) = std::env::var("TRIG_LOOP")
        .ok()
        .and_then(|v| v.parse::<u64>().ok())
    {
        let algebraic = std::env::var("TRIG_FORM").as_deref() != Ok("transcendental");
        match bits() {
            Some(b) => with_precision(b, || trig_loop::<Mp>(n, algebraic)),
            None => trig_loop::<f64>(n, algebraic),
        }
        return;
    }
    if let Some(n) = std::env::var("SAMPLE_LOOP")
        .ok()
        .and_then(|v| v.parse::<u64>().ok())
    {
        // SAMPLE_BITS=p: the same loop in MPFR at p bits.
        match bits() {
            Some(bits) => with_precision(bits, || sample_loop::<Mp>(n)),
            None => sample_loop::<f64>(n),
        }
        return;
    }
    sample();
    Criterion::default().configure_from_args().final_summary();
}
