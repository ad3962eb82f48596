//! How far one run of the walk (f64, MPFR at some precision, or another implementation's
//! CSV) is from another (the reference), column by column (spec/04-numerics.md §4.4).
//!
//! Differences are formed exactly: both values are lifted to the higher precision (an f64 or
//! a lower-precision MPFR value is exactly representable there) before subtracting.

use crate::reference::Mp;
use crate::sample::{column_names, values, Group, COLUMNS};
use crate::scalar::Real;
use crate::walk::Sample;
use rayon::prelude::*;
use rug::Float;
use serde::Serialize;

/// A scalar that can be lifted exactly to an MPFR float of at least its own precision.
pub trait Lift {
    /// `self` as an MPFR float of `bits` bits.
    fn lift(&self, bits: u32) -> Float;
}

impl Lift for f64 {
    fn lift(&self, bits: u32) -> Float {
        Float::with_val(bits.max(53), *self)
    }
}

impl Lift for Mp {
    fn lift(&self, bits: u32) -> Float {
        Float::with_val(bits.max(self.0.prec()), &self.0)
    }
}

/// A run's values: one row of 39 MPFR numbers per sample, plus each row's (t, phase).
#[derive(Clone, Debug)]
pub struct Table {
    /// Precision the values are held at (≥ the precision they were computed in).
    pub bits: u32,
    /// Precision they were computed in (53 for f64).
    pub source_bits: u32,
    /// Walk time of each row, s.
    pub t: Vec<f64>,
    /// Phase name of each row.
    pub phase: Vec<String>,
    /// The values of each row, in column order.
    pub rows: Vec<Vec<Float>>,
}

impl Table {
    /// Lifts `samples` to `bits` (exactly; `bits` must be ≥ the samples' precision).
    pub fn from_samples<S: Real + Lift>(
        samples: &[Sample<S>],
        phase_names: &[String],
        bits: u32,
    ) -> Table {
        Table {
            bits,
            source_bits: S::bits(),
            t: samples.iter().map(|s| s.t.to_f64()).collect(),
            phase: samples
                .iter()
                .map(|s| phase_names[s.phase].clone())
                .collect(),
            // Every Float here has an explicit precision, so the rows lift in parallel.
            rows: samples
                .par_iter()
                .map(|s| values(&s.state).map(|v| v.lift(bits)).collect())
                .collect(),
        }
    }
}

/// The drift of one column.
#[derive(Clone, Debug, Serialize)]
pub struct ColumnDrift {
    /// Column name.
    pub column: String,
    /// Group of the column (y, yd, ydd, tau, lambda).
    pub group: Group,
    /// max |value − reference| over the rows.
    pub max_abs: f64,
    /// max |value − reference| / peak (saturated at the largest f64: a difference beyond
    /// it is no closer to agreeing).
    pub max_rel: f64,
    /// max |reference| over the rows (the column's peak magnitude).
    pub peak: f64,
    /// Where the largest difference occurs.
    pub t: f64,
    /// Phase of the worst row.
    pub phase: String,
    /// Digits of agreement, −log10(max_rel) (capped at the reference's digits when exact).
    pub digits: f64,
    /// max_abs and max_rel at the working precision: below f64's range at high precision
    /// (2^−2048 ≈ 1e−617), where the f64 fields underflow to 0.
    #[serde(skip)]
    pub exact_abs: Float,
    /// `max_rel` at the working precision (with `exact_abs`).
    #[serde(skip)]
    pub exact_rel: Float,
}

/// One row of two runs: the run's values, the reference's, and where the row is.
pub struct DriftRow<'a> {
    /// The run's values.
    pub run: &'a [Float],
    /// The reference's values.
    pub reference: &'a [Float],
    /// Walk time, s.
    pub t: f64,
    /// Phase name.
    pub phase: &'a str,
}

/// The per-column drift, row by row (a streamed comparison never holds the rows).
pub struct DriftAccumulator {
    bits: u32,
    /// The digits reported for an exact agreement.
    cap: f64,
    columns: Vec<ColumnAcc>,
    /// (t, phase) of the first row: where a column without any difference is reported.
    first: Option<(f64, String)>,
}

struct ColumnAcc {
    peak: Float,
    worst: Float,
    at: Option<(f64, String)>,
}

impl DriftAccumulator {
    /// Differences formed at `bits` (≥ both runs' precisions) against a reference computed
    /// at `reference_bits`.
    pub fn new(bits: u32, reference_bits: u32) -> Self {
        DriftAccumulator {
            bits,
            cap: f64::from(reference_bits) * std::f64::consts::LOG10_2,
            columns: (0..COLUMNS)
                .map(|_| ColumnAcc {
                    peak: Float::new(bits),
                    worst: Float::new(bits),
                    at: None,
                })
                .collect(),
            first: None,
        }
    }

    /// Takes rows in order (the columns in parallel; every Float has an explicit precision).
    pub fn add_rows(&mut self, rows: &[DriftRow<'_>]) {
        if self.first.is_none() {
            self.first = rows.first().map(|r| (r.t, r.phase.to_string()));
        }
        let bits = self.bits;
        self.columns
            .par_iter_mut()
            .enumerate()
            .for_each(|(c, acc)| {
                for row in rows {
                    let a = Float::with_val(bits, row.reference[c].abs_ref());
                    if a > acc.peak {
                        acc.peak = a;
                    }
                    let d = Float::with_val(bits, &row.run[c] - &row.reference[c]).abs();
                    if d > acc.worst {
                        acc.worst = d;
                        acc.at = Some((row.t, row.phase.to_string()));
                    }
                }
            });
    }

    /// The drift of every column, in column order.
    pub fn finish(self) -> Vec<ColumnDrift> {
        let names = column_names();
        let (bits, cap) = (self.bits, self.cap);
        let first = self.first.unwrap_or((0.0, String::new()));
        self.columns
            .into_iter()
            .enumerate()
            .map(|(c, acc)| {
                let rel = if acc.peak.is_zero() {
                    acc.worst.clone()
                } else {
                    Float::with_val(bits, &acc.worst / &acc.peak)
                };
                let digits = if rel.is_zero() {
                    cap
                } else {
                    (-rel.clone().log10()).to_f64().min(cap)
                };
                let (t, phase) = acc.at.unwrap_or_else(|| first.clone());
                ColumnDrift {
                    column: names[c].clone(),
                    group: Group::of(c),
                    max_abs: acc.worst.to_f64().min(f64::MAX),
                    max_rel: rel.to_f64().min(f64::MAX),
                    peak: acc.peak.to_f64(),
                    t,
                    phase,
                    digits,
                    exact_abs: acc.worst,
                    exact_rel: rel,
                }
            })
            .collect()
    }
}

/// Per-column drift of `run` against `reference` (same rows, in the same order), over
/// `rows` (all when `None`).
///
/// A column whose reference peak is 0 (e.g. y_H's rate) is measured absolutely.
pub fn column_drift(run: &Table, reference: &Table, rows: Option<&[usize]>) -> Vec<ColumnDrift> {
    let bits = run.bits.max(reference.bits);
    let all: Vec<usize> = (0..reference.rows.len()).collect();
    let rows = rows.unwrap_or(&all);
    let mut acc = DriftAccumulator::new(bits, reference.source_bits);
    let rows: Vec<DriftRow<'_>> = rows
        .iter()
        .map(|&r| DriftRow {
            run: &run.rows[r],
            reference: &reference.rows[r],
            t: reference.t[r],
            phase: &reference.phase[r],
        })
        .collect();
    acc.add_rows(&rows);
    acc.finish()
}

/// The worst column: the largest relative drift. Of columns equal in f64 (to 16 digits, as
/// the mirror-image columns of the symmetric walk are), the last, as the reports always
/// named; where the f64 values underflow (0 or subnormal: relative differences below
/// 1e−308, at 2048 bits and more) the exact values decide, so that the column named is the
/// worst one and not merely the last.
pub fn worst(columns: &[ColumnDrift]) -> Option<&ColumnDrift> {
    let mut best: Option<&ColumnDrift> = None;
    for c in columns {
        let better = match best {
            None => true,
            Some(b) => match c.max_rel.total_cmp(&b.max_rel) {
                std::cmp::Ordering::Greater => true,
                std::cmp::Ordering::Less => false,
                std::cmp::Ordering::Equal if c.max_rel.is_normal() => true,
                std::cmp::Ordering::Equal => c.exact_rel >= b.exact_rel,
            },
        };
        if better {
            best = Some(c);
        }
    }
    best
}

/// The worst column of each group, in group order.
pub fn group_worst(columns: &[ColumnDrift]) -> Vec<ColumnDrift> {
    Group::ALL
        .iter()
        .filter_map(|g| {
            worst(
                &columns
                    .iter()
                    .filter(|c| c.group == *g)
                    .cloned()
                    .collect::<Vec<_>>(),
            )
            .cloned()
        })
        .collect()
}

/// `x` as `{:.3e}` prints it; a value that underflows f64 (f64 `shown` is 0 or subnormal
/// while the exact one is not) in the same form from its MPFR value.
pub fn sci3(shown: f64, exact: &Float) -> String {
    if shown.is_normal() || exact.is_zero() {
        return format!("{shown:.3e}");
    }
    // rug prints "1.517e-2466"; `{:.3e}` prints "1.517e-75": the same form.
    let text = exact.to_string_radix(10, Some(4));
    text.replace("e+", "e")
}

/// Markdown table of column drifts.
pub fn drift_markdown(columns: &[ColumnDrift]) -> String {
    let mut table = crate::markdown::Table::new([
        "column",
        "max abs diff",
        "peak",
        "max rel diff",
        "digits",
        "at t s",
        "phase",
    ]);
    for c in columns {
        table.row([
            c.column.clone(),
            sci3(c.max_abs, &c.exact_abs),
            format!("{:.6e}", c.peak),
            sci3(c.max_rel, &c.exact_rel),
            format!("{:.1}", c.digits),
            c.t.to_string(),
            c.phase.clone(),
        ]);
    }
    table.finish()
}
