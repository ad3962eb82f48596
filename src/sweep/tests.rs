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

#[test]
fn the_force_programs_computed_together_are_each_computed_alone() {
    // Along a last axis gait.force_program the points of one gait are computed together
    // (validation's stages 2-3 once, single-support samples once for both programs): every
    // row is, to the last printed digit, the row of the same point computed alone — valid
    // gaits, a gait refused at stage 2 (h_A = 0.4936: the knee folds), with a foot and
    // without, with the drift at some points.
    let g = grid(&[
        "gait.v0=0.35,0.6",
        "gait.h_A=0.45,0.4936",
        "gait.force_program=paper,zmp-blend",
    ]);
    let mut base = Config::default();
    base.foot.toe = Some("0.12".parse().unwrap());
    let options = PointOptions {
        limit: RowLimit::default(),
        tau_max: Some(80.0),
        drift_bits: Some(64),
    };
    let mut together = Vec::new();
    run_sweep::<()>(
        &base,
        &g,
        1,
        &options,
        Some(3),
        &|_| Source::Default,
        &crate::progress::Quiet,
        &|| false,
        |r| {
            together.push(csv_line(&cells(r)));
            Ok(())
        },
    )
    .unwrap()
    .unwrap();
    assert_eq!(together.len(), 7);
    let mut invalid = 0;
    for (i, line) in (1..g.len()).zip(&together) {
        let assignments: Vec<_> = g
            .axes
            .iter()
            .zip(g.point(i))
            .map(|(a, v)| (a.param, v.clone(), a.text(&v)))
            .collect();
        let alone = sweep_point(
            &base,
            &assignments,
            &|_| Source::Default,
            i,
            &options,
            i % 3 == 0,
        );
        invalid += usize::from(matches!(alone.outcome, Outcome::Invalid(_)));
        assert_eq!(*line, csv_line(&cells(&alone)), "point {i}");
    }
    // Both sides of the sharing: valid points and refused ones.
    assert_eq!(invalid, 4);
}
