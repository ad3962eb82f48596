//! Model, gait and output settings from a TOML file (`impactless walk --config FILE`).
//!
//! Every number is kept as the exact decimal text written in the file: the loader takes the
//! value's source span (via `toml_edit`'s span-preserving parser), so `m1 = 5.3` reaches the
//! model as the decimal `"5.3"` = 53/10 and never passes through the nearest binary double.
//! Errors name the file, the line and the key, and all of them are reported, not only the
//! first.
//!
//! ## Layout
//!
//! | section | keys |
//! |---|---|
//! | `[model]` | `m1 m2 m3 J1 J2 J3 l1 l2 c1 c2 c3 mT JT cT g knee` |
//! | `[gait]` | `s s0 s_d v0 h0 h_A steps` |
//! | `[pose]` | `x_stance0 x_swing0` |
//! | `[output]` | `dt` |
//! | `[foot]` | `heel toe` (optional; feasibility diagnostics only) |
//! | `[feedback]` | reserved for the feedback gains of Eq. (11); takes no keys yet |
//!
//! Every key is optional: a key left out keeps its default ([`default_toml`] prints them
//! all, commented, with units). Numbers may be TOML integers or floats (underscores allowed);
//! `nan` and `inf` are rejected. `steps` is an integer, `knee` the string `"forward"` or
//! `"backward"`. Physical plausibility (positive masses, reach, …) is checked afterwards by
//! [`crate::validation`].

use crate::model::{KneeBranch, ModelSpec};
use crate::program::GaitSpec;
use crate::scalar::Decimal;
use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;
use toml_edit::{ImDocument, Item, TableLike, Value};

mod input;
pub use input::{walk_input, walk_input_checked, InputOptions, Precision, WalkInput, MAX_ROWS};

/// Largest configuration file read (a resource limit; real files are a few kB).
pub const MAX_FILE_BYTES: u64 = 1 << 20;

/// The default sampling interval, s.
pub const DEFAULT_DT: &str = "0.01";

/// What a key holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KeyKind {
    /// An exact decimal number.
    Number,
    /// An exact decimal number that may be left out entirely (no default).
    OptionalNumber,
    /// A whole number (`steps`).
    Integer,
    /// `"forward"` or `"backward"` (`knee`).
    Knee,
}

/// One configurable key: where it lives, what it holds, and its documentation.
#[derive(Clone, Copy, Debug)]
pub struct KeyDoc {
    pub section: &'static str,
    pub key: &'static str,
    pub kind: KeyKind,
    /// SI unit (empty for dimensionless).
    pub unit: &'static str,
    /// One-line description.
    pub doc: &'static str,
}

const fn key(
    section: &'static str,
    key: &'static str,
    kind: KeyKind,
    unit: &'static str,
    doc: &'static str,
) -> KeyDoc {
    KeyDoc {
        section,
        key,
        kind,
        unit,
        doc,
    }
}

use KeyKind::{Integer, Knee, Number, OptionalNumber};

/// Every key of the file, in the order of [`default_toml`].
pub const KEYS: &[KeyDoc] = &[
    key("model", "m1", Number, "kg", "thigh mass"),
    key("model", "m2", Number, "kg", "shank mass"),
    key("model", "m3", Number, "kg", "foot mass"),
    key(
        "model",
        "J1",
        Number,
        "kg m^2",
        "thigh moment of inertia about the hip",
    ),
    key(
        "model",
        "J2",
        Number,
        "kg m^2",
        "shank moment of inertia about the knee",
    ),
    key(
        "model",
        "J3",
        Number,
        "kg m^2",
        "foot moment of inertia about the ankle",
    ),
    key("model", "l1", Number, "m", "thigh length, hip to knee"),
    key("model", "l2", Number, "m", "shank length, knee to ankle"),
    key("model", "c1", Number, "m", "hip to thigh centre of mass"),
    key("model", "c2", Number, "m", "knee to shank centre of mass"),
    key("model", "c3", Number, "m", "ankle to foot centre of mass"),
    key("model", "mT", Number, "kg", "trunk mass"),
    key(
        "model",
        "JT",
        Number,
        "kg m^2",
        "trunk moment of inertia about the hip",
    ),
    key("model", "cT", Number, "m", "hip to trunk centre of mass"),
    key("model", "g", Number, "m/s^2", "gravity (not in the paper)"),
    key(
        "model",
        "knee",
        Knee,
        "",
        "knee branch: \"forward\" (theta1 > theta2, the paper's) or \"backward\"",
    ),
    key(
        "gait",
        "s",
        Number,
        "m",
        "step length (distance between footprints)",
    ),
    key(
        "gait",
        "s0",
        Number,
        "m",
        "hip travel of the first (and of the last) step",
    ),
    key(
        "gait",
        "s_d",
        Number,
        "m",
        "hip travel in double support (T_d = s_d / v0)",
    ),
    key(
        "gait",
        "v0",
        Number,
        "m/s",
        "steady walking speed (T_s = (s - s_d) / v0)",
    ),
    key("gait", "h0", Number, "m", "hip height"),
    key("gait", "h_A", Number, "m", "swing-ankle lift height"),
    key(
        "gait",
        "steps",
        Integer,
        "",
        "number of steps K (single-support phases), at least 2",
    ),
    key(
        "pose",
        "x_stance0",
        Number,
        "m",
        "standing (L) ankle x at t = 0, relative to the hip",
    ),
    key(
        "pose",
        "x_swing0",
        Number,
        "m",
        "first swing (R) ankle x at t = 0, relative to the hip",
    ),
    key(
        "output",
        "dt",
        Number,
        "s",
        "sampling interval of the CSV rows (t = i dt)",
    ),
    key(
        "foot",
        "heel",
        OptionalNumber,
        "m",
        "ankle to heel (foot extent behind the ankle)",
    ),
    key(
        "foot",
        "toe",
        OptionalNumber,
        "m",
        "ankle to toe (foot extent ahead of the ankle)",
    ),
];

/// Sections of the file, in order, with a one-line description.
pub const SECTIONS: &[(&str, &str)] = &[
    ("model", "the seven-link biped (Table 1 of the paper)"),
    ("gait", "the program of motion (Sec. 4 of the paper)"),
    (
        "pose",
        "the start pose: both feet on the ground, the whole weight on L",
    ),
    ("output", "sampling of the walk"),
    ("foot", "foot extent, for the feasibility diagnostics only"),
    (
        "feedback",
        "reserved for the feedback gains of Eq. (11); no keys yet",
    ),
];

/// The documentation of `key` (exact spelling), if it is a key of the file.
pub fn key_doc(key: &str) -> Option<&'static KeyDoc> {
    KEYS.iter().find(|k| k.key == key)
}

/// Where a setting came from (for messages that point at the mistake).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Source {
    /// The compiled-in default.
    Default,
    /// A line of a configuration file.
    File { path: String, line: usize },
    /// A command-line flag, e.g. `--dt`.
    Flag(&'static str),
}

/// The source of every setting that does not have its default.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Sources {
    map: BTreeMap<&'static str, Source>,
}

impl Sources {
    /// Records where `key` was set.
    pub fn set(&mut self, key: &'static str, source: Source) {
        self.map.insert(key, source);
    }
    /// Where `key` was set ([`Source::Default`] if nowhere).
    pub fn get(&self, key: &str) -> &Source {
        self.map.get(key).unwrap_or(&Source::Default)
    }
    /// `key = value` with its origin, for messages: `my.toml:4: m1 = -5.3`,
    /// `--dt 0`, or `c1 = 0.07 (default)`.
    pub fn describe(&self, key: &str, value: &dyn fmt::Display) -> String {
        match self.get(key) {
            Source::Default => format!("{key} = {value} (default)"),
            Source::File { path, line } => format!("{path}:{line}: {key} = {value}"),
            Source::Flag(flag) => format!("{flag} {value}"),
        }
    }
    /// Where `key` came from, in parentheses for secondary mentions: `(my.toml:8)`,
    /// `(--steps)`, `(default)`.
    pub fn origin(&self, key: &str) -> String {
        match self.get(key) {
            Source::Default => "(default)".into(),
            Source::File { path, line } => format!("({path}:{line})"),
            Source::Flag(flag) => format!("({flag})"),
        }
    }
}

/// Everything a walk is computed from.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    pub model: ModelSpec,
    pub gait: GaitSpec,
    /// Sampling interval, s.
    pub dt: Decimal,
    pub sources: Sources,
}

impl Default for Config {
    /// Table 1, the paper's gait, K = 6, dt = 0.01 s.
    fn default() -> Self {
        Config {
            model: ModelSpec::default(),
            gait: GaitSpec::default(),
            dt: DEFAULT_DT.parse().expect("literal"),
            sources: Sources::default(),
        }
    }
}

impl Config {
    /// The decimal behind a [`KeyKind::Number`] key.
    pub fn number(&self, key: &str) -> Option<&Decimal> {
        let (m, g) = (&self.model, &self.gait);
        Some(match key {
            "m1" => &m.m1,
            "m2" => &m.m2,
            "m3" => &m.m3,
            "J1" => &m.j1,
            "J2" => &m.j2,
            "J3" => &m.j3,
            "l1" => &m.l1,
            "l2" => &m.l2,
            "c1" => &m.c1,
            "c2" => &m.c2,
            "c3" => &m.c3,
            "mT" => &m.m_t,
            "JT" => &m.j_t,
            "cT" => &m.c_t,
            "g" => &m.g,
            "s" => &g.s,
            "s0" => &g.s0,
            "s_d" => &g.s_d,
            "v0" => &g.v0,
            "h0" => &g.h0,
            "h_A" => &g.h_a,
            "x_stance0" => &g.x_stance0,
            "x_swing0" => &g.x_swing0,
            "dt" => &self.dt,
            "heel" => return m.heel.as_ref(),
            "toe" => return m.toe.as_ref(),
            _ => return None,
        })
    }

    fn number_mut(&mut self, key: &str) -> Option<&mut Decimal> {
        let (m, g) = (&mut self.model, &mut self.gait);
        Some(match key {
            "m1" => &mut m.m1,
            "m2" => &mut m.m2,
            "m3" => &mut m.m3,
            "J1" => &mut m.j1,
            "J2" => &mut m.j2,
            "J3" => &mut m.j3,
            "l1" => &mut m.l1,
            "l2" => &mut m.l2,
            "c1" => &mut m.c1,
            "c2" => &mut m.c2,
            "c3" => &mut m.c3,
            "mT" => &mut m.m_t,
            "JT" => &mut m.j_t,
            "cT" => &mut m.c_t,
            "g" => &mut m.g,
            "s" => &mut g.s,
            "s0" => &mut g.s0,
            "s_d" => &mut g.s_d,
            "v0" => &mut g.v0,
            "h0" => &mut g.h0,
            "h_A" => &mut g.h_a,
            "x_stance0" => &mut g.x_stance0,
            "x_swing0" => &mut g.x_swing0,
            "dt" => &mut self.dt,
            _ => return None,
        })
    }

    /// The value of `key` as it would be written in the file (`None` for an optional key
    /// that is not set).
    pub fn value_text(&self, key: &str) -> Option<String> {
        match key {
            "steps" => Some(self.gait.steps.to_string()),
            "knee" => Some(format!("\"{}\"", self.model.knee.name())),
            _ => self.number(key).map(|d| d.text().to_string()),
        }
    }

    /// Sets the number of steps from a command-line flag.
    pub fn set_steps(&mut self, steps: u32, flag: &'static str) {
        self.gait.steps = steps;
        self.sources.set("steps", Source::Flag(flag));
    }

    /// Sets the sampling interval from a command-line flag.
    pub fn set_dt(&mut self, dt: Decimal, flag: &'static str) {
        self.dt = dt;
        self.sources.set("dt", Source::Flag(flag));
    }
}

/// A problem with the configuration file: where, which key, what.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ConfigError {
    /// File name as given by the user.
    pub path: String,
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// The key (or section) concerned, when known.
    pub key: Option<String>,
    pub message: String,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        write!(f, ": ")?;
        if let Some(key) = &self.key {
            write!(f, "{key}: ")?;
        }
        f.write_str(&self.message)
    }
}

impl std::error::Error for ConfigError {}

/// All problems found in a configuration file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ConfigErrors(pub Vec<ConfigError>);

impl fmt::Display for ConfigErrors {
    /// One problem per line.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, e) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for ConfigErrors {}

/// Reads and parses the configuration file at `path` (on top of the defaults).
pub fn load(path: &Path) -> Result<Config, ConfigErrors> {
    let name = path.display().to_string();
    let fail = |message: String| {
        ConfigErrors(vec![ConfigError {
            path: name.clone(),
            line: None,
            key: None,
            message,
        }])
    };
    let meta = std::fs::metadata(path).map_err(|e| fail(format!("cannot read the file: {e}")))?;
    if meta.is_dir() {
        return Err(fail("is a directory, not a configuration file".into()));
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(fail(format!(
            "the file has {} bytes, over the limit of {MAX_FILE_BYTES} for a configuration file",
            meta.len()
        )));
    }
    let bytes = std::fs::read(path).map_err(|e| fail(format!("cannot read the file: {e}")))?;
    let text = String::from_utf8(bytes).map_err(|e| {
        let offset = e.utf8_error().valid_up_to();
        let line = 1 + e.as_bytes()[..offset]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        ConfigErrors(vec![ConfigError {
            path: name.clone(),
            line: Some(line),
            key: None,
            message: "the file is not UTF-8 text".into(),
        }])
    })?;
    parse(&text, &name)
}

/// Parses configuration text on top of the defaults; `name` is used in messages.
pub fn parse(text: &str, name: &str) -> Result<Config, ConfigErrors> {
    let mut parser = Parser {
        text,
        name,
        config: Config::default(),
        errors: Vec::new(),
    };
    match ImDocument::parse(text) {
        Ok(doc) => parser.document(doc.as_table()),
        Err(e) => parser.syntax_error(&e),
    }
    if parser.errors.is_empty() {
        Ok(parser.config)
    } else {
        Err(ConfigErrors(parser.errors))
    }
}

struct Parser<'a> {
    text: &'a str,
    name: &'a str,
    config: Config,
    errors: Vec<ConfigError>,
}

/// Human name of a TOML item's type.
fn type_name(item: &Item) -> &'static str {
    match item {
        Item::None => "nothing",
        Item::Table(_) => "a table",
        Item::ArrayOfTables(_) => "an array of tables",
        Item::Value(v) => match v {
            Value::String(_) => "a string",
            Value::Integer(_) => "an integer",
            Value::Float(_) => "a float",
            Value::Boolean(_) => "a boolean",
            Value::Datetime(_) => "a date-time",
            Value::Array(_) => "an array",
            Value::InlineTable(_) => "an inline table",
        },
    }
}

impl Parser<'_> {
    fn line_of(&self, offset: usize) -> usize {
        let offset = offset.min(self.text.len());
        1 + self.text.as_bytes()[..offset]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
    }

    fn error(&mut self, offset: Option<usize>, key: Option<String>, message: String) {
        let line = offset.map(|o| self.line_of(o));
        self.errors.push(ConfigError {
            path: self.name.to_string(),
            line,
            key,
            message,
        });
    }

    fn syntax_error(&mut self, e: &toml_edit::TomlError) {
        let start = e.span().map(|s| s.start);
        let (line, column, source_line) = match start {
            Some(o) => {
                let o = o.min(self.text.len());
                let line_start = self.text[..o].rfind('\n').map_or(0, |i| i + 1);
                let line_end = self.text[o..].find('\n').map_or(self.text.len(), |i| o + i);
                (
                    Some(self.line_of(o)),
                    self.text[line_start..o].chars().count() + 1,
                    self.text[line_start..line_end].trim(),
                )
            }
            None => (None, 0, ""),
        };
        let what = e
            .message()
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect::<Vec<_>>()
            .join("; ");
        let what = if what.is_empty() {
            "expected a value".to_string()
        } else {
            what
        };
        // The key of the offending line, when it has the shape `key = …`.
        let key = source_line
            .split_once('=')
            .map(|(k, _)| k.trim().trim_matches('"').to_string())
            .filter(|k| !k.is_empty() && !k.starts_with('[') && !k.starts_with('#'));
        let mut message = format!("TOML syntax error at column {column}: {what}");
        if !source_line.is_empty() {
            let shown: String = source_line.chars().take(80).collect();
            message.push_str(&format!(" (in `{shown}`)"));
        }
        self.errors.push(ConfigError {
            path: self.name.to_string(),
            line,
            key,
            message,
        });
    }

    fn document(&mut self, root: &toml_edit::Table) {
        for (name, item) in root.iter() {
            let key_offset = root
                .get_key_value(name)
                .and_then(|(k, _)| k.span())
                .map(|s| s.start);
            let offset = item.span().map(|s| s.start).or(key_offset);
            if let Some(&(section, _)) = SECTIONS.iter().find(|(s, _)| *s == name) {
                match item.as_table_like() {
                    Some(table) if !matches!(item, Item::ArrayOfTables(_)) => {
                        self.section(section, table)
                    }
                    _ => self.error(
                        offset,
                        Some(name.to_string()),
                        format!(
                            "expected the section [{section}], found {}",
                            type_name(item)
                        ),
                    ),
                }
            } else if let Some(doc) = key_doc(name) {
                self.error(
                    offset,
                    Some(name.to_string()),
                    format!(
                        "keys must be inside a section: put `{name}` under [{}]",
                        doc.section
                    ),
                );
            } else {
                let sections: Vec<&str> = SECTIONS.iter().map(|(s, _)| *s).collect();
                let hint = suggest_section(name)
                    .map(|s| format!("; did you mean [{s}]?"))
                    .unwrap_or_default();
                self.error(
                    offset,
                    Some(name.to_string()),
                    format!(
                        "unknown section (the sections are [{}]){hint}",
                        sections.join("], [")
                    ),
                );
            }
        }
    }

    fn section(&mut self, section: &'static str, table: &dyn TableLike) {
        for (name, item) in table.iter() {
            let key_offset = table
                .get_key_value(name)
                .and_then(|(k, _)| k.span())
                .map(|s| s.start);
            let offset = key_offset.or_else(|| item.span().map(|s| s.start));
            let doc = match KEYS.iter().find(|k| k.section == section && k.key == name) {
                Some(doc) => doc,
                None => {
                    let message = unknown_key_message(section, name);
                    self.error(offset, Some(format!("[{section}] {name}")), message);
                    continue;
                }
            };
            let line = offset.map(|o| self.line_of(o)).unwrap_or(0);
            match self.value(doc, item) {
                Ok(()) => self.config.sources.set(
                    doc.key,
                    Source::File {
                        path: self.name.to_string(),
                        line,
                    },
                ),
                Err(message) => self.error(offset, Some(doc.key.to_string()), message),
            }
        }
    }

    /// Stores `item` as the value of `doc.key`, or says why it cannot be.
    fn value(&mut self, doc: &KeyDoc, item: &Item) -> Result<(), String> {
        match doc.kind {
            Number | OptionalNumber => {
                let d = self.decimal(doc, item)?;
                match doc.key {
                    "heel" => self.config.model.heel = Some(d),
                    "toe" => self.config.model.toe = Some(d),
                    k => *self.config.number_mut(k).expect("every number key") = d,
                }
                Ok(())
            }
            Integer => {
                match item.as_value() {
                    Some(Value::Integer(i)) => {
                        let v = *i.value();
                        let steps = u32::try_from(v).map_err(|_| {
                        format!("{v} is not a possible number of steps (a whole number, at least 2)")
                    })?;
                        self.config.gait.steps = steps;
                        Ok(())
                    }
                    _ => Err(format!(
                        "expected a whole number, found {}{}",
                        type_name(item),
                        quoted_hint(item)
                    )),
                }
            }
            Knee => match item.as_value() {
                Some(Value::String(s)) => {
                    self.config.model.knee = match s.value().as_str() {
                        "forward" => KneeBranch::Forward,
                        "backward" => KneeBranch::Backward,
                        other => {
                            return Err(format!(
                                "expected \"forward\" or \"backward\", found \"{}\"",
                                other.escape_debug()
                            ))
                        }
                    };
                    Ok(())
                }
                _ => Err(format!(
                    "expected \"forward\" or \"backward\", found {}",
                    type_name(item)
                )),
            },
        }
    }

    /// The exact decimal written for a number key.
    fn decimal(&self, doc: &KeyDoc, item: &Item) -> Result<Decimal, String> {
        let unit = if doc.unit.is_empty() {
            String::new()
        } else {
            format!(" (in {})", doc.unit)
        };
        match item.as_value() {
            Some(Value::Integer(i)) => {
                Ok(i.value().to_string().parse().expect("an i64 is a decimal"))
            }
            Some(Value::Float(f)) => {
                let raw = f
                    .span()
                    .and_then(|s| self.text.get(s))
                    .map(str::to_string)
                    .unwrap_or_else(|| f.value().to_string());
                let v = *f.value();
                if v.is_nan() {
                    return Err(format!(
                        "`{raw}` is not a number; write a finite decimal{unit}"
                    ));
                }
                if v.is_infinite() && raw.trim_start_matches(['+', '-']).starts_with("inf") {
                    return Err(format!("`{raw}` is infinite; write a finite decimal{unit}"));
                }
                // TOML allows `_` between digits; the decimal is the same without them.
                let digits: String = raw.chars().filter(|&c| c != '_').collect();
                digits.parse::<Decimal>().map_err(|e| format!("{e}"))
            }
            _ => Err(format!(
                "expected a number{unit}, found {}{}",
                type_name(item),
                quoted_hint(item)
            )),
        }
    }
}

/// "; write it without quotes" when a string holds what would be a valid value.
fn quoted_hint(item: &Item) -> String {
    match item.as_value() {
        Some(Value::String(s)) if s.value().trim().parse::<Decimal>().is_ok() => {
            format!(
                " \"{}\"; write the number without quotes",
                s.value().escape_debug()
            )
        }
        Some(Value::String(s)) => format!(" \"{}\"", s.value().escape_debug()),
        _ => String::new(),
    }
}

/// Message for a key that is not in `section`.
fn unknown_key_message(section: &str, name: &str) -> String {
    if section == "feedback" {
        return "unknown key: the [feedback] section is reserved for the feedback gains of \
                Eq. (11), which are not configurable yet"
            .into();
    }
    if let Some(doc) = key_doc(name) {
        return format!("this key belongs in [{}], not [{section}]", doc.section);
    }
    let here: Vec<&str> = KEYS
        .iter()
        .filter(|k| k.section == section)
        .map(|k| k.key)
        .collect();
    let hint = KEYS
        .iter()
        .find(|k| {
            k.key.eq_ignore_ascii_case(name) || k.key.replace('_', "") == name.replace('_', "")
        })
        .map(|k| {
            if k.section == section {
                format!("; did you mean `{}`?", k.key)
            } else {
                format!("; did you mean `{}` in [{}]?", k.key, k.section)
            }
        })
        .unwrap_or_default();
    format!(
        "unknown key (the keys of [{section}] are {}){hint}",
        here.join(" ")
    )
}

/// A known section spelled like `name` up to case or a typo.
fn suggest_section(name: &str) -> Option<&'static str> {
    SECTIONS
        .iter()
        .map(|(s, _)| *s)
        .find(|s| edit_distance(&s.to_lowercase(), &name.to_lowercase()) <= 2)
}

/// Levenshtein distance (for "did you mean" hints; names are short).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// The default configuration file: every key with its default value, unit and meaning.
/// Loading it back gives exactly [`Config::default`].
pub fn default_toml() -> String {
    let defaults = Config::default();
    let mut out = String::new();
    out.push_str(
        "# impactless configuration: the model, gait and output of the nominal impactless walk\n\
         # of Blajer & Schiehlen (1992). Use it with `impactless walk --config FILE` (or any\n\
         # command that computes a walk); print this file with `impactless config --default`.\n\
         #\n\
         # Every key is optional: a key left out keeps the default shown here. Numbers are read\n\
         # as the exact decimals written (5.3 is 53/10, never the nearest binary double), so\n\
         # the reference precision sees exactly these values. Units are SI. The command-line\n\
         # flags --steps and --dt override this file. Unknown keys are errors.\n",
    );
    for &(section, about) in SECTIONS {
        out.push_str(&format!("\n# {about}\n[{section}]\n"));
        match section {
            "model" => out.push_str(
                "# Moments of inertia J are about the proximal joint (hip, knee, ankle; trunk: hip)\n\
                 # and must be at least m c^2 (positive inertia about the centre of mass).\n",
            ),
            "gait" => out.push_str(
                "# T0 = 2 s0 / v0 (first and last step), T_d = s_d / v0, T_s = (s - s_d) / v0.\n",
            ),
            "pose" => out.push_str(
                "# The first swing moves the R ankle by 2 s; footprints are then s apart.\n",
            ),
            "foot" => out.push_str(
                "# Optional. When given, `impactless walk --feasibility` reports where and for how\n\
                 # long the centre of pressure leaves the foot. Example values (uncomment to use):\n",
            ),
            "feedback" => out.push_str("# (empty)\n"),
            _ => {}
        }
        for k in KEYS.iter().filter(|k| k.section == section) {
            let unit = if k.unit.is_empty() {
                String::new()
            } else {
                format!(", {}", k.unit)
            };
            let (prefix, value) = match defaults.value_text(k.key) {
                Some(v) => ("", v),
                None => ("# ", example_value(k.key).to_string()),
            };
            let assignment = format!("{prefix}{} = {value}", k.key);
            out.push_str(&format!("{assignment:<22} # {}{unit}\n", k.doc));
        }
    }
    out
}

/// Example values of the optional keys, shown commented out in [`default_toml`].
fn example_value(key: &str) -> &'static str {
    match key {
        "heel" => "0.05",
        "toe" => "0.15",
        _ => "0",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_has_a_known_section() {
        for k in KEYS {
            assert!(SECTIONS.iter().any(|(s, _)| *s == k.section), "{}", k.key);
        }
    }

    #[test]
    fn every_number_key_is_reachable() {
        let c = Config::default();
        for k in KEYS {
            match k.kind {
                Number => assert!(c.number(k.key).is_some(), "{}", k.key),
                OptionalNumber => assert!(c.number(k.key).is_none(), "{}", k.key),
                _ => assert!(c.value_text(k.key).is_some(), "{}", k.key),
            }
        }
    }
}
