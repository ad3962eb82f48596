//! The walk CSV (README "CSV columns"): one row per sample, numbers in the scalar's
//! loss-free text (`{}` of f64: shortest round-trip; MPFR: ⌈bits·log10 2⌉ + 1 digits).

use crate::scalar::Real;
use crate::walk::{Sample, WalkPlan};
use std::io::{self, Write};

/// Names of y in column order.
pub const COORD_NAMES: [&str; 9] = [
    "x_H", "y_H", "th_R1", "th_R2", "th_R3", "th_L1", "th_L2", "th_L3", "th_T",
];
/// Names of τ in column order.
pub const TORQUE_NAMES: [&str; 6] = ["tau_R1", "tau_R2", "tau_R3", "tau_L1", "tau_L2", "tau_L3"];
/// Names of the ground reactions in column order.
pub const REACTION_NAMES: [&str; 6] = ["F_Rx", "F_Ry", "M_R", "F_Lx", "F_Ly", "M_L"];

/// The header line (without newline).
pub fn csv_header() -> String {
    let mut cols: Vec<String> = vec!["t".into(), "phase".into(), "standing_leg".into()];
    cols.extend(COORD_NAMES.iter().map(|s| s.to_string()));
    cols.extend(COORD_NAMES.iter().map(|s| format!("d_{s}")));
    cols.extend(COORD_NAMES.iter().map(|s| format!("dd_{s}")));
    cols.extend(TORQUE_NAMES.iter().map(|s| s.to_string()));
    cols.extend(REACTION_NAMES.iter().map(|s| s.to_string()));
    cols.join(",")
}

/// Writes the header and one row per sample, each number in its loss-free text.
pub fn write_csv<S: Real>(
    out: &mut dyn Write,
    plan: &WalkPlan<S>,
    samples: &[Sample<S>],
) -> io::Result<()> {
    write_csv_with(out, plan, samples, &S::to_text)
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
        line.clear();
        let phase = &plan.timeline.phases[s.phase];
        line.push_str(&text(&s.t));
        line.push(',');
        line.push_str(&phase.name());
        line.push(',');
        line.push_str(phase.standing.name());
        let m = &s.state.motion;
        let values =
            m.y.iter()
                .chain(m.yd.iter())
                .chain(m.ydd.iter())
                .chain(s.state.tau.iter())
                .chain(s.state.reactions[0].iter())
                .chain(s.state.reactions[1].iter());
        for v in values {
            line.push(',');
            line.push_str(&text(v));
        }
        writeln!(out, "{line}")?;
    }
    Ok(())
}
