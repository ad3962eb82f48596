//! A walk CSV read row by row ([`CsvRows`]): its header checked against the columns of
//! `impactless walk`, then each row's instant located on the walk and its values parsed as
//! exact decimals, every problem named at its line and field.

use super::{CompareError, OtherCsv};
use crate::config::{RowLimit, WalkInput};
use crate::csv_input::CsvInput;
use crate::failure::BadInput;
use crate::program::Timeline;
use crate::reference::MAX_PRECISION;
use crate::sample::{column_names, COLUMNS};
use crate::scalar::{quote_number, Decimal, DecimalLimits};
use crate::walk::SampleTime;
use rug::Rational;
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
pub(super) struct CsvRows<'a, R: Read> {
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
    /// Data rows read so far.
    pub(super) rows: u64,
    limit: RowLimit,
    /// Largest magnitude a value may have: f64's, which every value of a walk is within
    /// (`walk` refuses a walk that leaves it).
    largest: Rational,
    /// [`number_limits`], computed once (it counts the digits of 2^65536).
    limits: DecimalLimits,
}

impl<'a, R: Read> CsvRows<'a, R> {
    /// Reads the header: every column of `impactless walk` once (`standing_leg` optional),
    /// and no other. Another command's CSV is named in one line; otherwise every problem of
    /// the header is reported, one line each (all unknown columns in one).
    pub(super) fn open(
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
    pub(super) fn next_row(&mut self) -> Result<Option<(SampleTime, Vec<Decimal>)>, BadInput> {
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
