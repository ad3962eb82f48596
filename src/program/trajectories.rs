//! Program trajectories: hip x_Hn(t) (Sec. 4) and swing ankle (spec §2.3–2.4), with their
//! first and second time derivatives, in the scalar type.

use crate::model::Leg;
use crate::scalar::Real;
use nalgebra::Vector2;

/// Which hip program governs a phase.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum HipMotion {
    /// First step: x_H = 2 s0 (t/T0)³ − s0 (t/T0)⁴ (zero x, ẋ, ẍ at 0; s0, v0, 0 at T0).
    First,
    /// Steady walking: x_H = X + v0 t*.
    Steady,
    /// Stop step: x_H = X + s0 − x_first(T0 − t*).
    Stop,
}

/// A scalar program value with its first two time derivatives.
#[derive(Clone, Debug, PartialEq)]
pub struct Target<S> {
    /// Position.
    pub pos: S,
    /// Velocity.
    pub vel: S,
    /// Acceleration.
    pub acc: S,
}

/// Everything constraints (a)–(c) prescribe at one instant.
#[derive(Clone, Debug)]
pub struct ProgramTargets<S: Real> {
    /// x_Hn(t).
    pub hip_x: Target<S>,
    /// y_H = h0 (constant).
    pub hip_y: S,
    /// Ankle positions (R, L), with velocity and acceleration.
    pub ankle: [Target<Vector2<S>>; 2],
    /// θ_i3 = π/2 (flat foot), θ_T = 0.
    pub foot_angle: S,
    /// (sin, cos) of `foot_angle` (evaluated once per phase: spec/04-numerics.md §4.6).
    pub foot_sin_cos: (S, S),
}

/// The scalar constants of one phase's program (converted once per walk, so per-sample
/// evaluation allocates nothing).
#[derive(Clone, Debug)]
pub struct PhaseProgram<S: Real> {
    /// Single or double support.
    pub kind: super::PhaseKind,
    /// The standing leg.
    pub standing: Leg,
    /// The hip's motion in this phase.
    pub hip: HipMotion,
    /// Phase duration, s.
    pub duration: S,
    /// Hip x at the phase start, m.
    pub hip_start: S,
    /// The swing leg (single support only).
    pub swing: Option<Leg>,
    /// Ankle x of each leg at the phase start, m.
    pub ankles: [S; 2],
    /// Step length s0, m.
    pub s0: S,
    /// Walking speed v0, m/s.
    pub v0: S,
    /// First/last step period T0, s.
    pub t0: S,
    /// Hip height h0, m.
    pub h0: S,
    /// Swing ankle's peak height h_a, m.
    pub h_a: S,
    /// Stride 2s, m.
    pub stride: S,
    /// π/2 (the flat foot's angle).
    pub half_pi: S,
    /// (sin, cos) of `half_pi`, the foot angle's trigonometry.
    pub half_pi_sin_cos: (S, S),
}

/// x_first(t) = s0 (2u³ − u⁴), u = t/T0, and its derivatives.
fn first_step<S: Real>(p: &PhaseProgram<S>, t: &S) -> Target<S> {
    let u = t.clone() / p.t0.clone();
    let u2 = u.sq();
    let u3 = u2.clone() * u.clone();
    let i = S::from_int;
    Target {
        pos: p.s0.clone() * (i(2) * u3.clone() - u3.clone() * u.clone()),
        vel: p.s0.clone() * (i(6) * u2.clone() - i(4) * u3) / p.t0.clone(),
        acc: p.s0.clone() * (i(12) * u.clone() - i(12) * u2) / p.t0.sq(),
    }
}

/// x_Hn(t*) of the phase.
fn hip<S: Real>(p: &PhaseProgram<S>, t: &S) -> Target<S> {
    match p.hip {
        HipMotion::First => first_step(p, t),
        HipMotion::Steady => Target {
            pos: p.hip_start.clone() + p.v0.clone() * t.clone(),
            vel: p.v0.clone(),
            acc: S::zero(),
        },
        HipMotion::Stop => {
            let f = first_step(p, &(p.t0.clone() - t.clone()));
            Target {
                pos: p.hip_start.clone() + p.s0.clone() - f.pos,
                vel: f.vel,
                acc: -f.acc,
            }
        }
    }
}

/// Swing ankle, σ = t*/T: x = x_lift + 2s (10σ³ − 15σ⁴ + 6σ⁵), y = h_A·64 σ³(1 − σ)³.
fn swing_ankle<S: Real>(p: &PhaseProgram<S>, x_lift: &S, t: &S) -> Target<Vector2<S>> {
    let i = S::from_int;
    let tt = p.duration.clone();
    let sg = t.clone() / tt.clone();
    let sg2 = sg.sq();
    let sg3 = sg2.clone() * sg.clone();
    // x: quintic smoothstep p(σ) and its σ-derivatives.
    let px = sg3.clone() * (i(10) - i(15) * sg.clone() + i(6) * sg2.clone());
    let dpx = i(30) * sg2.clone() * (S::one() - sg.clone()).sq();
    let ddpx = i(60) * sg.clone() * (S::one() - i(3) * sg.clone() + i(2) * sg2.clone());
    // y: q = w³, w = σ(1 − σ); q' = 3 w² w', q'' = 6 w w'² + 3 w² w'' with w' = 1 − 2σ, w'' = −2.
    let w = sg.clone() - sg2;
    let dw = S::one() - i(2) * sg;
    let q = w.sq() * w.clone();
    let dq = i(3) * w.sq() * dw.clone();
    let ddq = i(6) * w.clone() * dw.sq() - i(6) * w.sq();
    let ky = i(64) * p.h_a.clone();
    Target {
        pos: Vector2::new(x_lift.clone() + p.stride.clone() * px, ky.clone() * q),
        vel: Vector2::new(
            p.stride.clone() * dpx / tt.clone(),
            ky.clone() * dq / tt.clone(),
        ),
        acc: Vector2::new(p.stride.clone() * ddpx / tt.sq(), ky * ddq / tt.sq()),
    }
}

/// The program at time t* into the phase.
pub fn program_targets<S: Real>(p: &PhaseProgram<S>, t: &S) -> ProgramTargets<S> {
    let still = |x: &S| Target {
        pos: Vector2::new(x.clone(), S::zero()),
        vel: Vector2::zeros(),
        acc: Vector2::zeros(),
    };
    let ankle = |leg: Leg| {
        let x0 = &p.ankles[leg.index()];
        if p.swing == Some(leg) {
            swing_ankle(p, x0, t)
        } else {
            still(x0)
        }
    };
    ProgramTargets {
        hip_x: hip(p, t),
        hip_y: p.h0.clone(),
        ankle: [ankle(Leg::R), ankle(Leg::L)],
        foot_angle: p.half_pi.clone(),
        foot_sin_cos: p.half_pi_sin_cos.clone(),
    }
}

impl<S: Real> PhaseProgram<S> {
    /// The scalar constants of `phase` for `gait` (each exact rational rounded once).
    pub fn new(phase: &super::Phase, gait: &super::GaitSpec) -> Self {
        Self::with_gait(phase, &GaitConstants::new(gait))
    }

    /// As [`PhaseProgram::new`], with the gait's constants converted once for all phases
    /// ([`super::Timeline::programs`]: a 20 000-step walk has 39 999 phases).
    pub(super) fn with_gait(phase: &super::Phase, g: &GaitConstants<S>) -> Self {
        let q = |r: &rug::Rational| S::from_rational(r);
        PhaseProgram {
            kind: phase.kind,
            standing: phase.standing,
            hip: phase.hip,
            duration: q(&phase.duration),
            hip_start: q(&phase.hip_start),
            swing: phase.swing(),
            ankles: [q(&phase.ankles[0]), q(&phase.ankles[1])],
            s0: g.s0.clone(),
            v0: g.v0.clone(),
            t0: g.t0.clone(),
            h0: g.h0.clone(),
            h_a: g.h_a.clone(),
            stride: g.stride.clone(),
            half_pi_sin_cos: g.half_pi_sin_cos.clone(),
            half_pi: g.half_pi.clone(),
        }
    }
}

/// The constants every phase's program shares, in the scalar type (each exact rational or
/// decimal rounded once, as [`PhaseProgram::new`] rounds them).
pub(super) struct GaitConstants<S: Real> {
    s0: S,
    v0: S,
    t0: S,
    h0: S,
    h_a: S,
    stride: S,
    half_pi: S,
    half_pi_sin_cos: (S, S),
}

impl<S: Real> GaitConstants<S> {
    pub(super) fn new(gait: &super::GaitSpec) -> Self {
        let half_pi = S::pi() / S::from_int(2);
        GaitConstants {
            s0: S::from_decimal(&gait.s0),
            v0: S::from_decimal(&gait.v0),
            t0: S::from_rational(&gait.periods().t0),
            h0: S::from_decimal(&gait.h0),
            h_a: S::from_decimal(&gait.h_a),
            stride: S::from_rational(&rug::Rational::from(2 * gait.s.rational())),
            half_pi_sin_cos: half_pi.sin_cos(),
            half_pi,
        }
    }
}
