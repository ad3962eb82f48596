//! Criterion benchmarks (issues 3, 11 and 23): one sample and the full default walk in f64 (at
//! 100 Hz and 1 kHz), at 256 and 1024 bits, the drift report, validation (default, fine dt,
//! 20 000 steps, a refusal), and the 20 000-step walk: its layout, its samples, its CSV rows.
//! `cargo bench --bench walk`.

use criterion::{criterion_group, criterion_main, Criterion};
use impactless::analysis::drift_report;
use impactless::config::{Config, WalkInput, MAX_ROWS};
use impactless::inverse_dynamics::evaluate;
use impactless::model::ModelSpec;
use impactless::program::{GaitSpec, Layout};
use impactless::reference::{with_precision, Mp};
use impactless::report::{render_walk, WalkOutput};
use impactless::scalar::Real;
use impactless::validation::validate;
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
        b.iter(|| drift_report(&input, 256, &impactless::progress::Quiet).unwrap())
    });
    g.finish();
}

/// Validation (issue 23): the default walk, the same at dt = 0.0001 s (its instants do not
/// depend on dt), a walk of 20 000 steps (one phase per congruence class: the cost of laying
/// out 39 999 phases, not of checking them) and the refusal of 999 999 steps (arithmetic).
fn validation_benches(c: &mut Criterion) {
    let config = |steps: u32, dt: &str| {
        let mut c = Config::default();
        c.set_steps(steps, "--steps");
        c.set_dt(dt.parse().unwrap(), "--dt");
        c
    };
    let mut g = c.benchmark_group("validation");
    g.sample_size(10);
    for (name, steps, dt) in [
        ("validate_default", 6, "0.01"),
        ("validate_dt_0.0001", 6, "0.0001"),
        ("validate_20000_steps", 20_000, "1"),
    ] {
        let cfg = config(steps, dt);
        g.bench_function(name, |b| {
            b.iter(|| validate(black_box(&cfg), u64::MAX).unwrap())
        });
    }
    let refused = config(999_999, "0.01");
    g.bench_function("refuse_999999_steps", |b| {
        b.iter(|| validate(black_box(&refused), MAX_ROWS).unwrap_err())
    });
    // The walk of 20 000 steps sampled every second (90 000 samples), no output.
    let long = GaitSpec {
        steps: 20_000,
        ..GaitSpec::default()
    };
    g.bench_function("walk_20000_steps_dt1_f64", |b| {
        b.iter(|| nominal_walk::<f64>(&ModelSpec::default(), &long, &Rational::from(1)).unwrap())
    });
    // Laying out its 39 999 phases (what `Timeline::new` does once per gait and thread: the
    // validation above reuses the first iteration's layout).
    g.bench_function("layout_20000_steps", |b| {
        b.iter(|| Layout::new(black_box(&long)).count())
    });
    // Its CSV (90 000 rows, 47 MB) streamed to nowhere: what `walk --steps 20000 --dt 1`
    // does after validation (plan, evaluations, rows formatted in blocks, written).
    let mut input = WalkInput::default();
    input.gait.steps = 20_000;
    input.dt = "1".parse().unwrap();
    let checks = validate(&config(20_000, "1"), u64::MAX).unwrap();
    g.bench_function("csv_rows_20000_steps_dt1_f64", |b| {
        b.iter(|| {
            render_walk::<f64>(&input, &checks, WalkOutput::Csv, &mut std::io::sink()).unwrap()
        })
    });
    g.finish();
}

criterion_group!(walk, benches, validation_benches);
criterion_main!(walk);
