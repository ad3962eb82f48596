//! The walk CSV (README "CSV columns"): one row per sample, numbers in the scalar's
//! loss-free text (`{}` of f64: shortest round-trip; MPFR: ⌈bits·log10 2⌉ + 1 digits).

use crate::sample::{column_names, values, COLUMNS};
use crate::scalar::Real;
use crate::walk::{Sample, WalkPlan};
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
    write_rows(out, plan, samples, &|v, line| v.push_text_bytes(line))
}

/// As [`write_csv`], with numbers printed by `text` (goldens print 30 digits).
pub fn write_csv_with<S: Real>(
    out: &mut dyn Write,
    plan: &WalkPlan<S>,
    samples: &[Sample<S>],
    text: &dyn Fn(&S) -> String,
) -> io::Result<()> {
    write_rows(out, plan, samples, &|v, line| {
        line.extend_from_slice(text(v).as_bytes())
    })
}

fn write_rows<S: Real>(
    out: &mut dyn Write,
    plan: &WalkPlan<S>,
    samples: &[Sample<S>],
    text: &impl Fn(&S, &mut Vec<u8>),
) -> io::Result<()> {
    writeln!(out, "{}", csv_header())?;
    let mut block = CsvBlock::default();
    for s in samples {
        block.clear();
        block.row(plan, s, text);
        out.write_all(block.bytes())?;
    }
    Ok(())
}

/// Fields of a row that are numbers: t and the values.
const NUMBERS: usize = 1 + COLUMNS;

/// Consecutive CSV rows in one buffer, written at once. A number whose text key
/// ([`Real::text_key`]) is that of the same column in the previous row of the block has its
/// text copied from there, not printed again: the two rows of a switch share t and the
/// configuration, and constant columns (y_H, the flat feet, the zeros) repeat at any dt.
/// The text is the same by construction (equal keys print equal texts).
#[derive(Debug)]
pub struct CsvBlock {
    bytes: Vec<u8>,
    /// Each number's key and text (a range of `bytes`) in the last row, if it had keys.
    last: [(u64, u32, u32); NUMBERS],
    keyed: bool,
}

impl Default for CsvBlock {
    fn default() -> Self {
        CsvBlock::with_capacity(0, 0)
    }
}

impl CsvBlock {
    /// An empty block with room for `rows` rows of about `line` bytes.
    pub fn with_capacity(rows: usize, line: usize) -> CsvBlock {
        CsvBlock {
            bytes: Vec::with_capacity(rows * line),
            last: [(0, 0, 0); NUMBERS],
            keyed: false,
        }
    }

    /// The rows written so far.
    pub fn bytes(&self) -> &[u8] {
        &self.bytes
    }

    /// Empties the block (its allocation kept).
    pub fn clear(&mut self) {
        self.bytes.clear();
        self.keyed = false;
    }

    /// Appends the row of `s` (README "CSV columns"), with its newline, numbers by `text`.
    pub fn row<S: Real>(
        &mut self,
        plan: &WalkPlan<S>,
        s: &Sample<S>,
        text: &impl Fn(&S, &mut Vec<u8>),
    ) {
        let phase = &plan.timeline.phases[s.phase];
        let previous = self.keyed;
        let mut keyed = self.number(0, &s.t, previous, text);
        self.bytes.push(b',');
        phase.push_name(&mut self.bytes);
        self.bytes.push(b',');
        self.bytes
            .extend_from_slice(phase.standing.name().as_bytes());
        // `for_each`, not a `for` loop: the chained slices fold as plain loops.
        values(&s.state).enumerate().for_each(|(i, v)| {
            self.bytes.push(b',');
            keyed &= self.number(1 + i, v, previous, text);
        });
        self.bytes.push(b'\n');
        self.keyed = keyed;
    }

    /// Number `i` of the row: its text copied from the last row when that row had keys and
    /// its key is the same, else printed; then recorded for the next row (entry i of the
    /// last row is read before it is overwritten). Whether it has a key.
    #[inline]
    fn number<S: Real>(
        &mut self,
        i: usize,
        v: &S,
        previous: bool,
        text: &impl Fn(&S, &mut Vec<u8>),
    ) -> bool {
        let start = self.bytes.len();
        let Some(key) = v.text_key() else {
            text(v, &mut self.bytes);
            return false;
        };
        let (last_key, a, b) = self.last[i];
        if previous && last_key == key {
            self.bytes.extend_from_within(a as usize..b as usize);
        } else {
            text(v, &mut self.bytes);
        }
        match (u32::try_from(start), u32::try_from(self.bytes.len())) {
            (Ok(a), Ok(b)) => {
                self.last[i] = (key, a, b);
                true
            }
            _ => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ModelSpec;
    use crate::program::GaitSpec;
    use rug::Rational;

    /// A block of many rows, each number's text copied from the previous row when its key
    /// repeats, is byte for byte the rows written one at a time (each printed in full), and
    /// those are `{}`'s texts; the walk has repeats of both kinds (the switch rows, constant
    /// columns) and a column holding 0 in one row and −0 in the next (equal values, different
    /// keys and texts).
    #[test]
    fn a_block_copies_repeated_texts_exactly() {
        let gait = GaitSpec::default();
        let (plan, samples) = crate::walk::nominal_walk::<f64>(
            &ModelSpec::default(),
            &gait,
            &Rational::from((1, 20)),
        )
        .unwrap();
        let mut block = CsvBlock::default();
        for s in &samples {
            block.row(&plan, s, &|v, out| v.push_text_bytes(out));
        }
        let mut one_by_one = Vec::new();
        write_csv(&mut one_by_one, &plan, &samples).unwrap();
        let header = csv_header().len() + 1;
        assert_eq!(block.bytes(), &one_by_one[header..]);
        let text = String::from_utf8(one_by_one).unwrap();
        let rows: Vec<Vec<&str>> = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect())
            .collect();
        for (row, s) in rows.iter().zip(&samples) {
            let numbers = std::iter::once(&s.t).chain(values(&s.state));
            let fields = std::iter::once(row[0]).chain(row[3..].iter().copied());
            for (v, f) in numbers.zip(fields) {
                assert_eq!(f, format!("{v}"));
            }
        }
        let signed_zero_flip = rows.windows(2).any(|w| {
            (3..w[0].len())
                .any(|i| (w[0][i] == "0" && w[1][i] == "-0") || (w[0][i] == "-0" && w[1][i] == "0"))
        });
        let repeats = rows
            .windows(2)
            .filter(|w| (3..w[0].len()).any(|i| w[0][i] == w[1][i] && w[0][i].len() > 2))
            .count();
        assert!(signed_zero_flip, "a column with 0 then −0");
        assert!(repeats > samples.len() / 2, "repeated texts: {repeats}");
    }
}
