//! Criterion benchmarks of one sample of the nominal walk (issue 11, item 5): f64 at mid
//! single support and mid double support, and the reference at 256 and 1024 bits (mid DS, where
//! every term of Eqs. (6), (9), (19) is active). `cargo bench --bench sample`.

use criterion::{criterion_group, Criterion};
use impactless::inverse_dynamics::evaluate;
use impactless::model::ModelSpec;
use impactless::program::GaitSpec;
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

criterion_group!(sample, benches);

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
    if let Some(n) = std::env::var("SAMPLE_LOOP")
        .ok()
        .and_then(|v| v.parse::<u64>().ok())
    {
        // SAMPLE_BITS=p: the same loop in MPFR at p bits.
        match std::env::var("SAMPLE_BITS")
            .ok()
            .and_then(|v| v.parse::<u32>().ok())
        {
            Some(bits) => with_precision(bits, || sample_loop::<Mp>(n)),
            None => sample_loop::<f64>(n),
        }
        return;
    }
    sample();
    Criterion::default().configure_from_args().final_summary();
}
