//! The events of a closed-loop run (spec/06-feedback-and-simulation.md §6.10–§6.12): the
//! start pose, touchdown (placement and plastic impact), lift-off and the fall criterion, and
//! the records an [`Observer`](super::observer::Observer) is told of them.

use super::contact::{select_landing, FootMode, Sole};
use super::controller::{amax, PlantState};
use super::plant::{plastic_impact, Support};
use super::scenario::Perturbation;
use crate::model::{ankle, Coords, Leg, Model, Reaction, TH_T, X_H, Y_H};
use crate::program::inverse_kinematics;
use crate::scalar::Real;
use nalgebra::Vector2;
use serde::Serialize;

/// A touchdown: the gap the placement closed and the plastic impact (spec/06 §6.10).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TouchdownRecord {
    /// Walk time, s.
    pub t: f64,
    /// The leg.
    pub leg: &'static str,
    /// Ankle height above the ground just before, m (closed by the placement).
    pub gap_height: f64,
    /// Foot angle θ_i3 − π/2 just before, rad (closed by the placement).
    pub gap_angle: f64,
    /// Largest change of θ_i1, θ_i2 made by the placement, rad.
    pub joint_change: f64,
    /// Where the foot landed relative to the nominal footprint, m.
    pub footprint_shift: f64,
    /// Impulse on the landing foot [Λ_x N·s, Λ_y N·s, Λ_M N·m·s].
    pub impulse: [f64; 3],
    /// Impulse on the other (already standing) foot.
    pub other_impulse: [f64; 3],
    /// max |ẏ⁺ − ẏ⁻|, m/s or rad/s.
    pub velocity_jump: f64,
    /// The landing foot's vertical impulse is < 0: the ground would have to pull it.
    pub ground_pulls: bool,
    /// The other foot's vertical impulse is < 0 (the impact would lift it).
    pub other_pulls: bool,
}

/// A lift-off: the managed leg's reaction just before (the force program wants 0).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Liftoff {
    /// Walk time, s.
    pub t: f64,
    /// The leg.
    pub leg: &'static str,
    /// [F_x N, F_y N, M N·m] at the left limit.
    pub reaction: [f64; 3],
}

/// Why and when the run stopped early.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Fall {
    /// Walk time, s.
    pub t: f64,
    /// Why.
    pub reason: String,
}

pub(crate) fn f3<S: Real>(v: &Reaction<S>) -> [f64; 3] {
    [v[0].to_f64(), v[1].to_f64(), v[2].to_f64()]
}

/// The start pose (spec/06 §6.11): the nominal y_n(0) with the perturbation's offsets, the
/// standing leg re-solved onto its footprint `footprint` with the plant's own kinematics, at
/// rest.
pub(crate) fn start_pose<S: Real>(
    plant: &Model<S>,
    nominal: &Coords<S>,
    pert: &Perturbation,
    standing: Leg,
    footprint: &S,
) -> Result<PlantState<S>, String> {
    let mut y = nominal.clone();
    y[X_H] += S::from_decimal(&pert.hip_offset);
    y[TH_T] += S::from_decimal(&pert.trunk_offset_deg) * S::pi() / S::from_int(180);
    let hip = Vector2::new(y[X_H].clone(), y[Y_H].clone());
    let (t1, t2) = inverse_kinematics(
        plant,
        &hip,
        &Vector2::new(footprint.clone(), S::zero()),
        standing,
    )
    .map_err(|e| format!("the start pose of the perturbation: {e}"))?;
    let idx = standing.angles();
    y[idx[0]] = t1;
    y[idx[1]] = t2;
    Ok(PlantState {
        y,
        yd: Coords::<S>::zeros(),
        z: Reaction::<S>::zeros(),
    })
}

/// Fall criterion of a step's end (spec/06 §6.12): hip below 0.3 m. (A non-finite value is
/// no fall: the loop's evaluation refuses it as a blow-up before any row shows it.)
pub(crate) fn fallen<S: Real>(x: &PlantState<S>) -> Option<&'static str> {
    (x.y[Y_H].to_f64() < 0.3).then_some("the hip fell below 0.3 m")
}

/// Lift-off of leg `leg` at `t` with the reaction `reaction` of its left limit: the foot is
/// free from now on.
pub(crate) fn liftoff<S: Real>(
    support: &mut Support<S>,
    leg: Leg,
    t: f64,
    reaction: &Reaction<S>,
) -> Liftoff {
    support.feet[leg.index()] = None;
    Liftoff {
        t,
        leg: leg.name(),
        reaction: f3(reaction),
    }
}

/// Touchdown of leg `w` at `t` (spec/06 §6.10): place the foot on the ground where it is
/// (ankle height → 0, foot flat, hip kept; the leg re-solved by the plant's inverse
/// kinematics), then the plastic impact with both feet fixed.
pub(crate) fn touchdown<S: Real>(
    plant: &Model<S>,
    support: &mut Support<S>,
    x: &mut PlantState<S>,
    (w, t): (Leg, f64),
    nominal_fp: &S,
    sole: Option<&Sole<S>>,
) -> Result<TouchdownRecord, String> {
    let a = ankle(plant, &x.y, w);
    let idx = w.angles();
    let half_pi = S::pi() / S::from_int(2);
    let gap_angle = x.y[idx[2]].clone() - half_pi.clone();
    let hip = Vector2::new(x.y[X_H].clone(), x.y[Y_H].clone());
    let (t1, t2) = inverse_kinematics(plant, &hip, &Vector2::new(a.x.clone(), S::zero()), w)
        // The kinematics error names the leg already ("leg R: hip–ankle distance …").
        .map_err(|e| format!("touchdown: {e}"))?;
    let moved = (t1.clone() - x.y[idx[0]].clone())
        .abs()
        .to_f64()
        .max((t2.clone() - x.y[idx[1]].clone()).abs().to_f64());
    x.y[idx[0]] = t1;
    x.y[idx[1]] = t2;
    x.y[idx[2]] = half_pi;
    support.feet[w.index()] = Some(a.x.clone());
    support.modes[w.index()] = FootMode::Flat;
    let (yd, imp) = match sole {
        // The unilateral plant (spec/06 §6.14): the impact with friction into the unique
        // admissible support.
        Some(sole) => {
            let (post, yd, imp) = select_landing(plant, sole, support, Some(w), &x.y, &x.yd)
                .map_err(|e| format!("touchdown: {e}"))?;
            *support = post;
            (yd, imp)
        }
        None => plastic_impact(plant, support, &x.y, &x.yd)
            .map_err(|_| "touchdown: the impact matrix is singular".to_string())?,
    };
    let dv = amax(&(yd.clone() - x.yd.clone())).to_f64();
    x.yd = yd;
    let other = w.other();
    Ok(TouchdownRecord {
        t,
        leg: w.name(),
        gap_height: a.y.to_f64(),
        gap_angle: gap_angle.to_f64(),
        joint_change: moved,
        footprint_shift: (a.x.clone() - nominal_fp.clone()).to_f64(),
        impulse: f3(&imp[w.index()]),
        other_impulse: f3(&imp[other.index()]),
        velocity_jump: dv,
        ground_pulls: imp[w.index()][1].to_f64() < 0.0,
        other_pulls: imp[other.index()][1].to_f64() < 0.0,
    })
}
