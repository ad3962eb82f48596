//! The walk as columns (what the Python package returns, README "Python package"): the
//! columns of the CSV (README "CSV columns", or "Joint-coordinate CSV"), each number the
//! nearest f64 of the value computed, and, for an MPFR walk, the loss-free text the CSV
//! prints of it. Built from the samples themselves, never from the CSV's text.

use super::walk_output::check_finite;
use crate::config::{Precision, WalkInput};
use crate::export::{joint_column_names, joint_values, Coordinates};
use crate::failure::Failure;
use crate::progress::Progress;
use crate::reference::{with_precision, Mp};
use crate::sample::{column_names, values};
use crate::scalar::Real;
use crate::walk::{stream_rendered, Sample, SampleTimes, WalkPlan};

/// The columns of a walk, in the CSV's order.
#[derive(Clone, Debug, PartialEq)]
pub struct WalkColumns {
    /// The numeric columns' names: `t`, then those of the CSV after `phase` and
    /// `standing_leg`.
    pub names: Vec<String>,
    /// Each numeric column (as `names`), one value a row: the nearest f64 of the value
    /// computed (in f64 the value itself, which the CSV's shortest text reads back as).
    pub values: Vec<Vec<f64>>,
    /// For an MPFR walk, each numeric column as the text the CSV prints (⌈bits·log10 2⌉ + 1
    /// significant digits); `None` in f64.
    pub texts: Option<Vec<Vec<String>>>,
    /// The phase of each row (`DS1`, `SS1`, …).
    pub phase: Vec<String>,
    /// The standing leg of each row (`R` or `L`).
    pub standing_leg: Vec<&'static str>,
}

impl WalkColumns {
    /// No rows yet, of the numeric columns `names` (`t` first); with `exact`, their texts too.
    pub fn empty(names: Vec<String>, exact: bool) -> WalkColumns {
        WalkColumns {
            values: vec![Vec::new(); names.len()],
            texts: exact.then(|| vec![Vec::new(); names.len()]),
            names,
            phase: Vec::new(),
            standing_leg: Vec::new(),
        }
    }

    /// Appends a row: its phase, standing leg, numbers (as `names`) and, when the columns keep
    /// texts, the numbers' texts.
    pub fn push_row(
        &mut self,
        phase: String,
        standing_leg: &'static str,
        numbers: impl IntoIterator<Item = f64>,
        texts: Option<impl IntoIterator<Item = String>>,
    ) {
        self.phase.push(phase);
        self.standing_leg.push(standing_leg);
        for (column, v) in self.values.iter_mut().zip(numbers) {
            column.push(v);
        }
        if let (Some(columns), Some(texts)) = (&mut self.texts, texts) {
            for (column, text) in columns.iter_mut().zip(texts) {
                column.push(text);
            }
        }
    }
}

/// One row: the phase's index, the numbers, their text (MPFR only).
type Row = (usize, Vec<f64>, Option<Vec<String>>);

/// Computes the walk of `input` in `precision` and returns its columns in `coordinates`,
/// the rows counted on `progress` (one stage of `rows`, the number validation counted, as
/// [`super::WalkJob::write`]). A value f64 cannot represent is refused as the CSV refuses it.
pub fn walk_columns(
    input: &WalkInput,
    rows: u64,
    coordinates: Coordinates,
    precision: Precision,
    progress: &dyn Progress,
) -> Result<WalkColumns, Failure> {
    progress.stage(&super::precision_label(precision), Some(rows), "rows");
    let result = match precision {
        Precision::F64 => columns_in::<f64>(input, coordinates, false, progress),
        Precision::Bits(bits) => with_precision(bits, || {
            columns_in::<Mp>(input, coordinates, true, progress)
        }),
    };
    progress.finish();
    result
}

fn columns_in<S: Real>(
    input: &WalkInput,
    coordinates: Coordinates,
    exact: bool,
    progress: &dyn Progress,
) -> Result<WalkColumns, Failure> {
    let plan = WalkPlan::<S>::new(&input.model, &input.gait)?;
    let times = SampleTimes::new(&plan.timeline, input.dt.rational());
    let mut names = vec!["t".to_string()];
    names.extend(match coordinates {
        Coordinates::Absolute => column_names(),
        Coordinates::Joint => joint_column_names(),
    });
    let row = |s: &Sample<S>| -> Result<Row, Failure> {
        check_finite(&plan, s)?;
        let numbers: Vec<S> = match coordinates {
            Coordinates::Absolute => values(&s.state).cloned().collect(),
            Coordinates::Joint => joint_values(&s.state).into(),
        };
        let numbers: Vec<&S> = std::iter::once(&s.t).chain(&numbers).collect();
        let texts = exact.then(|| numbers.iter().map(|v| v.to_text()).collect());
        Ok((s.phase, numbers.iter().map(|v| v.to_f64()).collect(), texts))
    };
    let mut out = WalkColumns::empty(names, exact);
    stream_rendered(&plan, times, row, |(phase, numbers, texts)| {
        progress.advance(1);
        let phase = &plan.timeline.phases[phase];
        out.push_row(phase.to_string(), phase.standing.name(), numbers, texts);
        Ok::<(), Failure>(())
    })?;
    Ok(out)
}

/// A CSV's text as (header, rows of fields): the tests' reading of what a writer wrote.
#[cfg(test)]
pub(crate) fn split_csv(bytes: Vec<u8>) -> (Vec<String>, Vec<Vec<String>>) {
    let text = String::from_utf8(bytes).expect("the CSV is UTF-8");
    let mut lines = text
        .lines()
        .map(|l| l.split(',').map(String::from).collect());
    (lines.next().expect("a header"), lines.collect())
}

#[cfg(test)]
impl WalkColumns {
    /// Asserts that these columns are the CSV `header`, `rows` (fields as text; `t`,
    /// `phase`, `standing_leg` first) read back: the same names and rows, each number the f64
    /// its text reads as, to the bit (NaN as NaN), and each text the CSV's.
    pub(crate) fn assert_reads_back(&self, header: &[String], rows: &[Vec<String>]) {
        let numeric: Vec<&String> = header
            .iter()
            .filter(|n| !matches!(n.as_str(), "phase" | "standing_leg"))
            .collect();
        assert_eq!(self.names.iter().collect::<Vec<_>>(), numeric);
        assert_eq!(self.phase.len(), rows.len());
        for (r, row) in rows.iter().enumerate() {
            assert_eq!(row[1], self.phase[r]);
            assert_eq!(row[2], self.standing_leg[r]);
            let fields = std::iter::once(&row[0]).chain(&row[3..]);
            for (c, field) in fields.enumerate() {
                let parsed: f64 = field.parse().unwrap();
                let got = self.values[c][r];
                assert!(
                    got.to_bits() == parsed.to_bits() || (got.is_nan() && parsed.is_nan()),
                    "{} row {r}: {field} reads as {parsed}, the column has {got}",
                    self.names[c]
                );
                if let Some(texts) = &self.texts {
                    assert_eq!(&texts[c][r], field);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::Quiet;
    use crate::report::{render_walk, WalkOutput};

    /// The CSV `render_walk` writes of `input` in S, as (header, rows of fields).
    fn csv<S: Real>(input: &WalkInput, what: WalkOutput) -> (Vec<String>, Vec<Vec<String>>) {
        let checks = crate::validation::validate(&crate::config::Config::default(), u64::MAX)
            .expect("the defaults are valid");
        let mut bytes = Vec::new();
        render_walk::<S>(input, &checks, what, &mut bytes).unwrap();
        split_csv(bytes)
    }

    /// The columns are the CSV's, and each number is the one its CSV text reads back as, to
    /// the bit: in f64 (shortest round-trip text) and at 256 bits (79 digits, whose nearest
    /// f64 is the value's own nearest f64 unless a midpoint of two f64 falls within 1e-79 of
    /// it).
    #[test]
    fn columns_are_the_csv_read_back() {
        let input = WalkInput::default();
        for (coordinates, what) in [
            (Coordinates::Absolute, WalkOutput::Csv),
            (Coordinates::Joint, WalkOutput::JointCsv),
        ] {
            for precision in [Precision::F64, Precision::Bits(256)] {
                let (header, rows) = match precision {
                    Precision::F64 => csv::<f64>(&input, what),
                    Precision::Bits(b) => with_precision(b, || csv::<Mp>(&input, what)),
                };
                let cols = walk_columns(&input, 0, coordinates, precision, &Quiet).unwrap();
                cols.assert_reads_back(&header, &rows);
                assert_eq!(cols.texts.is_some(), precision != Precision::F64);
            }
        }
    }
}
