//! Certification that the per-sample f64 evaluation of the walk allocates nothing (issue 2,
//! "Done when": fixed-size nalgebra matrices throughout).
//!
//! Spec: spec/04-numerics.md (generic LU on fixed-size matrices); spec/03-inverse-dynamics.md
//! §5 (one sample = Eqs. 8, 9, 6, 19).
//!
//! Independent reference: a counting global allocator installed by this test binary
//! (wrapping `std::alloc::System`), which counts only on a thread that has switched counting
//! on, so the test harness's own threads and output do not interfere.

use counting::allocations_in;
use impactless::force_program::ForceProgramKind;
use impactless::inverse_dynamics::evaluate;
use impactless::model::ModelSpec;
use impactless::program::GaitSpec;
use impactless::walk::WalkPlan;
use std::hint::black_box;

#[path = "common/counting.rs"]
mod counting;

#[global_allocator]
static GLOBAL: counting::Counting = counting::Counting;

#[test]
fn allocation_counter_sees_allocations() {
    // The check below is only meaningful if the counter counts: a Vec must register.
    let (n, v) = allocations_in(|| vec![1.0f64; 16]);
    assert_eq!(v.len(), 16);
    assert!(n >= 1, "counting allocator saw {n} allocations for a Vec");
}

#[test]
fn per_sample_f64_evaluation_allocates_nothing() {
    for kind in ForceProgramKind::ALL {
        let mut gait = GaitSpec::default();
        gait.force.kind = kind;
        samples_allocate_nothing(&gait);
    }
}

/// Every phase of the walk of `gait`, at five instants each (both ends included).
fn samples_allocate_nothing(gait: &GaitSpec) {
    // The plan (timeline, per-phase constants, λ_b0, the blend's δ) is built once, outside the
    // count.
    let plan = WalkPlan::<f64>::new(&ModelSpec::default(), gait).unwrap();
    let mut total = 0;
    let mut evaluated = 0;
    for (i, prog) in plan.programs.iter().enumerate() {
        let program = plan.managed(i);
        for k in 0..=4 {
            let t = prog.duration * f64::from(k) / 4.0;
            let (n, state) = allocations_in(|| evaluate::<f64>(&plan.model, prog, program, &t));
            let state = state.expect("sample evaluates");
            black_box(&state);
            assert_eq!(n, 0, "phase {i}, t* = {t}: evaluate allocated {n} times");
            // The same through WalkPlan::state (what the walk's samples use).
            let (n, state) = allocations_in(|| plan.state(i, &t));
            black_box(&state.expect("sample evaluates"));
            assert_eq!(
                n, 0,
                "phase {i}, t* = {t}: WalkPlan::state allocated {n} times"
            );
            total += n;
            evaluated += 1;
        }
    }
    eprintln!(
        "{}: {evaluated} samples evaluated, {total} allocations",
        gait.force.kind.name()
    );
}
