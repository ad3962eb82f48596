//! The per-phase summary (`impactless walk --summary`): span, standing leg, peak |τ| per
//! joint and peak F_y per leg over each phase's samples.

use crate::markdown::{sig6, Table};
use crate::sample::TORQUE_NAMES;
use crate::scalar::Real;
use crate::walk::{Sample, WalkPlan};
use std::io::{self, Write};

/// Peaks of one phase.
#[derive(Clone, Debug)]
pub struct PhaseSummary<S: Real> {
    /// Phase name.
    pub name: String,
    /// Start time, s.
    pub start: S,
    /// End time, s.
    pub end: S,
    /// The standing leg's name.
    pub standing: &'static str,
    /// max |τ_j| over the phase's samples.
    pub peak_tau: [S; 6],
    /// The walk time of the first sample with that |τ_j| (the phase start when all are 0).
    pub peak_tau_t: [S; 6],
    /// max F_y of R and L over the phase's samples.
    pub peak_fy: [S; 2],
}

fn max_into<S: Real>(slot: &mut S, v: S) -> bool {
    let larger = v > *slot;
    if larger {
        *slot = v;
    }
    larger
}

/// One summary per phase, from the samples (which include both ends of every phase).
pub fn phase_summaries<S: Real>(plan: &WalkPlan<S>, samples: &[Sample<S>]) -> Vec<PhaseSummary<S>> {
    let mut acc = PhaseSummaries::new(plan);
    for s in samples {
        acc.add(s);
    }
    acc.finish()
}

/// [`phase_summaries`] one sample at a time (a streamed walk).
pub struct PhaseSummaries<S: Real>(Vec<PhaseSummary<S>>);

impl<S: Real> PhaseSummaries<S> {
    /// Every phase of `plan`, nothing seen yet.
    pub fn new(plan: &WalkPlan<S>) -> Self {
        PhaseSummaries(
            plan.timeline
                .phases
                .iter()
                .map(|p| PhaseSummary {
                    name: p.name(),
                    start: S::from_rational(&p.start),
                    end: S::from_rational(&p.end()),
                    standing: p.standing.name(),
                    peak_tau: std::array::from_fn(|_| S::zero()),
                    peak_tau_t: std::array::from_fn(|_| S::from_rational(&p.start)),
                    peak_fy: [S::zero(), S::zero()],
                })
                .collect(),
        )
    }

    /// Takes one sample into its phase's peaks.
    pub fn add(&mut self, s: &Sample<S>) {
        let sum = &mut self.0[s.phase];
        for j in 0..6 {
            if max_into(&mut sum.peak_tau[j], s.state.tau[j].abs()) {
                sum.peak_tau_t[j] = s.t.clone();
            }
        }
        for leg in 0..2 {
            let _ = max_into(&mut sum.peak_fy[leg], s.state.reactions[leg][1].clone());
        }
    }

    /// The summaries.
    pub fn finish(self) -> Vec<PhaseSummary<S>> {
        self.0
    }
}

/// Writes the summary as a Markdown table (numbers to 6 significant digits: a table for
/// reading; the CSV carries the full digits).
pub fn write_summary<S: Real>(
    out: &mut dyn Write,
    summaries: &[PhaseSummary<S>],
) -> io::Result<()> {
    let mut header: Vec<String> = ["phase", "start s", "end s", "standing"]
        .map(String::from)
        .to_vec();
    // The pipes escaped: the header is a GFM table cell (an unescaped `|` splits it).
    header.extend(TORQUE_NAMES.iter().map(|n| format!("max \\|{n}\\| N·m")));
    header.extend(["max F_Ry N".to_string(), "max F_Ly N".to_string()]);
    let mut table = Table::new(header);
    for s in summaries {
        let mut row = vec![
            s.name.clone(),
            sig6(s.start.to_f64()),
            sig6(s.end.to_f64()),
            s.standing.to_string(),
        ];
        row.extend(
            s.peak_tau
                .iter()
                .chain(s.peak_fy.iter())
                .map(|v| sig6(v.to_f64())),
        );
        table.row(row);
    }
    out.write_all(table.finish().as_bytes())
}
