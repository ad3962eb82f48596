//! The shape of the code (issue 17, README "Layout", spec/04 §4.7): the front end's words stay
//! in the front end, and no library module imports one that imports it back.
//!
//! Reference: the source tree itself, read as text, and the command line's flags as clap
//! knows them (`Cli::command()`), so a flag added tomorrow is checked without editing this
//! file.

use clap::CommandFactory;
use impactless::cli::Cli;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The front end: the only places that may resolve `InputOptions`, draw with `indicatif` or
/// word a flag.
const FRONT_END: [&str; 5] = ["app/", "cli/", "config/", "python.rs", "main.rs"];

/// Every `.rs` file under `src/`, as (path relative to `src/`, text).
fn sources() -> Vec<(String, String)> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).expect("src/ is readable") {
            let p = e.expect("a directory entry").path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    walk(&root, &mut files);
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let rel = p
                .strip_prefix(&root)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            (
                rel,
                std::fs::read_to_string(&p).expect("a source file is UTF-8"),
            )
        })
        .collect()
}

fn in_front_end(rel: &str) -> bool {
    rel == "lib.rs" || FRONT_END.iter().any(|f| rel.starts_with(f) || rel == *f)
}

/// The code of a file: comments dropped (doc comments may name anything), unit tests cut.
fn code(text: &str) -> String {
    let body = match text.find("#[cfg(test)]\nmod tests") {
        Some(i) => &text[..i],
        None => text,
    };
    body.lines()
        .map(|l| match l.find("//") {
            // `//` inside a string (a URL) is rare in this crate; a line's comment starts at
            // its first `//` outside quotes.
            Some(i) if l[..i].matches('"').count() % 2 == 0 => &l[..i],
            _ => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The string literals of some code: plain `"…"` (with escapes) and raw `r#"…"#` (any number
/// of `#`, quotes inside: the URDF writer's XML), so a raw string does not put the rest of the
/// file out of step.
fn literals(code: &str) -> Vec<String> {
    let c: Vec<char> = code.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < c.len() {
        let ident_before = i > 0 && (c[i - 1].is_alphanumeric() || c[i - 1] == '_');
        // A raw string: `r`, then hashes, then a quote (not the end of an identifier like `for`).
        if c[i] == 'r' && !ident_before {
            let hashes = c[i + 1..].iter().take_while(|&&h| h == '#').count();
            if c.get(i + 1 + hashes) == Some(&'"') {
                let close: String = std::iter::once('"')
                    .chain(std::iter::repeat_n('#', hashes))
                    .collect();
                let body: String = c[i + 2 + hashes..].iter().collect();
                let end = body.find(&close).unwrap_or(body.len());
                out.push(body[..end].to_string());
                i += 2 + hashes + body[..end].chars().count() + close.chars().count();
                continue;
            }
        }
        // A char literal '"' is not a string.
        if c[i] == '"' && !(i > 0 && c[i - 1] == '\'') {
            let mut lit = String::new();
            i += 1;
            while i < c.len() && c[i] != '"' {
                if c[i] == '\\' {
                    i += 1;
                } else {
                    lit.push(c[i]);
                }
                i += 1;
            }
            out.push(lit);
        }
        i += 1;
    }
    out
}

/// Every long flag of the command line, `--steps` … (from clap, with its subcommands).
fn flags() -> BTreeSet<String> {
    fn collect(c: &clap::Command, out: &mut BTreeSet<String>) {
        for a in c.get_arguments() {
            if let Some(l) = a.get_long() {
                out.insert(format!("--{l}"));
            }
        }
        for s in c.get_subcommands() {
            collect(s, out);
        }
    }
    let mut out = BTreeSet::new();
    collect(&Cli::command(), &mut out);
    out
}

/// Whether `text` holds `flag` as a whole word (`--step` is not in `--steps`).
fn holds_flag(text: &str, flag: &str) -> bool {
    text.match_indices(flag).any(|(i, _)| {
        let next = text[i + flag.len()..].chars().next();
        let before = text[..i].chars().next_back();
        !next.is_some_and(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
            && !before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '-')
    })
}

#[test]
fn input_options_and_progress_bars_stay_in_the_front_end() {
    let leaks: Vec<String> = sources()
        .into_iter()
        .filter(|(rel, _)| !in_front_end(rel))
        .filter_map(|(rel, text)| {
            let c = code(&text);
            let words: Vec<&str> = ["InputOptions", "indicatif"]
                .into_iter()
                .filter(|w| c.contains(w))
                .collect();
            (!words.is_empty()).then(|| format!("{rel}: {}", words.join(", ")))
        })
        .collect();
    assert!(leaks.is_empty(), "below the front end: {leaks:#?}");
}

#[test]
fn no_flag_is_worded_below_the_front_end() {
    let flags = flags();
    // The check would see a flag: the list is clap's, not empty.
    assert!(
        flags.contains("--steps") && flags.contains("--max-rows"),
        "{flags:?}"
    );
    assert!(holds_flag("use --max-rows 9", "--max-rows") && !holds_flag("--steps", "--step"));
    // A raw string with quotes inside is one literal, and the code after it is read in step.
    let lits =
        literals("let a = r#\"<x y=\"1\"/>\"#; let c = '\"'; let b = \"say \\\"--dt\\\" here\";");
    assert_eq!(lits, ["<x y=\"1\"/>", "say --dt here"], "{lits:?}");
    let mut found = Vec::new();
    for (rel, text) in sources() {
        if in_front_end(&rel) {
            continue;
        }
        for lit in literals(&code(&text)) {
            for f in flags.iter().filter(|f| holds_flag(&lit, f)) {
                found.push(format!("{rel}: {f} in \"{lit}\""));
            }
        }
    }
    assert!(
        found.is_empty(),
        "flags worded below the front end: {found:#?}"
    );
}

/// The module of a file: `a/b.rs` and `a/b/mod.rs` are `a::b`; `lib.rs` is the root, "".
fn module_of(rel: &str) -> String {
    let stem = rel.trim_end_matches(".rs");
    let stem = stem.strip_suffix("/mod").unwrap_or(stem);
    if stem == "lib" {
        String::new()
    } else {
        stem.replace('/', "::")
    }
}

/// The paths a piece of code names after `crate::` (and `super::`, resolved against
/// `module`), with `{…}` groups expanded.
fn named_paths(code: &str, module: &str, is_mod_rs: bool) -> Vec<String> {
    fn ident_end(s: &[u8], mut i: usize) -> usize {
        while i < s.len() && (s[i].is_ascii_alphanumeric() || s[i] == b'_') {
            i += 1;
        }
        i
    }
    /// The paths of `prefix::…` starting at `i` (just after `prefix::`).
    fn expand(s: &[u8], mut i: usize, prefix: String, out: &mut Vec<String>) -> usize {
        let mut path = prefix;
        loop {
            if i < s.len() && s[i] == b'{' {
                i += 1;
                loop {
                    while i < s.len() && (s[i] as char).is_whitespace() {
                        i += 1;
                    }
                    if i >= s.len() || s[i] == b'}' {
                        return i + 1;
                    }
                    i = expand(s, i, path.clone(), out);
                    while i < s.len() && s[i] != b',' && s[i] != b'}' {
                        i += 1;
                    }
                    if i < s.len() && s[i] == b',' {
                        i += 1;
                    }
                }
            }
            let end = ident_end(s, i);
            if end == i {
                out.push(path);
                return i;
            }
            let id = std::str::from_utf8(&s[i..end]).unwrap();
            path = if path.is_empty() {
                id.to_string()
            } else {
                format!("{path}::{id}")
            };
            i = end;
            if s[i..].starts_with(b"::") {
                i += 2;
            } else {
                out.push(path);
                return i;
            }
        }
    }
    let s = code.as_bytes();
    let parent = match (module.rsplit_once("::"), is_mod_rs) {
        (Some((p, _)), _) => p.to_string(),
        (None, _) => String::new(),
    };
    let mut out = Vec::new();
    for (needle, base) in [("crate::", String::new()), ("super::", parent)] {
        let mut from = 0;
        while let Some(k) = code[from..].find(needle) {
            let at = from + k;
            let boundary = at == 0
                || !(s[at - 1].is_ascii_alphanumeric() || s[at - 1] == b'_' || s[at - 1] == b':');
            from = at + needle.len();
            if boundary {
                from = expand(s, from, base.clone(), &mut out).max(from);
            }
        }
    }
    out
}

/// Module → the modules it imports (the longest module prefix of each path it names).
fn imports() -> BTreeMap<String, BTreeSet<String>> {
    let files = sources();
    let modules: BTreeSet<String> = files.iter().map(|(r, _)| module_of(r)).collect();
    let resolve = |path: &str| -> Option<String> {
        let parts: Vec<&str> = path.split("::").collect();
        (1..=parts.len())
            .rev()
            .map(|n| parts[..n].join("::"))
            .find(|m| modules.contains(m))
    };
    let mut graph = BTreeMap::new();
    for (rel, text) in &files {
        if rel == "main.rs" || rel == "lib.rs" {
            continue;
        }
        let module = module_of(rel);
        let deps: BTreeSet<String> = named_paths(&code(text), &module, rel.ends_with("mod.rs"))
            .iter()
            .filter_map(|p| resolve(p))
            .filter(|d| *d != module)
            .collect();
        graph.insert(module, deps);
    }
    graph
}

fn top(m: &str) -> &str {
    m.split("::").next().unwrap()
}

/// Pairs that import each other: between files (a parent re-exporting its child is not a
/// cycle of concepts) and between top-level modules.
fn mutual_imports(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<String> {
    let related =
        |a: &str, b: &str| a.starts_with(&format!("{b}::")) || b.starts_with(&format!("{a}::"));
    let mut found = Vec::new();
    for (a, deps) in graph {
        for b in deps {
            if a < b
                && graph.get(b).is_some_and(|d| d.contains(a))
                && !related(a, b)
                && top(a) == top(b)
            {
                found.push(format!("{a} <-> {b}"));
            }
        }
    }
    let mut tops: BTreeMap<&str, BTreeSet<&str>> = BTreeMap::new();
    for (a, deps) in graph {
        for b in deps.iter().filter(|b| top(b) != top(a)) {
            tops.entry(top(a)).or_default().insert(top(b));
        }
    }
    for (a, deps) in &tops {
        for b in deps {
            if a < b && tops.get(b).is_some_and(|d| d.contains(a)) {
                found.push(format!("{a} <-> {b} (top level)"));
            }
        }
    }
    found
}

#[test]
fn the_import_reader_sees_groups_and_super() {
    let paths = named_paths(
        "use crate::a::{b, c::{D, e}};\nlet x = super::f::g();",
        "h::i",
        false,
    );
    for p in ["a::b", "a::c::D", "a::c::e", "h::f::g"] {
        assert!(paths.iter().any(|q| q == p), "{p} in {paths:?}");
    }
    // The check sees a cycle when there is one.
    let g: BTreeMap<String, BTreeSet<String>> = [
        ("x::a".to_string(), ["x::b".to_string()].into()),
        ("x::b".to_string(), ["x::a".to_string()].into()),
        ("y".to_string(), ["x::a".to_string()].into()),
    ]
    .into();
    assert_eq!(mutual_imports(&g), vec!["x::a <-> x::b".to_string()]);
}

#[test]
fn no_module_imports_one_that_imports_it_back() {
    let graph = imports();
    assert!(
        graph.len() > 50,
        "the reader found the modules: {}",
        graph.len()
    );
    assert!(
        graph["walk"].contains("inverse_dynamics"),
        "the reader found the imports"
    );
    let cycles = mutual_imports(&graph);
    assert!(
        cycles.is_empty(),
        "modules importing each other: {cycles:#?}"
    );
}
