//! The parameter table: one declaration per key (section, name, unit, doc line, sign rule,
//! accessor into the typed spec). The parser, [`Config::number`], [`ModelSpec::entries`],
//! [`GaitSpec::entries`], the default file and the per-key checks of validation all read it;
//! relations between keys are the named rules of `crate::validation::parameters`.

use super::Config;
use crate::feedback::ForceTarget;
use crate::force_program::{BlendShape, ForceProgramKind};
use crate::model::{ContactLaw, KneeBranch, ModelSpec};
use crate::program::GaitSpec;
use crate::scalar::Decimal;
use std::fmt;

/// A section of the file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Section {
    /// `[model]`.
    Model,
    /// `[gait]`.
    Gait,
    /// `[pose]`.
    Pose,
    /// `[output]`.
    Output,
    /// `[foot]`.
    Foot,
    /// `[ground]`.
    Ground,
    /// `[plant]`.
    Plant,
    /// `[feedback]`.
    Feedback,
    /// `[perturbation]`.
    Perturbation,
}

impl Section {
    /// In file order.
    pub const ALL: [Section; 9] = [
        Section::Model,
        Section::Gait,
        Section::Pose,
        Section::Output,
        Section::Foot,
        Section::Ground,
        Section::Plant,
        Section::Feedback,
        Section::Perturbation,
    ];

    /// The spelling in the file, `model` for `[model]`.
    pub fn name(self) -> &'static str {
        match self {
            Section::Model => "model",
            Section::Gait => "gait",
            Section::Pose => "pose",
            Section::Output => "output",
            Section::Foot => "foot",
            Section::Ground => "ground",
            Section::Plant => "plant",
            Section::Feedback => "feedback",
            Section::Perturbation => "perturbation",
        }
    }

    /// One line on what the section holds.
    pub fn about(self) -> &'static str {
        match self {
            Section::Model => "the seven-link biped (Table 1 of the paper)",
            Section::Gait => "the program of motion (Sec. 4 of the paper)",
            Section::Pose => "the start pose: both feet on the ground, the whole weight on L",
            Section::Output => "sampling of the walk",
            Section::Foot => {
                "foot extent: the feasibility diagnostics and the unilateral plant's sole"
            }
            Section::Ground => "the ground the feet stand on",
            Section::Plant => "the simulated plant's feet, for `impactless simulate`",
            Section::Feedback => "the feedback gains of Eq. (11), for `impactless simulate`",
            Section::Perturbation => {
                "the simulated plant's perturbation, for `impactless simulate` (none by default)"
            }
        }
    }

    /// The section spelled `name` exactly.
    pub fn named(name: &str) -> Option<Section> {
        Section::ALL.into_iter().find(|s| s.name() == name)
    }

    /// The keys of the section, in table order.
    pub fn params(self) -> impl Iterator<Item = &'static Param> {
        PARAMS.iter().filter(move |p| p.section == self)
    }
}

impl fmt::Display for Section {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Where a key's value lives in [`Config`], and what it holds.
#[derive(Clone, Copy)]
pub enum Slot {
    /// An exact decimal with a default.
    Number(fn(&Config) -> &Decimal, fn(&mut Config) -> &mut Decimal),
    /// An exact decimal that, left out, is derived from other keys (the value shown).
    Derived(
        fn(&Config) -> &Option<Decimal>,
        fn(&mut Config) -> &mut Option<Decimal>,
        fn(&Config) -> Decimal,
    ),
    /// An exact decimal that may be left out entirely (an example value for the default file).
    Optional(
        fn(&Config) -> &Option<Decimal>,
        fn(&mut Config) -> &mut Option<Decimal>,
        &'static str,
    ),
    /// The number of steps K, a whole number.
    Steps,
    /// Another whole number.
    Whole(fn(&Config) -> u32, fn(&mut Config) -> &mut u32),
    /// One of a fixed set of spellings (a string in the file).
    Choice(&'static Choice),
}

/// A key whose value is one of a fixed set of strings: the spellings, and where the index of
/// the one in effect is read and stored.
pub struct Choice {
    /// The spelling of index i (`None` past the last): the enum's own `name`.
    pub name: fn(usize) -> Option<&'static str>,
    /// The index of the spelling in effect.
    pub get: fn(&Config) -> usize,
    /// Stores the spelling of an index.
    pub set: fn(&mut Config, usize),
}

impl Choice {
    /// The spellings, in the order of their indices.
    pub fn names(&self) -> impl Iterator<Item = &'static str> + '_ {
        (0..).map_while(self.name)
    }

    /// The index of the spelling `text`.
    pub fn index(&self, text: &str) -> Option<usize> {
        self.names().position(|n| n == text)
    }

    /// `"a" or "b"`, `"a", "b" or "c"`: the spellings for messages.
    pub fn listed(&self) -> String {
        let quoted: Vec<String> = self.names().map(|n| format!("\"{n}\"")).collect();
        match quoted.split_last() {
            Some((last, [])) => last.clone(),
            Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
            None => String::new(),
        }
    }
}

/// What a key holds (the kinds of [`Slot`], without the accessors).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KeyKind {
    /// [`Slot::Number`].
    Number,
    /// [`Slot::Derived`].
    Derived,
    /// [`Slot::Optional`].
    OptionalNumber,
    /// A whole number ([`Slot::Steps`]).
    Integer,
    /// One of a fixed set of spellings.
    Choice,
}

/// The sign a value must have on its own (spec/05-validation-and-feasibility.md §5.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rule {
    /// Any value.
    Free,
    /// > 0; the text names the quantity ("the thigh mass").
    Positive(&'static str),
    /// ≥ 0.
    NonNegative(&'static str),
    /// A count of at least this many; the text is the whole message.
    AtLeast(u32, &'static str),
}

/// What a value must satisfy beyond its sign rule ([`Rule`]), checked only once the rule holds
/// (one message per mistake): the ranges of spec/06 §6.6 and §6.11. Each message names the
/// key where it was set (`{key} = v`), then says the bound.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bound {
    /// No bound beyond the rule.
    None,
    /// |v| ≤ `limit`: `{key} = v UNIT: |WHAT| must be ≤ LIMIT UNIT`.
    AbsAtMost {
        /// The bound, an exact decimal in the key's unit.
        limit: &'static str,
        /// What is bounded ("offset", "force").
        what: &'static str,
    },
    /// v ≤ `limit`: `{key} = v: WHAT must be ≤ LIMIT WHY`.
    AtMost {
        /// The bound, an exact decimal in the key's unit.
        limit: &'static str,
        /// What is bounded.
        what: &'static str,
        /// Why, appended.
        why: &'static str,
    },
    /// v ≤ `limit` for a key whose rule asks v > 0: `{key} = v: must be in (0, LIMIT]`.
    UpTo(&'static str),
    /// v ≥ 0 (a key with no sign rule of its own, e.g. derived when left out):
    /// `{key} = v UNIT: must be ≥ 0`.
    NotNegative,
    /// v is one of `values`: `{key} = v: MESSAGE`.
    OneOf {
        /// The values allowed, exact decimals.
        values: &'static [&'static str],
        /// What the message says after the key.
        message: &'static str,
    },
}

/// One key of the file.
#[derive(Clone, Copy)]
pub struct Param {
    /// The key's section.
    pub section: Section,
    /// The key's name.
    pub key: &'static str,
    /// SI unit (empty for dimensionless).
    pub unit: &'static str,
    /// One-line description (the default file's comment).
    pub doc: &'static str,
    /// Where its value lives.
    pub slot: Slot,
    /// What its value must satisfy.
    pub rule: Rule,
    /// What the rule protects, appended to its message (`; every period is …`).
    pub why: &'static str,
    /// The range the value must also be in, once the rule holds.
    pub bound: Bound,
}

impl fmt::Debug for Param {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "[{}] {}", self.section, self.key)
    }
}

impl Param {
    const fn new(
        section: Section,
        key: &'static str,
        unit: &'static str,
        doc: &'static str,
        slot: Slot,
    ) -> Param {
        Param {
            section,
            key,
            unit,
            doc,
            slot,
            rule: Rule::Free,
            why: "",
            bound: Bound::None,
        }
    }
    const fn positive(self, what: &'static str) -> Param {
        Param {
            rule: Rule::Positive(what),
            ..self
        }
    }
    const fn non_negative(self, what: &'static str) -> Param {
        Param {
            rule: Rule::NonNegative(what),
            ..self
        }
    }
    const fn at_least(self, n: u32, message: &'static str) -> Param {
        Param {
            rule: Rule::AtLeast(n, message),
            ..self
        }
    }
    const fn why(self, why: &'static str) -> Param {
        Param { why, ..self }
    }
    const fn bound(self, bound: Bound) -> Param {
        Param { bound, ..self }
    }

    /// What the key holds.
    pub fn kind(&self) -> KeyKind {
        match self.slot {
            Slot::Number(..) => KeyKind::Number,
            Slot::Derived(..) => KeyKind::Derived,
            Slot::Optional(..) => KeyKind::OptionalNumber,
            Slot::Steps | Slot::Whole(..) => KeyKind::Integer,
            Slot::Choice(_) => KeyKind::Choice,
        }
    }

    /// The decimal written or defaulted for this key (`None` for a derived or optional key
    /// left out, and for the keys that are not decimals).
    pub fn number<'c>(&self, c: &'c Config) -> Option<&'c Decimal> {
        match self.slot {
            Slot::Number(get, _) => Some(get(c)),
            Slot::Derived(get, ..) | Slot::Optional(get, ..) => get(c).as_ref(),
            Slot::Steps | Slot::Whole(..) | Slot::Choice(_) => None,
        }
    }

    /// The whole number in effect (`steps` and the other whole-number keys).
    pub fn whole(&self, c: &Config) -> Option<u32> {
        match self.slot {
            Slot::Steps => Some(c.gait.steps),
            Slot::Whole(get, _) => Some(get(c)),
            _ => None,
        }
    }

    /// The decimal in effect (a derived key's derived value).
    pub fn effective(&self, c: &Config) -> Option<Decimal> {
        match self.slot {
            Slot::Derived(get, _, derive) => Some(get(c).clone().unwrap_or_else(|| derive(c))),
            _ => self.number(c).cloned(),
        }
    }

    /// Stores `d` as this key's value (a decimal key).
    pub fn set_number(&self, c: &mut Config, d: Decimal) {
        match self.slot {
            Slot::Number(_, set) => *set(c) = d,
            Slot::Derived(_, set, _) | Slot::Optional(_, set, _) => *set(c) = Some(d),
            Slot::Steps | Slot::Whole(..) | Slot::Choice(_) => {
                unreachable!("{} is not a decimal key", self.key)
            }
        }
    }

    /// The value as it would be written in the file (`None`: left out, no value in effect).
    pub fn value_text(&self, c: &Config) -> Option<String> {
        match self.slot {
            Slot::Steps => Some(c.gait.steps.to_string()),
            Slot::Whole(get, _) => Some(get(c).to_string()),
            Slot::Choice(choice) => (choice.name)((choice.get)(c)).map(|n| format!("\"{n}\"")),
            _ => self.number(c).map(|d| d.text().to_string()),
        }
    }
}

/// A decimal key with a default: `number!(Section, key, unit, doc, path.to.field)`.
macro_rules! number {
    ($section:ident, $key:literal, $unit:literal, $doc:literal, $($f:ident).+) => {
        Param::new(Section::$section, $key, $unit, $doc,
            Slot::Number(|c| &c.$($f).+, |c| &mut c.$($f).+))
    };
}

/// A decimal key that is derived when left out.
macro_rules! derived {
    ($section:ident, $key:literal, $unit:literal, $doc:literal, $($f:ident).+, $derive:expr) => {
        Param::new(Section::$section, $key, $unit, $doc,
            Slot::Derived(|c| &c.$($f).+, |c| &mut c.$($f).+, $derive))
    };
}

/// A decimal key that may be left out.
macro_rules! optional {
    ($section:ident, $key:literal, $unit:literal, $doc:literal, $($f:ident).+, $example:literal) => {
        Param::new(Section::$section, $key, $unit, $doc,
            Slot::Optional(|c| &c.$($f).+, |c| &mut c.$($f).+, $example))
    };
}

/// The bound of a noise standard deviation (spec/06 §6.11).
macro_rules! noise_bound {
    ($limit:literal) => {
        Bound::AtMost {
            limit: $limit,
            what: "a noise standard deviation",
            why: " (the bound of spec/06 §6.11)",
        }
    };
}

/// Every key of the file, in the order of the default file.
#[rustfmt::skip]
pub const PARAMS: &[Param] = &[
    number!(Model, "m1", "kg", "thigh mass", model.m1).positive("the thigh mass"),
    number!(Model, "m2", "kg", "shank mass", model.m2).positive("the shank mass"),
    number!(Model, "m3", "kg", "foot mass", model.m3).positive("the foot mass"),
    number!(Model, "J1", "kg m^2", "thigh moment of inertia about the hip", model.j1)
        .positive("the thigh moment of inertia (about the hip)"),
    number!(Model, "J2", "kg m^2", "shank moment of inertia about the knee", model.j2)
        .positive("the shank moment of inertia (about the knee)"),
    number!(Model, "J3", "kg m^2", "foot moment of inertia about the ankle", model.j3)
        .positive("the foot moment of inertia (about the ankle)"),
    number!(Model, "l1", "m", "thigh length, hip to knee", model.l1).positive("the thigh length"),
    number!(Model, "l2", "m", "shank length, knee to ankle", model.l2).positive("the shank length"),
    number!(Model, "c1", "m", "hip to thigh centre of mass", model.c1)
        .non_negative("the distance from the hip to the thigh centre of mass"),
    number!(Model, "c2", "m", "knee to shank centre of mass", model.c2)
        .non_negative("the distance from the knee to the shank centre of mass"),
    number!(Model, "c3", "m", "ankle to foot centre of mass", model.c3)
        .non_negative("the distance from the ankle to the foot centre of mass"),
    number!(Model, "mT", "kg", "trunk mass", model.m_t).positive("the trunk mass"),
    number!(Model, "JT", "kg m^2", "trunk moment of inertia about the hip", model.j_t)
        .positive("the trunk moment of inertia (about the hip)"),
    number!(Model, "cT", "m", "hip to trunk centre of mass", model.c_t)
        .non_negative("the distance from the hip to the trunk centre of mass"),
    number!(Model, "g", "m/s^2", "gravity (not in the paper)", model.g).positive("gravity"),
    Param::new(Section::Model, "knee", "",
        "knee branch: \"forward\" (theta1 > theta2, the paper's) or \"backward\"", Slot::Choice(&KNEE)),
    number!(Gait, "s", "m", "step length (distance between footprints)", gait.s),
    number!(Gait, "s0", "m", "hip travel of the first (and of the last) step", gait.s0)
        .positive("the first-step hip travel").why(", so that T0 = 2 s0/v0 > 0"),
    number!(Gait, "s_d", "m", "hip travel in double support (T_d = s_d / v0)", gait.s_d)
        .positive("the double-support hip travel").why(", so that T_d = s_d/v0 > 0"),
    number!(Gait, "v0", "m/s", "steady walking speed (T_s = (s - s_d) / v0)", gait.v0)
        .positive("the walking speed").why("; every period is a distance over v0"),
    number!(Gait, "h0", "m", "hip height", gait.h0).positive("the hip height"),
    number!(Gait, "h_A", "m", "swing-ankle lift height", gait.h_a)
        .non_negative("the swing-ankle lift").why("; the ankle would go below the ground"),
    Param::new(Section::Gait, "steps", "", "number of steps K (single-support phases), at least 2",
        Slot::Steps).at_least(2, "a walk needs at least 2 steps (a start step and a stop step)"),
    Param::new(Section::Gait, "force_program", "",
        "double support: \"paper\" (Eq. 19) or \"zmp-blend\" (splits the ground wrench; spec/03 3.13)",
        Slot::Choice(&FORCE_PROGRAM)),
    Param::new(Section::Gait, "alpha", "",
        "zmp-blend: load-transfer blend, \"cosine\" or \"smoothstep\" (of s^alpha_power)",
        Slot::Choice(&ALPHA)),
    Param::new(Section::Gait, "alpha_power", "", "zmp-blend: p of the smoothstep's u = s^p, at least 1",
        Slot::Whole(|c| c.gait.force.alpha_power, |c| &mut c.gait.force.alpha_power))
        .at_least(1, "the smoothstep's power must be at least 1 (alpha' = 0 at both ends)"),
    number!(Gait, "landing_cop", "m", "zmp-blend: landing foot's CoP at touchdown, ahead of its ankle",
        gait.force.landing_cop),
    optional!(Gait, "liftoff_cop", "m",
        "zmp-blend: trailing foot's CoP at lift-off, ahead of its ankle (left out: constant CoP separation)",
        gait.force.liftoff_cop, "0.06"),
    derived!(Pose, "x_stance0", "m", "standing (L) ankle x at t = 0, relative to the hip",
        gait.x_stance0, |c| c.gait.pose().stance),
    derived!(Pose, "x_swing0", "m", "first swing (R) ankle x at t = 0, relative to the hip",
        gait.x_swing0, |c| c.gait.pose().swing),
    number!(Output, "dt", "s", "sampling interval of the CSV rows (t = i dt)", dt)
        .positive("the sampling interval"),
    optional!(Foot, "heel", "m", "ankle to heel (foot extent behind the ankle)", foot.heel, "0.05")
        .non_negative("a foot extent from the ankle"),
    optional!(Foot, "toe", "m", "ankle to toe (foot extent ahead of the ankle)", foot.toe, "0.15")
        .non_negative("a foot extent from the ankle"),
    number!(Ground, "mu", "", "Coulomb friction coefficient of sole on ground (static = kinetic)", ground.mu)
        .positive("the friction coefficient mu").why("; a ground without friction cannot carry a walk"),
    Param::new(Section::Plant, "contact", "",
        "standing feet: \"unilateral\" (heel/toe, ground only pushes, friction mu) or \"bilateral\" (glued)",
        Slot::Choice(&CONTACT)),
    number!(Feedback, "omega", "1/s", "program-error bandwidth: K_p = omega^2, K_c = 2 omega", feedback.omega)
        .non_negative("the feedback bandwidth omega"),
    number!(Feedback, "K_f", "", "proportional force gain (> -1; |K_f| < 1 when delayed)", feedback.k_f),
    number!(Feedback, "K_f0", "1/s", "integral force gain", feedback.k_f0)
        .non_negative("the integral force gain K_f0"),
    number!(Feedback, "force_delay", "", "lambda_b measured 0 (exact) or 1 control sample late", feedback.force_delay)
        .non_negative("the force-measurement delay")
        .bound(Bound::OneOf { values: &["0", "1"], message: "must be 0 (exact) or 1 (one sample delayed)" }),
    Param::new(Section::Feedback, "force_target", "",
        "double support: lambda_b held at \"program\" (Eq. 11) or \"wrench\" (zmp-blend's share of the commanded motion's wrench; spec/06 6.16)",
        Slot::Choice(&FORCE_TARGET)),
    // The offsets small enough that the start pose exists (spec/06 §6.11).
    number!(Perturbation, "hip_offset", "m", "hip x offset at t = 0", perturbation.hip_offset)
        .bound(Bound::AbsAtMost { limit: "0.1", what: "offset" }),
    number!(Perturbation, "trunk_offset", "deg", "trunk angle offset at t = 0 (+ leans forward)", perturbation.trunk_offset_deg)
        .bound(Bound::AbsAtMost { limit: "45", what: "offset" }),
    number!(Perturbation, "trunk_mass_scale", "", "plant trunk mass / the model's mT", perturbation.trunk_mass_scale)
        .positive("the plant's trunk mass scale")
        .bound(Bound::UpTo("10")),
    number!(Perturbation, "push_force", "N", "horizontal force on the trunk centre of mass", perturbation.push_force)
        .bound(Bound::AbsAtMost { limit: "10000", what: "force" }),
    derived!(Perturbation, "push_start", "s", "start of the push (left out: mid-walk)",
        perturbation.push_start, mid_walk)
        .bound(Bound::NotNegative),
    number!(Perturbation, "push_duration", "s", "duration of the push", perturbation.push_duration)
        .non_negative("the push duration"),
    // The noise bounds: on y the largest start offset (hip_offset); on dy/dt, through
    // K_c = 2 omega, the torque of 0.1 through K_p = omega^2 at the default omega = 20 /s
    // (omega/2 0.1); on lambda_b the push's bound.
    number!(Perturbation, "noise_y", "m or rad", "measurement noise on y, standard deviation", perturbation.noise_y)
        .non_negative("a noise standard deviation").bound(noise_bound!("0.1")),
    number!(Perturbation, "noise_yd", "m/s or rad/s", "measurement noise on dy/dt, standard deviation", perturbation.noise_yd)
        .non_negative("a noise standard deviation").bound(noise_bound!("1")),
    number!(Perturbation, "noise_lambda", "N or N m", "measurement noise on lambda_b, standard deviation", perturbation.noise_lambda)
        .non_negative("a noise standard deviation").bound(noise_bound!("10000")),
];

/// `[model] knee`.
static KNEE: Choice = Choice {
    name: |i| KneeBranch::ALL.get(i).map(|k| k.name()),
    get: |c| {
        KneeBranch::ALL
            .iter()
            .position(|k| *k == c.model.knee)
            .unwrap_or(0)
    },
    set: |c, i| c.model.knee = KneeBranch::ALL[i],
};

/// `[gait] force_program`.
static FORCE_PROGRAM: Choice = Choice {
    name: |i| ForceProgramKind::ALL.get(i).map(|k| k.name()),
    get: |c| {
        ForceProgramKind::ALL
            .iter()
            .position(|k| *k == c.gait.force.kind)
            .unwrap_or(0)
    },
    set: |c, i| c.gait.force.kind = ForceProgramKind::ALL[i],
};

/// `[feedback] force_target`.
static FORCE_TARGET: Choice = Choice {
    name: |i| ForceTarget::ALL.get(i).map(|k| k.name()),
    get: |c| {
        ForceTarget::ALL
            .iter()
            .position(|k| *k == c.feedback.force_target)
            .unwrap_or(0)
    },
    set: |c, i| c.feedback.force_target = ForceTarget::ALL[i],
};

/// `[plant] contact`.
static CONTACT: Choice = Choice {
    name: |i| ContactLaw::ALL.get(i).map(|k| k.name()),
    get: |c| {
        ContactLaw::ALL
            .iter()
            .position(|k| *k == c.plant.contact)
            .unwrap_or(0)
    },
    set: |c, i| c.plant.contact = ContactLaw::ALL[i],
};

/// `[gait] alpha`.
static ALPHA: Choice = Choice {
    name: |i| BlendShape::ALL.get(i).map(|k| k.name()),
    get: |c| {
        BlendShape::ALL
            .iter()
            .position(|k| *k == c.gait.force.alpha)
            .unwrap_or(0)
    },
    set: |c, i| c.gait.force.alpha = BlendShape::ALL[i],
};

/// The `[gait]` keys of the force program: not part of [`GaitSpec::entries`] (the motion's
/// keys), reported by [`crate::force_program::ForceProgramSpec::words`] instead.
pub const FORCE_PROGRAM_KEYS: [&str; 5] = [
    "force_program",
    "alpha",
    "alpha_power",
    "landing_cop",
    "liftoff_cop",
];

/// Mid-walk, t_end / 2, exactly (0 for a gait without a timeline: v0 = 0 is refused anyway).
fn mid_walk(c: &Config) -> Decimal {
    if *c.gait.v0.rational() == 0 {
        return Decimal::from_rational(rug::Rational::new());
    }
    let end = c.gait.end();
    Decimal::from_rational(end / 2u32)
}

/// The key spelled `key` exactly (keys are unique across sections).
pub fn param(key: &str) -> Option<&'static Param> {
    PARAMS.iter().find(|p| p.key == key)
}

impl Config {
    /// The decimal written or defaulted for `key` (`None` for a derived or optional key left
    /// out, and for `steps` and `knee`).
    pub fn number(&self, key: &str) -> Option<&Decimal> {
        param(key)?.number(self)
    }

    /// The value of `key` as it would be written in the file.
    pub fn value_text(&self, key: &str) -> Option<String> {
        param(key)?.value_text(self)
    }
}

/// The decimals in effect of the keys of `sections`, in table order, as (key, value).
fn entries(c: &Config, sections: &[Section]) -> Vec<(&'static str, Decimal)> {
    PARAMS
        .iter()
        .filter(|p| sections.contains(&p.section) && !FORCE_PROGRAM_KEYS.contains(&p.key))
        .filter_map(|p| p.effective(c).map(|d| (p.key, d)))
        .collect()
}

impl ModelSpec {
    /// (name, value) of the `[model]` decimals, in table order (fingerprints, messages).
    pub fn entries(&self) -> Vec<(&'static str, Decimal)> {
        let c = Config {
            model: self.clone(),
            ..Config::default()
        };
        entries(&c, &[Section::Model])
    }
}

impl GaitSpec {
    /// (name, value) of the `[gait]` decimals of the motion (not the force program's) and the
    /// start pose in effect, in table order.
    pub fn entries(&self) -> Vec<(&'static str, Decimal)> {
        let c = Config {
            gait: self.clone(),
            ..Config::default()
        };
        entries(&c, &[Section::Gait, Section::Pose])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_unique_and_every_section_is_known() {
        for (i, p) in PARAMS.iter().enumerate() {
            assert!(PARAMS[..i].iter().all(|q| q.key != p.key), "{p:?}");
            assert!(Section::ALL.contains(&p.section));
        }
    }

    #[test]
    fn every_key_reads_back_what_is_stored() {
        // A distinct value per key: an accessor pointing at another key's field fails.
        let mark = |i: usize| -> Decimal { format!("0.{}", i + 1).parse().unwrap() };
        let mut c = Config::default();
        for (i, p) in PARAMS.iter().enumerate() {
            match p.kind() {
                KeyKind::Integer | KeyKind::Choice => assert!(p.value_text(&c).is_some(), "{p:?}"),
                _ => p.set_number(&mut c, mark(i)),
            }
        }
        for (i, p) in PARAMS.iter().enumerate() {
            if !matches!(p.kind(), KeyKind::Integer | KeyKind::Choice) {
                assert_eq!(p.number(&c), Some(&mark(i)), "{p:?}");
                assert_eq!(p.effective(&c), Some(mark(i)), "{p:?}");
            }
        }
    }

    #[test]
    fn entries_follow_the_table() {
        let m = ModelSpec::default().entries();
        let keys: Vec<_> = m.iter().map(|(k, _)| *k).collect();
        assert_eq!(
            keys,
            [
                "m1", "m2", "m3", "J1", "J2", "J3", "l1", "l2", "c1", "c2", "c3", "mT", "JT", "cT",
                "g"
            ]
        );
        let g = GaitSpec::default().entries();
        let text: Vec<String> = g.iter().map(|(k, v)| format!("{k}={v}")).collect();
        // The golden fingerprints' gait line: the derived pose prints as the decimals it is.
        assert_eq!(
            text.join(" "),
            "s=0.25 s0=0.15 s_d=0.1 v0=0.5 h0=0.55 h_A=0.1 x_stance0=0.075 x_swing0=-0.175"
        );
    }
}
