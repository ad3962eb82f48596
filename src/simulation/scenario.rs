//! The named scenarios of issue 10 (spec/06-feedback-and-simulation.md §6.11), each a
//! [`Perturbation`] of the plant and of the measurement, and the seeded measurement noise.
//! All numbers are exact decimals, like the model.

pub use crate::perturbation::Perturbation;
use crate::rng::SplitMix64;
use crate::scalar::dec;
use std::fmt;

/// The named scenarios.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Scenario {
    /// The nominal walk, unperturbed.
    Nominal,
    /// Hip and trunk offset at t = 0.
    Offset,
    /// The plant's trunk mass off by a factor.
    Mass,
    /// A horizontal push on the trunk.
    Push,
    /// Noise on the measured state and reactions.
    Noise,
}

impl Scenario {
    /// Every scenario.
    pub const ALL: [Scenario; 5] = [
        Scenario::Nominal,
        Scenario::Offset,
        Scenario::Mass,
        Scenario::Push,
        Scenario::Noise,
    ];

    /// The command-line spelling.
    pub fn name(self) -> &'static str {
        match self {
            Scenario::Nominal => "nominal",
            Scenario::Offset => "offset",
            Scenario::Mass => "mass",
            Scenario::Push => "push",
            Scenario::Noise => "noise",
        }
    }

    /// Parses the command-line spelling.
    pub fn parse(text: &str) -> Result<Scenario, ScenarioError> {
        Scenario::ALL
            .into_iter()
            .find(|s| s.name() == text)
            .ok_or_else(|| {
                ScenarioError(format!(
                    "unknown scenario `{text}` (known: nominal, offset, mass, push, noise)"
                ))
            })
    }

    /// The perturbation of the scenario (spec/06 §6.11).
    pub fn perturbation(self) -> Perturbation {
        let none = Perturbation::default();
        match self {
            Scenario::Nominal => none,
            Scenario::Offset => Perturbation {
                hip_offset: dec("0.01"),
                trunk_offset_deg: dec("2"),
                ..none
            },
            Scenario::Mass => Perturbation {
                trunk_mass_scale: dec("1.1"),
                ..none
            },
            Scenario::Push => Perturbation {
                push_force: dec("50"),
                push_duration: dec("0.1"),
                ..none
            },
            Scenario::Noise => Perturbation {
                noise_y: dec("1e-4"),
                noise_yd: dec("1e-3"),
                noise_lambda: dec("1"),
                ..none
            },
        }
    }
}

/// A scenario or perturbation that cannot be simulated.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScenarioError(pub String);

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ScenarioError {}

/// Seeded Gaussian measurement noise: [`SplitMix64`] and Box–Muller (spec/06 §6.11). The
/// samples are data, drawn in f64 and lifted exactly into the scalar, so an f64 and an MPFR
/// run see the same noise.
#[derive(Clone, Debug)]
pub struct NoiseSource {
    rng: SplitMix64,
    spare: Option<f64>,
}

impl NoiseSource {
    /// A noise source seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        NoiseSource {
            rng: SplitMix64::new(seed),
            spare: None,
        }
    }

    /// A standard normal sample.
    pub fn gaussian(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let (u1, u2) = (self.rng.uniform_open0(), self.rng.uniform_open0());
        let r = (-2.0 * u1.ln()).sqrt();
        let a = 2.0 * std::f64::consts::PI * u2;
        self.spare = Some(r * a.sin());
        r * a.cos()
    }
}
