//! The force program of the managed (trailing) leg in double support, λ_bn(t) of Eq. (7):
//! the paper's Eq. (19), and the ZMP blend that splits the whole-body ground wrench between
//! the feet so that neither needs a centre of pressure off its sole (spec/03-inverse-dynamics.md
//! §3.6, §3.13).
//!
//! Everything here is generic over the scalar; the whole-body wrench W itself (Eq. 6 with
//! λ_b = 0) is computed with the rest of the inverse dynamics
//! ([`crate::inverse_dynamics::whole_body_wrench`]).

use crate::model::Reaction;
use crate::scalar::{dec, Decimal, Real};

/// Which law λ_bn(t) follows in double support (`[gait] force_program`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ForceProgramKind {
    /// Eq. (19): λ_bn = (λ_b0/2)(1 + cos(π t*/T_d)), the paper's.
    #[default]
    Paper,
    /// The ZMP blend (spec/03 §3.13): λ_bn = (1 − α)W_b + α(1 − α) δ F_y e_M.
    ZmpBlend,
}

impl ForceProgramKind {
    /// Every kind, in the order of its spellings.
    pub const ALL: [ForceProgramKind; 2] = [ForceProgramKind::Paper, ForceProgramKind::ZmpBlend];

    /// The spelling in the file.
    pub fn name(self) -> &'static str {
        match self {
            ForceProgramKind::Paper => "paper",
            ForceProgramKind::ZmpBlend => "zmp-blend",
        }
    }
}

/// The blend α(s), s = t*/T_d, of the ZMP program (`[gait] alpha`): α(0) = 0, α(1) = 1,
/// α′ = 0 at both ends, monotone (spec/03 §3.13).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum BlendShape {
    /// α = (1 − cos πs)/2.
    Cosine,
    /// α = 3u² − 2u³ with u = s^p, p = `alpha_power`.
    #[default]
    Smoothstep,
}

impl BlendShape {
    /// Every shape, in the order of its spellings.
    pub const ALL: [BlendShape; 2] = [BlendShape::Cosine, BlendShape::Smoothstep];

    /// The spelling in the file.
    pub fn name(self) -> &'static str {
        match self {
            BlendShape::Cosine => "cosine",
            BlendShape::Smoothstep => "smoothstep",
        }
    }
}

/// The force program as configured (`[gait] force_program`, `alpha`, `alpha_power`,
/// `landing_cop`, `liftoff_cop`); the blend's keys are used only by the ZMP blend.
#[derive(Clone, Debug, PartialEq)]
pub struct ForceProgramSpec {
    /// Which law.
    pub kind: ForceProgramKind,
    /// The blend's shape.
    pub alpha: BlendShape,
    /// p of the smoothstep's u = s^p (≥ 1).
    pub alpha_power: u32,
    /// Where the landing foot's CoP starts at touchdown, m ahead of its ankle.
    pub landing_cop: Decimal,
    /// Where the trailing foot's CoP ends at lift-off, m ahead of its ankle; `None`: the CoP
    /// separation δ keeps its touchdown value through the double support.
    pub liftoff_cop: Option<Decimal>,
}

impl Default for ForceProgramSpec {
    /// The paper's program; the blend's defaults (used when `force_program = "zmp-blend"`):
    /// smoothstep of s³, the landing CoP 0.05 m ahead of the ankle, a constant CoP separation (spec/03
    /// §3.13 says why).
    fn default() -> Self {
        ForceProgramSpec {
            kind: ForceProgramKind::Paper,
            alpha: BlendShape::Smoothstep,
            alpha_power: 3,
            landing_cop: dec("0.05"),
            liftoff_cop: None,
        }
    }
}

impl ForceProgramSpec {
    /// `key=value` words of the program for fingerprints and reports: none for the paper's
    /// (whose outputs predate the key), the kind and [`Self::blend_words`] for the blend.
    pub fn words(&self) -> Vec<String> {
        match self.kind {
            ForceProgramKind::Paper => Vec::new(),
            ForceProgramKind::ZmpBlend => {
                let mut words = vec![format!("force_program={}", self.kind.name())];
                words.extend(self.blend_words());
                words
            }
        }
    }

    /// `key=value` words of the blend's own keys (whatever the kind in effect).
    pub fn blend_words(&self) -> Vec<String> {
        let mut words = vec![
            format!("alpha={}", self.alpha.name()),
            format!("alpha_power={}", self.alpha_power),
            format!("landing_cop={}", self.landing_cop),
        ];
        words.extend(self.liftoff_cop.iter().map(|d| format!("liftoff_cop={d}")));
        words
    }
}

/// The constants of the ZMP blend in one double-support phase (spec/03 §3.13), fixed when the
/// walk is laid out: the ankle abscissae of the standing (leading) foot c and the managed
/// (trailing) foot b, and the CoP separation δ at both ends.
#[derive(Clone, Debug, PartialEq)]
pub struct BlendPhase<S: Real> {
    /// The blend's shape.
    pub shape: BlendShape,
    /// p of the smoothstep.
    pub power: u32,
    /// x of the standing ankle c, m.
    pub x_c: S,
    /// x of the managed ankle b, m.
    pub x_b: S,
    /// δ(0) = x_Z(0) − x_c − landing_cop; δ(1) = x_b + liftoff_cop − x_Z(T_d) (δ(0) when
    /// `liftoff_cop` is left out), m.
    pub delta0: S,
    /// δ(1), m.
    pub delta1: S,
}

impl<S: Real> BlendPhase<S> {
    /// The constants from the whole-body wrench at touchdown (at the managed ankle b, where it is
    /// λ_b0) and at lift-off (at the standing ankle c). Where the whole body is not pushed up
    /// (F_y ≤ 0) at an end the ZMP, and so the blend, is undefined: the error names that end
    /// (`"touchdown"` or `"lift-off"`).
    pub fn new(
        spec: &ForceProgramSpec,
        x_c: S,
        x_b: S,
        w_b_touchdown: &Reaction<S>,
        w_c_liftoff: &Reaction<S>,
    ) -> Result<BlendPhase<S>, &'static str> {
        let x_z0 = x_b.clone() + zmp_offset(w_b_touchdown).ok_or("touchdown")?;
        let x_z1 = x_c.clone() + zmp_offset(w_c_liftoff).ok_or("lift-off")?;
        let delta0 = x_z0 - x_c.clone() - S::from_decimal(&spec.landing_cop);
        let delta1 = match &spec.liftoff_cop {
            Some(cop) => x_b.clone() + S::from_decimal(cop) - x_z1,
            None => delta0.clone(),
        };
        Ok(BlendPhase {
            shape: spec.alpha,
            power: spec.alpha_power,
            x_c,
            x_b,
            delta0,
            delta1,
        })
    }

    /// α(s) and δ(s) = δ(0) + (δ(1) − δ(0)) α(s) at s = t*/T_d (spec/03 §3.13).
    pub fn at(&self, t_local: &S, t_d: &S) -> (S, S) {
        let s = t_local.clone() / t_d.clone();
        let alpha = blend(self.shape, self.power, &s);
        let delta =
            self.delta0.clone() + (self.delta1.clone() - self.delta0.clone()) * alpha.clone();
        (alpha, delta)
    }

    /// λ_bn at t* from the whole-body wrench W_c at the standing ankle (spec/03 §3.13).
    pub fn reaction(&self, w_c: &Reaction<S>, t_local: &S, t_d: &S) -> Reaction<S> {
        let (alpha, delta) = self.at(t_local, t_d);
        let w_b = transfer(w_c, &self.x_c, &self.x_b);
        zmp_blend(&w_b, &alpha, &delta)
    }
}

/// Eq. (19): λ_bn(t*) = (λ_b0/2)(1 + cos(π t*/T_d)). Smooth, equal to λ_b0 at t* = 0 and
/// exactly 0 with zero slope at t* = T_d (the cosine of π is −1 in every precision).
pub fn cosine_law<S: Real>(lambda_b0: &Reaction<S>, t: &S, t_d: &S) -> Reaction<S> {
    let w = (S::one() + (S::pi() * t.clone() / t_d.clone()).cos()) / S::from_int(2);
    lambda_b0.map(|v| v * w.clone())
}

/// The blend α(s) of spec/03 §3.13: exactly 0 at s = 0 and exactly 1 at s = 1 in every
/// precision (cos 0 = 1; cos π̂ rounds to −1, §3.6; the smoothstep is exact at 0 and 1).
pub fn blend<S: Real>(shape: BlendShape, power: u32, s: &S) -> S {
    match shape {
        BlendShape::Cosine => (S::one() - (S::pi() * s.clone()).cos()) / S::from_int(2),
        BlendShape::Smoothstep => {
            let mut u = s.clone();
            for _ in 1..power {
                u *= s.clone();
            }
            u.sq() * (S::from_int(3) - S::from_int(2) * u.clone())
        }
    }
}

/// A planar wrench λ = [F_x, F_y, M] at the ankle point (x_from, 0) expressed at (x_to, 0):
/// the same force, the moment M + (x_from − x_to) F_y (the rigid transfer T⁻¹ of spec/03 §3.13;
/// both ankles of a double support are on the ground, y = 0).
pub fn transfer<S: Real>(w: &Reaction<S>, x_from: &S, x_to: &S) -> Reaction<S> {
    let mut out = w.clone();
    out[2] = w[2].clone() + (x_from.clone() - x_to.clone()) * w[1].clone();
    out
}

/// λ_bn = (1 − α) W_b + α(1 − α) δ F_y e_M (spec/03 §3.13), W_b the whole-body wrench at the
/// managed ankle.
pub fn zmp_blend<S: Real>(w_b: &Reaction<S>, alpha: &S, delta: &S) -> Reaction<S> {
    let keep = S::one() - alpha.clone();
    let mut out = w_b.map(|v| keep.clone() * v);
    out[2] = out[2].clone() + alpha.clone() * keep * delta.clone() * w_b[1].clone();
    out
}

/// The centre of pressure of a wrench relative to the point it is expressed at, M / F_y
/// (m, positive ahead); `None` unless F_y > 0.
pub fn zmp_offset<S: Real>(w: &Reaction<S>) -> Option<S> {
    (w[1] > S::zero()).then(|| w[2].clone() / w[1].clone())
}

/// The force program of the phase being evaluated, as the walk laid it out.
#[derive(Clone, Copy, Debug)]
pub enum ManagedProgram<'a, S: Real> {
    /// No managed leg (single support): λ_b = 0.
    None,
    /// Eq. (19) with this λ_b0.
    Paper(&'a Reaction<S>),
    /// The ZMP blend with these constants.
    ZmpBlend(&'a BlendPhase<S>),
}

impl<S: Real> ManagedProgram<'_, S> {
    /// λ_bn at t* into a phase of duration T_d; `whole` gives the whole-body wrench at the
    /// standing ankle (Eq. 6 with λ_b = 0), asked for by the blend only.
    pub fn reaction<E>(
        &self,
        t_local: &S,
        t_d: &S,
        whole: impl FnOnce() -> Result<Reaction<S>, E>,
    ) -> Result<Reaction<S>, E> {
        Ok(match self {
            ManagedProgram::None => Reaction::<S>::zeros(),
            ManagedProgram::Paper(l0) => cosine_law(l0, t_local, t_d),
            ManagedProgram::ZmpBlend(b) => b.reaction(&whole()?, t_local, t_d),
        })
    }
}
