//! Model parameters: Table 1 of the paper, plus gravity (a default; the paper gives none).

use crate::scalar::{dec, Decimal, Real};
use rug::Rational;

/// The model as exact decimals (what the user wrote, or Table 1).
///
/// Inertias J are about the proximal joint (hip for the thigh and trunk, knee for the shank,
/// ankle for the foot), as in the Appendix.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelSpec {
    /// Thigh mass m1, kg.
    pub m1: Decimal,
    /// Shank mass m2, kg.
    pub m2: Decimal,
    /// Foot mass m3, kg.
    pub m3: Decimal,
    /// Thigh inertia J1 about the hip, kg·m².
    pub j1: Decimal,
    /// Shank inertia J2 about the knee, kg·m².
    pub j2: Decimal,
    /// Foot inertia J3 about the ankle, kg·m².
    pub j3: Decimal,
    /// Thigh length l1, m.
    pub l1: Decimal,
    /// Shank length l2, m.
    pub l2: Decimal,
    /// Thigh centre of mass c1 from the hip, m.
    pub c1: Decimal,
    /// Shank centre of mass c2 from the knee, m.
    pub c2: Decimal,
    /// Foot centre of mass c3 from the ankle, m.
    pub c3: Decimal,
    /// Trunk mass m_T, kg.
    pub m_t: Decimal,
    /// Trunk inertia J_T about the hip, kg·m².
    pub j_t: Decimal,
    /// Trunk centre of mass c_T from the hip, m.
    pub c_t: Decimal,
    /// Gravity g, m/s².
    pub g: Decimal,
    /// Knee branch of the two-link inverse kinematics (spec/02-program-of-motion.md §2.5).
    pub knee: KneeBranch,
}

/// Which of the two solutions of the leg's inverse kinematics the program uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum KneeBranch {
    /// θ1 = α + β, θ2 = α − γ (θ1 > θ2): the knee ahead of the hip–ankle line (the paper's).
    #[default]
    Forward,
    /// θ1 = α − β, θ2 = α + γ (θ1 < θ2): the knee behind the hip–ankle line.
    Backward,
}

impl KneeBranch {
    /// Both branches, in the order of their spellings.
    pub const ALL: [KneeBranch; 2] = [KneeBranch::Forward, KneeBranch::Backward];
    /// `forward` or `backward` (the config-file spelling).
    pub fn name(self) -> &'static str {
        match self {
            KneeBranch::Forward => "forward",
            KneeBranch::Backward => "backward",
        }
    }
}

impl Default for ModelSpec {
    /// Table 1 of the paper, g = 9.81 m/s².
    fn default() -> Self {
        ModelSpec {
            m1: dec("5.3"),
            m2: dec("2.25"),
            m3: dec("0.5"),
            j1: dec("0.08"),
            j2: dec("0.09"),
            j3: dec("0.006"),
            l1: dec("0.3"),
            l2: dec("0.35"),
            c1: dec("0.07"),
            c2: dec("0.145"),
            c3: dec("0.05"),
            m_t: dec("14.8"),
            j_t: dec("0.9"),
            c_t: dec("0.2"),
            g: dec("9.81"),
            knee: KneeBranch::Forward,
        }
    }
}

impl ModelSpec {
    // The (name, value) pairs, `ModelSpec::entries`, derive from the parameter table
    // (src/config/table.rs), where each key is declared once.

    /// The parameters in the scalar type, each rounded once from its exact decimal.
    pub fn to_model<S: Real>(&self) -> Model<S> {
        Model::new(self)
    }
}

/// The model in the scalar type, with the Appendix's derived constants.
#[derive(Clone, Debug)]
pub struct Model<S: Real> {
    /// Thigh mass m1, kg.
    pub m1: S,
    /// Shank mass m2, kg.
    pub m2: S,
    /// Foot mass m3, kg.
    pub m3: S,
    /// Thigh inertia J1 about the hip, kg·m².
    pub j1: S,
    /// Shank inertia J2 about the knee, kg·m².
    pub j2: S,
    /// Foot inertia J3 about the ankle, kg·m².
    pub j3: S,
    /// Thigh length l1, m.
    pub l1: S,
    /// Shank length l2, m.
    pub l2: S,
    /// Thigh centre of mass c1 from the hip, m.
    pub c1: S,
    /// Shank centre of mass c2 from the knee, m.
    pub c2: S,
    /// Foot centre of mass c3 from the ankle, m.
    pub c3: S,
    /// Trunk mass m_T, kg.
    pub m_t: S,
    /// Trunk inertia J_T about the hip, kg·m².
    pub j_t: S,
    /// Trunk centre of mass c_T from the hip, m.
    pub c_t: S,
    /// Gravity g, m/s².
    pub g: S,
    /// Knee branch of the inverse kinematics.
    pub knee: KneeBranch,
    /// m = 2(m1 + m2 + m3) + m_T.
    pub mass: S,
    /// μ1 = m1 c1 + (m2 + m3) l1.
    pub mu1: S,
    /// μ2 = m2 c2 + m3 l2.
    pub mu2: S,
    /// μ3 = m3 c3.
    pub mu3: S,
    /// μ_T = m_T c_T.
    pub mu_t: S,
}

impl<S: Real> Model<S> {
    /// Converts `spec` to the scalar type and forms the Appendix constants (spec/01-model.md §1.2).
    ///
    /// The derived constants (m, μ1, μ2, μ3, μ_T) are formed exactly in rationals and rounded
    /// once, like the parameters themselves.
    pub fn new(spec: &ModelSpec) -> Self {
        let v = |d: &Decimal| S::from_decimal(d);
        let q = |d: &Decimal| d.rational().clone();
        let exact = |r: Rational| S::from_rational(&r);
        let (m1, m2, m3, m_t) = (q(&spec.m1), q(&spec.m2), q(&spec.m3), q(&spec.m_t));
        let (l1, l2, c1, c2, c3, c_t) = (
            q(&spec.l1),
            q(&spec.l2),
            q(&spec.c1),
            q(&spec.c2),
            q(&spec.c3),
            q(&spec.c_t),
        );
        Model {
            m1: v(&spec.m1),
            m2: v(&spec.m2),
            m3: v(&spec.m3),
            j1: v(&spec.j1),
            j2: v(&spec.j2),
            j3: v(&spec.j3),
            l1: v(&spec.l1),
            l2: v(&spec.l2),
            c1: v(&spec.c1),
            c2: v(&spec.c2),
            c3: v(&spec.c3),
            m_t: v(&spec.m_t),
            j_t: v(&spec.j_t),
            c_t: v(&spec.c_t),
            g: v(&spec.g),
            knee: spec.knee,
            mass: exact((Rational::from(&m1 + &m2) + &m3) * 2u32 + &m_t),
            mu1: exact(Rational::from(&m1 * &c1) + Rational::from(&m2 + &m3) * &l1),
            mu2: exact(Rational::from(&m2 * &c2) + Rational::from(&m3 * &l2)),
            mu3: exact(Rational::from(&m3 * &c3)),
            mu_t: exact(Rational::from(&m_t * &c_t)),
        }
    }
}
