//! Stage 1 of validation (spec/05-validation-and-feasibility.md §5.1): every number on its own,
//! by the rule declared with its key in the parameter table, and the relations between keys,
//! a short list of named rules. All exact (rational comparisons of the decimals as written).

use super::Scope;
use crate::config::{Bound, Config, Param, Rule, Section, PARAMS};
use crate::scalar::Decimal;
use rug::Rational;
use std::fmt;

/// Largest magnitude of any number (SI units): beyond it f64 products overflow or lose all
/// meaning in the equations.
pub const MAX_MAGNITUDE: i64 = 1_000_000_000_000;

/// Smallest magnitude of a non-zero number (SI units), 1/[`MAX_MAGNITUDE`].
pub const MIN_MAGNITUDE_RECIPROCAL: i64 = MAX_MAGNITUDE;

/// A rule between several keys: its name and the check (a message when it does not hold).
/// A rule whose inputs already broke their own sign rule stays silent (one message per
/// mistake).
pub struct Relation {
    /// The relation's name.
    pub name: &'static str,
    /// The section whose messages it follows.
    pub section: Section,
    /// The message if `Config` breaks the relation.
    pub check: fn(&Config) -> Option<String>,
}

/// The relations between keys.
pub const RELATIONS: &[Relation] = &[
    Relation {
        name: "J1 >= m1 c1^2",
        section: Section::Model,
        check: |c| {
            let m = &c.model;
            steiner(
                c,
                "thigh",
                "the hip",
                ("m1", &m.m1),
                ("J1", &m.j1),
                ("c1", &m.c1),
            )
        },
    },
    Relation {
        name: "J2 >= m2 c2^2",
        section: Section::Model,
        check: |c| {
            let m = &c.model;
            steiner(
                c,
                "shank",
                "the knee",
                ("m2", &m.m2),
                ("J2", &m.j2),
                ("c2", &m.c2),
            )
        },
    },
    Relation {
        name: "J3 >= m3 c3^2",
        section: Section::Model,
        check: |c| {
            let m = &c.model;
            steiner(
                c,
                "foot",
                "the ankle",
                ("m3", &m.m3),
                ("J3", &m.j3),
                ("c3", &m.c3),
            )
        },
    },
    Relation {
        name: "JT >= mT cT^2",
        section: Section::Model,
        check: |c| {
            let m = &c.model;
            steiner(
                c,
                "trunk",
                "the hip",
                ("mT", &m.m_t),
                ("JT", &m.j_t),
                ("cT", &m.c_t),
            )
        },
    },
    Relation {
        name: "c1 <= l1",
        section: Section::Model,
        check: |c| on_link(c, "thigh", ("c1", &c.model.c1), ("l1", &c.model.l1)),
    },
    Relation {
        name: "c2 <= l2",
        section: Section::Model,
        check: |c| on_link(c, "shank", ("c2", &c.model.c2), ("l2", &c.model.l2)),
    },
    Relation {
        name: "s > s_d",
        section: Section::Gait,
        check: |c| {
            let g = &c.gait;
            (g.s.rational() <= g.s_d.rational()).then(|| {
                format!(
                    "{}: the step length must exceed s_d = {} {}, so that T_s = (s - s_d)/v0 > 0",
                    c.sources.describe("s", &g.s),
                    g.s_d,
                    c.sources.origin("s_d")
                )
            })
        },
    },
    Relation {
        name: "x_stance0 - x_swing0 = s",
        section: Section::Pose,
        check: even_footprints,
    },
];

fn positive(d: &Decimal) -> bool {
    *d.rational() > 0
}

fn non_negative(d: &Decimal) -> bool {
    *d.rational() >= 0
}

/// J ≥ m c²: J is about the proximal joint, so by Steiner J − m c² is the inertia about the
/// centre of mass, which must not be negative (equality, a point mass, is accepted).
fn steiner(
    c: &Config,
    link: &str,
    joint: &str,
    (mk, m): (&str, &Decimal),
    (jk, j): (&str, &Decimal),
    (ck, cc): (&str, &Decimal),
) -> Option<String> {
    if !(positive(m) && positive(j) && non_negative(cc)) {
        return None;
    }
    let mc2 = Rational::from(m.rational() * cc.rational()) * cc.rational();
    (*j.rational() < mc2).then(|| {
        format!(
            "{}: the {link} moment of inertia about {joint} must be at least {mk}*{ck}^2 = {} kg m^2 \
             ({mk} = {m} {}, {ck} = {cc} {}); less would be a negative inertia about the centre of mass",
            c.sources.describe(jk, j),
            Decimal::from_rational(mc2.clone()),
            c.sources.origin(mk),
            c.sources.origin(ck),
        )
    })
}

/// c ≤ l: the centre of mass on the link (c ≥ 0 is the key's own rule).
fn on_link(
    c: &Config,
    link: &str,
    (ck, cc): (&str, &Decimal),
    (lk, l): (&str, &Decimal),
) -> Option<String> {
    (positive(l) && non_negative(cc) && cc.rational() > l.rational()).then(|| {
        format!(
            "{}: the {link} centre of mass lies beyond the end of the link ({lk} = {l} {}); \
             it must satisfy 0 <= {ck} <= {lk}",
            c.sources.describe(ck, cc),
            c.sources.origin(lk)
        )
    })
}

/// Footprints s apart (spec/02-program-of-motion.md §2.7): each swing moves an ankle by 2s, so
/// the footprints alternate x_stance0 − x_swing0 and 2s − (x_stance0 − x_swing0) apart; only
/// x_stance0 − x_swing0 = s gives the gait of the paper. Only a pose with both keys written can
/// break it (a key left out is derived to keep it).
fn even_footprints(c: &Config) -> Option<String> {
    let g = &c.gait;
    let pose = g.pose();
    let gap = Rational::from(pose.stance.rational() - pose.swing.rational());
    if gap == *g.s.rational() {
        return None;
    }
    let other = Rational::from(2 * g.s.rational()) - &gap;
    let should = Decimal::from_rational(Rational::from(pose.stance.rational() - g.s.rational()));
    Some(format!(
        "{} and {}: the footprints would alternate {} and {} m apart; the start pose must have \
         x_stance0 - x_swing0 = s = {} {} so that they are s apart: leave [pose] out to derive it \
         from the gait, or set x_swing0 = {should}",
        c.sources.describe("x_stance0", &pose.stance),
        c.sources.describe("x_swing0", &pose.swing),
        Decimal::from_rational(gap),
        Decimal::from_rational(other),
        g.s,
        c.sources.origin("s"),
    ))
}

/// Stage 1 for every section: see [`check_parameters_of`].
pub fn check_parameters(c: &Config) -> Vec<String> {
    check_parameters_of(c, Scope::ALL)
}

/// Names a key where it was set, with its value (`my.toml:4: K_f = -0.99`).
pub type Describe<'a> = &'a dyn Fn(&str, &dyn fmt::Display) -> String;

/// Stage 1 for the sections `scope` reads: every parameter on its own and the relations
/// between them, exactly; the messages of each section in table order, then its relations,
/// then its keys' bounds ([`Bound`]), then for `[feedback]` the relation of `K_f` to
/// `force_delay` (`GainSpec::problems`), all of them.
pub fn check_parameters_of(c: &Config, scope: Scope) -> Vec<String> {
    let out = check_magnitudes(c, scope);
    if !out.is_empty() {
        // Relations between out-of-range numbers would only repeat the same problem.
        return out;
    }
    let mut out = Vec::new();
    let describe = |key: &str, value: &dyn fmt::Display| c.sources.describe(key, value);
    for section in Section::ALL.into_iter().filter(|s| scope.reads(*s)) {
        for p in section.params() {
            if let Some(m) = rule_problem(c, p, &describe) {
                out.push(m);
            }
        }
        out.extend(
            RELATIONS
                .iter()
                .filter(|r| r.section == section)
                .filter_map(|r| (r.check)(c)),
        );
        out.extend(bound_problems(c, section, &describe));
        if section == Section::Feedback {
            out.extend(c.feedback.problems(&|k: &str, v: &Decimal| describe(k, v)));
        }
    }
    out
}

/// The rules, then the bounds, of the keys of `section` (table order) in `c`, each key named
/// by `describe`: the checks of values set in code rather than read from a file (a closed
/// loop's gains and perturbation).
pub fn section_problems(c: &Config, section: Section, describe: Describe<'_>) -> Vec<String> {
    let mut out: Vec<String> = section
        .params()
        .filter_map(|p| rule_problem(c, p, describe))
        .collect();
    out.extend(bound_problems(c, section, describe));
    out
}

/// The messages of the bounds of `section`'s keys whose own rule holds, in table order.
fn bound_problems(c: &Config, section: Section, describe: Describe<'_>) -> Vec<String> {
    section
        .params()
        .filter(|p| rule_problem(c, p, describe).is_none())
        .filter_map(|p| bound_problem(p, p.number(c)?, describe))
        .collect()
}

/// The message of `p`'s bound, if `d` breaks it.
fn bound_problem(p: &Param, d: &Decimal, describe: Describe<'_>) -> Option<String> {
    let q = |text: &str| {
        text.parse::<Decimal>()
            .expect("a table literal")
            .rational()
            .clone()
    };
    let v = d.rational();
    let named = describe(p.key, d);
    match p.bound {
        Bound::None => None,
        Bound::AbsAtMost { limit, what } => (Rational::from(v.abs_ref()) > q(limit))
            .then(|| format!("{named} {u}: |{what}| must be ≤ {limit} {u}", u = p.unit)),
        Bound::AtMost { limit, what, why } => {
            (*v > q(limit)).then(|| format!("{named}: {what} must be ≤ {limit}{why}"))
        }
        Bound::UpTo(limit) => (*v > q(limit)).then(|| format!("{named}: must be in (0, {limit}]")),
        Bound::NotNegative => (*v < 0).then(|| format!("{named} {}: must be ≥ 0", p.unit)),
        Bound::OneOf { values, message } => {
            (!values.iter().any(|x| *v == q(x))).then(|| format!("{named}: {message}"))
        }
    }
}

/// The message of `p`'s own rule, if its value breaks it, the key named by `describe`.
fn rule_problem(c: &Config, p: &Param, describe: Describe<'_>) -> Option<String> {
    let unit = |u: &str| {
        if u.is_empty() {
            String::new()
        } else {
            format!(" ({u})")
        }
    };
    match p.rule {
        Rule::Free => None,
        Rule::AtLeast(n, message) => {
            let v = p.whole(c)?;
            (v < n).then(|| format!("{}: {message}", describe(p.key, &v)))
        }
        Rule::Positive(what) => {
            let d = p.number(c)?;
            (!positive(d)).then(|| {
                format!(
                    "{}: {what} must be positive{}{}",
                    describe(p.key, d),
                    unit(p.unit),
                    p.why
                )
            })
        }
        Rule::NonNegative(what) => {
            let d = p.number(c)?;
            (!non_negative(d)).then(|| {
                format!(
                    "{}: {what} must not be negative{}{}",
                    describe(p.key, d),
                    unit(p.unit),
                    p.why
                )
            })
        }
    }
}

/// Every number written or defaulted is 0 or of magnitude in [1e-12, 1e12] (SI), so that f64
/// can carry it through the equations.
fn check_magnitudes(c: &Config, scope: Scope) -> Vec<String> {
    let big = Rational::from(MAX_MAGNITUDE);
    let small = Rational::from((1, MIN_MAGNITUDE_RECIPROCAL));
    PARAMS
        .iter()
        .filter(|p| scope.reads(p.section))
        .filter_map(|p| {
            let d = p.number(c)?;
            let a = Rational::from(d.rational().abs_ref());
            (a > big || (a != 0 && a < small)).then(|| {
                format!(
                    "{}: out of the supported range (a magnitude from 1e-12 to 1e12 in SI units, or 0)",
                    c.sources.describe(p.key, d)
                )
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relation_names_are_unique_and_the_defaults_satisfy_every_rule() {
        for (i, r) in RELATIONS.iter().enumerate() {
            assert!(
                RELATIONS[..i].iter().all(|q| q.name != r.name),
                "{}",
                r.name
            );
        }
        assert_eq!(check_parameters(&Config::default()), Vec::<String>::new());
    }

    /// The table's bounds word their messages as `simulate` always printed them, and a key
    /// that breaks its own sign rule is not held to its bound too (one message per mistake).
    #[test]
    fn the_bounds_of_the_table_word_each_message() {
        let mut c = Config::default();
        let d = |s: &str| s.parse::<Decimal>().unwrap();
        c.perturbation.hip_offset = d("-0.2");
        c.perturbation.trunk_mass_scale = d("11");
        c.perturbation.push_start = Some(d("-1"));
        c.perturbation.noise_lambda = d("10001");
        c.feedback.force_delay = d("0.5");
        let plain = |k: &str, v: &dyn fmt::Display| format!("{k} = {v}");
        assert_eq!(
            section_problems(&c, Section::Perturbation, &plain),
            [
                "hip_offset = -0.2 m: |offset| must be ≤ 0.1 m",
                "trunk_mass_scale = 11: must be in (0, 10]",
                "push_start = -1 s: must be ≥ 0",
                "noise_lambda = 10001: a noise standard deviation must be ≤ 10000 (the bound of \
                 spec/06 §6.11)",
            ]
        );
        assert_eq!(
            section_problems(&c, Section::Feedback, &plain),
            ["force_delay = 0.5: must be 0 (exact) or 1 (one sample delayed)"]
        );
        c.feedback.force_delay = d("-1");
        assert_eq!(
            section_problems(&c, Section::Feedback, &plain),
            ["force_delay = -1: the force-measurement delay must not be negative"]
        );
    }
}
