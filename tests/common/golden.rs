//! Golden snapshot diffing: when a golden no longer matches, a readable account of what
//! moved (changed parameters, largest change per column group) instead of a digit-by-digit
//! diff. Used by tests/certify_goldens.rs; the goldens themselves are rendered by
//! `impactless::report::golden`.

use impactless::report::golden::UPDATE_COMMAND;
use impactless::sample::{column_names, Group};
use impactless::scalar::Decimal;
use rug::Rational;

/// The `# key: value` header lines of a golden text.
pub fn header(text: &str) -> Vec<(String, String)> {
    text.lines()
        .map_while(|l| l.strip_prefix("# "))
        .filter_map(|l| {
            l.split_once(": ")
                .map(|(k, v)| (k.to_string(), v.to_string()))
        })
        .collect()
}

/// The body (everything after the `#` header) split into rows of cells: CSV, or Markdown
/// table rows (`| a | b |`), separator rows dropped.
fn body_rows(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty() && !l.starts_with("|---"))
        .map(|l| {
            if l.starts_with('|') {
                l.trim_matches('|')
                    .split('|')
                    .map(|c| c.trim().to_string())
                    .collect()
            } else {
                l.split(',').map(str::to_string).collect()
            }
        })
        .collect()
}

/// The group a numeric cell belongs to, for "largest change per column group".
fn cell_group(columns: &[String], row: &[String], col: usize) -> String {
    if let Some(q) = columns.iter().position(|c| c == "quantity") {
        return row.get(q).cloned().unwrap_or_default();
    }
    let names = column_names();
    match names.iter().position(|n| *n == columns[col]) {
        Some(i) => Group::of(i).name().to_string(),
        None => columns[col].clone(),
    }
}

/// A readable account of how `new` differs from the golden `old` (both whole golden texts):
/// which parameters changed, the largest change per column group, and the update command.
/// `None` when they are identical.
pub fn describe_change(name: &str, old: &str, new: &str) -> Option<String> {
    if old.trim_end() == new.trim_end() {
        return None;
    }
    let mut msg = format!("golden `{name}` does not match the reference output.\n");
    let (ho, hn) = (header(old), header(new));
    let value =
        |h: &[(String, String)], k: &str| h.iter().find(|(a, _)| a == k).map(|(_, v)| v.clone());
    if value(&ho, "fingerprint") != value(&hn, "fingerprint") {
        msg.push_str(&format!(
            "  fingerprint changed: {} → {}\n",
            value(&ho, "fingerprint").unwrap_or_else(|| "(none)".into()),
            value(&hn, "fingerprint").unwrap_or_default()
        ));
        for key in ["model", "gait", "sampling", "precision"] {
            let (a, b) = (
                value(&ho, key).unwrap_or_default(),
                value(&hn, key).unwrap_or_default(),
            );
            let pairs = |s: &str| -> Vec<(String, String)> {
                s.split(' ')
                    .filter_map(|kv| kv.split_once('=').map(|(k, v)| (k.into(), v.into())))
                    .collect()
            };
            let (pa, pb) = (pairs(&a), pairs(&b));
            for (k, v) in &pb {
                match pa.iter().find(|(k2, _)| k2 == k) {
                    Some((_, old_v)) if old_v != v => {
                        msg.push_str(&format!("  {key} parameter {k}: {old_v} → {v}\n"))
                    }
                    None => msg.push_str(&format!("  {key} parameter {k}: (absent) → {v}\n")),
                    _ => {}
                }
            }
            if pa.is_empty() && pb.is_empty() && a != b {
                msg.push_str(&format!("  {key}: `{a}` → `{b}`\n"));
            }
        }
    } else {
        msg.push_str("  same parameters (fingerprint unchanged): the code changed the results.\n");
    }
    let (ro, rn) = (body_rows(old), body_rows(new));
    if ro.len() != rn.len() {
        msg.push_str(&format!(
            "  rows: {} in the golden, {} now\n",
            ro.len(),
            rn.len()
        ));
    }
    if let (Some(co), Some(cn)) = (ro.first(), rn.first()) {
        if co != cn {
            msg.push_str("  the column header differs\n");
        } else {
            // (group → (largest |change|, column, row label)).
            let mut worst: Vec<(String, f64, String, String)> = Vec::new();
            for (r, (a, b)) in ro.iter().zip(rn.iter()).enumerate().skip(1) {
                for (c, (x, y)) in a.iter().zip(b.iter()).enumerate() {
                    if x == y {
                        continue;
                    }
                    let label = format!(
                        "row {r} ({})",
                        a.iter().take(2).cloned().collect::<Vec<_>>().join(", ")
                    );
                    let change = match (x.parse::<Decimal>(), y.parse::<Decimal>()) {
                        (Ok(p), Ok(q)) => {
                            (Rational::from(q.rational() - p.rational())).abs().to_f64()
                        }
                        _ => f64::INFINITY,
                    };
                    let g = cell_group(co, a, c);
                    match worst.iter_mut().find(|w| w.0 == g) {
                        Some(w) if change > w.1 => *w = (g, change, co[c].clone(), label),
                        Some(_) => {}
                        None => worst.push((g, change, co[c].clone(), label)),
                    }
                }
            }
            if !worst.is_empty() {
                msg.push_str("  largest change per column group:\n");
                for (g, ch, col, label) in worst {
                    let ch = if ch.is_finite() {
                        format!("{ch:.3e}")
                    } else {
                        "text changed".into()
                    };
                    msg.push_str(&format!("    {g}: {ch} in {col} at {label}\n"));
                }
            }
        }
    }
    msg.push_str(&format!(
        "  if the change is intended, review and accept it: {UPDATE_COMMAND}\n  (or regenerate the text: impactless golden {name}); the commit must say what caused it."
    ));
    Some(msg)
}
