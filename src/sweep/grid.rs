//! The axes of a sweep and the grid they span (spec/05 §5.3): `section.key=START:STOP:COUNT`
//! (COUNT equally spaced exact values from START to STOP) or `section.key=A,B,…` (a list),
//! for any key of the parameter table ([`crate::config::PARAMS`]).

use crate::config::{param, Config, KeyKind, Param, Slot, Source};
use crate::scalar::Decimal;
use rug::Rational;
use std::fmt;

/// The most values one axis may have (a range's COUNT).
pub const MAX_COUNT: u64 = 1_000_000;

/// The most points a sweep may have (the product of its axes' counts): 10⁷ points at the
/// measured 6.4–9 ms of CPU each (notes/README-sweep.md) are 9–13 hours on two cores, a
/// cluster's job.
pub const MAX_POINTS: u64 = 10_000_000;

/// Why an axis or a value is refused (the message names the key; the front end says where
/// it was written).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AxisError(pub String);

impl fmt::Display for AxisError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for AxisError {}

/// One value of a key.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Value {
    /// An exact decimal (a number key).
    Number(Decimal),
    /// A whole number (`steps`, `alpha_power`).
    Whole(u32),
    /// The index of a spelling (`force_program`, `alpha`, `knee`).
    Choice(usize),
}

/// One varied key and its values.
#[derive(Clone, Debug)]
pub struct Axis {
    /// The key.
    pub param: &'static Param,
    /// `section.key`, as the column is named.
    pub name: String,
    values: Values,
}

#[derive(Clone, Debug)]
enum Values {
    /// START + i (STOP − START)/(COUNT − 1), exactly, i < COUNT.
    Range {
        start: Rational,
        step: Rational,
        count: u64,
        whole: bool,
    },
    List(Vec<Value>),
}

impl Axis {
    /// How many values.
    pub fn count(&self) -> u64 {
        match &self.values {
            Values::Range { count, .. } => *count,
            Values::List(v) => v.len() as u64,
        }
    }

    /// The value of index `i` (< [`Axis::count`]).
    pub fn value(&self, i: u64) -> Value {
        match &self.values {
            Values::Range {
                start, step, whole, ..
            } => {
                let v = start + Rational::from(step * i);
                if *whole {
                    Value::Whole(v.numer().to_u32().expect("checked to fit"))
                } else {
                    Value::Number(Decimal::from_rational(v))
                }
            }
            Values::List(v) => v[i as usize].clone(),
        }
    }

    /// The text of a value as the CSV shows it (the decimal's exact text, `p/q` when it has
    /// none; the whole number; the spelling).
    pub fn text(&self, v: &Value) -> String {
        value_text(self.param, v)
    }
}

/// The text of `v`, a value of `p`, as the CSV shows it.
pub fn value_text(p: &Param, v: &Value) -> String {
    match (v, p.slot) {
        (Value::Number(d), _) => d.text().to_string(),
        (Value::Whole(n), _) => n.to_string(),
        (Value::Choice(i), Slot::Choice(c)) => (c.name)(*i).unwrap_or("?").to_string(),
        (Value::Choice(i), _) => i.to_string(),
    }
}

/// The key named `section.key`.
fn key_of(name: &str) -> Result<&'static Param, AxisError> {
    let Some((section, key)) = name.split_once('.') else {
        let hint = param(name)
            .map(|p| format!("; did you mean `{}.{}`?", p.section, p.key))
            .unwrap_or_default();
        return Err(AxisError(format!(
            "`{name}`: name the key as section.key (e.g. gait.v0){hint}"
        )));
    };
    match param(key) {
        Some(p) if p.section.name() == section => Ok(p),
        Some(p) => Err(AxisError(format!(
            "`{name}`: {key} is a key of [{}], not of [{section}]; did you mean `{}.{key}`?",
            p.section, p.section
        ))),
        None => Err(AxisError(format!(
            "`{name}`: no key {key} in the parameter table (the default configuration file lists them)"
        ))),
    }
}

/// A whole number of `p` from `text`.
fn whole_number(p: &Param, name: &str, text: &str) -> Result<u32, AxisError> {
    text.trim()
        .parse::<u32>()
        .map_err(|_| AxisError(format!("{name} = `{text}`: {} takes a whole number", p.key)))
}

/// One value of the key `name` (`section.key`) from its text: a decimal (or an exact
/// fraction `p/q`), a whole number, or one of the key's spellings.
pub fn parse_value(name: &str, text: &str) -> Result<(&'static Param, Value), AxisError> {
    let p = key_of(name)?;
    Ok((p, value_of(p, name, text)?))
}

fn value_of(p: &'static Param, name: &str, text: &str) -> Result<Value, AxisError> {
    match p.kind() {
        KeyKind::Integer => Ok(Value::Whole(whole_number(p, name, text)?)),
        KeyKind::Choice => {
            let Slot::Choice(c) = p.slot else {
                unreachable!("a choice key")
            };
            c.index(text.trim().trim_matches('"'))
                .map(Value::Choice)
                .ok_or_else(|| {
                    AxisError(format!(
                        "{name} = `{text}`: unknown choice; {} is {}",
                        p.key,
                        c.listed()
                    ))
                })
        }
        _ => number(name, text).map(Value::Number),
    }
}

/// A decimal, or an exact fraction `p/q` (the text a range point of a non-decimal step has).
fn number(name: &str, text: &str) -> Result<Decimal, AxisError> {
    if let Some((n, d)) = text.split_once('/') {
        let (n, d) = (
            n.trim().parse::<rug::Integer>(),
            d.trim().parse::<rug::Integer>(),
        );
        if let (Ok(n), Ok(d)) = (n, d) {
            if d != 0 {
                return Ok(Decimal::from_rational(Rational::from((n, d))));
            }
        }
    }
    text.parse::<Decimal>()
        .map_err(|e| AxisError(format!("{name} = `{text}`: {e}")))
}

/// The axis `section.key=START:STOP:COUNT` or `section.key=A,B,…`.
pub fn parse_axis(text: &str) -> Result<Axis, AxisError> {
    let Some((name, spec)) = text.split_once('=') else {
        return Err(AxisError(format!(
            "`{text}`: write KEY=START:STOP:COUNT or KEY=A,B,… (e.g. gait.v0=0.3:0.8:11)"
        )));
    };
    let name = name.trim();
    let p = key_of(name)?;
    let values = if spec.contains(':') {
        range(p, name, spec)?
    } else {
        let list = spec
            .split(',')
            .map(|v| value_of(p, name, v))
            .collect::<Result<Vec<_>, _>>()?;
        Values::List(list)
    };
    Ok(Axis {
        param: p,
        name: name.to_string(),
        values,
    })
}

fn range(p: &'static Param, name: &str, spec: &str) -> Result<Values, AxisError> {
    let parts: Vec<&str> = spec.split(':').collect();
    let [start, stop, count] = parts[..] else {
        return Err(AxisError(format!(
            "{name}={spec}: a range is START:STOP:COUNT (three fields, {} given)",
            parts.len()
        )));
    };
    let whole = match p.kind() {
        KeyKind::Choice => {
            let Slot::Choice(c) = p.slot else {
                unreachable!("a choice key")
            };
            return Err(AxisError(format!(
                "{name}={spec}: {} is not a number and takes no range; list its values \
                 instead ({name}={})",
                p.key,
                c.names().collect::<Vec<_>>().join(",")
            )));
        }
        KeyKind::Integer => true,
        _ => false,
    };
    let count: u64 = count.trim().parse().map_err(|_| {
        AxisError(format!(
            "{name}={spec}: COUNT `{count}` is not a whole number"
        ))
    })?;
    if count == 0 {
        return Err(AxisError(format!(
            "{name}={spec}: COUNT must be at least 1"
        )));
    }
    if count > MAX_COUNT {
        return Err(AxisError(format!(
            "{name}={spec}: COUNT {count} is over the limit of {MAX_COUNT} values per key"
        )));
    }
    let at = |t: &str| -> Result<Rational, AxisError> {
        if whole {
            Ok(Rational::from(whole_number(p, name, t)?))
        } else {
            Ok(number(name, t)?.rational().clone())
        }
    };
    let (start, stop) = (at(start)?, at(stop)?);
    if stop < start {
        return Err(AxisError(format!(
            "{name}={spec}: STOP is below START; write the range from the smaller value"
        )));
    }
    if count == 1 && stop != start {
        return Err(AxisError(format!(
            "{name}={spec}: one value (COUNT 1) needs STOP = START"
        )));
    }
    let step = if count == 1 {
        Rational::new()
    } else {
        Rational::from(&stop - &start) / (count - 1)
    };
    if whole && *step.denom() != 1 {
        return Err(AxisError(format!(
            "{name}={spec}: {} is a whole number, and COUNT {count} values from START to STOP \
             are not whole",
            p.key
        )));
    }
    Ok(Values::Range {
        start,
        step,
        count,
        whole,
    })
}

/// The points of a sweep: every combination of the axes' values, the first axis varying
/// slowest (nested loops in the order the axes are given).
#[derive(Clone, Debug)]
pub struct Grid {
    /// The axes, in order.
    pub axes: Vec<Axis>,
}

impl Grid {
    /// The grid of `axes`; refused when it has more than [`MAX_POINTS`] points, or a key
    /// twice.
    pub fn new(axes: Vec<Axis>) -> Result<Grid, AxisError> {
        for (i, a) in axes.iter().enumerate() {
            if axes[..i].iter().any(|b| b.param.key == a.param.key) {
                return Err(AxisError(format!("{} is varied twice", a.name)));
            }
        }
        let mut n: u64 = 1;
        for a in &axes {
            n = n.saturating_mul(a.count());
        }
        if n > MAX_POINTS {
            return Err(AxisError(format!(
                "the grid has {n} points, over the limit of {MAX_POINTS}; split it into \
                 smaller sweeps or run it on a cluster (README \"Sweeps on a cluster\")"
            )));
        }
        Ok(Grid { axes })
    }

    /// How many points.
    pub fn len(&self) -> u64 {
        self.axes.iter().map(Axis::count).product()
    }

    /// Whether the grid has no point (never: every axis has a value).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The values of point `i` (< [`Grid::len`]), one per axis.
    pub fn point(&self, mut i: u64) -> Vec<Value> {
        let mut out = vec![Value::Whole(0); self.axes.len()];
        for (k, a) in self.axes.iter().enumerate().rev() {
            let n = a.count();
            out[k] = a.value(i % n);
            i /= n;
        }
        out
    }

    /// The texts of point `i`'s values.
    pub fn texts(&self, i: u64) -> Vec<String> {
        let values = self.point(i);
        self.axes
            .iter()
            .zip(&values)
            .map(|(a, v)| a.text(v))
            .collect()
    }
}

/// `config` with `value` stored for `p`, set from `source`.
pub(super) fn assign(config: &mut Config, p: &'static Param, value: &Value, source: &Source) {
    match (value, p.slot) {
        (Value::Number(d), _) => p.set_number(config, d.clone()),
        (Value::Whole(n), Slot::Steps) => config.gait.steps = *n,
        (Value::Whole(n), Slot::Whole(_, set)) => *set(config) = *n,
        (Value::Choice(i), Slot::Choice(c)) => (c.set)(config, *i),
        _ => unreachable!("a value of the key's own kind"),
    }
    config.sources.set(p.key, source.clone());
}
