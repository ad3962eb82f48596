//! Criterion benchmark of `impactless sweep` (issue 22 item 5): 10⁴ points with the
//! feasibility diagnostics (gait.v0 × gait.s, 100 × 100, a 0.2 m foot), run as the command
//! runs them (`run_sweep` on every core, rows formatted as CSV lines and dropped), and one
//! point alone. `cargo bench --bench sweep`; the 10⁴-point run takes tens of seconds, so
//! its group takes the least samples criterion allows.

use criterion::{criterion_group, criterion_main, Criterion};
use impactless::config::{Config, RowLimit, Source};
use impactless::progress::Quiet;
use impactless::sweep::{cells, csv_line, parse_axis, run_sweep, Grid, PointOptions};
use std::hint::black_box;
use std::time::Duration;

fn grid(v0: &str, s: &str) -> Grid {
    Grid::new(vec![
        parse_axis(&format!("gait.v0={v0}")).unwrap(),
        parse_axis(&format!("gait.s={s}")).unwrap(),
    ])
    .unwrap()
}

fn base() -> Config {
    let mut c = Config::default();
    c.foot.heel = Some("0.05".parse().unwrap());
    c.foot.toe = Some("0.15".parse().unwrap());
    c
}

fn sweep(base: &Config, grid: &Grid) -> usize {
    let options = PointOptions {
        limit: RowLimit::default(),
        tau_max: Some(80.0),
        drift_bits: None,
    };
    let mut bytes = 0;
    run_sweep::<()>(
        base,
        grid,
        0,
        &options,
        None,
        &|_| Source::Default,
        &Quiet,
        &|| false,
        |row| {
            bytes += csv_line(&cells(row)).len();
            Ok(())
        },
    )
    .unwrap()
    .unwrap();
    bytes
}

fn benches(c: &mut Criterion) {
    let base = base();
    let one = grid("0.5", "0.25");
    c.bench_function("sweep_one_point", |b| {
        b.iter(|| sweep(&base, black_box(&one)))
    });
    let mut g = c.benchmark_group("sweep");
    g.sample_size(10);
    g.warm_up_time(Duration::from_secs(1));
    g.measurement_time(Duration::from_secs(10));
    let big = grid("0.3:0.8:100", "0.2:0.3:100");
    g.bench_function("sweep_10000_points", |b| {
        b.iter(|| sweep(&base, black_box(&big)))
    });
    g.finish();
}

criterion_group!(bench_group, benches);
criterion_main!(bench_group);
