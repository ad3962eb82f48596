//! The columns of a sweep's rows, defined once (name, unit, meaning, value): the CSV header
//! and lines, the JSON lines and the Python dict all read [`FIXED`] (spec/05 §5.3).

use super::grid::Grid;
use super::point::{Figures, Outcome, SweepRow};
use crate::scalar::push_shortest;

/// One cell of a row.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    /// A text (a varied key's value, a message, a column name).
    Text(String),
    /// A number (f64, printed as `{}` prints it: the shortest text that reads back).
    Num(f64),
    /// `true` or `false`.
    Bool(bool),
    /// No value (an invalid point's figures; the CoP without a foot extent).
    Empty,
}

/// A column of the sweep's rows.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Column {
    /// Its name in the header.
    pub name: String,
    /// Its unit (empty: none).
    pub unit: &'static str,
    /// What it holds.
    pub doc: &'static str,
}

/// A column after the varied keys': name, unit, meaning, and its value for a valid walk.
type Fixed = (
    &'static str,
    &'static str,
    &'static str,
    fn(&Figures) -> Cell,
);

fn num(x: f64) -> Cell {
    Cell::Num(x)
}

/// The columns after `point`, the varied keys and `valid`, in order (`message` is last).
#[rustfmt::skip]
pub const FIXED: &[Fixed] = &[
    ("feasible", "", "the whole walk is in the feasible region: F_y >= 0, friction <= mu, CoP on the foot ([foot], each side left out the default sole's: heel 0.05, toe 0.15 m), |tau| <= the torque limit", |f| f.feasible().map_or(Cell::Empty, Cell::Bool)),
    ("feasible_steady", "", "the steady steps (every phase but the first, the start from rest, and the last, the stop step) meet the four conditions of feasible", |f| f.feasible_steady().map_or(Cell::Empty, Cell::Bool)),
    ("feasible_ground", "", "F_y >= 0, friction <= mu and |tau| <= the torque limit (feasible but for the CoP; judged without a foot extent too)", |f| Cell::Bool(f.ground_and_torque())),
    ("duration", "s", "t_end of the walk", |f| num(f.duration)),
    ("max_abs_tau_R1", "N m", "max |tau_R1| over the rows (the summary's peak)", |f| num(f.max_tau[0])),
    ("max_abs_tau_R2", "N m", "max |tau_R2|", |f| num(f.max_tau[1])),
    ("max_abs_tau_R3", "N m", "max |tau_R3|", |f| num(f.max_tau[2])),
    ("max_abs_tau_L1", "N m", "max |tau_L1|", |f| num(f.max_tau[3])),
    ("max_abs_tau_L2", "N m", "max |tau_L2|", |f| num(f.max_tau[4])),
    ("max_abs_tau_L3", "N m", "max |tau_L3|", |f| num(f.max_tau[5])),
    ("t_max_abs_tau_R1", "s", "the first row with max |tau_R1|", |f| num(f.max_tau_t[0])),
    ("t_max_abs_tau_R2", "s", "the first row with max |tau_R2|", |f| num(f.max_tau_t[1])),
    ("t_max_abs_tau_R3", "s", "the first row with max |tau_R3|", |f| num(f.max_tau_t[2])),
    ("t_max_abs_tau_L1", "s", "the first row with max |tau_L1|", |f| num(f.max_tau_t[3])),
    ("t_max_abs_tau_L2", "s", "the first row with max |tau_L2|", |f| num(f.max_tau_t[4])),
    ("t_max_abs_tau_L3", "s", "the first row with max |tau_L3|", |f| num(f.max_tau_t[5])),
    ("work_positive", "J", "positive mechanical work of the six joints, sum of int max(tau_j omega_j, 0) dt over the rows", |f| num(f.work)),
    ("cost_of_transport", "", "work_positive / (m g distance travelled by the hip)", |f| num(f.cost_of_transport)),
    ("max_Fy", "N", "largest F_y of either foot over the rows (the summary's)", |f| num(f.max_fy)),
    ("min_Fy", "N", "smallest F_y of a loaded foot over the feasibility report's instants", |f| num(f.min_fy)),
    ("max_friction", "", "largest |F_x|/F_y over the loaded instants (the feasibility report's)", |f| f.max_friction.map_or(Cell::Empty, |(v, _)| num(v))),
    ("t_max_friction", "s", "where it occurs", |f| f.max_friction.map_or(Cell::Empty, |(_, t)| num(t))),
    ("mu", "", "[ground] mu, the friction the feasible region allows", |f| num(f.mu)),
    ("cop_off_program", "s", "time with a CoP off its foot in double support that another sharing of the moments would avoid (touchdown; the force program's)", |f| cop(f, 0)),
    ("cop_off_liftoff", "s", "time in double support before lift-off where no sharing helps (the lift-off ZMP's)", |f| cop(f, 1)),
    ("cop_off_motion", "s", "time in single support (the CoP is the ZMP: the motion's)", |f| cop(f, 2)),
    ("cop_off_total", "s", "the sum of the three", |f| if f.foot_given { num(f.cop_off.iter().sum()) } else { Cell::Empty }),
    ("cop_off_steady", "s", "time with a CoP off its foot in the steady steps (every phase but the first and the last)", |f| if f.foot_given { num(f.steady.cop_off) } else { Cell::Empty }),
    ("heel_needed", "m", "the heel every loaded CoP of the walk is on: max(0, -min CoP); the walk keeps its CoPs on a foot iff its heel and toe are at least heel_needed and toe_needed", |f| num(f.sole_needed.0)),
    ("toe_needed", "m", "the toe every loaded CoP of the walk is on: max(0, max CoP)", |f| num(f.sole_needed.1)),
    ("heel_needed_steady", "m", "heel_needed over the steady steps", |f| num(f.steady.sole_needed.0)),
    ("toe_needed_steady", "m", "toe_needed over the steady steps", |f| num(f.steady.sole_needed.1)),
    ("kappa_C", "", "worst kappa_1 of C (Eq. 8) along the walk (validation's)", |f| num(f.kappa[0])),
    ("kappa_DcBT", "", "worst kappa_1 of D_c B^T (Eq. 9)", |f| num(f.kappa[1])),
    ("kappa_M", "", "worst kappa_1 of M (Eq. 1)", |f| num(f.kappa[2])),
    ("kappa_CcMinvCcT", "", "worst kappa_1 of C_c M^-1 C_c^T (Eq. 6)", |f| num(f.kappa[3])),
    ("drift_max_rel", "", "at every Nth point when asked (a precision of BITS bits): the f64 walk's worst difference from the BITS reference, relative to the column's peak (drift's worst)", |f| f.drift.as_ref().map_or(Cell::Empty, |(v, _)| num(*v))),
    ("drift_column", "", "the column where it occurs", |f| f.drift.as_ref().map_or(Cell::Empty, |(_, c)| Cell::Text(c.clone()))),
];

fn cop(f: &Figures, i: usize) -> Cell {
    if f.foot_given {
        num(f.cop_off[i])
    } else {
        Cell::Empty
    }
}

/// Every column of a sweep over `keys` (`section.key` names), in order: `point`, the keys,
/// `valid`, the figures (`FIXED`), `message`.
pub fn columns(keys: &[String]) -> Vec<Column> {
    let mut out = vec![Column {
        name: "point".into(),
        unit: "",
        doc: "index of the point in the grid (the first axis varies slowest)",
    }];
    out.extend(keys.iter().map(|k| Column {
        name: k.clone(),
        unit: "",
        doc: "the varied key's value (exact decimal text; p/q when it has none)",
    }));
    out.push(Column {
        name: "valid".into(),
        unit: "",
        doc: "whether validation accepted the point and its walk was computed",
    });
    out.extend(FIXED.iter().map(|(name, unit, doc, _)| Column {
        name: (*name).into(),
        unit,
        doc,
    }));
    out.push(Column {
        name: "message".into(),
        unit: "",
        doc: "why not valid: walk's messages, one per problem, joined by \" | \"",
    });
    out
}

/// The cells of `row`, in the order of [`columns`].
pub fn cells(row: &SweepRow) -> Vec<Cell> {
    let mut out = vec![Cell::Num(row.point as f64)];
    out.extend(row.values.iter().map(|v| Cell::Text(v.clone())));
    let (valid, message) = match &row.outcome {
        Outcome::Walk(_) => (true, String::new()),
        Outcome::Invalid(problems) => (false, problems.join(" | ")),
        Outcome::Failed(m) => (false, m.clone()),
    };
    out.push(Cell::Bool(valid));
    match &row.outcome {
        Outcome::Walk(f) => out.extend(FIXED.iter().map(|c| (c.3)(f))),
        _ => out.extend(FIXED.iter().map(|_| Cell::Empty)),
    }
    out.push(if message.is_empty() {
        Cell::Empty
    } else {
        Cell::Text(message)
    });
    out
}

/// The CSV header of a sweep over `grid` (without newline).
pub fn csv_header(grid: &Grid) -> String {
    let keys: Vec<String> = grid.axes.iter().map(|a| a.name.clone()).collect();
    let names: Vec<String> = columns(&keys)
        .into_iter()
        .map(|c| csv_field(&c.name))
        .collect();
    names.join(",")
}

fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// One CSV line of `cells` (RFC 4180 quoting where needed), with its newline.
pub fn csv_line(cells: &[Cell]) -> String {
    let mut line = String::with_capacity(512);
    for (i, c) in cells.iter().enumerate() {
        if i > 0 {
            line.push(',');
        }
        match c {
            Cell::Text(t) => line.push_str(&csv_field(t)),
            Cell::Num(x) => push_shortest(&mut line, *x),
            Cell::Bool(b) => line.push_str(if *b { "true" } else { "false" }),
            Cell::Empty => {}
        }
    }
    line.push('\n');
    line
}

/// One JSON object of `cells` named by `names` (one line, with its newline; a non-finite
/// number, which JSON has no spelling for, is `null`).
pub fn json_line(names: &[Column], cells: &[Cell]) -> String {
    let mut map = serde_json::Map::new();
    for (c, v) in names.iter().zip(cells) {
        let value = match v {
            Cell::Text(t) => serde_json::Value::String(t.clone()),
            Cell::Num(x) => serde_json::Number::from_f64(*x)
                .map_or(serde_json::Value::Null, serde_json::Value::Number),
            Cell::Bool(b) => serde_json::Value::Bool(*b),
            Cell::Empty => serde_json::Value::Null,
        };
        map.insert(c.name.clone(), value);
    }
    let mut s = serde_json::Value::Object(map).to_string();
    s.push('\n');
    s
}
