//! Certifies another implementation's walk CSV against this reference (`impactless
//! compare`): the CSV is parsed as exact decimals, the reference is computed at the file's
//! own instants, and every column must agree within a tolerance relative to its peak.
//!
//! The file is streamed: rows are read, evaluated in parallel chunks and folded into the
//! per-column drift ([`DriftAccumulator`]), so memory does not grow with the file. The CSV
//! is read by [`CsvInput`](crate::csv_input::CsvInput) (its error convention
//! `FILE:LINE:COLUMN: …`, `rows.rs`); every read is bounded while reading
//! ([`crate::csv_input::MAX_RECORD_BYTES`] a line, the row limit's rows), whatever the file is
//! (a pipe, a device, a FIFO). Another command's CSV is an error of its own (`error.rs`), which
//! the caller words.

mod error;
mod rows;

pub use error::{CompareError, OtherCsv};

use super::table::{drift_markdown, sci3, worst, ColumnDrift, DriftAccumulator, DriftRow, Lift};
use crate::config::{Precision, RowLimit, WalkInput};
use crate::failure::{BadInput, Failure};
use crate::program::Timeline;
use crate::reference::{with_precision, Mp, DEFAULT_PRECISION};
use crate::sample::{values as values_of, COLUMNS};
use crate::scalar::{Decimal, Real};
use crate::walk::{chunk_len_for, stream_tagged, WalkPlan};
use rows::CsvRows;
use rug::Float;
use serde::Serialize;
use std::io::Read;

/// A chunk of rows lifted to the working precision: run, reference, t, phase index.
type Lifted = Vec<(Vec<Float>, Vec<Float>, f64, usize)>;

/// Streams the rows of `csv` through the reference in S and accumulates the drift at `hold`
/// bits; returns the columns and the number of rows.
fn compare_rows<S: Real + Lift, R: Read + Send>(
    csv: &mut CsvRows<'_, R>,
    input: &WalkInput,
    hold: u32,
) -> Result<(Vec<ColumnDrift>, u64), Failure> {
    let plan = WalkPlan::<S>::new(&input.model, &input.gait)?;
    let names: Vec<String> = plan.timeline.phases.iter().map(|p| p.name()).collect();
    let mut acc = DriftAccumulator::new(hold, S::bits());
    // Rows lifted to `hold` bits, handed to the accumulator a chunk at a time.
    let chunk = chunk_len_for(hold, 2 * COLUMNS);
    let mut lifted: Lifted = Vec::with_capacity(chunk);
    let flush = |acc: &mut DriftAccumulator, lifted: &mut Lifted| {
        let rows: Vec<DriftRow<'_>> = lifted
            .iter()
            .map(|(run, reference, t, p)| DriftRow {
                run,
                reference,
                t: *t,
                phase: &names[*p],
            })
            .collect();
        acc.add_rows(&rows);
        lifted.clear();
    };
    let mut bad: Option<BadInput> = None;
    let items = std::iter::from_fn(|| match csv.next_row() {
        Ok(row) => row,
        Err(e) => {
            bad = Some(e);
            None
        }
    });
    // A row's decimals (text and exact value) take about three times its digits.
    let weight = |values: &Vec<Decimal>| values.iter().map(|d| 3 * d.text().len()).sum();
    stream_tagged(
        &plan,
        items,
        weight,
        |_, values, sample| -> Result<(), Failure> {
            let run: Vec<Float> = values
                .iter()
                .map(|d| Float::with_val(hold, d.rational()))
                .collect();
            let reference: Vec<Float> = values_of(&sample.state).map(|v| v.lift(hold)).collect();
            lifted.push((run, reference, sample.t.to_f64(), sample.phase));
            if lifted.len() >= chunk {
                flush(&mut acc, &mut lifted);
            }
            Ok(())
        },
    )?;
    if let Some(e) = bad {
        return Err(e.into());
    }
    flush(&mut acc, &mut lifted);
    Ok((acc.finish(), csv.rows))
}

/// The compare report (JSON keys: README "compare JSON").
#[derive(Debug, Serialize)]
pub struct CompareReport {
    /// The CSV compared, as named in messages.
    pub file: String,
    /// The reference's precision (`f64` or bits).
    pub against: String,
    /// Data rows read.
    pub rows: usize,
    /// Tolerance, relative to each column's peak.
    pub tol: f64,
    /// Whether every column agrees within `tol`.
    pub pass: bool,
    /// The column that differs most.
    pub worst: Option<ColumnDrift>,
    /// Every column's drift.
    pub columns: Vec<ColumnDrift>,
}

/// Compares the CSV `text` (read from `path`, named in messages) against the reference, at
/// most [`crate::config::MAX_ROWS`] rows. A file that is not a walk CSV of `input` is bad
/// input; so is a `tol` that is not a finite non-negative number.
pub fn compare(
    text: &str,
    path: &str,
    input: &WalkInput,
    against: Precision,
    tol: f64,
) -> Result<CompareReport, CompareError> {
    compare_reader(
        text.as_bytes(),
        path,
        input,
        against,
        tol,
        RowLimit::default(),
    )
}

/// As [`compare`], reading the CSV from `reader` row by row (memory does not grow with the
/// file), refusing a file of more data rows than `limit`.
pub fn compare_reader<R: Read + Send>(
    reader: R,
    path: &str,
    input: &WalkInput,
    against: Precision,
    tol: f64,
    limit: RowLimit,
) -> Result<CompareReport, CompareError> {
    check_tolerance(tol)?;
    let timeline = Timeline::new(&input.gait);
    let mut csv = CsvRows::open(reader, path, input, &timeline, limit)?;
    // The user's decimals are held at ≥ 256 bits, so rounding them adds nothing visible.
    let (columns, rows) = match against {
        Precision::F64 => compare_rows::<f64, R>(&mut csv, input, DEFAULT_PRECISION)?,
        Precision::Bits(b) => {
            let hold = b.max(DEFAULT_PRECISION);
            with_precision(b, || compare_rows::<Mp, R>(&mut csv, input, hold))?
        }
    };
    if rows == 0 {
        return Err(BadInput(format!("{path}:2: no data rows")).into());
    }
    let w = worst(&columns).cloned();
    let pass = columns.iter().all(|c| c.max_rel <= tol);
    Ok(CompareReport {
        file: path.to_string(),
        against: against.to_string(),
        rows: rows as usize,
        tol,
        pass,
        worst: w,
        columns,
    })
}

/// What a tolerance must be: the one text of the command line (`compare --tol`) and of the
/// Python package (`compare(tol=…)`), each after its argument's name.
pub const TOLERANCE_RULE: &str =
    "the tolerance is a finite non-negative number (relative to each column's peak)";

/// Refuses a tolerance that is not a finite non-negative number ([`TOLERANCE_RULE`]); the
/// message names the parameter, `tol`.
pub fn check_tolerance(tol: f64) -> Result<(), BadInput> {
    if tol.is_finite() && tol >= 0.0 {
        Ok(())
    } else {
        Err(BadInput(format!("tol = {tol}: {TOLERANCE_RULE}")))
    }
}

impl CompareReport {
    /// The one-line verdict: AGREES or DIFFERS, with the worst column.
    pub fn verdict(&self) -> String {
        match &self.worst {
            Some(w) => format!(
                "{}: worst column {} at t = {} s ({}): {} relative to its peak (tol {:.1e}, {:.1} digits)",
                if self.pass { "AGREES" } else { "DIFFERS" },
                w.column,
                w.t,
                w.phase,
                sci3(w.max_rel, &w.exact_rel),
                self.tol,
                w.digits
            ),
            None => "no columns".into(),
        }
    }

    /// The JSON form (README "compare JSON").
    pub fn json(&self) -> String {
        serde_json::to_string_pretty(self).expect("serializable") + "\n"
    }

    /// The Markdown form: the per-column table, then the verdict.
    pub fn markdown(&self) -> String {
        format!(
            "# {} against the {} reference ({} rows)\n\n{}\n{}\n",
            self.file,
            self.against,
            self.rows,
            drift_markdown(&self.columns),
            self.verdict()
        )
    }
}
