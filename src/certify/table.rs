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
    pub t: Vec<f64>,
    pub phase: Vec<String>,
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
    pub column: String,
    pub group: Group,
    /// max |value − reference| over the rows.
    pub max_abs: f64,
    /// max |value − reference| / peak.
    pub max_rel: f64,
    /// max |reference| over the rows (the column's peak magnitude).
    pub peak: f64,
    /// Where the largest difference occurs.
    pub t: f64,
    pub phase: String,
    /// Digits of agreement, −log10(max_rel) (capped at the reference's digits when exact).
    pub digits: f64,
}

/// Per-column drift of `run` against `reference` (same rows, in the same order).
///
/// A column whose reference peak is 0 (e.g. y_H's rate) is measured absolutely.
pub fn column_drift(run: &Table, reference: &Table, rows: Option<&[usize]>) -> Vec<ColumnDrift> {
    let bits = run.bits.max(reference.bits);
    let names = column_names();
    let all: Vec<usize> = (0..reference.rows.len()).collect();
    let rows = rows.unwrap_or(&all);
    // An exact agreement is reported as all the digits the reference carries.
    let cap = f64::from(reference.source_bits) * std::f64::consts::LOG10_2;
    (0..COLUMNS)
        .into_par_iter()
        .map(|c| {
            let mut peak = Float::new(bits);
            for r in rows {
                let a = Float::with_val(bits, reference.rows[*r][c].abs_ref());
                if a > peak {
                    peak = a;
                }
            }
            let mut worst = Float::new(bits);
            let mut at = rows.first().copied().unwrap_or(0);
            for r in rows {
                let d = Float::with_val(bits, &run.rows[*r][c] - &reference.rows[*r][c]).abs();
                if d > worst {
                    worst = d;
                    at = *r;
                }
            }
            let max_abs = worst.to_f64();
            let rel = if peak.is_zero() {
                worst.clone()
            } else {
                Float::with_val(bits, &worst / &peak)
            };
            let max_rel = rel.to_f64();
            let digits = if rel.is_zero() {
                cap
            } else {
                (-rel.log10()).to_f64().min(cap)
            };
            ColumnDrift {
                column: names[c].clone(),
                group: Group::of(c),
                max_abs,
                max_rel,
                peak: peak.to_f64(),
                t: reference.t.get(at).copied().unwrap_or(0.0),
                phase: reference.phase.get(at).cloned().unwrap_or_default(),
                digits,
            }
        })
        .collect()
}

/// The worst column (largest relative drift).
pub fn worst(columns: &[ColumnDrift]) -> Option<&ColumnDrift> {
    columns
        .iter()
        .max_by(|a, b| a.max_rel.total_cmp(&b.max_rel))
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

/// Markdown table of column drifts.
pub fn drift_markdown(columns: &[ColumnDrift]) -> String {
    let mut s = String::from("| column | max abs diff | peak | max rel diff | digits | at t s | phase |\n|---|---|---|---|---|---|---|\n");
    for c in columns {
        s.push_str(&format!(
            "| {} | {:.3e} | {:.6e} | {:.3e} | {:.1} | {} | {} |\n",
            c.column, c.max_abs, c.peak, c.max_rel, c.digits, c.t, c.phase
        ));
    }
    s
}
