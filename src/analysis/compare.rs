//! Certifies another implementation's walk CSV against this reference (`impactless
//! compare`): the CSV is parsed as exact decimals, the reference is computed at the file's
//! own instants, and every column must agree within a tolerance relative to its peak.
//!
//! The file is streamed: rows are read, evaluated in parallel chunks and folded into the
//! per-column drift ([`DriftAccumulator`]), so memory does not grow with the file. The CSV
//! is read by [`CsvInput`] (its error convention `FILE:LINE:COLUMN: …`); every read is bounded
//! while reading ([`crate::csv_input::MAX_RECORD_BYTES`] a line, the row limit's rows),
//! whatever the file is (a pipe, a device, a FIFO).

use super::table::{drift_markdown, sci3, worst, ColumnDrift, DriftAccumulator, DriftRow, Lift};
use crate::config::{Precision, RowLimit, WalkInput};
use crate::csv_input::CsvInput;
use crate::failure::{BadInput, Failure};
use crate::program::Timeline;
use crate::reference::{with_precision, Mp, DEFAULT_PRECISION, MAX_PRECISION};
use crate::sample::{column_names, values as values_of, COLUMNS};
use crate::scalar::{quote_number, Decimal, DecimalLimits, Real};
use crate::walk::{chunk_len_for, stream_tagged, SampleTime, WalkError, WalkPlan};
use rug::{Float, Rational};
use serde::Serialize;
use std::collections::HashMap;
use std::fmt;
use std::io::Read;

/// How far (s) a row's t may lie outside its phase and still mean the phase's end: far above
/// any print rounding (an f64 t of 100 s is within 1.5e-14 of its value), far below any real
/// sampling interval.
const SWITCH_SLACK: (i32, i32) = (1, 1_000_000_000);

/// The limits of a number in a CSV: what `impactless walk` prints at any precision.
fn number_limits() -> DecimalLimits {
    DecimalLimits::for_bits(MAX_PRECISION)
}

/// A walk CSV read row by row: the header's columns, then each row's instant and values.
struct CsvRows<'a, R: Read> {
    csv: CsvInput<R>,
    fields: usize,
    t_col: usize,
    phase_col: usize,
    leg_col: Option<usize>,
    value_cols: Vec<usize>,
    names: Vec<String>,
    timeline: &'a Timeline,
    phases: HashMap<String, usize>,
    steps: u32,
    rows: u64,
    limit: RowLimit,
    /// Largest magnitude a value may have: f64's, which every value of a walk is within
    /// (`walk` refuses a walk that leaves it).
    largest: Rational,
    /// [`number_limits`], computed once (it counts the digits of 2^65536).
    limits: DecimalLimits,
}

/// What `compare` reads, for the messages about a CSV that is something else.
const TAKES: &str = "compare takes the CSV of `impactless walk` (its default absolute coordinates)";

/// Another command's CSV, which `compare` does not take: its header is recognised and the
/// command named ([`CompareError::OtherCsv`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OtherCsv {
    /// The walk in joint coordinates (README "Joint-coordinate CSV").
    JointCoordinates,
    /// The closed loop of `impactless simulate`, with its feedback columns.
    ClosedLoop,
}

impl OtherCsv {
    /// The CSV whose header is `cols`, if it is another command's.
    fn of(cols: &[&str]) -> Option<OtherCsv> {
        let joined = cols.join(",");
        if joined == crate::export::joint_csv_header() {
            Some(OtherCsv::JointCoordinates)
        } else if joined == crate::simulation::output::header() {
            Some(OtherCsv::ClosedLoop)
        } else {
            None
        }
    }

    /// How it is asked for, in the library's words (by the parameter: `coordinates`).
    pub fn made_by(self) -> String {
        match self {
            OtherCsv::JointCoordinates => "`impactless walk` with coordinates = joint".into(),
            OtherCsv::ClosedLoop => "`impactless simulate`".into(),
        }
    }

    /// The CSV, named by `made_by` (how it is asked for).
    fn described(self, made_by: &str) -> String {
        match self {
            OtherCsv::JointCoordinates => format!("the joint-coordinate CSV of {made_by}"),
            OtherCsv::ClosedLoop => {
                format!("the CSV of {made_by} (the closed loop, with its feedback columns)")
            }
        }
    }
}

/// Why a comparison produced no report.
#[derive(Clone, Debug, PartialEq)]
pub enum CompareError {
    /// The file is another command's CSV (its header, on `line` of `file`): the front end
    /// says how that CSV is asked for ([`CompareError::worded`]).
    OtherCsv {
        /// The file, as named in messages.
        file: String,
        /// The header's line.
        line: u64,
        /// Which CSV it is.
        csv: OtherCsv,
    },
    /// Anything else: bad input (one line per problem) or a failed computation.
    Failure(Failure),
}

impl CompareError {
    /// The failure, another command's CSV named by `made_by` (how the front end asks for it).
    pub fn worded(self, made_by: impl Fn(OtherCsv) -> String) -> Failure {
        match self {
            CompareError::OtherCsv { file, line, csv } => BadInput(format!(
                "{file}:{line}: this is {}; {TAKES}",
                csv.described(&made_by(csv))
            ))
            .into(),
            CompareError::Failure(f) => f,
        }
    }
}

impl From<CompareError> for Failure {
    /// In the library's words ([`OtherCsv::made_by`]).
    fn from(e: CompareError) -> Failure {
        e.worded(OtherCsv::made_by)
    }
}

impl From<Failure> for CompareError {
    fn from(f: Failure) -> CompareError {
        CompareError::Failure(f)
    }
}

impl From<BadInput> for CompareError {
    fn from(e: BadInput) -> CompareError {
        CompareError::Failure(e.into())
    }
}

impl From<WalkError> for CompareError {
    fn from(e: WalkError) -> CompareError {
        CompareError::Failure(e.into())
    }
}

impl fmt::Display for CompareError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        Failure::from(self.clone()).fmt(f)
    }
}

impl std::error::Error for CompareError {}

impl<'a, R: Read> CsvRows<'a, R> {
    /// Reads the header: every column of `impactless walk` once (`standing_leg` optional),
    /// and no other. Another command's CSV is named in one line; otherwise every problem of
    /// the header is reported, one line each (all unknown columns in one).
    fn open(
        reader: R,
        path: &str,
        input: &WalkInput,
        timeline: &'a Timeline,
        limit: RowLimit,
    ) -> Result<Self, CompareError> {
        let mut csv = CsvInput::new(reader, path);
        if !csv.next_record()? {
            let e = csv.error_at(1, "empty file: expected the header of `impactless walk`");
            return Err(e.into());
        }
        let line = csv.line();
        let names = column_names();
        let cols = csv.fields();
        if let Some(other) = OtherCsv::of(&cols) {
            return Err(CompareError::OtherCsv {
                file: path.to_string(),
                line,
                csv: other,
            });
        }
        let known: Vec<&str> = ["t", "phase", "standing_leg"]
            .into_iter()
            .chain(names.iter().map(String::as_str))
            .collect();
        let mut problems = Vec::new();
        let mut unknown = Vec::new();
        let mut at: HashMap<&str, usize> = HashMap::new();
        for (i, c) in cols.iter().enumerate() {
            if !known.contains(c) {
                unknown.push(i);
            } else if let Some(&first) = at.get(c) {
                problems.push(csv.field_error(
                    line,
                    i + 1,
                    format!(
                        "column `{c}` appears twice (fields {} and {})",
                        first + 1,
                        i + 1
                    ),
                ));
            } else {
                at.insert(c, i);
            }
        }
        let columns = format!(
            "the columns are those of `impactless walk`: t, phase, standing_leg, {} … {}",
            known[3],
            known[known.len() - 1]
        );
        match unknown[..] {
            [] => {}
            [i] => problems.insert(
                0,
                csv.field_error(
                    line,
                    i + 1,
                    format!("unknown column {}; {columns}", quote_number(cols[i])),
                ),
            ),
            [i, ..] => problems.insert(
                0,
                csv.field_error(
                    line,
                    i + 1,
                    format!(
                        "{} unknown columns, the first {}: this is not a CSV of `impactless \
                         walk`; {columns}",
                        unknown.len(),
                        quote_number(cols[i])
                    ),
                ),
            ),
        }
        let missing: Vec<&str> = known
            .iter()
            .filter(|n| **n != "standing_leg" && !at.contains_key(*n))
            .copied()
            .collect();
        if !missing.is_empty() && unknown.len() < 2 {
            problems.push(csv.error_at(line, format!("missing column(s): {}", missing.join(", "))));
        }
        if !problems.is_empty() {
            let lines: Vec<String> = problems.into_iter().map(|p| p.0).collect();
            return Err(BadInput(lines.join("\n")).into());
        }
        let fields = cols.len();
        let (t_col, phase_col) = (at["t"], at["phase"]);
        let leg_col = at.get("standing_leg").copied();
        let value_cols = names.iter().map(|n| at[n.as_str()]).collect();
        Ok(CsvRows {
            csv,
            fields,
            t_col,
            phase_col,
            leg_col,
            value_cols,
            names,
            timeline,
            phases: timeline
                .phases
                .iter()
                .enumerate()
                .map(|(i, p)| (p.name(), i))
                .collect(),
            steps: input.gait.steps,
            rows: 0,
            limit,
            largest: Rational::from_f64(f64::MAX).expect("finite"),
            limits: number_limits(),
        })
    }

    fn err(&self, msg: impl fmt::Display) -> BadInput {
        self.csv.error_at(self.csv.line(), msg)
    }

    /// A value of column `name` (field `col`, from 0) on the current line: a decimal within
    /// the limits and f64's range.
    fn value(&self, col: usize, name: &str, field: &str) -> Result<Decimal, BadInput> {
        let n = self.csv.line();
        let d = Decimal::parse_within(field, self.limits).map_err(|e| {
            self.csv
                .field_error(n, col + 1, format!("column {name}: {e}"))
        })?;
        if d.rational().cmp_abs(&self.largest) == std::cmp::Ordering::Greater {
            return Err(self.csv.field_error(
                n,
                col + 1,
                format!(
                    "column {name}: {} is beyond the range of f64 (|x| ≤ {:e}), \
                     which every value of a walk is within",
                    quote_number(d.text()),
                    f64::MAX
                ),
            ));
        }
        Ok(d)
    }

    /// The next row: its instant on the walk and its 39 values.
    fn next_row(&mut self) -> Result<Option<(SampleTime, Vec<Decimal>)>, BadInput> {
        if !self.csv.next_record()? {
            return Ok(None);
        }
        let n = self.csv.line();
        self.rows += 1;
        if self.rows > self.limit.rows {
            return Err(self.err(format!(
                "more than {} data rows, over the row limit; raise it with {}",
                self.limit.rows, self.limit.named
            )));
        }
        let fields = self.csv.fields();
        if fields.len() != self.fields {
            return Err(self.err(format!(
                "{} fields, the header has {}",
                fields.len(),
                self.fields
            )));
        }
        let t = self.value(self.t_col, "t", fields[self.t_col])?;
        let name = fields[self.phase_col];
        let p = *self.phases.get(name).ok_or_else(|| {
            self.csv.field_error(
                n,
                self.phase_col + 1,
                format!(
                    "phase {} is not on this walk (SS0 … SS{})",
                    quote_number(name),
                    self.steps - 1
                ),
            )
        })?;
        let phase = &self.timeline.phases[p];
        // A time printed at finite precision may sit a rounding outside its phase (0.6 at
        // 256 bits prints as 0.6000…035); within SWITCH_SLACK of an end it means that end.
        let mut local = Rational::from(t.rational() - &phase.start);
        let slack = Rational::from(SWITCH_SLACK);
        if local < 0 && Rational::from(-&local) <= slack {
            local = Rational::new();
        } else if local > phase.duration && Rational::from(&local - &phase.duration) <= slack {
            local = phase.duration.clone();
        }
        if local < 0 || local > phase.duration {
            return Err(self.csv.field_error(
                n,
                self.t_col + 1,
                format!(
                    "t = {} is not in phase {name} [{}, {}] s of this walk",
                    quote_number(t.text()),
                    Decimal::from_rational(phase.start.clone()),
                    Decimal::from_rational(phase.end())
                ),
            ));
        }
        if let Some(c) = self.leg_col {
            if fields[c] != phase.standing.name() {
                return Err(self.csv.field_error(
                    n,
                    c + 1,
                    format!(
                        "standing_leg {} but phase {name} stands on {}",
                        quote_number(fields[c]),
                        phase.standing.name()
                    ),
                ));
            }
        }
        let mut row = Vec::with_capacity(COLUMNS);
        for (k, c) in self.value_cols.iter().enumerate() {
            row.push(self.value(*c, &self.names[k], fields[*c])?);
        }
        let time = SampleTime {
            phase: p,
            t: t.rational().clone(),
            local,
        };
        Ok(Some((time, row)))
    }
}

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
