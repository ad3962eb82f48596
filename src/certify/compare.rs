//! Certifies another implementation's walk CSV against this reference (`impactless
//! compare`): the CSV is parsed as exact decimals, the reference is computed at the file's
//! own instants, and every column must agree within a tolerance relative to its peak.

use super::table::{column_drift, drift_markdown, worst, ColumnDrift, Lift, Table};
use crate::config::{Precision, WalkInput};
use crate::failure::{BadInput, Failure};
use crate::reference::{with_precision, Mp, DEFAULT_PRECISION};
use crate::sample::{column_names, COLUMNS};
use crate::scalar::{Decimal, Real};
use crate::walk::{evaluate_all, SampleTime, WalkError, WalkPlan};
use rug::{Float, Rational};
use serde::Serialize;

/// How far (s) a row's t may lie outside its phase and still mean the phase's end: far above
/// any print rounding (an f64 t of 100 s is within 1.5e-14 of its value), far below any real
/// sampling interval.
const SWITCH_SLACK: (i32, i32) = (1, 1_000_000_000);

/// A parsed user CSV: the rows' times and their 39 values as exact decimals.
struct UserCsv {
    times: Vec<SampleTime>,
    values: Vec<Vec<Decimal>>,
}

fn parse_csv(text: &str, input: &WalkInput, path: &str) -> Result<UserCsv, BadInput> {
    let err = |line: usize, msg: String| BadInput(format!("{path}:{line}: {msg}"));
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines.next().ok_or_else(|| {
        err(
            1,
            "empty file: expected the header of `impactless walk`".into(),
        )
    })?;
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    let find = |name: &str| cols.iter().position(|c| *c == name);
    let names = column_names();
    let mut missing: Vec<&str> = ["t", "phase"]
        .into_iter()
        .filter(|n| find(n).is_none())
        .collect();
    missing.extend(
        names
            .iter()
            .map(String::as_str)
            .filter(|n| find(n).is_none()),
    );
    if !missing.is_empty() {
        return Err(err(1, format!("missing column(s): {}", missing.join(", "))));
    }
    let t_col = find("t").expect("checked");
    let phase_col = find("phase").expect("checked");
    let leg_col = find("standing_leg");
    let value_cols: Vec<usize> = names.iter().map(|n| find(n).expect("checked")).collect();
    let timeline = crate::program::Timeline::new(&input.gait);
    let mut out = UserCsv {
        times: Vec::new(),
        values: Vec::new(),
    };
    for (i, line) in lines {
        let n = i + 1;
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != cols.len() {
            return Err(err(
                n,
                format!("{} fields, the header has {}", fields.len(), cols.len()),
            ));
        }
        let t: Decimal = fields[t_col]
            .parse()
            .map_err(|e| err(n, format!("column t: {e}")))?;
        let name = fields[phase_col];
        let (p, phase) = timeline
            .phases
            .iter()
            .enumerate()
            .find(|(_, ph)| ph.name() == name)
            .ok_or_else(|| {
                err(
                    n,
                    format!(
                        "phase `{name}` is not on this walk (SS0 … SS{})",
                        input.gait.steps - 1
                    ),
                )
            })?;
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
            return Err(err(
                n,
                format!(
                    "t = {t} is not in phase {name} [{}, {}] s of this walk",
                    Decimal::from_rational(phase.start.clone()),
                    Decimal::from_rational(phase.end())
                ),
            ));
        }
        if let Some(c) = leg_col {
            if fields[c] != phase.standing.name() {
                return Err(err(
                    n,
                    format!(
                        "standing_leg `{}` but phase {name} stands on {}",
                        fields[c],
                        phase.standing.name()
                    ),
                ));
            }
        }
        let mut row = Vec::with_capacity(COLUMNS);
        for (k, c) in value_cols.iter().enumerate() {
            row.push(
                fields[*c]
                    .parse::<Decimal>()
                    .map_err(|e| err(n, format!("column {}: {e}", names[k])))?,
            );
        }
        out.times.push(SampleTime {
            phase: p,
            t: t.rational().clone(),
            local,
        });
        out.values.push(row);
    }
    if out.times.is_empty() {
        return Err(err(2, "no data rows".into()));
    }
    Ok(out)
}

fn reference_table<S: Real + Lift>(
    input: &WalkInput,
    times: &[SampleTime],
    bits: u32,
) -> Result<Table, WalkError> {
    let plan = WalkPlan::<S>::new(&input.model, &input.gait)?;
    let samples = evaluate_all(&plan, times)?;
    let names: Vec<String> = plan.timeline.phases.iter().map(|p| p.name()).collect();
    Ok(Table::from_samples(&samples, &names, bits))
}

/// The compare report (JSON keys: README "compare JSON").
#[derive(Serialize)]
pub struct CompareReport {
    pub file: String,
    pub against: String,
    pub rows: usize,
    pub tol: f64,
    pub pass: bool,
    pub worst: Option<ColumnDrift>,
    pub columns: Vec<ColumnDrift>,
}

/// Compares the CSV `text` (read from `path`, named in messages) against the reference.
/// A file that is not a walk CSV of `input` is bad input; so is a `tol` that is not a
/// finite non-negative number.
pub fn compare(
    text: &str,
    path: &str,
    input: &WalkInput,
    against: Precision,
    tol: f64,
) -> Result<CompareReport, Failure> {
    check_tolerance(tol)?;
    let user = parse_csv(text, input, path)?;
    // The user's decimals are held at ≥ 256 bits, so rounding them adds nothing visible.
    let (bits, reference) = match against {
        Precision::F64 => (
            DEFAULT_PRECISION,
            reference_table::<f64>(input, &user.times, DEFAULT_PRECISION)?,
        ),
        Precision::Bits(b) => {
            let hold = b.max(DEFAULT_PRECISION);
            (
                hold,
                with_precision(b, || reference_table::<Mp>(input, &user.times, hold))?,
            )
        }
    };
    let run = Table {
        bits,
        source_bits: bits,
        t: reference.t.clone(),
        phase: reference.phase.clone(),
        rows: user
            .values
            .iter()
            .map(|r| {
                r.iter()
                    .map(|d| Float::with_val(bits, d.rational()))
                    .collect()
            })
            .collect(),
    };
    let columns = column_drift(&run, &reference, None);
    let w = worst(&columns).cloned();
    let pass = columns.iter().all(|c| c.max_rel <= tol);
    Ok(CompareReport {
        file: path.to_string(),
        against: against.to_string(),
        rows: user.times.len(),
        tol,
        pass,
        worst: w,
        columns,
    })
}

/// Refuses a tolerance that is not a finite non-negative number.
pub fn check_tolerance(tol: f64) -> Result<(), BadInput> {
    if tol.is_finite() && tol >= 0.0 {
        Ok(())
    } else {
        Err(BadInput(format!(
            "--tol must be a finite non-negative number, got {tol}"
        )))
    }
}

impl CompareReport {
    /// The one-line verdict: AGREES or DIFFERS, with the worst column.
    pub fn verdict(&self) -> String {
        match &self.worst {
            Some(w) => format!(
                "{}: worst column {} at t = {} s ({}): {:.3e} relative to its peak (tol {:.1e}, {:.1} digits)",
                if self.pass { "AGREES" } else { "DIFFERS" },
                w.column,
                w.t,
                w.phase,
                w.max_rel,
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

/// `impactless compare`: resolves the input, reads the CSV at `file` and compares it.
pub fn compare_file(
    file: &std::path::Path,
    opts: &crate::config::InputOptions,
    against: Precision,
    tol: f64,
) -> Result<CompareReport, Failure> {
    check_tolerance(tol)?;
    let input = crate::config::walk_input(opts)?;
    let path = file.display().to_string();
    let text = std::fs::read_to_string(file)
        .map_err(|e| BadInput(format!("cannot read `{path}`: {e}")))?;
    compare(&text, &path, &input, against, tol)
}
