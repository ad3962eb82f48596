//! The program of motion as the certificate lists it (spec/02-program-of-motion.md §2.6):
//! phases with exact times, periods and footprints; and its independent check, the program's
//! derivatives against 256-bit central differences (erratum E9).

use super::property::{worst, CERTIFICATE_BITS};
use crate::config::WalkInput;
use crate::figures::footprints;
use crate::markdown::time_text;
use crate::model::{Leg, N};
use crate::program::{nominal_motion, program_targets, PhaseKind};
use crate::reference::{with_precision, Mp};
use crate::scalar::{Decimal, Real};
use crate::walk::{Sample, WalkError, WalkPlan};
use rug::ops::Pow;
use rug::{Integer, Rational};

/// A phase of the program of motion (spec/02-program-of-motion.md §2.6), times exact.
#[derive(Clone, Debug, PartialEq)]
pub struct PhaseRow {
    /// Phase name (`SS0`, `DS1`, …).
    pub name: String,
    /// Start time, s (exact).
    pub start: Decimal,
    /// End time, s (exact).
    pub end: Decimal,
    /// The standing leg.
    pub standing: Leg,
    /// Single or double support.
    pub kind: PhaseKind,
}

/// The program of motion: phases, periods and footprints.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    /// Every phase of the walk, in order.
    pub phases: Vec<PhaseRow>,
    /// T0 (first and last step), T_s (single support), T_d (double support), s.
    pub t0: Decimal,
    /// Single-support period T_s, s (exact).
    pub t_s: Decimal,
    /// Double-support period T_d, s (exact).
    pub t_d: Decimal,
    /// Where each foot stands (leg, ankle x in m), in order of appearance.
    pub footprints: Vec<(Leg, f64)>,
}

/// The program of `plan`, its footprints from `samples`.
pub fn program(plan: &WalkPlan<f64>, samples: &[Sample<f64>]) -> Program {
    let d = |q: Rational| Decimal::from_rational(q);
    let phases = plan
        .timeline
        .phases
        .iter()
        .map(|p| PhaseRow {
            name: p.name(),
            start: d(p.start.clone()),
            end: d(p.end()),
            standing: p.standing,
            kind: p.kind,
        })
        .collect();
    let first = &plan.timeline.phases[0];
    let ss = plan
        .timeline
        .phases
        .iter()
        .find(|p| p.kind == PhaseKind::Single && p.index > 0);
    let ds = plan
        .timeline
        .phases
        .iter()
        .find(|p| p.kind == PhaseKind::Double);
    Program {
        phases,
        t0: d(first.duration.clone()),
        t_s: ss.map_or_else(|| d(Rational::new()), |p| d(p.duration.clone())),
        t_d: ds.map_or_else(|| d(Rational::new()), |p| d(p.duration.clone())),
        footprints: footprints(plan, samples),
    }
}

/// The largest relative difference between ẏ_n (ÿ_n) and the 256-bit central difference of
/// y_n (ẏ_n) of the program, at a quarter, half and three quarters of every phase; relative
/// to the peak |ẏ| (|ÿ|) of those instants.
pub(super) fn program_differences(input: &WalkInput) -> Result<(f64, String), WalkError> {
    with_precision(CERTIFICATE_BITS, || {
        let model = input.model.to_model::<Mp>();
        let timeline = crate::program::Timeline::new(&input.gait);
        let programs = timeline.programs::<Mp>(&input.gait);
        let delta = Rational::from((Integer::from(1), Integer::from(10).pow(20)));
        let mut rows = Vec::new();
        for (p, (phase, prog)) in timeline.phases.iter().zip(&programs).enumerate() {
            for q in [(1, 4), (1, 2), (3, 4)] {
                let t = &phase.duration * Rational::from(q);
                let motion_at = |t: &Rational| {
                    nominal_motion(&model, &program_targets(prog, &Mp::from_rational(t))).map_err(
                        |e| WalkError {
                            phase: phase.name(),
                            t: (Rational::from(&phase.start + t)).to_f64(),
                            cause: crate::walk::WalkErrorCause::Kinematics(e),
                        },
                    )
                };
                let mid = motion_at(&t)?;
                let plus = motion_at(&Rational::from(&t + &delta))?;
                let minus = motion_at(&Rational::from(&t - &delta))?;
                let two_delta = Mp::from_rational(&Rational::from(&delta * 2u32));
                let at = format!(
                    "t = {} s ({})",
                    time_text(Rational::from(&phase.start + &t).to_f64()),
                    phase.name()
                );
                let mut dv = 0.0f64;
                let mut da = 0.0f64;
                let mut pv = 0.0f64;
                let mut pa = 0.0f64;
                for i in 0..N {
                    let v = (plus.y[i].clone() - minus.y[i].clone()) / two_delta.clone();
                    let a = (plus.yd[i].clone() - minus.yd[i].clone()) / two_delta.clone();
                    dv = dv.max((v - mid.yd[i].clone()).abs().to_f64());
                    da = da.max((a - mid.ydd[i].clone()).abs().to_f64());
                    pv = pv.max(mid.yd[i].abs().to_f64());
                    pa = pa.max(mid.ydd[i].abs().to_f64());
                }
                rows.push((p, dv, da, pv, pa, at));
            }
        }
        let pv = rows.iter().fold(0.0f64, |m, r| m.max(r.3));
        let pa = rows.iter().fold(0.0f64, |m, r| m.max(r.4));
        Ok(worst(rows.into_iter().flat_map(|(_, dv, da, _, _, at)| {
            [
                (dv / pv, format!("ẏ_n at {at}")),
                (da / pa, format!("ÿ_n at {at}")),
            ]
        })))
    })
}
