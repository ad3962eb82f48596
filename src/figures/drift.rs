//! The f64 drift against the MPFR reference along the walk (spec/04-numerics.md §4.4): the
//! figure, and the points it draws ([`DriftPoints`]), taken one row at a time.

use super::chart::{self, Panel, Series};
use super::thinning::{bucket, MAX_POINTS};
use super::{time_axis, Figure, FigureError};
use crate::sample::{Group, COLUMNS};
use crate::walk::WalkPlan;
use plotters::style::RGBColor;

/// |f64 − reference| per column group against time, relative to each column's peak, log scale
/// (the per-row view of `impactless drift`). An exactly equal row is drawn at the floor.
/// `rows` holds, per drawn point, its t and the |f64 − reference| of every column (the
/// largest of the rows the point stands for, [`DriftPoints`]); `peaks` the reference's peak
/// |value| of every column over the walk.
pub fn drift(
    plan: &WalkPlan<f64>,
    rows: &[(f64, Vec<f64>)],
    peaks: &[f64],
    reference_bits: u32,
) -> Result<Figure, FigureError> {
    let groups = [
        (Group::Y, "y", RGBColor(31, 119, 180)),
        (Group::Yd, "ẏ", RGBColor(44, 160, 44)),
        (Group::Ydd, "ÿ", RGBColor(255, 127, 14)),
        (Group::Tau, "τ", RGBColor(214, 39, 40)),
        (Group::Lambda, "λ", RGBColor(148, 103, 189)),
    ];
    let mut all = Vec::new();
    let raw: Vec<Vec<f64>> = groups
        .iter()
        .map(|(g, _, _)| {
            rows.iter()
                .map(|(_, diffs)| {
                    g.columns()
                        .filter(|&c| peaks[c] > 0.0)
                        .map(|c| diffs[c] / peaks[c])
                        .fold(0.0, f64::max)
                })
                .inspect(|&v| all.push(v))
                .collect()
        })
        .collect();
    let nonzero: Vec<f64> = all.iter().copied().filter(|v| *v > 0.0).collect();
    let (min, max) = if nonzero.is_empty() {
        (1e-17, 1e-15)
    } else {
        chart::min_max(&nonzero)
    };
    let floor = min / 2.0;
    let series = groups
        .iter()
        .zip(raw)
        .map(|((_, label, color), v)| Series {
            label: format!("{label} (worst column of the group)"),
            color: *color,
            points: rows
                .iter()
                .zip(v)
                .map(|((t, _), v)| (*t, v.max(floor)))
                .collect(),
        })
        .collect();
    let panel = Panel {
        title: format!(
            "f64 against the {reference_bits}-bit MPFR reference: |difference| / column peak \
             (rows equal to the last bit drawn at {floor:.1e})"
        ),
        y_desc: "relative difference".into(),
        series,
        log: true,
        range: None,
    };
    Ok(Figure {
        file: "drift.svg",
        svg: chart::time_figure_with_range(
            &time_axis(plan),
            &[panel],
            1100,
            560,
            Some((floor, max * 2.0)),
        )?,
    })
}

/// The drift figure's rows, taken one at a time: per row its t and |f64 − reference| of every
/// column, all rows of a walk of at most [`MAX_POINTS`] rows, otherwise per time bucket the
/// largest difference of each column over its rows (at the bucket's first t; the figure
/// divides by the column's peak, which commutes with the maximum); and the reference's peak
/// |value| of every column.
pub struct DriftPoints {
    axis: Option<(f64, f64)>,
    /// The bucket of the last row (thinned walks).
    current: Option<usize>,
    /// Per drawn point: t and the largest |f64 − reference| of every column.
    pub rows: Vec<(f64, Vec<f64>)>,
    /// The reference's peak |value| of every column.
    pub peaks: Vec<f64>,
}

impl DriftPoints {
    /// For a walk of at most `rows` rows ending at `end` s.
    pub fn new(rows: u64, end: f64) -> DriftPoints {
        DriftPoints {
            axis: (rows > MAX_POINTS).then_some((0.0, end)),
            current: None,
            rows: Vec::new(),
            peaks: vec![0.0; COLUMNS],
        }
    }

    /// Takes the next row: its t, the reference's values and the differences, per column.
    pub fn add(&mut self, t: f64, reference: &[f64], diffs: Vec<f64>) {
        for (p, r) in self.peaks.iter_mut().zip(reference) {
            *p = p.max(r.abs());
        }
        let b = self.axis.map(|axis| bucket(t, axis));
        match self.rows.last_mut() {
            Some((_, last)) if b.is_some() && b == self.current => {
                for (m, d) in last.iter_mut().zip(&diffs) {
                    *m = m.max(*d);
                }
            }
            _ => self.rows.push((t, diffs)),
        }
        self.current = b;
    }

    /// Takes the next row from its values: its t, the f64 walk's values and the reference's,
    /// column by column; the difference is taken at `bits` (the reference's precision).
    pub fn add_values<'r>(
        &mut self,
        t: f64,
        values: impl Iterator<Item = f64>,
        reference: impl Iterator<Item = &'r rug::Float>,
        bits: u32,
    ) {
        let (exact, diffs): (Vec<f64>, Vec<f64>) = values
            .zip(reference)
            .map(|(a, b)| {
                let a = rug::Float::with_val(bits, a);
                (
                    b.to_f64(),
                    rug::Float::with_val(bits, &a - b).abs().to_f64(),
                )
            })
            .unzip();
        self.add(t, &exact, diffs);
    }
}
