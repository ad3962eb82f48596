//! The one builder of the Markdown pipe tables every report prints (the walk's summary and
//! feasibility report, the drift and compare tables, the closed loop's summary, the
//! certificate), and the number formats those tables use, one per purpose. A report says
//! *what* each column holds; this module alone says how a table and a number are written.

use std::fmt::Display;

/// A GitHub-flavoured Markdown pipe table, built row by row: `| a | b |`, then `|---|---|`,
/// then one `| … |` line per row, each ending in a newline.
#[derive(Clone, Debug)]
pub struct Table {
    text: String,
    columns: usize,
}

impl Table {
    /// A table with these column headers.
    pub fn new<S: Display>(header: impl IntoIterator<Item = S>) -> Table {
        let mut table = Table {
            text: String::new(),
            columns: 0,
        };
        table.columns = table.line(header);
        table.text.push('|');
        for _ in 0..table.columns {
            table.text.push_str("---|");
        }
        table.text.push('\n');
        table
    }

    /// Appends a row. Its number of cells must be the header's (a report that writes a row
    /// of another width is a bug, so this panics in debug builds).
    pub fn row<S: Display>(&mut self, cells: impl IntoIterator<Item = S>) -> &mut Table {
        let n = self.line(cells);
        debug_assert_eq!(
            n, self.columns,
            "a row of {n} cells in a table of {}",
            self.columns
        );
        self
    }

    /// The table's text.
    pub fn finish(self) -> String {
        self.text
    }

    fn line<S: Display>(&mut self, cells: impl IntoIterator<Item = S>) -> usize {
        use std::fmt::Write;
        let mut n = 0;
        self.text.push('|');
        for c in cells {
            // Writing to a String cannot fail.
            let _ = write!(self.text, " {c} |");
            n += 1;
        }
        self.text.push('\n');
        n
    }
}

/// `s` made safe for a pipe-table cell: `|` escaped, line breaks as spaces.
pub fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// Four significant digits: fixed notation for magnitudes from 10⁻³ to below 10⁵, scientific
/// with three decimals otherwise; 0, infinities and NaN as Rust prints them.
pub fn sig4(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let mag = x.abs().log10().floor() as i32;
    if (-3..5).contains(&mag) {
        let decimals = (3 - mag).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.3e}")
    }
}

/// Six significant digits, trailing zeros dropped (`0.25`, `-12.3457`): fixed notation for
/// magnitudes from 10⁻⁴ to below 10⁶, scientific with five decimals otherwise; 0 as `0`.
/// The walk's per-phase summary: a table for reading (the CSV carries every digit).
pub fn sig6(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let mag = x.abs().log10().floor() as i32;
    if (-4..6).contains(&mag) {
        let decimals = (5 - mag).max(0) as usize;
        let s = format!("{x:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{x:.5e}")
    }
}

/// A walk time in seconds to the microsecond, as a table column (`0.250000`): the first probe
/// after a phase switch is 1 µs after it, so fewer digits would merge them.
pub fn time_column(t: f64) -> String {
    format!("{t:.6}")
}

/// A walk time in seconds in running text: to the microsecond, without trailing zeros
/// (`0.25`, `1.3`, `2`).
pub fn time_text(t: f64) -> String {
    let s = format!("{t:.6}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// A measured difference or residual, scientific with three decimals (`1.234e-15`), and an
/// exact zero as `0`.
pub fn sci(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else {
        format!("{x:.3e}")
    }
}

/// A measured magnitude in scientific notation with three decimals, zero included
/// (`1.234e-5`, `0.000e0`): the closed loop's summary, whose columns compare magnitudes.
pub fn scientific(x: f64) -> String {
    format!("{x:.3e}")
}

/// A value to `decimals` fixed decimals (`12.35` for two): forces in newtons, ratios.
pub fn fixed(x: f64, decimals: usize) -> String {
    format!("{x:.decimals$}")
}

/// A cell of a figure that was not measured (the run never reached it).
pub const MISSING: &str = "—";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_is_header_rule_and_rows() {
        let mut t = Table::new(["a", "b"]);
        t.row([1, 2]).row(["x", "y|z"]);
        assert_eq!(t.finish(), "| a | b |\n|---|---|\n| 1 | 2 |\n| x | y|z |\n");
        assert_eq!(cell("y|z\nw"), "y\\|z w");
    }

    #[test]
    fn sig4_switches_notation_at_both_ends() {
        // Each side of 1e-3 and of 1e5, the ends of the fixed range.
        assert_eq!(sig4(0.001), "0.001000");
        assert_eq!(sig4(0.000_999_9), "9.999e-4");
        assert_eq!(sig4(99_999.0), "99999");
        assert_eq!(sig4(100_000.0), "1.000e5");
        assert_eq!(sig4(-12.3456), "-12.35");
        assert_eq!(sig4(0.0), "0");
    }

    #[test]
    fn sig6_switches_notation_at_both_ends() {
        // Each side of 1e-4 and of 1e6, the ends of the fixed range; trailing zeros dropped.
        assert_eq!(sig6(0.0001), "0.0001");
        assert_eq!(sig6(0.000_099_999_9), "9.99999e-5");
        assert_eq!(sig6(999_999.0), "999999");
        assert_eq!(sig6(1_000_000.0), "1.00000e6");
        assert_eq!(sig6(-12.345_678), "-12.3457");
        assert_eq!(sig6(0.25), "0.25");
        assert_eq!(sig6(0.0), "0");
    }

    #[test]
    fn times_and_differences() {
        assert_eq!(time_column(0.25), "0.250000");
        assert_eq!(time_text(0.25), "0.25");
        assert_eq!(time_text(2.0), "2");
        assert_eq!(time_text(0.000_001), "0.000001");
        assert_eq!(sci(0.0), "0");
        assert_eq!(sci(-1.5e-15), "-1.500e-15");
        assert_eq!(scientific(0.0), "0.000e0");
        assert_eq!(scientific(-1.5e-15), "-1.500e-15");
        assert_eq!(fixed(12.345_6, 2), "12.35");
    }
}
