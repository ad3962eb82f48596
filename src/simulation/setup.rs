//! What a closed-loop run is given (spec/06-feedback-and-simulation.md §6.8): the [`Setup`],
//! the plant's own parameters, and why a setup cannot run ([`SimError`]). A problem names the
//! run parameters it is about ([`RunParam`]: `step`, `dt`, `steps`, `precision`) as data, so
//! the caller words them: the table key here, the flag on the command line (`src/app/`).

use super::contact::Sole;
use super::scenario::{Perturbation, ScenarioError};
use crate::config::Sources;
use crate::failure::{BadInput, Failure};
use crate::feedback::GainSpec;
use crate::model::{ContactLaw, FootSpec, GroundSpec, ModelSpec, DEFAULT_SOLE};
use crate::program::GaitSpec;
use crate::scalar::Real;
use crate::scalar::{dec, Decimal};
use crate::walk::WalkError;
use rug::Rational;
use std::fmt;

/// Everything a closed-loop run needs (spec/06 §6.8).
#[derive(Clone, Debug, PartialEq)]
pub struct Setup {
    /// The controller's model (its nominal walk and tables); the plant starts from it and
    /// applies `perturbation`.
    pub model: ModelSpec,
    /// The gait.
    pub gait: GaitSpec,
    /// The feedback gains.
    pub gains: GainSpec,
    /// `false`: feedforward τ_n only.
    pub feedback: bool,
    /// The perturbation of the scenario.
    pub perturbation: Perturbation,
    /// Output interval (rows at t = i·dt), s.
    pub dt: Decimal,
    /// Largest integrator step h, s (each interval between breakpoints is split into equal steps ≤ h).
    pub step: Decimal,
    /// Seed of the measurement noise.
    pub seed: u64,
    /// Baumgarte rate α of the material constraints, 1/s.
    pub baumgarte: Decimal,
    /// How the plant's standing feet meet the ground (spec/06 §6.14; `[plant] contact`).
    pub contact: ContactLaw,
    /// The sole of a unilateral foot (`[foot]`; [`DEFAULT_SOLE`] for a side left out).
    pub foot: FootSpec,
    /// The ground's friction (`[ground]`).
    pub ground: GroundSpec,
    /// Where each key was set, for messages (`my.toml:3: K_f = -0.99`); `None` for a setup
    /// built in code (keys named `feedback.K_f = -0.99`).
    pub sources: Option<Sources>,
    /// The controller sampled (τ of Eq. (11) computed at each step's start, the force loop
    /// with the reactions of that instant, held over the step: spec/06 §6.14) or continuous
    /// (τ at every evaluation, §6.5). `None`: the plant's rule — sampled on the unilateral
    /// plant, continuous on the bilateral one.
    pub sampled: Option<bool>,
}

impl Default for Setup {
    /// The default walk, default gains, feedback on, no perturbation, dt = 0.01 s,
    /// step bound h ≤ 0.004 s (three steps of 1/300 s per output interval), α = 20 /s, seed 1
    /// (spec/06 §6.6, §6.8), the bilateral (glued) plant of §6.7 — the paper's idealisation,
    /// which the library's numerical checks are stated for; `impactless simulate` reads
    /// `[plant] contact`, unilateral by default (§6.14).
    fn default() -> Self {
        Setup {
            model: ModelSpec::default(),
            gait: GaitSpec::default(),
            gains: GainSpec::default(),
            feedback: true,
            perturbation: Perturbation::default(),
            dt: dec("0.01"),
            step: dec("0.004"),
            seed: 1,
            baumgarte: dec("20"),
            contact: ContactLaw::Bilateral,
            foot: FootSpec::default(),
            ground: GroundSpec::default(),
            sources: None,
            sampled: None,
        }
    }
}

/// The plant's parameters: the controller's with the perturbation's trunk mass.
pub fn plant_model(setup: &Setup) -> ModelSpec {
    let mut m = setup.model.clone();
    let scale = setup.perturbation.trunk_mass_scale.rational();
    m.m_t = Decimal::from_rational(Rational::from(m.m_t.rational() * scale));
    m
}

/// The unilateral plant's sole and ground in the scalar (`None` for the bilateral plant):
/// `[foot] heel toe`, each side left out [`DEFAULT_SOLE`]'s, and `[ground] mu`.
pub fn sole<S: Real>(setup: &Setup) -> Option<Sole<S>> {
    if setup.contact == ContactLaw::Bilateral {
        return None;
    }
    let side = |v: &Option<Decimal>, d: &str| {
        S::from_decimal(&v.clone().unwrap_or_else(|| d.parse().expect("literal")))
    };
    Some(Sole {
        heel: side(&setup.foot.heel, DEFAULT_SOLE.0),
        toe: side(&setup.foot.toe, DEFAULT_SOLE.1),
        mu: S::from_decimal(&setup.ground.mu),
    })
}

/// A parameter of a run outside the file's `[feedback]` and `[perturbation]` sections: a
/// field of [`Setup`] (or the arithmetic) that the front end sets with a flag.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RunParam {
    /// [`Setup::step`], the integrator's step bound.
    Step,
    /// [`Setup::dt`], the output interval.
    Dt,
    /// The gait's number of steps K.
    Steps,
    /// The arithmetic (MPFR bits).
    Precision,
}

impl RunParam {
    /// The parameter's key: `step`, `dt`, `steps`, `precision`.
    pub fn key(self) -> &'static str {
        match self {
            RunParam::Step => "step",
            RunParam::Dt => "dt",
            RunParam::Steps => "steps",
            RunParam::Precision => "precision",
        }
    }
}

/// A piece of a [`Problem`]'s message: text, or a run parameter the caller names.
#[derive(Clone, Debug, PartialEq)]
pub enum Part {
    /// Text as it is printed.
    Text(String),
    /// The name of a run parameter (its key, or the flag that set it).
    Param(RunParam),
}

/// One problem of a setup: its message with the run parameters it is about left as
/// [`Part::Param`] for the caller to name.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem(pub Vec<Part>);

impl Problem {
    /// A problem that names no run parameter.
    pub fn text(text: impl Into<String>) -> Problem {
        Problem(vec![Part::Text(text.into())])
    }

    /// The run parameters the message names, in order.
    pub fn params(&self) -> impl Iterator<Item = RunParam> + '_ {
        self.0.iter().filter_map(|p| match p {
            Part::Param(r) => Some(*r),
            Part::Text(_) => None,
        })
    }

    /// The message with each run parameter named by `name`.
    pub fn worded(&self, name: &dyn Fn(RunParam) -> String) -> String {
        self.0
            .iter()
            .map(|p| match p {
                Part::Text(t) => t.clone(),
                Part::Param(r) => name(*r),
            })
            .collect()
    }
}

impl fmt::Display for Problem {
    /// The message with the run parameters named by their keys.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.worded(&|r| r.key().to_string()))
    }
}

/// Why a run could not start (falls are not errors: they are in the
/// [`Outcome`](super::Outcome)).
#[derive(Clone, Debug, PartialEq)]
pub enum SimError {
    /// The setup is wrong (one problem per line): the user's to fix.
    Invalid(Vec<Problem>),
    /// The controller's nominal walk or tables, or the first evaluation, failed on a setup
    /// that passed validation.
    Computation(WalkError),
}

impl SimError {
    /// A setup refused for one reason that names no run parameter.
    pub fn invalid(text: impl Into<String>) -> SimError {
        SimError::Invalid(vec![Problem::text(text)])
    }

    /// The message, one problem per line, each run parameter named by `name`.
    pub fn worded(&self, name: &dyn Fn(RunParam) -> String) -> String {
        match self {
            SimError::Invalid(problems) => {
                let lines: Vec<String> = problems.iter().map(|p| p.worded(name)).collect();
                lines.join("\n")
            }
            SimError::Computation(e) => e.to_string(),
        }
    }

    /// As [`Failure`], each run parameter named by `name`.
    pub fn into_failure(self, name: &dyn Fn(RunParam) -> String) -> Failure {
        match self {
            SimError::Invalid(_) => Failure::BadInput(BadInput(self.worded(name))),
            SimError::Computation(e) => Failure::Computation(e),
        }
    }
}

impl fmt::Display for SimError {
    /// The message with the run parameters named by their keys.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.worded(&|r| r.key().to_string()))
    }
}

impl std::error::Error for SimError {}

impl From<ScenarioError> for SimError {
    fn from(e: ScenarioError) -> Self {
        SimError::invalid(e.0)
    }
}

impl From<SimError> for Failure {
    /// The run parameters named by their keys (the command line words its flags instead).
    fn from(e: SimError) -> Self {
        e.into_failure(&|r| r.key().to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_problem_names_its_parameter_as_the_caller_words_it() {
        let p = Problem(vec![
            Part::Param(RunParam::Step),
            Part::Text(" 0 s must be in (0, 0.05]".into()),
        ]);
        assert_eq!(p.params().collect::<Vec<_>>(), [RunParam::Step]);
        assert_eq!(p.to_string(), "step 0 s must be in (0, 0.05]");
        let flag = |r: RunParam| format!("<{}>", r.key());
        assert_eq!(p.worded(&flag), "<step> 0 s must be in (0, 0.05]");
        let e = SimError::Invalid(vec![p, Problem::text("baumgarte = -1 /s must be ≥ 0")]);
        assert_eq!(
            e.worded(&flag),
            "<step> 0 s must be in (0, 0.05]\nbaumgarte = -1 /s must be ≥ 0"
        );
    }
}
