//! The walk CSV (README "CSV columns"): one row per sample, numbers in the scalar's
//! loss-free text (`{}` of f64: shortest round-trip; MPFR: ⌈bits·log10 2⌉ + 1 digits).

use crate::sample::{column_names, values};
use crate::scalar::Real;
use crate::walk::{Sample, WalkPlan};
use std::fmt::Write as _;
use std::io::{self, Write};

/// The header line (without newline).
pub fn csv_header() -> String {
    let mut cols: Vec<String> = vec!["t".into(), "phase".into(), "standing_leg".into()];
    cols.extend(column_names());
    cols.join(",")
}

/// Writes the header and one row per sample, each number in its loss-free text.
pub fn write_csv<S: Real>(
    out: &mut dyn Write,
    plan: &WalkPlan<S>,
    samples: &[Sample<S>],
) -> io::Result<()> {
    writeln!(out, "{}", csv_header())?;
    let mut line = String::with_capacity(1024);
    for s in samples {
        csv_row(&mut line, plan, s, &S::push_text);
        out.write_all(line.as_bytes())?;
    }
    Ok(())
}

/// As [`write_csv`], with numbers printed by `text` (goldens print 30 digits).
pub fn write_csv_with<S: Real>(
    out: &mut dyn Write,
    plan: &WalkPlan<S>,
    samples: &[Sample<S>],
    text: &dyn Fn(&S) -> String,
) -> io::Result<()> {
    writeln!(out, "{}", csv_header())?;
    let mut line = String::with_capacity(1024);
    for s in samples {
        csv_row(&mut line, plan, s, &|v, out| out.push_str(&text(v)));
        out.write_all(line.as_bytes())?;
    }
    Ok(())
}

/// One row of the CSV, with its newline, into `line` (cleared first; reused from row to
/// row so that a streamed walk formats without allocating per row in f64).
pub fn csv_row<S: Real>(
    line: &mut String,
    plan: &WalkPlan<S>,
    s: &Sample<S>,
    text: &dyn Fn(&S, &mut String),
) {
    line.clear();
    let phase = &plan.timeline.phases[s.phase];
    text(&s.t, line);
    line.push(',');
    write!(line, "{phase}").expect("writing to a String");
    line.push(',');
    line.push_str(phase.standing.name());
    for v in values(&s.state) {
        line.push(',');
        text(v, line);
    }
    line.push('\n');
}
