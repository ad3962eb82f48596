//! Certifies what `impactless drift --json` reports, column by column (issue 18: which value a
//! column is measured against, and which column is named the worst, each pinned on its own).
//!
//! Independent computation: the two CSVs a user gets from `impactless walk` (f64) and
//! `impactless walk --precision 256` (79 significant digits), read here with rug and
//! differenced at 320 bits, without the crate's drift tables. spec/04 §4.4 and README "drift
//! JSON" say what each field is: `max_abs` = max over rows of |f64 − reference|, `peak` = max
//! |reference|, `max_rel` = max_abs / peak, `digits` = −log10(max_rel), `t` and `phase` the first
//! row of the largest difference,
//! `groups` the worst column of each group, `worst` the worst of all, `growth` the same over
//! the rows of the first and the last step.

use rug::Float;
use serde_json::Value;
use std::process::Command;

/// Working precision of the independent differences: above the reference's 256 bits, so the
/// difference of an f64 and a 79-digit decimal is exact to far below f64's resolution.
const BITS: u32 = 320;

const ARGS: [&str; 4] = ["--steps", "3", "--dt", "0.05"];

fn run(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_impactless"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// A CSV as its header and rows of fields.
fn read(text: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

/// One column's figures, computed here.
#[derive(Debug)]
struct Independent {
    max_abs: Float,
    peak: Float,
    /// Rows (indices) at which the difference is the largest (ties are possible).
    worst_rows: Vec<usize>,
}

fn independent(
    f64_rows: &[Vec<String>],
    ref_rows: &[Vec<String>],
    col: usize,
    rows: &[usize],
) -> Independent {
    independent_as(Reading::F64, f64_rows, ref_rows, col, rows)
}

/// How a run's text is read: as the f64 it prints (drift compares the computed f64) or as
/// the decimal it is, rounded once to the reference's 256 bits (compare reads the file's
/// text at the precision it certifies against).
#[derive(Clone, Copy)]
enum Reading {
    F64,
    Decimal,
}

fn independent_as(
    reading: Reading,
    f64_rows: &[Vec<String>],
    ref_rows: &[Vec<String>],
    col: usize,
    rows: &[usize],
) -> Independent {
    let mut max_abs = Float::with_val(BITS, 0);
    let mut peak = Float::with_val(BITS, 0);
    let mut worst_rows = Vec::new();
    for &r in rows {
        // The f64 text reads back exactly as the f64 the walk computed; that f64 is exact in
        // 320 bits; so is a decimal text rounded to 256 bits.
        let a = match reading {
            Reading::F64 => Float::with_val(BITS, f64_rows[r][col].parse::<f64>().unwrap()),
            Reading::Decimal => Float::with_val(
                BITS,
                Float::with_val(256, Float::parse(&f64_rows[r][col]).unwrap()),
            ),
        };
        // The reference's 79 digits read back at 256 bits as the very value it computed.
        let b = Float::with_val(
            BITS,
            Float::with_val(256, Float::parse(&ref_rows[r][col]).unwrap()),
        );
        let d = Float::with_val(BITS, &a - &b).abs();
        let m = b.abs();
        if m > peak {
            peak = m;
        }
        if d > max_abs {
            max_abs = d;
            worst_rows = vec![r];
        } else if d == max_abs {
            worst_rows.push(r);
        }
    }
    Independent {
        max_abs,
        peak,
        worst_rows,
    }
}

fn rel(x: &Independent) -> f64 {
    if x.peak == 0 {
        return if x.max_abs == 0 { 0.0 } else { f64::MAX };
    }
    Float::with_val(BITS, &x.max_abs / &x.peak).to_f64()
}

/// `reported` is `exact` rounded to f64 once (or twice: the JSON prints the shortest digits
/// of the f64, which read back exactly): 4 ulp covers both roundings with margin.
fn close(reported: f64, exact: f64) -> bool {
    reported == exact || (reported - exact).abs() <= 4.0 * f64::EPSILON * exact.abs()
}

struct Setup {
    header: Vec<String>,
    f64_rows: Vec<Vec<String>>,
    ref_rows: Vec<Vec<String>>,
    drift: Value,
}

fn setup() -> Setup {
    let (header, f64_rows) = read(&run(&["walk", ARGS[0], ARGS[1], ARGS[2], ARGS[3]]));
    let (h2, ref_rows) = read(&run(&[
        "walk",
        ARGS[0],
        ARGS[1],
        ARGS[2],
        ARGS[3],
        "--precision",
        "256",
    ]));
    assert_eq!(header, h2);
    assert_eq!(f64_rows.len(), ref_rows.len());
    let drift: Value = serde_json::from_str(&run(&[
        "drift", ARGS[0], ARGS[1], ARGS[2], ARGS[3], "--json",
    ]))
    .unwrap();
    Setup {
        header,
        f64_rows,
        ref_rows,
        drift,
    }
}

/// Checks one reported column object against the independent figures over `rows`.
fn check_column(s: &Setup, c: &Value, rows: &[usize], context: &str) -> Independent {
    check_column_as(Reading::F64, s, c, rows, context)
}

fn check_column_as(
    reading: Reading,
    s: &Setup,
    c: &Value,
    rows: &[usize],
    context: &str,
) -> Independent {
    let name = c["column"].as_str().unwrap();
    let col = s.header.iter().position(|h| h == name).unwrap();
    let x = independent_as(reading, &s.f64_rows, &s.ref_rows, col, rows);
    let max_abs = c["max_abs"].as_f64().unwrap();
    let peak = c["peak"].as_f64().unwrap();
    let max_rel = c["max_rel"].as_f64().unwrap();
    assert!(
        close(max_abs, x.max_abs.to_f64()),
        "{context} {name}: max_abs {max_abs:e}, independently {:e}",
        x.max_abs.to_f64()
    );
    assert!(
        close(peak, x.peak.to_f64()),
        "{context} {name}: peak {peak}, independently {}",
        x.peak.to_f64()
    );
    assert!(
        close(max_rel, rel(&x)),
        "{context} {name}: max_rel {max_rel:e}, independently {:e}",
        rel(&x)
    );
    // The digits of agreement: −log10(max_rel), at most the reference's own 256·log10 2 ≈ 77.1
    // digits (reported for an exact agreement). Both sides round the same exact logarithm to f64
    // (the crate's at 512 bits, this one at 320): `close` (4 ulp) covers it.
    let cap = 256.0 * std::f64::consts::LOG10_2;
    let digits = if x.max_abs == 0 {
        cap
    } else {
        (-Float::with_val(BITS, &x.max_abs / &x.peak).log10())
            .to_f64()
            .min(cap)
    };
    let reported = c["digits"].as_f64().unwrap();
    assert!(
        close(reported, digits),
        "{context} {name}: digits {reported}, independently {digits}"
    );
    // The row named is the first of the rows where the largest difference occurs (the first
    // row of all when the column agrees exactly), with its phase.
    let t = c["t"].as_f64().unwrap();
    let phase = c["phase"].as_str().unwrap();
    let first = if x.max_abs > 0 {
        x.worst_rows[0]
    } else {
        rows[0]
    };
    assert_eq!(
        (
            s.f64_rows[first][0].parse::<f64>().unwrap(),
            s.f64_rows[first][1].as_str()
        ),
        (t, phase),
        "{context} {name}: not the first row of the largest difference {:e} (rows {:?})",
        x.max_abs.to_f64(),
        x.worst_rows
    );
    x
}

/// The group of a column, by the CSV's naming (spec/03 §3.10 column order).
fn group(name: &str) -> &'static str {
    if name.starts_with("dd_") {
        "ydd"
    } else if name.starts_with("d_") {
        "yd"
    } else if name.starts_with("tau_") {
        "tau"
    } else if name.starts_with("F_") || name.starts_with("M_") {
        "lambda"
    } else {
        "y"
    }
}

#[test]
fn every_column_is_measured_against_the_reference_and_its_peak() {
    let s = setup();
    let all: Vec<usize> = (0..s.f64_rows.len()).collect();
    let columns = s.drift["columns"].as_array().unwrap();
    // Every value column of the walk (t, phase and standing_leg are not values).
    let names: Vec<&str> = columns
        .iter()
        .map(|c| c["column"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        s.header[3..].iter().map(String::as_str).collect::<Vec<_>>()
    );
    assert_eq!(s.drift["rows"].as_u64().unwrap() as usize, all.len());
    let mut nonzero = 0;
    for c in columns {
        assert_eq!(c["group"], group(c["column"].as_str().unwrap()));
        let x = check_column(&s, c, &all, "columns");
        if x.max_abs > 0 {
            nonzero += 1;
        }
    }
    // The check must see real differences: f64 differs from 256 bits in most columns.
    assert!(nonzero > 20, "only {nonzero} columns differ at all");
}

/// The entry of the largest relative drift (the last of equal ones).
fn largest<'a>(it: impl Iterator<Item = &'a (String, f64)>) -> Option<&'a (String, f64)> {
    it.fold(None, |b, c| match b {
        Some(b) if b.1 > c.1 => Some(b),
        _ => Some(c),
    })
}

#[test]
fn the_worst_column_and_each_groups_worst_are_the_largest_relative_drift() {
    let s = setup();
    let all: Vec<usize> = (0..s.f64_rows.len()).collect();
    let columns = s.drift["columns"].as_array().unwrap();
    let rels: Vec<(String, f64)> = columns
        .iter()
        .map(|c| {
            let name = c["column"].as_str().unwrap().to_string();
            let col = s.header.iter().position(|h| *h == name).unwrap();
            (name, rel(&independent(&s.f64_rows, &s.ref_rows, col, &all)))
        })
        .collect();
    let w = largest(rels.iter()).unwrap();
    let reported = &s.drift["worst"];
    let named = reported["column"].as_str().unwrap();
    let named_rel = rels.iter().find(|(n, _)| n == named).unwrap().1;
    // The column named is the largest; of columns equal in f64 (the walk's mirror-image
    // columns tie) the last, as spec/04 §4.4 and the reports always named.
    assert!(
        named_rel == w.1 && named == w.0,
        "worst named {named} ({named_rel:e}), but {} drifts {:e}",
        w.0,
        w.1
    );
    check_column(&s, reported, &all, "worst");
    let groups = s.drift["groups"].as_array().unwrap();
    let group_names: Vec<&str> = groups
        .iter()
        .map(|g| g["group"].as_str().unwrap())
        .collect();
    assert_eq!(group_names, ["y", "yd", "ydd", "tau", "lambda"]);
    for g in groups {
        let gname = g["group"].as_str().unwrap();
        let named = g["column"].as_str().unwrap();
        assert_eq!(group(named), gname, "group {gname} names {named}");
        let best = largest(rels.iter().filter(|(n, _)| group(n) == gname)).unwrap();
        let named_rel = rels.iter().find(|(n, _)| n == named).unwrap().1;
        assert!(
            named_rel == best.1 && named == best.0,
            "group {gname}: named {named} ({named_rel:e}), but {} drifts {:e}",
            best.0,
            best.1
        );
        check_column(&s, g, &all, gname);
    }
    // The groups differ: the worst of all is not the worst of every group (so a report that
    // named one column everywhere would fail above).
    let distinct: std::collections::BTreeSet<&str> = groups
        .iter()
        .map(|g| g["column"].as_str().unwrap())
        .collect();
    assert!(distinct.len() >= 4, "{distinct:?}");
}

#[test]
fn growth_is_measured_over_the_rows_of_the_first_and_the_last_step() {
    let s = setup();
    let growth = s.drift["growth"].as_array().unwrap();
    assert_eq!(growth.len(), 2);
    // The phases of the walk in order of appearance in the CSV: the first step is SS0, the
    // last the last phase (the stop step).
    let mut phases: Vec<&str> = Vec::new();
    for r in &s.f64_rows {
        if phases.last() != Some(&r[1].as_str()) {
            phases.push(&r[1]);
        }
    }
    let wanted = [phases[0], *phases.last().unwrap()];
    assert_eq!(wanted[0], "SS0");
    for (g, phase) in growth.iter().zip(wanted) {
        assert_eq!(g["phase"], phase);
        let rows: Vec<usize> = (0..s.f64_rows.len())
            .filter(|&r| s.f64_rows[r][1] == phase)
            .collect();
        assert!(rows.len() > 3, "{phase}: {} rows", rows.len());
        // The step's start: its first row's t (rows at t = i dt; 0.05 divides the phase
        // starts of this gait, so the first row is the start itself).
        let first_t: f64 = s.f64_rows[rows[0]][0].parse().unwrap();
        assert_eq!(g["start"].as_f64().unwrap(), first_t, "{phase} start");
        // The worst column over the step's rows, measured against those rows' peaks.
        let w = &g["worst"];
        check_column(&s, w, &rows, phase);
        let named_rel = {
            let col = s
                .header
                .iter()
                .position(|h| h == w["column"].as_str().unwrap());
            rel(&independent(&s.f64_rows, &s.ref_rows, col.unwrap(), &rows))
        };
        for (col, name) in s.header.iter().enumerate().skip(3) {
            let r = rel(&independent(&s.f64_rows, &s.ref_rows, col, &rows));
            assert!(
                r <= named_rel,
                "{phase}: {name} drifts {r:e} over the step, more than the named {named_rel:e}"
            );
        }
        // x_H at the step's last row, against the reference.
        let end = *rows.last().unwrap();
        let x = independent(&s.f64_rows, &s.ref_rows, 3, &[end]);
        assert!(close(
            g["hip_x_abs_error_at_end"].as_f64().unwrap(),
            x.max_abs.to_f64()
        ));
        // The time at the step's last row: the f64 time against the exact one (a multiple of
        // dt = 1/20 here, so the row's shortest text is the exact decimal).
        let text = &s.f64_rows[end][0];
        let t_f64 = Float::with_val(BITS, text.parse::<f64>().unwrap());
        let t_exact = Float::with_val(BITS, Float::parse(text).unwrap());
        let dt = Float::with_val(BITS, &t_f64 - &t_exact).abs().to_f64();
        assert!(
            close(g["time_abs_error_at_end"].as_f64().unwrap(), dt),
            "{phase}: time error {} against {dt:e}",
            g["time_abs_error_at_end"]
        );
    }
}

/// `impactless compare FILE --json` measures each column of the file against the reference
/// (not the reference against the file): the same figures as above, with the f64 CSV as the
/// user's file, its text read as the decimal it is; and a file whose peak row is doubled is measured against the reference's
/// peak, so its relative difference is 1, not 1/2.
#[test]
fn compare_measures_the_file_against_the_reference_and_its_peak() {
    let s = setup();
    let dir = std::env::temp_dir().join(format!("impactless-cmp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("mine.csv");
    let write = |rows: &[Vec<String>]| {
        let mut text = s.header.join(",") + "\n";
        for r in rows {
            text += &(r.join(",") + "\n");
        }
        std::fs::write(&file, text).unwrap();
    };
    let compare = || -> Value {
        let out = Command::new(env!("CARGO_BIN_EXE_impactless"))
            .arg("compare")
            .arg(&file)
            .args(ARGS)
            .arg("--json")
            .output()
            .unwrap();
        serde_json::from_slice(&out.stdout).unwrap()
    };
    write(&s.f64_rows);
    let report = compare();
    let all: Vec<usize> = (0..s.f64_rows.len()).collect();
    assert_eq!(report["against"], "256");
    for c in report["columns"].as_array().unwrap() {
        check_column_as(Reading::Decimal, &s, c, &all, "compare");
    }
    check_column_as(
        Reading::Decimal,
        &s,
        &report["worst"],
        &all,
        "compare worst",
    );
    // The peak row of F_Ly doubled in the file.
    let col = s.header.iter().position(|h| h == "F_Ly").unwrap();
    let peak_row = (0..s.ref_rows.len())
        .max_by(|&a, &b| {
            let v = |r: usize| s.ref_rows[r][col].parse::<f64>().unwrap().abs();
            v(a).total_cmp(&v(b))
        })
        .unwrap();
    let mut rows = s.f64_rows.clone();
    let v: f64 = rows[peak_row][col].parse().unwrap();
    rows[peak_row][col] = format!("{}", 2.0 * v);
    write(&rows);
    let report = compare();
    assert_eq!(report["pass"], false);
    let w = &report["worst"];
    assert_eq!(w["column"], "F_Ly");
    // |2v − v_ref| / |v_ref| = 1 up to the f64 walk's own 1e-13 drift (the difference of an f64
    // and the reference, relative).
    let rel = w["max_rel"].as_f64().unwrap();
    assert!((rel - 1.0).abs() < 1e-9, "{rel}");
    assert_eq!(
        w["t"].as_f64().unwrap(),
        s.f64_rows[peak_row][0].parse::<f64>().unwrap()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The tables of a Markdown report as a CommonMark + GFM reader (pulldown-cmark, GitHub's
/// table rules) sees them: each `## ` heading's rows of cells, its header row first. A cell
/// with an unescaped `|` splits there, and a header whose cell count differs from its
/// delimiter row is no table at all, so a report that GitHub would render broken fails here.
fn markdown_tables(md: &str) -> Vec<(String, Vec<Vec<String>>)> {
    use pulldown_cmark::{Event, HeadingLevel, Options, Parser, Tag, TagEnd};
    let mut tables: Vec<(String, Vec<Vec<String>>)> = vec![(String::new(), Vec::new())];
    let (mut heading, mut in_heading, mut cell) = (String::new(), false, None::<String>);
    for event in Parser::new_ext(md, Options::ENABLE_TABLES) {
        match event {
            Event::Start(Tag::Heading { level, .. }) => {
                (in_heading, heading) = (level == HeadingLevel::H2, String::new())
            }
            Event::End(TagEnd::Heading(_)) if in_heading => {
                in_heading = false;
                tables.push((std::mem::take(&mut heading), Vec::new()));
            }
            Event::Start(Tag::TableHead | Tag::TableRow) => {
                tables.last_mut().unwrap().1.push(Vec::new())
            }
            Event::Start(Tag::TableCell) => cell = Some(String::new()),
            Event::End(TagEnd::TableCell) => {
                let text = cell.take().unwrap().trim().to_string();
                tables.last_mut().unwrap().1.last_mut().unwrap().push(text);
            }
            Event::Text(t) | Event::Code(t) => match (&mut cell, in_heading) {
                (Some(c), _) => c.push_str(&t),
                (None, true) => heading.push_str(&t),
                _ => {}
            },
            _ => {}
        }
    }
    tables
}

/// A worst-column entry as the Markdown words it, from its JSON fields.
fn worst_text(w: &Value) -> String {
    if w.is_null() {
        return "—".into();
    }
    format!(
        "{:.3e} ({:.1} digits) in {} at t = {} s ({})",
        w["max_rel"].as_f64().unwrap(),
        w["digits"].as_f64().unwrap(),
        w["column"].as_str().unwrap(),
        w["t"].as_f64().unwrap(),
        w["phase"].as_str().unwrap()
    )
}

/// The Markdown `impactless drift` prints reports what `--json` does (whose every field is
/// pinned above): the walk line, each column's row, each group's worst, each rung, each
/// matrix's κ₁ and each growth step, cell by cell, in the forms README "impactless drift"
/// shows (`{:.3e}`, the peak `{:.6e}`, digits `{:.1}`; t as the JSON's shortest f64 text).
#[test]
fn the_markdown_report_prints_what_the_json_reports() {
    let s = setup();
    let d = &s.drift;
    let md = run(&["drift", ARGS[0], ARGS[1], ARGS[2], ARGS[3]]);
    let mut lines = md.lines();
    assert_eq!(
        lines.next().unwrap(),
        format!(
            "# Precision drift: f64 against the {}-bit MPFR reference",
            d["reference_bits"]
        )
    );
    assert_eq!(lines.next().unwrap(), "");
    assert_eq!(
        lines.next().unwrap(),
        format!(
            "Walk: {} steps, dt = {} s, {} rows.",
            d["steps"],
            d["dt"].as_str().unwrap(),
            d["rows"]
        )
    );
    let tables = markdown_tables(&md);
    let headings: Vec<&str> = tables[1..].iter().map(|(h, _)| h.as_str()).collect();
    assert_eq!(
        headings,
        [
            "f64 against the reference, per column",
            "Worst column per group",
            "The reference's own convergence",
            "Conditioning along the walk (κ₁)",
            "Growth over the walk: first and last step",
        ]
    );
    let e3 = |v: &Value| format!("{:.3e}", v.as_f64().unwrap());
    let text = |v: &Value| v.as_str().unwrap().to_string();
    let num = |v: &Value| v.as_f64().unwrap().to_string();
    // Each table: its header, then one row per JSON entry, in order.
    let check =
        |i: usize, header: &[&str], entries: &Value, row: &dyn Fn(&Value) -> Vec<String>| {
            let (name, rows) = &tables[i];
            assert!(!rows.is_empty(), "{name}: no table that a GFM reader sees");
            assert_eq!(rows[0], header, "{name}");
            let entries = entries.as_array().unwrap();
            assert!(!entries.is_empty(), "{name}");
            assert_eq!(rows.len() - 1, entries.len(), "{name}");
            for (cells, e) in rows[1..].iter().zip(entries) {
                assert_eq!(*cells, row(e), "{name}");
            }
        };
    check(
        1,
        &[
            "column",
            "max abs diff",
            "peak",
            "max rel diff",
            "digits",
            "at t s",
            "phase",
        ],
        &d["columns"],
        &|c| {
            vec![
                text(&c["column"]),
                e3(&c["max_abs"]),
                format!("{:.6e}", c["peak"].as_f64().unwrap()),
                e3(&c["max_rel"]),
                format!("{:.1}", c["digits"].as_f64().unwrap()),
                num(&c["t"]),
                text(&c["phase"]),
            ]
        },
    );
    check(2, &["group", "worst"], &d["groups"], &|g| {
        vec![text(&g["group"]), worst_text(g)]
    });
    check(
        3,
        &["bits", "against", "worst relative difference"],
        &d["ladder"],
        &|r| {
            vec![
                r["bits_low"].to_string(),
                r["bits_high"].to_string(),
                worst_text(&r["worst"]),
            ]
        },
    );
    check(
        4,
        &[
            "matrix",
            "min κ₁",
            "max κ₁",
            "at t s",
            "phase",
            "f64 digits at risk",
        ],
        &d["conditioning"],
        &|c| {
            vec![
                text(&c["matrix"]),
                e3(&c["min"]),
                e3(&c["max"]),
                num(&c["t"]),
                text(&c["phase"]),
                format!("{:.1}", c["max"].as_f64().unwrap().log10()),
            ]
        },
    );
    check(
        5,
        &[
            "step",
            "starts s",
            "worst f64 relative difference",
            "|x_H error| at end m",
            "|t error| at end s",
        ],
        &d["growth"],
        &|g| {
            vec![
                text(&g["phase"]),
                num(&g["start"]),
                worst_text(&g["worst"]),
                e3(&g["hip_x_abs_error_at_end"]),
                e3(&g["time_abs_error_at_end"]),
            ]
        },
    );
    // A column that agrees exactly prints its zero difference as `{:.3e}` does (0.000e0), so
    // the check above saw that form too.
    assert!(d["columns"]
        .as_array()
        .unwrap()
        .iter()
        .any(|c| c["max_abs"].as_f64() == Some(0.0)));
}

/// A column's drift with only what [`worst`] ranks by set: `max_rel` as the report's f64 and
/// its exact value `exact` at 4096 bits.
fn ranked(column: &str, exact: &Float) -> impactless::analysis::ColumnDrift {
    impactless::analysis::ColumnDrift {
        column: column.into(),
        group: impactless::sample::Group::Y,
        max_abs: exact.to_f64(),
        max_rel: exact.to_f64(),
        peak: 1.0,
        t: 0.0,
        phase: "SS0".into(),
        digits: 0.0,
        exact_abs: exact.clone(),
        exact_rel: exact.clone(),
    }
}

/// Which column is named the worst (spec/04 §4.4, `analysis::worst`): the largest relative
/// drift; of columns equal in f64 (the walk's mirror-image columns, equal to 16 digits) the
/// last, whatever their exact values; of columns whose f64 drift underflows (0 or subnormal,
/// relative drifts below 1e−308 at 2048 bits and more) the exact values decide, the last of
/// exactly equal ones. Each case is decided here from the values themselves.
#[test]
fn of_columns_equal_in_f64_the_last_is_named_and_below_f64_the_exact_decides() {
    use impactless::analysis::worst;
    const P: u32 = 4096;
    let f = |x: f64| Float::with_val(P, x);
    // 2e−14 and 2e−14·(1 + 1e−30): one f64, two exact values.
    let two = f(2e-14);
    let two_more = Float::with_val(P, &two + Float::with_val(P, &two * f(1e-30)));
    assert_eq!(two.to_f64(), two_more.to_f64());
    assert!(two_more > two);
    let name = |cols: &[impactless::analysis::ColumnDrift]| worst(cols).unwrap().column.clone();
    // Larger in f64 wins wherever it stands.
    assert_eq!(name(&[ranked("a", &f(1e-14)), ranked("b", &two)]), "b");
    assert_eq!(name(&[ranked("b", &two), ranked("a", &f(1e-14))]), "b");
    // Equal in f64 (normal): the last, even when an earlier one is larger exactly.
    assert_eq!(
        name(&[
            ranked("a", &f(1e-14)),
            ranked("b", &two_more),
            ranked("c", &two)
        ]),
        "c"
    );
    assert_eq!(name(&[ranked("b", &two), ranked("c", &two_more)]), "c");
    // Below f64's range (both f64 values 0): the exact values decide, in either order.
    let tiny = Float::with_val(P, Float::i_exp(1, -2400));
    let tinier = Float::with_val(P, Float::i_exp(1, -2500));
    assert_eq!(tiny.to_f64(), 0.0);
    assert_eq!(tinier.to_f64(), 0.0);
    assert_eq!(name(&[ranked("a", &tiny), ranked("b", &tinier)]), "a");
    assert_eq!(name(&[ranked("b", &tinier), ranked("a", &tiny)]), "a");
    // Exactly equal there: the last.
    assert_eq!(name(&[ranked("a", &tiny), ranked("b", &tiny)]), "b");
    // An underflowing drift is below every normal one.
    assert_eq!(name(&[ranked("a", &f(1e-300)), ranked("b", &tiny)]), "a");
}

/// One stage as a listener saw it: label, announced length, unit, units advanced.
type Stage = (String, Option<u64>, &'static str, u64);

/// Progress of `drift_report` as a listener records it: each stage's label and length, and
/// the units advanced in it.
#[derive(Default)]
struct Recorder(std::sync::Mutex<Vec<Stage>>);

impl impactless::progress::Progress for Recorder {
    fn stage(&self, label: &str, len: Option<u64>, unit: &'static str) {
        self.0
            .lock()
            .unwrap()
            .push((label.to_string(), len, unit, 0));
    }
    fn advance(&self, n: u64) {
        self.0.lock().unwrap().last_mut().unwrap().3 += n;
    }
    fn finish(&self) {}
}

/// `drift` computes the walk once in f64 and once at each precision of the ladder (64, 113,
/// 256, 512 bits), every sample of the walk each time, and names each run's bar with the top
/// precision (its values are lifted to it: "512-bit walk"), counting samples.
#[test]
fn every_run_is_announced_with_the_top_precision_and_counts_every_sample() {
    use impactless::app::input::{walk_input, InputOptions};
    let input = walk_input(&InputOptions {
        steps: Some(3),
        dt: Some("0.05".parse().unwrap()),
        ..InputOptions::default()
    })
    .unwrap();
    let progress = Recorder::default();
    let report = impactless::analysis::drift_report(&input, 256, &progress).unwrap();
    let rows = report.rows as u64;
    let stages = progress.0.into_inner().unwrap();
    let ladder = impactless::analysis::drift::ladder(256);
    assert_eq!(ladder, [64, 113, 256, 512]);
    assert_eq!(stages.len(), 1 + ladder.len());
    for stage in &stages {
        assert_eq!(
            *stage,
            ("512-bit walk".to_string(), Some(rows), "samples", rows)
        );
    }
}

/// The precision `drift --precision` takes, on both sides of its lower bound, and the rule an
/// out-of-range value is refused with: it names the bounds the command accepts (53 bits, f64's
/// own, is the least; 65536 the most, MPFR's limit here).
#[test]
fn the_precision_rule_names_the_bounds_drift_accepts() {
    use impactless::reference::{MAX_PRECISION, MIN_PRECISION};
    let bounds = format!("from {MIN_PRECISION} to {MAX_PRECISION}");
    for bad in [MIN_PRECISION - 1, MAX_PRECISION + 1] {
        let out = Command::new(env!("CARGO_BIN_EXE_impactless"))
            .args(["drift", "--precision", &bad.to_string(), "--json"])
            .args(ARGS)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "--precision {bad}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("--precision") && err.contains(&bounds) && err.contains("bits"),
            "--precision {bad}: {err}"
        );
    }
    let ok: Value = serde_json::from_str(&run(&[
        "drift",
        "--precision",
        &MIN_PRECISION.to_string(),
        "--json",
        ARGS[0],
        ARGS[1],
        ARGS[2],
        ARGS[3],
    ]))
    .unwrap();
    assert_eq!(ok["reference_bits"], MIN_PRECISION);
}
