//! Criterion benchmark of the closed loop (issue 10): the default walk (3.4 s of walking) with
//! feedback, in f64, at the default step h = 2.5 ms; the real-time factor is 3.4 s divided by
//! the measured time (target ≥ 200×). `cargo bench --bench closed_loop`.

use criterion::{criterion_group, criterion_main, Criterion};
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
}

criterion_group! {
    name = closed_loop;
    config = Criterion::default().sample_size(20);
    targets = benches
}
criterion_main!(closed_loop);
