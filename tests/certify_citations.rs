//! Spec citations cannot rot: every `§a.b` citation in src/, tests/, benches/, README.md, spec/
//! and .ci/ names a section that exists in spec/, and where the same line cites an equation
//! number, that equation appears in the cited section.
//!
//! Reference: the headings of spec/*.md themselves (`## a.b Title`; section a.b lives in the
//! file numbered 0a). Citation forms recognized:
//! - `spec/NN-name.md §a.b`, `spec/NN §a.b`, `NN §a.b` (the README's tables): the file NN must
//!   exist, and a must equal NN;
//! - a bare `§a.b` (inside spec/ and elsewhere): the file 0a must exist and hold a.b;
//! - a bare `§a` names a whole chapter: the file 0a must exist.

use regex::Regex;
use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// One spec file: its chapter number and its numbered sections with their text.
struct Chapter {
    file: String,
    /// "a.b" → the section's text (heading included, up to the next numbered heading).
    sections: BTreeMap<String, String>,
}

fn chapters() -> BTreeMap<u32, Chapter> {
    let heading = Regex::new(r"^#{1,6}\s+(\d+(?:\.\d+)*)\.?\s").unwrap();
    let mut out = BTreeMap::new();
    for entry in fs::read_dir(root().join("spec")).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let Some(num) = name.get(..2).and_then(|n| n.parse::<u32>().ok()) else {
            continue;
        };
        let text = fs::read_to_string(&path).unwrap();
        let mut sections = BTreeMap::new();
        let mut current: Option<(String, String)> = None;
        for line in text.lines() {
            if let Some(c) = heading.captures(line) {
                if let Some((k, v)) = current.take() {
                    sections.insert(k, v);
                }
                current = Some((c[1].to_string(), String::new()));
            }
            if let Some((_, v)) = current.as_mut() {
                v.push_str(line);
                v.push('\n');
            }
        }
        if let Some((k, v)) = current {
            sections.insert(k, v);
        }
        out.insert(
            num,
            Chapter {
                file: name,
                sections,
            },
        );
    }
    out
}

/// Files scanned for citations.
fn scanned_files() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let Ok(rd) = fs::read_dir(dir) else { return };
        for e in rd {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.is_file() {
                out.push(p);
            }
        }
    }
    let mut files = vec![root().join("README.md")];
    for d in ["src", "tests", "benches", "spec", ".ci"] {
        walk(&root().join(d), &mut files);
    }
    files.retain(|p| {
        let ext = p.extension().map(|e| e.to_string_lossy().to_string());
        // .ci/ holds scripts without extensions.
        matches!(
            ext.as_deref(),
            Some("rs" | "md" | "py" | "sh" | "toml") | None
        )
    });
    files
}

#[derive(Debug)]
struct Citation {
    file: PathBuf,
    line: usize,
    text: String,
    /// Chapter named by the file part (`spec/NN…`, `NN §`), if any.
    chapter: Option<u32>,
    /// The cited section number, "a" or "a.b…".
    section: String,
    /// Every section cited in the same sentence (an equation there may be held by any of them).
    siblings: Vec<String>,
}

fn citations_in(path: &Path, text: &str) -> Vec<Citation> {
    // Optional file part, then § and the section number; the file part is `spec/NN…` or a
    // bare two-digit chapter immediately before `§` (README tables).
    let re = Regex::new(
        r"(?:spec/(\d\d)[-a-z0-9]*(?:\.md)?\s*|(?:^|[^\d./])(\d\d)\s+)?§\s?(\d+(?:\.\d+)*)",
    )
    .unwrap();
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        for sentence in sentences(line) {
            let first = out.len();
            for c in re.captures_iter(sentence) {
                let chapter = c
                    .get(1)
                    .or_else(|| c.get(2))
                    .map(|m| m.as_str().parse().unwrap());
                out.push(Citation {
                    file: path.to_path_buf(),
                    line: i + 1,
                    text: sentence.trim().to_string(),
                    chapter,
                    section: c[3].trim_end_matches('.').to_string(),
                    siblings: Vec::new(),
                });
            }
            let cited: Vec<String> = out[first..].iter().map(|c| c.section.clone()).collect();
            for c in &mut out[first..] {
                c.siblings = cited.clone();
            }
        }
    }
    out
}

/// The sentences of a line: split at table cells (`|`) and at a full stop or semicolon followed
/// by a space, except after the abbreviations `Eq.`, `Eqs.`, `Sec.`, `Fig.`, `e.g.`, `i.e.`,
/// `vs.`, `cf.` (an equation number belongs to the sentence that cites it).
fn sentences(line: &str) -> Vec<&str> {
    const ABBREVIATIONS: [&str; 8] = ["Eq", "Eqs", "Sec", "Fig", "e.g", "i.e", "vs", "cf"];
    let mut out = Vec::new();
    let mut start = 0;
    let bytes = line.as_bytes();
    for (i, ch) in line.char_indices() {
        let end = match ch {
            '|' => true,
            '.' | ';' => {
                bytes.get(i + 1) == Some(&b' ')
                    && !ABBREVIATIONS.iter().any(|a| line[..i].ends_with(a))
            }
            _ => false,
        };
        if end {
            out.push(&line[start..i]);
            start = i + 1;
        }
    }
    out.push(&line[start..]);
    out
}

/// The equation numbers a line cites: `Eq. (9)`, `Eq. 9`, `Eqs. (14)–(18)`, `Eqs. 6, 19`.
fn equations_in(line: &str) -> Vec<u32> {
    let re = Regex::new(r"Eqs?\.\s*((?:\(?\d+\)?(?:\s*(?:,|–|-|and|→)\s*)?)+)").unwrap();
    let num = Regex::new(r"\d+").unwrap();
    let mut out = Vec::new();
    for c in re.captures_iter(line) {
        let list = &c[1];
        let nums: Vec<u32> = num
            .find_iter(list)
            .map(|m| m.as_str().parse().unwrap())
            .collect();
        if list.contains('–') && nums.len() == 2 {
            out.extend(nums[0]..=nums[1]);
        } else {
            out.extend(nums);
        }
    }
    out
}

/// Whether `section` mentions equation `n`: `(n)` or `Eq. n`, or a printed range covering it.
fn section_has_equation(section: &str, n: u32) -> bool {
    equations_in(section).contains(&n)
        || section.contains(&format!("({n})"))
        || Regex::new(r"\((\d+)\)\s*[–-]\s*\((\d+)\)")
            .unwrap()
            .captures_iter(section)
            .any(|c| {
                let (a, b): (u32, u32) = (c[1].parse().unwrap(), c[2].parse().unwrap());
                (a..=b).contains(&n)
            })
}

/// Problems with one citation, if any.
fn check(c: &Citation, chapters: &BTreeMap<u32, Chapter>) -> Option<String> {
    let top: u32 = c.section.split('.').next().unwrap().parse().unwrap();
    if let Some(ch) = c.chapter {
        if ch != top {
            return Some(format!(
                "cites spec chapter {ch:02} but section §{} belongs to chapter {top:02}",
                c.section
            ));
        }
    }
    let Some(chapter) = chapters.get(&top) else {
        return Some(format!("no spec chapter {top:02} for §{}", c.section));
    };
    if !c.section.contains('.') {
        return None; // a whole chapter
    }
    let Some(text) = chapter.sections.get(&c.section) else {
        return Some(format!("{} has no section §{}", chapter.file, c.section));
    };
    let held_by_sibling = |n: u32| {
        c.siblings.iter().any(|s| {
            let top: u32 = s.split('.').next().unwrap().parse().unwrap();
            chapters
                .get(&top)
                .and_then(|ch| ch.sections.get(s))
                .is_some_and(|t| section_has_equation(t, n))
        })
    };
    let missing: Vec<u32> = equations_in(&c.text)
        .into_iter()
        .filter(|&n| !section_has_equation(text, n) && !held_by_sibling(n))
        .collect();
    if !missing.is_empty() {
        return Some(format!(
            "the line cites Eq. {missing:?}, which §{} of {} does not mention",
            c.section, chapter.file
        ));
    }
    None
}

fn all_citations() -> Vec<Citation> {
    let me = root()
        .join(file!().trim_start_matches("tests/"))
        .canonicalize()
        .ok();
    let mut out = Vec::new();
    for f in scanned_files() {
        // This file's own documentation shows the citation forms with placeholders.
        if f.ends_with("tests/certify_citations.rs") || Some(&f) == me.as_ref() {
            continue;
        }
        let Ok(text) = fs::read_to_string(&f) else {
            continue;
        };
        out.extend(citations_in(&f, &text));
    }
    out
}

#[test]
fn every_spec_citation_names_an_existing_section_that_holds_its_equation() {
    let chapters = chapters();
    let cites = all_citations();
    // The project cites its spec everywhere; a scanner that finds few citations is broken.
    assert!(cites.len() > 100, "only {} citations found", cites.len());
    let problems: Vec<String> = cites
        .iter()
        .filter_map(|c| {
            check(c, &chapters).map(|p| {
                let rel = c.file.strip_prefix(root()).unwrap_or(&c.file);
                format!("{}:{}: {p}\n    {}", rel.display(), c.line, c.text)
            })
        })
        .collect();
    assert!(
        problems.is_empty(),
        "{} stale spec citation(s):\n{}",
        problems.len(),
        problems.join("\n")
    );
}

/// The checker itself rejects what it must and accepts what it must.
#[test]
fn the_citation_checker_catches_stale_citations() {
    let chapters = chapters();
    let one = |line: &str| {
        let c = citations_in(Path::new("x.rs"), line);
        assert_eq!(c.len(), 1, "{line}: {c:?}");
        check(&c[0], &chapters)
    };
    // Existing section, equation present there.
    assert_eq!(one("Eq. (9): spec/03-inverse-dynamics.md §3.4"), None);
    assert_eq!(one("| 02 §2.2 |"), None);
    assert_eq!(one("see §1.4"), None);
    // Section of another chapter under a file prefix.
    assert!(one("spec/01-model.md §3").is_some());
    // A section that does not exist.
    assert!(one("spec/03 §3.99").is_some());
    assert!(one("§9.1").is_some());
    // The section exists but does not hold the cited equation.
    assert!(one("Eq. (19): spec/03-inverse-dynamics.md §3.4").is_some());
    assert_eq!(equations_in("Eqs. (14)–(18)"), vec![14, 15, 16, 17, 18]);
    assert_eq!(equations_in("Eqs. 6, 19 and Eq. (9)"), vec![6, 19, 9]);
    // An equation in another sentence of the line is not the citation's.
    assert_eq!(one("After Eq. (19) of the paper. See §3.4"), None);
    assert!(one("Eq. (19), see §3.4").is_some());
    // Several citations in one sentence: the equation may be held by any of them.
    let two = citations_in(Path::new("x.rs"), "φ (§2.1), c0 (§2.4, Eq. 8)");
    assert_eq!(two.len(), 2);
    assert!(two.iter().all(|c| check(c, &chapters).is_none()));
    let two = citations_in(Path::new("x.rs"), "φ (§2.1), τ (§2.3, Eq. 9)");
    assert!(two.iter().all(|c| check(c, &chapters).is_some()));
}
