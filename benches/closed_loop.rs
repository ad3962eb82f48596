//! Criterion benchmark of the closed loop (issue 10): the default walk (3.4 s of walking) with
//! feedback, in f64, at the default step h = 2.5 ms; the real-time factor is 3.4 s divided by
//! the measured time (target ≥ 200×). `cargo bench --bench closed_loop`.

use criterion::{criterion_group, criterion_main, Criterion};
use impactless::model::{ContactLaw, FootSpec, GroundSpec};
use impactless::simulation::{simulate, Setup};
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let setup = Setup::default();
    c.bench_function("closed_loop_default_f64", |b| {
        b.iter(|| {
            let mut rows = 0usize;
            let o = simulate::<f64>(black_box(&setup), &mut |_| rows += 1).unwrap();
            assert!(o.fell.is_none() && rows == 351);
            o
        })
    });
    // The same walk on the unilateral plant (spec/06 §6.14; issue 20 item 6, target ≤ 2× the
    // bilateral): a 100 m sole and μ = 100, which admit every force (no event: the cost of
    // the guards and the sampled loop), and real feet (heel 0.15 m, toe 0.2 m, μ = 0.8: 87
    // contact events, the cost of locating and selecting them).
    for (name, heel, toe, mu) in [
        ("closed_loop_unilateral_no_event_f64", "100", "100", "100"),
        ("closed_loop_unilateral_real_feet_f64", "0.15", "0.2", "0.8"),
    ] {
        let real = Setup {
            contact: ContactLaw::Unilateral,
            foot: FootSpec {
                heel: Some(heel.parse().unwrap()),
                toe: Some(toe.parse().unwrap()),
            },
            ground: GroundSpec {
                mu: mu.parse().unwrap(),
            },
            ..setup.clone()
        };
        c.bench_function(name, |b| {
            b.iter(|| {
                let o = simulate::<f64>(black_box(&real), &mut |_| {}).unwrap();
                assert!(o.fell.is_none());
                o
            })
        });
    }
}

criterion_group! {
    name = closed_loop;
    config = Criterion::default().sample_size(20);
    targets = benches
}
criterion_main!(closed_loop);
