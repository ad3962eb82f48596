//! Where each setting came from (a file line, a flag, or the default), for messages that
//! point at the mistake.

use std::collections::BTreeMap;
use std::fmt;

/// Where a setting came from (for messages that point at the mistake).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Source {
    /// The compiled-in default.
    Default,
    /// A line of a configuration file.
    File {
        /// The file, as named in messages.
        path: String,
        /// The line, from 1.
        line: usize,
    },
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
