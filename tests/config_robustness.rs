//! The configuration file (issue 5 §1) and robustness of the loader (issue 5 §4): exact
//! decimals, line-numbered errors, the default file round trip, the knee branch, and
//! property tests over arbitrary config text (no panic; every case ends in a valid walk or a
//! clear error). The argument-vector tests are in tests/cli_args.rs.

use impactless::config::{self, default_toml, Config, KeyKind, Slot, Source, PARAMS};
use impactless::force_program::{BlendShape, ForceProgramKind};
use impactless::model::{ankle, KneeBranch, Leg, Model};
use impactless::program::program_targets;
use impactless::reference::{with_precision, Mp};
use impactless::validation::validate;
use impactless::walk::{nominal_walk, WalkPlan};
use impactless::Real;
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use seeded::runner;

#[path = "common/seeded.rs"]
mod seeded;
use rug::Rational;
use std::cell::Cell;
use std::panic::{catch_unwind, AssertUnwindSafe};

fn parse(text: &str) -> Result<Config, config::ConfigErrors> {
    config::parse(text, "my.toml")
}

fn errors(text: &str) -> Vec<String> {
    match parse(text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.0.iter().map(|e| e.to_string()).collect(),
    }
}

fn one_error(text: &str) -> String {
    let e = errors(text);
    assert_eq!(e.len(), 1, "{e:#?}");
    e.into_iter().next().unwrap()
}

#[test]
fn default_file_loads_back_to_exactly_the_defaults() {
    let text = default_toml();
    let loaded = parse(&text).expect("the default file parses");
    let defaults = Config::default();
    // Decimal equality compares the text as well as the value: "5.3" must stay "5.3".
    assert_eq!(loaded.model, defaults.model);
    assert_eq!(loaded.gait, defaults.gait);
    assert_eq!(loaded.dt, defaults.dt);
    assert_eq!(loaded.foot, defaults.foot);
    // Every key with a value of its own is written (uncommented) in the default file; the
    // derived pose and the optional foot are shown commented out.
    for k in PARAMS {
        let written = matches!(loaded.sources.get(k.key), Source::File { .. });
        assert_eq!(
            written,
            !matches!(k.kind(), KeyKind::OptionalNumber | KeyKind::Derived),
            "key {} in the default file",
            k.key
        );
        assert!(text.contains(k.key), "{} documented", k.key);
        if !k.unit.is_empty() {
            let assignment = format!("{} = ", k.key);
            let line = text
                .lines()
                .find(|l| l.trim_start_matches("# ").starts_with(&assignment))
                .unwrap();
            assert!(
                line.contains(k.unit),
                "unit of {} on its line: {line}",
                k.key
            );
        }
    }
    // Uncommenting the example foot gives a foot; nothing else changes.
    let with_foot = text
        .replace("# heel = ", "heel = ")
        .replace("# toe = ", "toe = ");
    let c = parse(&with_foot).unwrap();
    assert_eq!(c.foot.heel.as_ref().map(|d| d.text()), Some("0.05"));
    assert_eq!(c.foot.toe.as_ref().map(|d| d.text()), Some("0.15"));
    assert_eq!(c.gait, defaults.gait);
    // Uncommenting the pose gives the pose the default gait derives: the same walk.
    let with_pose = text
        .replace("# x_stance0 = ", "x_stance0 = ")
        .replace("# x_swing0 = ", "x_swing0 = ");
    let c = parse(&with_pose).unwrap();
    assert_eq!(c.gait.pose(), defaults.gait.pose());
    assert_eq!(c.gait.x_stance0.as_ref().map(|d| d.text()), Some("0.075"));
    assert_eq!(c.gait.x_swing0.as_ref().map(|d| d.text()), Some("-0.175"));
}

/// spec/02 §2.6: left out, the start pose follows the gait (standing ankle s_s/2 ahead of the
/// hip, the other s − s_s/2 behind), so the footprints are s apart whatever s and s_d; one
/// key given fixes the other s away.
#[test]
fn the_start_pose_follows_the_gait() {
    let footprints = |text: &str| -> Vec<Rational> {
        let c = parse(text).unwrap();
        let timeline = impactless::program::Timeline::new(&c.gait);
        let mut x: Vec<Rational> = timeline
            .phases
            .iter()
            .flat_map(|p| p.ankles.iter().cloned())
            .collect();
        x.sort();
        x.dedup();
        x.windows(2)
            .map(|w| Rational::from(&w[1] - &w[0]))
            .collect()
    };
    for (text, s) in [
        ("", (1, 4)),
        ("[gait]\ns = 0.3\n", (3, 10)),
        ("[gait]\ns = 0.3\ns_d = 0.05\n", (3, 10)),
        ("[gait]\ns = 0.3\n[pose]\nx_stance0 = 0.1\n", (3, 10)),
        ("[gait]\ns = 0.3\n[pose]\nx_swing0 = -0.2\n", (3, 10)),
    ] {
        let gaps = footprints(text);
        // K = 6: the ankles at the phase starts are the start pose and the 5 landings before
        // the stop step's, 7 footprints (exact rationals).
        assert_eq!(gaps.len(), 6, "{text:?}: {gaps:?}");
        assert!(
            gaps.iter().all(|g| *g == Rational::from(s)),
            "{text:?}: {gaps:?}"
        );
    }
    let c = parse("[gait]\ns = 0.3\ns_d = 0.05\n").unwrap();
    // s_s = 0.25: stance 0.125 ahead, swing 0.175 behind.
    assert_eq!(c.gait.pose().stance.rational(), &Rational::from((1, 8)));
    assert_eq!(c.gait.pose().swing.rational(), &Rational::from((-7, 40)));
    let c = parse("[pose]\nx_swing0 = -0.2\n").unwrap();
    assert_eq!(c.gait.pose().stance.text(), "0.05");
}

#[test]
fn empty_file_and_comments_only_give_the_defaults() {
    for text in ["", "\n\n", "# nothing\n", "[model]\n[gait]\n[feedback]\n"] {
        let c = parse(text).unwrap();
        assert_eq!(c.model, Config::default().model);
        assert_eq!(c.gait, Config::default().gait);
        assert_eq!(c.dt, Config::default().dt);
    }
}

#[test]
fn numbers_are_kept_as_the_exact_decimals_written() {
    let c =
        parse("[model]\nm1 = 5.3\nm2 = 2.250\nJ1 = 8e-2\nmT = 1_4.8\ng = 10\n[output]\ndt = 0.1\n")
            .unwrap();
    assert_eq!(c.model.m1.text(), "5.3");
    assert_eq!(c.model.m1.rational(), &Rational::from((53, 10)));
    assert_eq!(c.model.m2.text(), "2.250");
    assert_eq!(c.model.m2.rational(), &Rational::from((9, 4)));
    assert_eq!(c.model.j1.rational(), &Rational::from((2, 25)));
    assert_eq!(c.model.m_t.rational(), &Rational::from((74, 5)));
    assert_eq!(c.model.g.rational(), &Rational::from(10));
    // 0.1 is exactly 1/10, not the double 0.1000000000000000055511151231257827…
    assert_eq!(c.dt.rational(), &Rational::from((1, 10)));
    assert_ne!(c.dt.rational(), &Rational::from_f64(0.1).unwrap());
    // The reference precision sees 5.3 = 53/10 rounded once at 256 bits, not the double 5.3.
    with_precision(256, || {
        let m: Model<Mp> = c.model.to_model();
        assert_eq!(m.m1, Mp::from_rational(&Rational::from((53, 10))));
        assert_ne!(m.m1, Mp::from_rational(&Rational::from_f64(5.3).unwrap()));
    });
    // Where each value came from.
    assert_eq!(
        c.sources.get("m1"),
        &Source::File {
            path: "my.toml".into(),
            line: 2
        }
    );
    assert_eq!(c.sources.get("h0"), &Source::Default);
}

#[test]
fn every_key_is_accepted_in_its_section() {
    let mut text = String::new();
    let mut section = None;
    for k in PARAMS {
        if Some(k.section) != section {
            text.push_str(&format!("[{}]\n", k.section));
            section = Some(k.section);
        }
        let value = match k.kind() {
            KeyKind::Integer => "3".to_string(),
            // A spelling other than the default's, so that a choice stored elsewhere shows.
            KeyKind::Choice => match k.slot {
                Slot::Choice(choice) => {
                    let default = k.value_text(&Config::default()).unwrap();
                    let other = choice.names().map(|n| format!("\"{n}\""));
                    other.into_iter().find(|n| *n != default).unwrap()
                }
                _ => unreachable!("{k:?} is a choice"),
            },
            // The default pose (footprints s apart), the rest their defaults or 0.1.
            _ => k
                .effective(&Config::default())
                .map_or_else(|| "0.1".into(), |d| d.to_string()),
        };
        text.push_str(&format!("{} = {value}\n", k.key));
    }
    let c = parse(&text).unwrap();
    assert_eq!(c.gait.steps, 3);
    assert_eq!(c.model.knee, KneeBranch::Backward);
    assert_eq!(c.gait.force.kind, ForceProgramKind::ZmpBlend);
    assert_eq!(c.gait.force.alpha, BlendShape::Cosine);
    assert_eq!(c.gait.force.alpha_power, 3);
    assert!(c.foot.heel.is_some() && c.foot.toe.is_some());
    assert!(c.gait.x_stance0.is_some() && c.gait.x_swing0.is_some());
    // Inline tables and dotted keys are the same TOML.
    let c = parse("model = { m1 = 6 }\ngait.steps = 4\n").unwrap();
    assert_eq!(c.model.m1.text(), "6");
    assert_eq!(c.gait.steps, 4);
}

#[test]
fn errors_name_the_file_the_line_and_the_key() {
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "[model]\nm4 = 1\n",
            "my.toml:2: [model] m4:",
            &["unknown key", "m1 m2 m3"],
        ),
        (
            "[model]\nj1 = 0.08\n",
            "my.toml:2: [model] j1:",
            &["did you mean `J1`"],
        ),
        (
            "[gait]\ndt = 0.1\n",
            "my.toml:2: [gait] dt:",
            &["belongs in [output]"],
        ),
        (
            "\n[model]\nm1 = \"5.3\"\n",
            "my.toml:3: m1:",
            &["expected a number", "without quotes"],
        ),
        (
            "[model]\nm1 = true\n",
            "my.toml:2: m1:",
            &["found a boolean"],
        ),
        (
            "[model]\nm1 = [1, 2]\n",
            "my.toml:2: m1:",
            &["found an array"],
        ),
        (
            "[model]\nm1 = nan\n",
            "my.toml:2: m1:",
            &["`nan` is not a number"],
        ),
        ("[model]\nm1 = +inf\n", "my.toml:2: m1:", &["infinite"]),
        ("[model]\nm1 = -inf\n", "my.toml:2: m1:", &["infinite"]),
        (
            "[model]\nm1 = 1e400\n",
            "my.toml:2: m1:",
            &["syntax error", "invalid floating-point"],
        ),
        (
            "[model]\nm1 = 5.3.2\n",
            "my.toml:2: m1:",
            &["syntax error", "5.3.2"],
        ),
        ("[model]\nm1 = \n", "my.toml:2: m1:", &["syntax error"]),
        (
            "[model]\nm1 = 1e99999\n",
            "my.toml:2: m1:",
            &["syntax error"],
        ),
        (
            "[model]\nm1 = 1\nm1 = 2\n",
            "my.toml:3: m1:",
            &["duplicate key"],
        ),
        (
            "[gait]\nsteps = 2.5\n",
            "my.toml:2: steps:",
            &["whole number", "float"],
        ),
        ("[gait]\nsteps = -3\n", "my.toml:2: steps:", &["-3"]),
        (
            "[gait]\nsteps = 99999999999\n",
            "my.toml:2: steps:",
            &["99999999999"],
        ),
        (
            "[model]\nknee = \"sideways\"\n",
            "my.toml:2: knee:",
            &["\"forward\" or \"backward\""],
        ),
        (
            "[model]\nknee = 1\n",
            "my.toml:2: knee:",
            &["found an integer"],
        ),
        (
            "[modle]\nm1 = 1\n",
            "my.toml:1: modle:",
            &["unknown section", "did you mean [model]"],
        ),
        (
            "m1 = 5.3\n",
            "my.toml:1: m1:",
            &["inside a section", "[model]"],
        ),
        (
            "[feedback]\nkp = 1\n",
            "my.toml:2: [feedback] kp:",
            &["unknown key", "omega K_f K_f0 force_delay"],
        ),
        (
            "[[model]]\nm1 = 1\n",
            "my.toml:1: model:",
            &["expected the section"],
        ),
        (
            "[model.sub]\na = 1\n",
            "my.toml:1: [model] sub:",
            &["unknown key"],
        ),
        (
            "[output]\ndt = 1979-05-27\n",
            "my.toml:2: dt:",
            &["date-time"],
        ),
    ];
    for (text, prefix, words) in cases {
        let e = one_error(text);
        assert!(
            e.starts_with(prefix),
            "{text:?}: `{e}` should start with `{prefix}`"
        );
        for w in *words {
            assert!(e.contains(w), "{text:?}: `{e}` should mention `{w}`");
        }
        assert!(!e.contains('\n'), "one line: {e}");
    }
}

#[test]
fn all_problems_of_a_file_are_reported() {
    let e = errors("[model]\nm1 = \"x\"\nm9 = 1\ng = nan\n[gait]\nsteps = 1.0\n[nope]\n");
    assert_eq!(e.len(), 5, "{e:#?}");
    let lines: Vec<&str> = e.iter().map(|m| m.split(':').nth(1).unwrap()).collect();
    assert_eq!(lines, ["2", "3", "4", "6", "7"]);
}

#[test]
fn files_that_cannot_be_read_are_clear_errors() {
    let dir = std::env::temp_dir().join(format!("impactless-cfg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let missing = config::load(&dir.join("missing.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        missing.contains("missing.toml") && missing.contains("cannot read"),
        "{missing}"
    );
    let is_dir = config::load(&dir).unwrap_err().to_string();
    assert!(is_dir.contains("directory"), "{is_dir}");
    let binary = dir.join("binary.toml");
    std::fs::write(&binary, b"[model]\nm1 = 5\n\xff\xfe\n").unwrap();
    let e = config::load(&binary).unwrap_err().to_string();
    assert!(e.contains("binary.toml:3") && e.contains("UTF-8"), "{e}");
    let big = dir.join("big.toml");
    std::fs::write(&big, vec![b'#'; (config::MAX_FILE_BYTES + 1) as usize]).unwrap();
    let e = config::load(&big).unwrap_err().to_string();
    assert!(e.contains("over the limit"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The backward knee branch: θ1 < θ2 on both legs at every sample, and forward kinematics of
/// y_n puts each ankle where the program says (to 1e-12 m: an inverse/forward kinematics
/// round trip of O(1) angles loses a few ulps of 0.65 m).
#[test]
fn knee_backward_branch_solves_the_same_program() {
    let c =
        parse("[model]\nknee = \"backward\"\n[gait]\nsteps = 2\n[output]\ndt = 0.05\n").unwrap();
    let checks = validate(&c, 1_000_000).expect("the backward walk is valid");
    assert!(checks
        .conditioning
        .iter()
        .all(|k| k.max < impactless::validation::MAX_CONDITION));
    let (plan, samples): (WalkPlan<f64>, _) =
        nominal_walk(&c.model, &c.gait, c.dt.rational()).unwrap();
    let (_, forward) =
        nominal_walk::<f64>(&Config::default().model, &c.gait, c.dt.rational()).unwrap();
    for (s, f) in samples.iter().zip(&forward) {
        let y = &s.state.motion.y;
        assert!(y[2] < y[3] && y[5] < y[6], "knee backward at t = {}", s.t);
        let yf = &f.state.motion.y;
        assert!(
            yf[2] > yf[3] && yf[5] > yf[6],
            "knee forward at t = {}",
            f.t
        );
        let targets = program_targets(&plan.programs[s.phase], &s.t_local);
        for leg in Leg::BOTH {
            let a = ankle(&plan.model, y, leg);
            let want = &targets.ankle[leg.index()].pos;
            assert!((a - want).amax() < 1e-12, "ankle {leg:?} at t = {}", s.t);
        }
    }
}

/// Config text: TOML-ish lines mixing real keys, wrong sections, hostile values and noise.
fn arb_config_text() -> impl Strategy<Value = String> {
    let keys = prop::sample::select(
        PARAMS
            .iter()
            .map(|k| k.key.to_string())
            .chain(["m4", "J 1", "", "=", "model", "x.y", "\"m1\""].map(String::from))
            .collect::<Vec<_>>(),
    );
    let values = prop_oneof![
        prop::sample::select(vec![
            "nan",
            "+nan",
            "inf",
            "-inf",
            "1e308",
            "1e-308",
            "-1e308",
            "0",
            "-0.0",
            "1",
            "-1",
            "2",
            "1e12",
            "1e13",
            "1e-13",
            "\"5.3\"",
            "\"forward\"",
            "\"backward\"",
            "true",
            "[1, 2]",
            "{ a = 1 }",
            "1979-05-27",
            "0x10",
            "0o7",
            "1_000",
            "1__0",
            "1e",
            ".5",
            "5.",
            "\"",
            "'x'",
            "18446744073709551616",
            "4294967296",
            "-4294967296",
        ])
        .prop_map(String::from),
        (-1e6f64..1e6).prop_map(|x| format!("{x}")),
        (0.0f64..1.0).prop_map(|x| format!("{x:.3}")),
        (1u32..20).prop_map(|k| k.to_string()),
        "[0-9eE.+_-]{1,12}",
    ];
    let header = prop::sample::select(vec![
        "[model]",
        "[gait]",
        "[pose]",
        "[output]",
        "[foot]",
        "[feedback]",
        "[modle]",
        "[[gait]]",
        "[model.sub]",
        "[",
        "",
    ])
    .prop_map(String::from);
    let line = prop_oneof![
        3 => (keys, values).prop_map(|(k, v)| format!("{k} = {v}")),
        1 => header,
        1 => "[ -~]{0,30}",
        1 => Just("# comment".to_string()),
    ];
    prop::collection::vec(line, 0..14).prop_map(|lines| lines.join("\n"))
}

/// Any text: the loader and the validation return, without panicking, either a config that
/// validates or messages that each name the file (or a value's origin) on one line.
#[test]
fn arbitrary_config_text_never_panics_and_errors_are_clear() {
    // The seed is fixed in `runner`: failures reproduce.
    let (ok, bad) = (Cell::new(0), Cell::new(0));
    runner(256)
        .run(&arb_config_text(), |text| {
            let result = catch_unwind(AssertUnwindSafe(|| match parse(&text) {
                Ok(c) => validate(&c, 20_000).map(|_| ()),
                Err(e) => Err(e.0.iter().map(|e| e.to_string()).collect()),
            }));
            let result = result.map_err(|_| TestCaseError::fail(format!("panic on {text:?}")))?;
            match result {
                Ok(()) => ok.set(ok.get() + 1),
                Err(messages) => {
                    bad.set(bad.get() + 1);
                    prop_assert!(!messages.is_empty());
                    for m in &messages {
                        prop_assert!(!m.trim().is_empty() && !m.contains('\n'), "{m:?}");
                        // Every message says where: the file, a flag, or a key's origin.
                        prop_assert!(
                            m.starts_with("my.toml")
                                || m.contains("(default)")
                                || m.contains("my.toml:")
                                || m.starts_with("kinematic reach")
                                || m.starts_with("the matrix"),
                            "{m:?}"
                        );
                    }
                }
            }
            Ok(())
        })
        .unwrap();
    // The generator must exercise both outcomes, or the property says little.
    let (ok, bad) = (ok.get(), bad.get());
    eprintln!("config text: {ok} valid, {bad} refused");
    assert!(ok > 0 && bad > 0, "valid {ok}, invalid {bad}");
}

/// Perturbed but well-formed configs, each computed as a (small) walk: every case is a
/// validation error or a walk with finite values everywhere.
#[test]
fn perturbed_configs_give_a_finite_walk_or_a_clear_error() {
    let keys: Vec<&str> = PARAMS
        .iter()
        .filter(|k| k.kind() == KeyKind::Number)
        .map(|k| k.key)
        .filter(|k| *k != "dt")
        .collect();
    let strat = prop::collection::vec(
        (
            prop::sample::select(keys),
            prop_oneof![
                (0.5f64..1.5).prop_map(|f| ("scale", f)),
                prop::sample::select(vec![0.0, -1.0, 1e-12, 1e12, 1e-6, 1e6])
                    .prop_map(|v| ("set", v)),
            ],
        ),
        0..4,
    );
    let (walks, refused) = (Cell::new(0), Cell::new(0));
    runner(48)
        .run(&strat, |changes| {
            let base = Config::default();
            let mut text = String::from("[gait]\nsteps = 2\n[output]\ndt = 0.1\n");
            for (key, (how, v)) in &changes {
                let doc = config::param(key).unwrap();
                let value = match *how {
                    "scale" => base.number(key).unwrap().to_f64() * v,
                    _ => *v,
                };
                text.push_str(&format!("[{}]\n{key} = {value:?}\n", doc.section));
            }
            let outcome = catch_unwind(AssertUnwindSafe(|| -> Result<bool, String> {
                let c = match parse(&text) {
                    Ok(c) => c,
                    // Two changes of the same key: a duplicate-key error is a clear error.
                    Err(e) => return Err(e.to_string()),
                };
                validate(&c, 20_000).map_err(|p| p.join("\n"))?;
                let (_, samples) = nominal_walk::<f64>(&c.model, &c.gait, c.dt.rational())
                    .map_err(|e| e.to_string())?;
                Ok(samples
                    .iter()
                    .all(|s| impactless::sample::values(&s.state).all(|v| v.is_finite())))
            }))
            .map_err(|_| TestCaseError::fail(format!("panic on {text}")))?;
            match outcome {
                Ok(finite) => {
                    walks.set(walks.get() + 1);
                    prop_assert!(finite, "non-finite values in a validated walk:\n{}", text);
                }
                Err(m) => {
                    refused.set(refused.get() + 1);
                    prop_assert!(!m.trim().is_empty());
                }
            }
            Ok(())
        })
        .unwrap();
    let (walks, refused) = (walks.get(), refused.get());
    eprintln!("perturbed configs: {walks} walks, {refused} refused");
    assert!(walks > 0 && refused > 0, "walks {walks}, refused {refused}");
}
