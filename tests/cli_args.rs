//! Robustness of the command line (issue 5, item 4), in-process through `impactless::cli::run`:
//! arbitrary argument vectors (no panic; every case ends in a valid output or a clear
//! error), and command-line flags overriding the configuration file.

use impactless::program::GaitSpec;
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use seeded::runner;

#[path = "common/seeded.rs"]
mod seeded;
use std::cell::Cell;
use std::ffi::OsString;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::process::ExitCode;

fn scratch_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("impactless-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Arbitrary argument vectors through `impactless::cli::run` in-process: no panic, exit
/// status 0 or 2 (a 3, a computation failing on validated input, would be a gap in the
/// validation), and a success leaves a well-formed output file. Walks are kept small by
/// the vocabulary (dt ≥ 0.05 or an invalid dt; `--out` always given so nothing floods the
/// test output).
#[test]
fn arbitrary_command_lines_never_panic() {
    let dir = scratch_dir("cli");
    let good = dir.join("good.toml");
    std::fs::write(
        &good,
        "[gait]\nsteps = 2\n[output]\ndt = 0.1\n[foot]\nheel = 0.06\ntoe = 0.16\n",
    )
    .unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "[model]\nm1 = -1\n[gait]\nv0 = nan\n").unwrap();
    let value = prop::sample::select(vec![
        "2".to_string(),
        "3".into(),
        "0".into(),
        "-1".into(),
        "99999999999".into(),
        "0.1".into(),
        "0.05".into(),
        "-0.1".into(),
        "1e-30".into(),
        "abc".into(),
        "nan".into(),
        "10".into(),
        "f64".into(),
        "1".into(),
        good.display().to_string(),
        bad.display().to_string(),
        dir.join("missing.toml").display().to_string(),
        "".into(),
        "\u{0}".into(),
        "ünïcode".into(),
    ]);
    let flag = prop::sample::select(vec![
        "--steps",
        "--dt",
        "--max-rows",
        "--precision",
        "--config",
    ]);
    let item = prop_oneof![
        4 => (flag, value.clone()).prop_map(|(f, v)| vec![f.to_string(), v]),
        2 => prop::sample::select(vec!["--summary", "--feasibility", "--default", "--bogus"])
            .prop_map(|f| vec![f.to_string()]),
        1 => value.prop_map(|v| vec![v]),
    ];
    let command = prop::sample::select(vec![
        "walk", "walk", "walk", "walk", "walk", "config", "", "bogus",
    ]);
    let argv = (command, prop::collection::vec(item, 0..5)).prop_map(|(c, items)| {
        let mut v = vec![c.to_string()];
        v.extend(items.into_iter().flatten());
        v
    });
    let out = dir.join("out.txt");
    let (success, usage) = (Cell::new(0), Cell::new(0));
    runner(64)
        .run(&argv, |tokens| {
            let _ = std::fs::remove_file(&out);
            let mut args: Vec<OsString> = vec!["impactless".into()];
            args.extend(tokens.iter().map(OsString::from));
            let writes = tokens.first().map(String::as_str) == Some("walk");
            if writes {
                args.push("--out".into());
                args.push(out.clone().into());
            }
            let code = catch_unwind(AssertUnwindSafe(|| impactless::cli::run(args.clone())))
                .map_err(|_| TestCaseError::fail(format!("panic on {args:?}")))?;
            if code == ExitCode::SUCCESS {
                success.set(success.get() + 1);
                if writes {
                    let text = std::fs::read_to_string(&out).unwrap_or_default();
                    prop_assert!(!text.is_empty(), "no output for {:?}", args);
                    prop_assert!(!text.contains("NaN") && !text.contains("inf"), "{:?}", args);
                }
            } else {
                prop_assert_eq!(code, ExitCode::from(2), "{:?}", args);
                usage.set(usage.get() + 1);
                // An error never leaves an output file behind.
                prop_assert!(!out.exists(), "partial output for {:?}", args);
            }
            Ok(())
        })
        .unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    let (success, usage) = (success.get(), usage.get());
    eprintln!("command lines: {success} succeeded, {usage} usage errors");
    assert!(
        success > 0 && usage > 0,
        "success {success}, usage errors {usage}"
    );
}

#[test]
fn cli_flags_override_the_file() {
    let dir = scratch_dir("override");
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("c.toml");
    std::fs::write(&cfg, "[gait]\nsteps = 3\n[output]\ndt = 0.2\n").unwrap();
    let out = dir.join("walk.csv");
    let run = |extra: &[&str]| {
        let mut args: Vec<OsString> = vec!["impactless".into(), "walk".into(), "--config".into()];
        args.push(cfg.clone().into());
        args.extend(extra.iter().map(OsString::from));
        args.push("--out".into());
        args.push(out.clone().into());
        assert_eq!(impactless::cli::run(args), ExitCode::SUCCESS);
        std::fs::read_to_string(&out).unwrap()
    };
    let phases = |csv: &str| {
        let mut p: Vec<String> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(1).unwrap().to_string())
            .collect();
        p.dedup();
        p
    };
    let from_file = run(&[]);
    assert_eq!(phases(&from_file), ["SS0", "DS1", "SS1", "DS2", "SS2"]);
    assert!(from_file.lines().any(|l| l.starts_with("0.2,")));
    assert!(!from_file.lines().any(|l| l.starts_with("0.1,")));
    let overridden = run(&["--steps", "2", "--dt", "0.1"]);
    assert_eq!(phases(&overridden), ["SS0", "DS1", "SS1"]);
    assert!(overridden.lines().any(|l| l.starts_with("0.1,")));
    std::fs::remove_dir_all(&dir).unwrap();
    let _ = GaitSpec::default();
}
