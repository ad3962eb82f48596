//! Every Markdown table the commands print is a table to a CommonMark + GFM reader (GitHub's
//! rules, as pulldown-cmark implements them): a header cell with an unescaped `|` makes the
//! header wider than its delimiter row and the whole table text, and a body cell with one is cut
//! (GFM drops the extra cells). The reference here is the reader, not our table writer.

use pulldown_cmark::{Event, Options, Parser, Tag};
use std::process::Command;

fn run(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_impactless"))
        .args(args)
        .output()
        .expect("the binary runs");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8 output")
}

/// The cells of a pipe-table line: split at every `|` that is not escaped by a backslash.
fn raw_cells(line: &str) -> usize {
    let (mut n, mut escaped) = (0, false);
    for c in line.trim().trim_start_matches('|').chars() {
        match c {
            '\\' => escaped = !escaped,
            '|' if !escaped => n += 1,
            _ => escaped = false,
        }
    }
    n
}

fn check(name: &str, md: &str) {
    // Our tables: a header line, a delimiter line "|---|…", then the rows.
    let lines: Vec<&str> = md.lines().collect();
    let mut ours = 0;
    for (i, l) in lines.iter().enumerate() {
        if l.starts_with("|---") {
            ours += 1;
            let width = raw_cells(l);
            assert_eq!(
                raw_cells(lines[i - 1]),
                width,
                "{name}: header {}",
                lines[i - 1]
            );
            for row in lines[i + 1..].iter().take_while(|r| r.starts_with('|')) {
                assert_eq!(raw_cells(row), width, "{name}: row {row}");
            }
        }
    }
    let seen = Parser::new_ext(md, Options::ENABLE_TABLES)
        .filter(|e| matches!(e, Event::Start(Tag::Table(_))))
        .count();
    assert!(ours > 0, "{name}: no table printed");
    assert_eq!(seen, ours, "{name}: the tables a GFM reader sees");
}

#[test]
fn the_raw_cell_count_sees_escaped_and_unescaped_pipes() {
    // Both sides: an escaped pipe stays inside its cell, an unescaped one splits it.
    assert_eq!(raw_cells(r"| a | max \|tau\| N·m |"), 2);
    assert_eq!(raw_cells("| a | max |tau| N·m |"), 4);
    let broken = "| a | max |tau| |\n|---|---|\n| 1 | 2 |\n";
    let seen = Parser::new_ext(broken, Options::ENABLE_TABLES)
        .filter(|e| matches!(e, Event::Start(Tag::Table(_))))
        .count();
    assert_eq!(seen, 0, "a header wider than its delimiter row is no table");
}

#[test]
fn every_table_of_the_walk_summary_and_feasibility_reports_is_a_gfm_table() {
    check(
        "walk --summary",
        &run(&["walk", "--summary", "--steps", "2"]),
    );
    check(
        "walk --feasibility",
        &run(&["walk", "--feasibility", "--steps", "2"]),
    );
}

#[test]
fn every_table_of_drift_and_simulate_is_a_gfm_table() {
    check("drift", &run(&["drift", "--steps", "2", "--dt", "0.05"]));
    check("simulate", &run(&["simulate", "--scenario", "push"]));
}

#[test]
fn every_table_of_compare_and_of_the_real_feet_simulation_is_a_gfm_table() {
    let dir = std::env::temp_dir().join(format!("impactless-md-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let walk = dir.join("w.csv");
    run(&["walk", "--steps", "2", "--out", walk.to_str().unwrap()]);
    check(
        "compare",
        &run(&[
            "compare",
            walk.to_str().unwrap(),
            "--against",
            "f64",
            "--steps",
            "2",
        ]),
    );
    // The unilateral plant adds the contact-event table (modes, impulses with commas and signs).
    let config = dir.join("real.toml");
    std::fs::write(
        &config,
        "[plant]\ncontact = \"unilateral\"\n[foot]\nheel = 0.15\ntoe = 0.2\n\
         [gait]\nforce_program = \"zmp-blend\"\n",
    )
    .unwrap();
    let md = run(&[
        "simulate",
        "--steps",
        "2",
        "--config",
        config.to_str().unwrap(),
    ]);
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(
        md.contains("| t s | leg | event |"),
        "the contact-event table is printed"
    );
    check("simulate, unilateral", &md);
}
