//! The grid's values and order, and the columns of a row (one definition for the header and
//! every row).

use super::*;
use crate::config::{Config, RowLimit, Source};

fn grid(axes: &[&str]) -> Grid {
    Grid::new(axes.iter().map(|a| parse_axis(a).unwrap()).collect()).unwrap()
}

/// The rows of `g` from point `start` on over the default configuration, and how the run
/// ended (`stop` asked to stop before every chunk).
fn rows_of(g: &Grid, start: u64, stop: bool) -> (Vec<SweepRow>, Result<(), Stopped>) {
    let options = PointOptions {
        limit: RowLimit::default(),
        tau_max: None,
        drift_bits: None,
    };
    let mut rows = Vec::new();
    let end = run_sweep::<()>(
        &Config::default(),
        g,
        start,
        &options,
        None,
        &|_| Source::Default,
        &crate::progress::Quiet,
        &|| stop,
        |r| {
            rows.push(r.clone());
            Ok(())
        },
    )
    .unwrap();
    (rows, end)
}

#[test]
fn ranges_are_exact_and_the_first_axis_varies_slowest() {
    let g = grid(&["gait.v0=0.3:0.8:11", "gait.force_program=paper,zmp-blend"]);
    assert_eq!(g.len(), 22);
    assert_eq!(g.texts(0), ["0.3", "paper"]);
    assert_eq!(g.texts(1), ["0.3", "zmp-blend"]);
    assert_eq!(g.texts(3), ["0.35", "zmp-blend"]);
    assert_eq!(g.texts(21), ["0.8", "zmp-blend"]);
    // A step with no finite decimal is the exact fraction, not a rounding.
    let g = grid(&["gait.h_A=0:1:4"]);
    let texts: Vec<String> = (0..4).map(|i| g.texts(i)[0].clone()).collect();
    assert_eq!(texts, ["0", "1/3", "2/3", "1"]);
    // and it reads back as the same value (the Python package passes the texts).
    let (_, v) = parse_value("gait.h_A", "1/3").unwrap();
    assert_eq!(v, g.point(1)[0]);
    let g = grid(&["gait.steps=2:6:3"]);
    assert_eq!(
        (0..3).map(|i| g.point(i)[0].clone()).collect::<Vec<_>>(),
        [Value::Whole(2), Value::Whole(4), Value::Whole(6)]
    );
}

#[test]
fn every_row_has_the_headers_columns() {
    let g = grid(&["gait.s=0.25,0.35"]);
    let keys = vec!["gait.s".to_string()];
    let (rows, end) = rows_of(&g, 0, false);
    assert_eq!(end, Ok(()));
    assert!(matches!(rows[0].outcome, Outcome::Walk(_)));
    assert!(matches!(rows[1].outcome, Outcome::Invalid(_)));
    let n = columns(&keys).len();
    assert_eq!(csv_header(&g).split(',').count(), n);
    for r in &rows {
        assert_eq!(cells(r).len(), n);
    }
    // No [foot]: the CoP is judged on the default sole (heel 0.05, toe 0.15), which the
    // default walk's start from rest leaves (spec/05 §5.3), steady steps included.
    let Outcome::Walk(f) = &rows[0].outcome else {
        unreachable!()
    };
    assert!(f.foot_given);
    assert_eq!(f.feasible(), Some(false));
    assert_eq!(f.feasible_steady(), Some(false));
    assert!(f.ground_and_torque());
    // The sole it would need covers the default one's heel it leaves (0.1322 m > 0.05 m).
    assert!(f.sole_needed.0 > 0.05 && f.steady.sole_needed.0 <= f.sole_needed.0);
}

#[test]
fn a_stop_leaves_the_rows_before_it() {
    let g = grid(&["gait.v0=0.4:0.6:3"]);
    let (rows, end) = rows_of(&g, 1, true);
    assert_eq!(end, Err(Stopped { next: 1 }));
    assert!(rows.is_empty());
}
