//! Criterion benchmarks of one sample of the nominal walk (issue 11, item 5): f64 at mid
//! single support and mid double support, and the reference at 256 and 1024 bits (mid DS, where
//! every term of Eqs. (6), (9), (19) is active). `cargo bench --bench sample`.

use criterion::{criterion_group, Criterion};
use impactless::model::ModelSpec;
use impactless::program::GaitSpec;
use impactless::reference::{with_precision, Mp};
use impactless::scalar::Real;
use impactless::walk::{evaluate, WalkPlan};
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
                plan.lambda_b0[phase].as_ref(),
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

/// `SAMPLE_KERNELS=1`: CPU time of each kernel of one f64 mid-DS sample (ns), for the profile.
fn kernels() {
    use impactless::inverse_dynamics::{control_torques_projected, reaction_standing_leg};
    use impactless::linalg::Lu;
    use impactless::model::{
        forces_from, input_matrix, mass_matrix_from, projected_input, Reaction,
    };
    use impactless::program::{complement_from, leg_rows, nominal_motion, program_targets};
    use std::time::Instant;
    let plan = WalkPlan::<f64>::new(&ModelSpec::default(), &GaitSpec::default()).unwrap();
    let (model, prog) = (&plan.model, &plan.programs[1]);
    let t = 0.1;
    let n = 200_000;
    let time = |name: &str, f: &mut dyn FnMut()| {
        let start = Instant::now();
        for _ in 0..n {
            f();
        }
        eprintln!(
            "{name:28} {:7.1} ns",
            start.elapsed().as_nanos() as f64 / n as f64
        );
    };
    let targets = program_targets(prog, &t);
    let motion = nominal_motion(model, &targets).unwrap();
    let mass = mass_matrix_from(model, &motion.trig);
    let h = forces_from(model, &motion.trig, &motion.yd);
    let d_c = complement_from(model, &motion.trig, prog.standing);
    let lambda_b = Reaction::<f64>::new(1.0, 2.0, 3.0);
    let mf = leg_rows(&motion.c, prog.standing.other()).transpose() * lambda_b;
    let b_t = input_matrix::<f64>().transpose();
    let tau = control_torques_projected(
        &d_c,
        &projected_input(prog.standing),
        &mass,
        &h,
        &motion.ydd,
        &mf,
    )
    .unwrap();
    let applied = h + b_t * tau + mf;
    let c_c = leg_rows(&motion.c, prog.standing);
    let c_c0 = motion.c0.fixed_rows::<3>(3).into_owned();
    time("program_targets", &mut || {
        black_box(program_targets(prog, black_box(&t)));
    });
    time("nominal_motion", &mut || {
        black_box(nominal_motion(model, black_box(&targets)).unwrap());
    });
    time("Trig::new", &mut || {
        black_box(impactless::model::Trig::new(black_box(&motion.y)));
    });
    time("mass_matrix_from", &mut || {
        black_box(mass_matrix_from(model, black_box(&motion.trig)));
    });
    time("forces_from", &mut || {
        black_box(forces_from(model, black_box(&motion.trig), &motion.yd));
    });
    time("complement_from", &mut || {
        black_box(complement_from(
            model,
            black_box(&motion.trig),
            prog.standing,
        ));
    });
    time("control_torques_projected", &mut || {
        black_box(
            control_torques_projected(
                &d_c,
                &projected_input(prog.standing),
                black_box(&mass),
                &h,
                &motion.ydd,
                &mf,
            )
            .unwrap(),
        );
    });
    time("applied (h + Bᵀτ + C_bᵀλ)", &mut || {
        let b_t = input_matrix::<f64>().transpose();
        black_box(black_box(h) + b_t * tau + mf);
    });
    time("Lu::new(M)", &mut || {
        black_box(Lu::new(black_box(mass)).unwrap());
    });
    let lu = Lu::new(mass).unwrap();
    time("reaction_standing_leg", &mut || {
        black_box(reaction_standing_leg(black_box(&lu), &c_c, &c_c0, &applied).unwrap());
    });
}

/// `SAMPLE_LOOP=n` runs n f64 mid-DS samples and nothing else, for a load-independent count
/// of cycles and instructions under `perf stat` (the machine is shared; wall time is noisy).
fn main() {
    if let Some(n) = std::env::var("SAMPLE_LOOP")
        .ok()
        .and_then(|v| v.parse::<u64>().ok())
    {
        let plan = WalkPlan::<f64>::new(&ModelSpec::default(), &GaitSpec::default()).unwrap();
        let t = 0.1;
        for _ in 0..n {
            black_box(
                evaluate(
                    &plan.model,
                    &plan.programs[1],
                    plan.lambda_b0[1].as_ref(),
                    black_box(&t),
                )
                .unwrap(),
            );
        }
        return;
    }
    if std::env::var("SAMPLE_KERNELS").is_ok() {
        kernels();
        return;
    }
    sample();
    Criterion::default().configure_from_args().final_summary();
}
