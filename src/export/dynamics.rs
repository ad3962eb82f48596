//! The crate's M(y) and h(ẏ, y) of Eq. (1) at states the caller gives (`impactless
//! dynamics`, README): what a peer tool's mass matrix and bias forces are checked against
//! (spec/07-interoperability.md §7.4).

use crate::csv_input::CsvInput;
use crate::failure::{BadInput, Failure};
use crate::model::{forces, mass_matrix, Coords, ModelSpec, N};
use crate::sample::COORD_NAMES;
use std::fmt::Write as _;
use std::io::{Read, Write};

/// The header of the states file: the nine coordinate names, then `d_` + each.
fn states_header() -> Vec<String> {
    COORD_NAMES
        .iter()
        .map(|s| s.to_string())
        .chain(COORD_NAMES.iter().map(|s| format!("d_{s}")))
        .collect()
}

/// The header of the output: the states' columns, `M_i_j` (row i, column j, in the order
/// of y), `h_i`.
pub fn dynamics_header() -> Vec<String> {
    let mut cols = states_header();
    for i in 0..N {
        for j in 0..N {
            cols.push(format!("M_{i}_{j}"));
        }
    }
    cols.extend((0..N).map(|i| format!("h_{i}")));
    cols
}

/// Reads the states file `path` a line at a time (memory does not grow with the file; a FIFO
/// without a writer is refused, [`crate::input_file`]) and writes [`dynamics_to`] of it to
/// `out`.
pub fn dynamics_of_file(
    spec: &ModelSpec,
    path: &std::path::Path,
    out: &mut dyn Write,
) -> Result<(), Failure> {
    let source = path.display().to_string();
    let file = crate::input_file::open(path)
        .map_err(|e| BadInput(format!("cannot read `{source}`: {e}")))?;
    dynamics_to(spec, file, &source, out)
}

/// Reads `text`, a CSV of states, and returns [`dynamics_to`] of it as text.
pub fn dynamics_at_states(spec: &ModelSpec, text: &str, source: &str) -> Result<String, BadInput> {
    let mut out = Vec::new();
    match dynamics_to(spec, text.as_bytes(), source, &mut out) {
        Ok(()) => Ok(String::from_utf8(out).expect("the output is ASCII")),
        Err(Failure::BadInput(e)) => Err(e),
        Err(e) => unreachable!("writing to memory cannot fail: {e}"),
    }
}

/// Reads a CSV of states from `reader` (header `x_H,…,th_T,d_x_H,…,d_th_T`, one state y, ẏ per
/// line, finite decimal numbers; [`CsvInput`], errors `FILE:LINE:COLUMN: …`) and writes, a
/// state at a time, the CSV of each state with M(y) (spec/01-model.md §1.4) and h(ẏ, y) (§1.5)
/// in f64, each number in its shortest round-trip text. A state whose M or h is not finite in
/// f64 (finite inputs whose products overflow) is an error naming its line, never printed.
pub fn dynamics_to(
    spec: &ModelSpec,
    reader: impl Read,
    source: &str,
    out: &mut dyn Write,
) -> Result<(), Failure> {
    let model = spec.to_model::<f64>();
    let mut csv = CsvInput::new(reader, source);
    let header = states_header();
    if !csv.next_record()? {
        return Err(csv
            .error_at(
                1,
                format!("empty file: expected the header `{}`", header.join(",")),
            )
            .into());
    }
    let fields = csv.fields();
    if fields != header {
        let at = header
            .iter()
            .zip(&fields)
            .position(|(h, f)| h != f)
            .unwrap_or(header.len().min(fields.len()));
        return Err(csv
            .field_error(
                csv.line(),
                at + 1,
                format!("the first line must be the header `{}`", header.join(",")),
            )
            .into());
    }
    let names = dynamics_header();
    let mut line = names.join(",");
    line.push('\n');
    out.write_all(line.as_bytes())?;
    while csv.next_record()? {
        let fields = csv.fields();
        let n = csv.line();
        if fields.len() != 2 * N {
            return Err(csv
                .error_at(n, format!("{} values, expected {}", fields.len(), 2 * N))
                .into());
        }
        let mut v = [0.0f64; 2 * N];
        for (i, (slot, f)) in v.iter_mut().zip(&fields).enumerate() {
            *slot = f
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    csv.field_error(n, i + 1, format!("`{f}` is not a finite number"))
                })?;
        }
        let y = Coords::from_column_slice(&v[..N]);
        let yd = Coords::from_column_slice(&v[N..]);
        let m = mass_matrix(&model, &y);
        let h = forces(&model, &y, &yd);
        let values: Vec<f64> = v
            .iter()
            .copied()
            .chain(m.transpose().iter().copied()) // row-major: M_0_0, M_0_1, …
            .chain(h.iter().copied())
            .collect();
        if let Some(k) = values.iter().position(|x| !x.is_finite()) {
            let j = (0..2 * N)
                .max_by(|&a, &b| v[a].abs().total_cmp(&v[b].abs()))
                .expect("18 values");
            return Err(csv
                .error_at(
                    n,
                    format!(
                        "{} = {} at this state: beyond the range of f64 (its largest value is \
                         {} = {}); not printed",
                        names[k], values[k], header[j], fields[j]
                    ),
                )
                .into());
        }
        line.clear();
        for (i, x) in values.iter().enumerate() {
            if i > 0 {
                line.push(',');
            }
            write!(line, "{x}").expect("a String");
        }
        line.push('\n');
        out.write_all(line.as_bytes())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_state_gets_its_row_major_mass_matrix_and_forces() {
        let spec = ModelSpec::default();
        let y = [0.1, 0.55, 0.2, -0.1, 1.5, -0.3, -0.4, 1.7, 0.05];
        let yd = [0.5, 0.01, -1.0, 2.0, 0.3, 0.7, -0.2, 0.1, 0.02];
        let line: Vec<String> = y.iter().chain(&yd).map(|x| format!("{x}")).collect();
        let text = format!("{}\n{}\n", states_header().join(","), line.join(","));
        let out = dynamics_at_states(&spec, &text, "states").unwrap();
        let rows: Vec<&str> = out.lines().collect();
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[0], dynamics_header().join(","));
        let v: Vec<f64> = rows[1].split(',').map(|f| f.parse().unwrap()).collect();
        let model = spec.to_model::<f64>();
        let (yv, ydv) = (
            Coords::from_column_slice(&y),
            Coords::from_column_slice(&yd),
        );
        let m = mass_matrix(&model, &yv);
        let h = forces(&model, &yv, &ydv);
        // The same f64 computation printed round-trip: equal bit for bit.
        assert_eq!(v[2 * N + 2], m[(0, 2)], "M_0_2");
        assert_eq!(v[2 * N + N + 8], m[(1, 8)], "M_1_8");
        assert_eq!(v[2 * N + N * N + 8], h[8], "h_8");
    }

    #[test]
    fn bad_states_are_one_line_errors() {
        let spec = ModelSpec::default();
        let header = states_header().join(",");
        let e = dynamics_at_states(&spec, "x_H,y\n", "s.csv").unwrap_err();
        assert!(
            e.0.starts_with("s.csv:1:2: the first line must be the header"),
            "{e}"
        );
        let e = dynamics_at_states(&spec, "", "s.csv").unwrap_err();
        assert!(e.0.starts_with("s.csv:1: empty file"), "{e}");
        let e = dynamics_at_states(&spec, &format!("{header}\n1,2\n"), "s.csv").unwrap_err();
        assert_eq!(e.0, "s.csv:2: 2 values, expected 18");
        let nan = vec!["NaN"; 18].join(",");
        let e = dynamics_at_states(&spec, &format!("{header}\n{nan}\n"), "s.csv").unwrap_err();
        assert_eq!(e.0, "s.csv:2:1: `NaN` is not a finite number");
    }

    #[test]
    fn bom_and_crlf_are_read_as_compare_reads_them() {
        let spec = ModelSpec::default();
        let header = states_header().join(",");
        let zeros = vec!["0"; 18].join(",");
        let plain = dynamics_at_states(&spec, &format!("{header}\n{zeros}\n"), "s").unwrap();
        let dos = format!("\u{feff}{header}\r\n\r\n{zeros}\r\n");
        assert_eq!(dynamics_at_states(&spec, &dos, "s").unwrap(), plain);
        let mut bytes = format!("{header}\n{zeros}\n").into_bytes();
        let last = bytes.len() - 2;
        bytes[last] = 0xff;
        let mut out = Vec::new();
        let e = dynamics_to(&spec, &bytes[..], "s.csv", &mut out).unwrap_err();
        assert_eq!(
            e.to_string(),
            "s.csv:2:18: not UTF-8 text (byte 1 of the field)"
        );
    }

    /// Issue 25 item 3: finite rates whose squares overflow f64 give an error naming the line
    /// and the value, not `inf`; 1e150 (square 1e300, inside f64's range) still prints.
    #[test]
    fn a_state_whose_forces_overflow_is_refused_not_printed() {
        let spec = ModelSpec::default();
        let header = states_header().join(",");
        let state = |rate: &str| {
            let mut v = vec!["0"; 18];
            v[17] = rate;
            format!("{header}\n{}\n", v.join(","))
        };
        let ok = dynamics_at_states(&spec, &state("1e150"), "s.csv").unwrap();
        assert!(!ok.contains("inf") && !ok.contains("NaN"), "{ok}");
        let e = dynamics_at_states(&spec, &state("1.5e154"), "s.csv").unwrap_err();
        assert!(e.0.starts_with("s.csv:2: h_"), "{e}");
        assert!(e.0.contains("beyond the range of f64"), "{e}");
        assert!(e.0.contains("d_th_T = 1.5e154"), "{e}");
    }
}
