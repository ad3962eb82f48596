//! Reading and parsing a configuration file into a [`Config`], with every problem reported
//! (file, line, key), and the exact decimal text of every number kept.

use super::table::{param, Param, Section, Slot, PARAMS};
use super::{Config, Source};
use crate::scalar::Decimal;
use std::fmt;
use std::io::Read;
use std::path::Path;
use toml_edit::{ImDocument, Item, TableLike, Value};

/// Largest configuration file read (a resource limit; real files are a few kB).
pub const MAX_FILE_BYTES: u64 = 1 << 20;

/// A problem with the configuration file: where, which key, what.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ConfigError {
    /// File name as given by the user.
    pub path: String,
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// The key (or section) concerned, when known.
    pub key: Option<String>,
    /// What is wrong, one line.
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
    // Bounded while reading, not by the reported size: a pipe, a FIFO or /dev/zero reports
    // none (or a wrong one). A FIFO without a writer is refused, not waited on forever.
    let mut bytes = Vec::new();
    crate::input_file::open(path)
        .and_then(|f| f.take(MAX_FILE_BYTES + 1).read_to_end(&mut bytes))
        .map_err(|e| fail(format!("cannot read the file: {e}")))?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(fail(format!(
            "the file has more than {MAX_FILE_BYTES} bytes, over the limit for a configuration file"
        )));
    }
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
            if let Some(section) = Section::named(name) {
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
            } else if let Some(doc) = param(name) {
                self.error(
                    offset,
                    Some(name.to_string()),
                    format!(
                        "keys must be inside a section: put `{name}` under [{}]",
                        doc.section
                    ),
                );
            } else {
                let sections: Vec<&str> = Section::ALL.iter().map(|s| s.name()).collect();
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

    fn section(&mut self, section: Section, table: &dyn TableLike) {
        for (name, item) in table.iter() {
            let key_offset = table
                .get_key_value(name)
                .and_then(|(k, _)| k.span())
                .map(|s| s.start);
            let offset = key_offset.or_else(|| item.span().map(|s| s.start));
            let doc = match section.params().find(|k| k.key == name) {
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
    fn value(&mut self, doc: &Param, item: &Item) -> Result<(), String> {
        match doc.slot {
            Slot::Number(..) | Slot::Derived(..) | Slot::Optional(..) => {
                let d = self.decimal(doc, item)?;
                doc.set_number(&mut self.config, d);
                Ok(())
            }
            Slot::Steps => {
                match item.as_value() {
                    Some(Value::Integer(i)) => {
                        let v = *i.value();
                        self.config.gait.steps = u32::try_from(v).map_err(|_| {
                        format!("{v} is not a possible number of steps (a whole number, at least 2)")
                    })?;
                        Ok(())
                    }
                    _ => Err(format!(
                        "expected a whole number, found {}{}",
                        type_name(item),
                        quoted_hint(item)
                    )),
                }
            }
            Slot::Whole(_, set) => match item.as_value() {
                Some(Value::Integer(i)) => {
                    let v = *i.value();
                    *set(&mut self.config) = u32::try_from(v).map_err(|_| {
                        format!("{v} is not a possible value (a whole number, at least 0)")
                    })?;
                    Ok(())
                }
                _ => Err(format!(
                    "expected a whole number, found {}{}",
                    type_name(item),
                    quoted_hint(item)
                )),
            },
            Slot::Choice(choice) => match item.as_value() {
                Some(Value::String(s)) => match choice.index(s.value()) {
                    Some(i) => {
                        (choice.set)(&mut self.config, i);
                        Ok(())
                    }
                    None => Err(format!(
                        "expected {}, found \"{}\"",
                        choice.listed(),
                        s.value().escape_debug()
                    )),
                },
                _ => Err(format!(
                    "expected {}, found {}",
                    choice.listed(),
                    type_name(item)
                )),
            },
        }
    }

    /// The exact decimal written for a number key.
    fn decimal(&self, doc: &Param, item: &Item) -> Result<Decimal, String> {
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
            format!(" {}; write the number without quotes", quoted(s.value()))
        }
        Some(Value::String(s)) => format!(" {}", quoted(s.value())),
        _ => String::new(),
    }
}

/// A string value in a message, quoted and escaped; only its start when long.
fn quoted(value: &str) -> String {
    const SHOWN: usize = 48;
    let escaped = value.escape_debug().to_string();
    if escaped.chars().count() <= SHOWN {
        return format!("\"{escaped}\"");
    }
    let head: String = escaped.chars().take(SHOWN / 2).collect();
    format!("\"{head}…\" ({} characters)", value.chars().count())
}

/// Message for a key that is not in `section`.
fn unknown_key_message(section: Section, name: &str) -> String {
    let here: Vec<&str> = section.params().map(|k| k.key).collect();
    if here.is_empty() {
        return format!(
            "unknown key: the [{section}] section is {}",
            section.about()
        );
    }
    if let Some(doc) = param(name) {
        return format!("this key belongs in [{}], not [{section}]", doc.section);
    }
    let hint = PARAMS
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
    Section::ALL
        .iter()
        .map(|s| s.name())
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
