//! The per-phase summary (`impactless walk --summary`): span, standing leg, peak |τ| per
//! joint and peak F_y per leg over each phase's samples.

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
    /// max F_y of R and L over the phase's samples.
    pub peak_fy: [S; 2],
}

fn max_into<S: Real>(slot: &mut S, v: S) {
    if v > *slot {
        *slot = v;
    }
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
                    peak_fy: [S::zero(), S::zero()],
                })
                .collect(),
        )
    }

    /// Takes one sample into its phase's peaks.
    pub fn add(&mut self, s: &Sample<S>) {
        let sum = &mut self.0[s.phase];
        for j in 0..6 {
            max_into(&mut sum.peak_tau[j], s.state.tau[j].abs());
        }
        for leg in 0..2 {
            max_into(&mut sum.peak_fy[leg], s.state.reactions[leg][1].clone());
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
    let mut head = String::from("| phase | start s | end s | standing |");
    for n in TORQUE_NAMES {
        head.push_str(&format!(" max|{n}| N·m |"));
    }
    head.push_str(" max F_Ry N | max F_Ly N |");
    writeln!(out, "{head}")?;
    writeln!(out, "|{}", "---|".repeat(4 + 6 + 2))?;
    for s in summaries {
        let mut row = format!(
            "| {} | {} | {} | {} |",
            s.name,
            g6(&s.start),
            g6(&s.end),
            s.standing
        );
        for v in s.peak_tau.iter().chain(s.peak_fy.iter()) {
            row.push_str(&format!(" {} |", g6(v)));
        }
        writeln!(out, "{row}")?;
    }
    Ok(())
}

/// Six significant digits, for tables.
pub(crate) fn g6<S: Real>(v: &S) -> String {
    let x = v.to_f64();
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
