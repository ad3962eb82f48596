//! The crate's M(y) and h(ẏ, y) of Eq. (1) at states the caller gives (`impactless
//! dynamics`, README): what a peer tool's mass matrix and bias forces are checked against
//! (spec/07-interoperability.md §7.4).

use crate::failure::BadInput;
use crate::model::{forces, mass_matrix, Coords, ModelSpec, N};
use crate::sample::COORD_NAMES;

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

/// Largest states file `impactless dynamics` reads (a resource limit: 16 MiB is some 35 000
/// states, whose output of M and h is about 80 MB).
pub const MAX_STATES_BYTES: u64 = 16 << 20;

/// Reads the states file `path` — at most [`MAX_STATES_BYTES`], bounded while reading (a device
/// or pipe is read only that far) — and returns [`dynamics_at_states`] of it.
pub fn dynamics_of_file(spec: &ModelSpec, path: &std::path::Path) -> Result<String, BadInput> {
    use std::io::Read;
    let source = path.display().to_string();
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_STATES_BYTES + 1).read_to_end(&mut bytes))
        .map_err(|e| BadInput(format!("cannot read `{source}`: {e}")))?;
    if bytes.len() as u64 > MAX_STATES_BYTES {
        return Err(BadInput(format!(
            "{source}: the file has more than {MAX_STATES_BYTES} bytes, over the limit for a states file"
        )));
    }
    let text = String::from_utf8(bytes)
        .map_err(|e| BadInput(format!("{source}: not UTF-8 text ({e})")))?;
    dynamics_at_states(spec, &text, &source)
}

/// Reads `text`, a CSV of states (header `x_H,…,th_T,d_x_H,…,d_th_T`, one state y, ẏ per
/// line, finite decimal numbers), and returns the CSV of each state with M(y) (spec/01-model.md
/// §1.4) and h(ẏ, y) (§1.5) in f64, each number in its shortest round-trip text.
pub fn dynamics_at_states(spec: &ModelSpec, text: &str, source: &str) -> Result<String, BadInput> {
    let model = spec.to_model::<f64>();
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let expected = states_header().join(",");
    match lines.next() {
        Some((_, h)) if h.trim() == expected => {}
        _ => {
            return Err(BadInput(format!(
                "{source}: the first line must be the header `{expected}`"
            )))
        }
    }
    let mut out = dynamics_header().join(",");
    out.push('\n');
    for (n, line) in lines {
        let mut v = [0.0f64; 2 * N];
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != 2 * N {
            return Err(BadInput(format!(
                "{source} line {}: {} values, expected {}",
                n + 1,
                fields.len(),
                2 * N
            )));
        }
        for (slot, f) in v.iter_mut().zip(&fields) {
            *slot = f
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    BadInput(format!(
                        "{source} line {}: `{f}` is not a finite number",
                        n + 1
                    ))
                })?;
        }
        let y = Coords::from_column_slice(&v[..N]);
        let yd = Coords::from_column_slice(&v[N..]);
        let m = mass_matrix(&model, &y);
        let h = forces(&model, &y, &yd);
        let row: Vec<String> = v
            .iter()
            .copied()
            .chain(m.transpose().iter().copied()) // row-major: M_0_0, M_0_1, …
            .chain(h.iter().copied())
            .map(|x| format!("{x}"))
            .collect();
        out.push_str(&row.join(","));
        out.push('\n');
    }
    Ok(out)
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
        let e = dynamics_at_states(&spec, "x,y\n", "s.csv").unwrap_err();
        assert!(
            e.0.starts_with("s.csv: the first line must be the header"),
            "{e}"
        );
        let e = dynamics_at_states(&spec, &format!("{header}\n1,2\n"), "s.csv").unwrap_err();
        assert_eq!(e.0, "s.csv line 2: 2 values, expected 18");
        let nan = vec!["NaN"; 18].join(",");
        let e = dynamics_at_states(&spec, &format!("{header}\n{nan}\n"), "s.csv").unwrap_err();
        assert_eq!(e.0, "s.csv line 2: `NaN` is not a finite number");
    }
}
