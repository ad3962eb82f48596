//! Validation before computing (issue 5 §2): every documented bad input gives its own
//! message naming the key and where it was set, all problems are reported together, and the
//! command line exits with status 2 without leaving an output file.

use impactless::analysis::conditioning::matrix_conditioning;
use impactless::config::{self, Config};
use impactless::model::{ankle, Leg};
use impactless::program::Timeline;
use impactless::validation::{
    check_conditioning, representatives, validate, Checks, Matrix, CONDITION, MAX_CONDITION,
    REACH_GRID, REACH_MARGIN,
};
use impactless::walk::nominal_walk;
use std::path::PathBuf;
use std::process::Command;

const NO_LIMIT: u64 = 5_000_000;

fn cfg(text: &str) -> Config {
    config::parse(text, "my.toml").unwrap_or_else(|e| panic!("{e}"))
}

fn problems(text: &str) -> Vec<String> {
    match validate(&cfg(text), NO_LIMIT) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(p) => p,
    }
}

fn checks(text: &str) -> Checks {
    validate(&cfg(text), NO_LIMIT).unwrap_or_else(|p| panic!("{}", p.join("\n")))
}

/// One problem, starting with `prefix` and mentioning every word.
fn assert_one(text: &str, prefix: &str, words: &[&str]) {
    let p = problems(text);
    assert_eq!(p.len(), 1, "{text:?}: {p:#?}");
    assert!(
        p[0].starts_with(prefix),
        "{text:?}: `{}` should start with `{prefix}`",
        p[0]
    );
    for w in words {
        assert!(
            p[0].contains(w),
            "{text:?}: `{}` should mention `{w}`",
            p[0]
        );
    }
    assert!(!p[0].contains('\n'));
}

#[test]
fn each_parameter_rule_has_its_message() {
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "[model]\nm1 = 0\n",
            "my.toml:2: m1 = 0:",
            &["thigh mass must be positive"],
        ),
        (
            "[model]\nmT = -14.8\n",
            "my.toml:2: mT = -14.8:",
            &["trunk mass must be positive"],
        ),
        (
            "[model]\nl2 = 0\nc2 = 0\n",
            "my.toml:2: l2 = 0:",
            &["shank length must be positive"],
        ),
        (
            "[model]\nJ3 = 0\n",
            "my.toml:2: J3 = 0:",
            &["must be positive"],
        ),
        (
            "[model]\nJ1 = 0.025969\n",
            "my.toml:2: J1 = 0.025969:",
            &[
                "at least m1*c1^2 = 0.02597 kg m^2",
                "m1 = 5.3 (default)",
                "c1 = 0.07 (default)",
            ],
        ),
        (
            "[model]\nJT = 0.5\n",
            "my.toml:2: JT = 0.5:",
            &["trunk", "mT*cT^2 = 0.592"],
        ),
        (
            "[model]\nc1 = 0.31\nJ1 = 0.6\n",
            "my.toml:2: c1 = 0.31:",
            &["beyond the end", "l1 = 0.3 (default)"],
        ),
        (
            "[model]\nc2 = 0.36\nJ2 = 0.4\n",
            "my.toml:2: c2 = 0.36:",
            &["0 <= c2 <= l2"],
        ),
        (
            "[model]\nc3 = -0.01\n",
            "my.toml:2: c3 = -0.01:",
            &["must not be negative"],
        ),
        (
            "[model]\ncT = -0.2\n",
            "my.toml:2: cT = -0.2:",
            &["trunk centre of mass"],
        ),
        (
            "[model]\ng = 0\n",
            "my.toml:2: g = 0:",
            &["gravity must be positive"],
        ),
        (
            "[gait]\nv0 = 0\n",
            "my.toml:2: v0 = 0:",
            &["walking speed must be positive"],
        ),
        (
            "[gait]\ns0 = -0.15\n",
            "my.toml:2: s0 = -0.15:",
            &["T0 = 2 s0/v0 > 0"],
        ),
        (
            "[gait]\ns_d = 0\n",
            "my.toml:2: s_d = 0:",
            &["T_d = s_d/v0 > 0"],
        ),
        (
            "[gait]\ns = 0.1\n",
            "my.toml:2: s = 0.1:",
            &["must exceed s_d = 0.1 (default)", "T_s"],
        ),
        (
            "[gait]\nh0 = 0\n",
            "my.toml:2: h0 = 0:",
            &["hip height must be positive"],
        ),
        (
            "[gait]\nh_A = -0.1\n",
            "my.toml:2: h_A = -0.1:",
            &["below the ground"],
        ),
        (
            "[gait]\nsteps = 1\n",
            "my.toml:2: steps = 1:",
            &["at least 2 steps"],
        ),
        (
            "[output]\ndt = 0\n",
            "my.toml:2: dt = 0:",
            &["sampling interval must be positive"],
        ),
        (
            "[foot]\nheel = -0.05\n",
            "my.toml:2: heel = -0.05:",
            &["foot extent", "negative"],
        ),
        (
            "[model]\nm1 = 1e13\n",
            "my.toml:2: m1 = 1e13:",
            &["out of the supported range"],
        ),
        (
            "[pose]\nx_swing0 = -1e-13\n",
            "my.toml:2: x_swing0 = -1e-13:",
            &["out of the supported range"],
        ),
    ];
    for (text, prefix, words) in cases {
        assert_one(text, prefix, words);
    }
}

/// J = m c² exactly is allowed (a point mass about its CoM): decided in exact rationals,
/// where f64 would round 5.3 · 0.07² to 0.025970000000000002 and refuse 0.02597.
#[test]
fn inertia_bound_is_decided_exactly() {
    let (m1, c1) = (std::hint::black_box(5.3f64), std::hint::black_box(0.07f64));
    assert!(m1 * c1 * c1 > 0.02597, "the f64 product overshoots");
    checks("[model]\nJ1 = 0.02597\n");
}

#[test]
fn all_problems_are_reported_at_once_with_their_origins() {
    let mut c = cfg("[model]\nm1 = -5.3\nc2 = 0.5\n[gait]\nv0 = 0\ns_d = 0.3\nsteps = 1\n");
    c.set_dt("0".parse().unwrap(), "--dt");
    let p = validate(&c, NO_LIMIT).unwrap_err();
    let expected = [
        "my.toml:2: m1 = -5.3: the thigh mass must be positive",
        "J2 = 0.09 (default): the shank moment of inertia about the knee must be at least m2*c2^2 = 0.5625",
        "my.toml:3: c2 = 0.5: the shank centre of mass lies beyond the end of the link (l2 = 0.35 (default))",
        "my.toml:5: v0 = 0: the walking speed must be positive",
        "my.toml:7: steps = 1: a walk needs at least 2 steps",
        "s = 0.25 (default): the step length must exceed s_d = 0.3 (my.toml:6)",
        "--dt 0: the sampling interval must be positive (s)",
    ];
    assert_eq!(p.len(), expected.len(), "{p:#?}");
    for (got, want) in p.iter().zip(expected) {
        assert!(got.starts_with(want), "`{got}` should start with `{want}`");
    }
}

#[test]
fn row_limit_is_a_resource_limit_that_can_be_raised() {
    let c = cfg("[output]\ndt = 0.001\n");
    let p = validate(&c, 1000).unwrap_err();
    assert_eq!(p.len(), 1);
    assert!(
        p[0].starts_with("my.toml:2: dt = 0.001: the walk (3.4 s) would have about 3423 rows, over the limit of 1000")
            && p[0].ends_with("raise the limit with max_rows"),
        "{}",
        p[0]
    );
    assert_eq!(validate(&c, 3423).unwrap().rows, 3423);
    // Huge walks are refused for their steps before anything is laid out (no timeline of
    // 8e9 phases): each phase has at least its two switch rows.
    let p = problems("[gait]\nsteps = 4000000000\n");
    assert!(
        p[0].starts_with("my.toml:2: steps = 4000000000: the walk would have 7999999999 phases")
            && p[0].contains("over the limit of 5000000 rows"),
        "{}",
        p[0]
    );
    // Both sides of that bound: 2 (2K − 1) rows against the limit.
    let steps = |k: u32, limit: u64| {
        let mut c = cfg("[output]\ndt = 1000\n");
        c.set_steps(k, "--steps");
        validate(&c, limit)
    };
    // K = 3 at dt = 1000 s: 5 phases, 1 grid row and 2 per phase, 11 rows.
    assert!(steps(3, 9).unwrap_err()[0].contains("5 phases of at least 2 rows"));
    assert!(steps(3, 10).unwrap_err()[0].contains("would have about 11 rows"));
    assert_eq!(steps(3, 11).unwrap().rows, 11);
}

/// The library names the row limit by its parameter, `max_rows`; the front end says what
/// sets it (the command line's `--max-rows`), in every message about it.
#[test]
fn the_row_limit_is_named_by_its_parameter_or_as_the_caller_says() {
    use impactless::config::RowLimit;
    use impactless::validation::{validate_scope, Scope};
    let named = |c: &Config, limit: RowLimit| {
        validate_scope(c, limit, Scope::Walk)
            .unwrap_err()
            .join("\n")
    };
    let by_flag = |rows| RowLimit::new(rows).named("--max-rows");
    // Too few rows for the default walk's 11 phases, and for its 363 rows.
    let c = Config::default();
    assert!(named(&c, RowLimit::new(10)).starts_with("max_rows 10: the walk would have 11 phases"));
    assert!(named(&c, by_flag(10)).starts_with("--max-rows 10: the walk would have 11 phases"));
    assert!(named(&c, RowLimit::new(30)).starts_with("max_rows 30: the walk (3.4 s)"));
    assert!(named(&c, by_flag(30)).starts_with("--max-rows 30: the walk (3.4 s)"));
    // A setting to blame, and the limit as the way out.
    let c = cfg("[output]\ndt = 0.001\n");
    assert!(named(&c, RowLimit::new(1000)).ends_with("or raise the limit with max_rows"));
    assert!(named(&c, by_flag(1000)).ends_with("or raise the limit with --max-rows"));
    let mut c = Config::default();
    c.set_steps(100, "--steps");
    let p = named(&c, RowLimit::new(150));
    assert!(
        p.starts_with("--steps 100: the walk would have 199 phases")
            && p.ends_with("take fewer steps or raise the limit with max_rows"),
        "{p}"
    );
    assert!(named(&c, by_flag(150)).ends_with("raise the limit with --max-rows"));
}

/// The reach reported for the default walk is the extreme of |A − H| over the walk's own
/// samples, recomputed here by forward kinematics of y_n (an independent path: inverse
/// kinematics then forward kinematics agree to rounding, 1e-12 m).
#[test]
fn reach_of_the_default_walk_matches_forward_kinematics() {
    let c = Config::default();
    let ch = checks("");
    let (plan, samples) = nominal_walk::<f64>(&c.model, &c.gait, c.dt.rational()).unwrap();
    let (mut max, mut min) = (0.0f64, f64::INFINITY);
    for s in &samples {
        let y = &s.state.motion.y;
        for leg in Leg::BOTH {
            let a = ankle(&plan.model, y, leg);
            let r = (a.x - y[0]).hypot(a.y - y[1]);
            max = max.max(r);
            min = min.min(r);
        }
    }
    // The reach grid (REACH_GRID intervals per phase, T/1024 apart) lies within ½·|r̈|·h² ≈
    // 1e-5 m below the samples' maximum, and exceeds it by less than the ½·|r̈|·dt² ≈
    // ½·40·1e-4 = 2e-3 m a 0.01 s sampling can miss.
    assert!(
        ch.reach.max >= max - 1e-5 && ch.reach.max - max < 2e-3,
        "{} vs {max}",
        ch.reach.max
    );
    assert!(
        (ch.reach.min - min).abs() < 1e-12,
        "{} vs {min}",
        ch.reach.min
    );
    // spec/02 §2.5: 0.45 ≤ r ≤ 0.5817 m in the default walk, 0.45 at mid-swing (SS1 at 0.95 s).
    assert!((ch.reach.min - 0.45).abs() < 1e-12);
    assert_eq!(ch.reach.min_at.t, 0.95);
    assert!((ch.reach.max - 0.5816).abs() < 1e-4);
    // One phase of each of the six congruence classes (SS0, DS1, SS1, DS2, SS2, SS5), each at
    // the REACH_GRID + 1 points of its grid.
    let reps = representatives(&plan.timeline).len();
    assert_eq!(reps, 6);
    assert_eq!(ch.reach.instants as usize, reps * (REACH_GRID as usize + 1));
    assert!((ch.reach.limit - 0.65 * (1.0 - REACH_MARGIN)).abs() < 1e-15);
}

/// A program that passes full reach between output rows must be refused at every dt
/// (found by tests/certify_walk_properties.rs: at dt = 0.2 s the rows missed it).
#[test]
fn reach_is_checked_on_the_program_not_only_at_the_rows() {
    let text = "[model]\nl1 = 0.246\nl2 = 0.3815\n[gait]\ns = 0.196\ns0 = 0.185\ns_d = 0.08036\n\
                v0 = 0.599\nh0 = 0.583\nh_A = 0.032\nsteps = 4\n[pose]\nx_stance0 = 0.05782\n\
                x_swing0 = -0.13818\n";
    for dt in ["0.2", "0.1", "0.01"] {
        let mut c = cfg(text);
        c.set_dt(dt.parse().unwrap(), "--dt");
        let p = validate(&c, NO_LIMIT)
            .err()
            .unwrap_or_else(|| panic!("accepted at dt = {dt}"));
        assert!(
            p.iter()
                .any(|m| m.contains("knee would straighten") && m.contains("SS3")),
            "{p:?}"
        );
    }
}

#[test]
fn reach_violations_name_the_worst_instant() {
    // h0 = 0.61 keeps every hip–ankle distance below 0.99 (l1 + l2) = 0.6435 m; 0.62 does not.
    let ok = checks("[gait]\nh0 = 0.61\n");
    assert!(ok.reach.max < ok.reach.limit);
    assert_one(
        "[gait]\nh0 = 0.62\n",
        "kinematic reach: the hip-ankle distance of leg R is",
        &[
            "(SS0)",
            "(1 - 0.01)(l1 + l2) = 0.643500 m",
            "straighten",
            "h0 (my.toml:2)",
        ],
    );
    // Worst instant of h0 = 0.635: the first swing (R) near its end, where
    // x_H = s0 (2u³ − u⁴) and the swing ankle is at x_swing0 + 2s p(σ), y = h_A 64 σ³(1 − σ)³
    // (u = σ = t/T0 in SS0). The true maximum by a dense search of this closed form:
    let (s0, h0, h_a) = (0.15, 0.635, 0.1);
    let r_at = |t: f64| {
        let u = t / 0.6;
        let xh = s0 * (2.0 * u.powi(3) - u.powi(4));
        let xa = -0.175 + 0.5 * u.powi(3) * (10.0 - 15.0 * u + 6.0 * u * u);
        let ya = h_a * 64.0 * (u * (1.0 - u)).powi(3);
        (xa - xh).hypot(ya - h0)
    };
    let (t_star, r_star) = (0..=600_000)
        .map(|i| f64::from(i) * 1e-6)
        .map(|t| (t, r_at(t)))
        .fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    let msg = problems("[gait]\nh0 = 0.635\n").join("\n");
    let prefix = "kinematic reach: the hip-ankle distance of leg R is ";
    let rest = msg.strip_prefix(prefix).unwrap_or_else(|| panic!("{msg}"));
    let r: f64 = rest.split(' ').next().unwrap().parse().unwrap();
    let t: f64 = rest
        .split("at t = ")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    // The message prints 6 decimals, and the reach grid (T0/1024 apart) misses the maximum
    // by at most ½·|r̈|·h² ≈ 1e-5 m; it lies within one grid step of the true argmax.
    assert!((r - r_star).abs() < 1e-5, "{r} vs {r_star}");
    assert!((t - t_star).abs() <= 0.6 / 1024.0, "{t} vs {t_star}");
    assert!(rest.contains("(SS0)"), "{msg}");
    // The knee folding completely: mid-swing distance h0 − h_A = 0.15 m < |l1 − l2| = 0.2 m.
    assert_one(
        "[model]\nl2 = 0.1\nc2 = 0.05\n[gait]\nh0 = 0.25\n",
        "kinematic reach: the hip-ankle distance of leg L is 0.150000 m at t = 0.95 s (SS1), \
         not above |l1 - l2| + 0.01(l1 + l2) = 0.204000 m",
        &["fold", "|l1 - l2| = 0.200000 m"],
    );
}

/// Issue 9 §2: `h_A = 0.5` brings the swing ankle to h0 − h_A = 0.05 m = |l1 − l2| below the hip
/// at mid-swing (t = 0.95 s): the knee folds completely and C is singular (κ₁(C) = 8.45e9 in
/// f64, under the old limit 1e10, with no correct digit in τ and λ). The fold end now has the
/// straight end's margin, 0.01 (l1 + l2) = 6.5 mm: r must exceed 0.0565 m. Mid-swing of a steady
/// step is a reach-grid point (σ = 1/2) with the ankle straight below the hip, so the smallest r
/// is exactly h0 − h_A; 0.1 mm either side of the limit is far beyond rounding (1e-16 m).
#[test]
fn the_fold_end_of_the_reach_has_a_margin_on_both_knee_branches() {
    for knee in ["forward", "backward"] {
        let text = |h_a: &str| format!("[model]\nknee = \"{knee}\"\n[gait]\nh_A = {h_a}\n");
        // The singular case of the issue.
        assert_one(
            &text("0.5"),
            "kinematic reach: the hip-ankle distance of leg L is 0.050000 m at t = 0.95 s (SS1), not above",
            &["0.056500 m", "fold completely", "h_A = 0.5"],
        );
        // Just inside the fold margin: refused by the reach check.
        assert_one(
            &text("0.4936"),
            "kinematic reach: the hip-ankle distance of leg L is 0.056400 m",
            &["fold"],
        );
        // Just outside: accepted, and every matrix well inside the conditioning limit (the
        // knee is still bent to within 5° of folding: κ₁(C) grows like 1/sin of that angle).
        let ok = checks(&text("0.4934"));
        assert!(
            (ok.reach.min - 0.0566).abs() < 1e-12,
            "{knee}: {}",
            ok.reach.min
        );
        assert!(ok.reach.min > ok.reach.fold_limit);
        for c in &ok.conditioning {
            assert!(c.max < MAX_CONDITION / 1e3, "{knee}: {c:?}");
        }
    }
}

/// The conditioning limit is where an f64 solve keeps MIN_DIGITS = 6 digits: ε κ₁ ≤ 1e-6,
/// κ₁ ≤ 4.50e9 (spec/05 §5.1). A foot of vanishing inertia about its joint (c3 = 0) makes
/// κ₁(M) ∝ 1/J3 (measured 36.8/J3 here); J3 = 1e-8 puts it at 3.7e9, just under the limit,
/// J3 = 6e-9 at 6.1e9, just over (accepted by the old limit 1e10).
#[test]
fn the_conditioning_limit_is_checked_on_both_sides() {
    assert!((MAX_CONDITION * f64::EPSILON - 1e-6).abs() < 1e-20);
    let ok = checks("[model]\nc3 = 0\nJ3 = 1e-8\n[gait]\nsteps = 2\n");
    let m = &ok.conditioning[Matrix::M];
    assert!(
        m.max < MAX_CONDITION && m.max > MAX_CONDITION / 2.0,
        "{m:?}"
    );
    let p = problems("[model]\nc3 = 0\nJ3 = 6e-9\n[gait]\nsteps = 2\n");
    assert_eq!(p.len(), 1, "{p:#?}");
    let kappa: f64 = p[0]
        .strip_prefix("the matrix M of Eq. (1) is ill-conditioned: condition number ")
        .unwrap_or_else(|| panic!("{}", p[0]))
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        kappa > MAX_CONDITION && kappa < 2.0 * MAX_CONDITION,
        "{}",
        p[0]
    );
    assert!(p[0].contains("fewer than 6"), "{}", p[0]);
}

/// Validation checks the program, not the output (spec/05 §5.1): its instants are the same
/// whatever dt — the measurements and verdicts agree to the bit — and as many whatever the
/// number of steps (one phase per congruence class: a walk of 20 000 steps took 1023 reach
/// instants per phase, 41 million, most of its 8.9 s).
#[test]
fn validation_is_the_same_check_whatever_dt_and_length() {
    let at = |dt: &str, steps: u32| {
        let mut c = cfg("");
        c.set_dt(dt.parse().unwrap(), "--dt");
        c.set_steps(steps, "--steps");
        let ch = validate(&c, u64::MAX).unwrap_or_else(|p| panic!("{p:?}"));
        (ch.reach, ch.conditioning, ch.conditioning_instants)
    };
    let reference = at("0.01", 6);
    for dt in ["0.2", "0.0001", "0.0007", "1"] {
        assert_eq!(at(dt, 6), reference, "dt = {dt}");
    }
    // K = 400 and K = 20 000 visit the instants K = 6 does (no phase class is added after
    // the stop step's), at the same local times; only the stop step's walk time moves.
    for steps in [400, 20_000] {
        let (reach, cond, n) = at("1", steps);
        assert_eq!(reach.instants, reference.0.instants, "K = {steps}");
        assert_eq!(n, reference.2, "K = {steps}");
        // The stop step holds the maximum; at x ≈ K·s its f64 positions round to about
        // 4 ε·K·s (4.4e-12 m at K = 20 000), the only difference.
        let tol = 4.0 * f64::EPSILON * f64::from(steps) * 0.25;
        assert!((reach.max - reference.0.max).abs() <= tol, "K = {steps}");
        assert_eq!(cond.iter().count(), 4);
    }
}

/// A walk singular between two instants of the old dt-grid is refused at every dt. With
/// h_A = 0.5 the swing ankle comes h0 − h_A = 0.05 m = |l1 − l2| below the hip at mid-swing of
/// SS1 (t = 0.95 s): the knee folds and C is singular. The conditioning check alone (the reach
/// check would refuse it first) finds it on the program's grid, while the rows of dt = 0.2 s
/// (0.8, 1.0, 1.1 s in SS1), which the conditioning was checked at before, see C well inside
/// the limit.
#[test]
fn a_singularity_between_the_rows_is_caught_by_the_conditioning_grid() {
    let c = cfg("[gait]\nh_A = 0.5\n");
    let timeline = Timeline::new(&c.gait);
    let (w, _) = check_conditioning(&c.model, &c.gait, &timeline);
    let kc = &w[Matrix::C];
    assert!(kc.max.is_nan() || kc.max > MAX_CONDITION, "{kc:?}");
    assert_eq!(kc.at().t, 0.95, "{kc:?}");
    // The rows of dt = 0.2 s: every one computes, with κ₁(C) below the limit by far (the
    // nearest rows are 0.05 s from the fold: the knee is still bent by tens of degrees).
    let mut rows = c.clone();
    rows.set_dt("0.2".parse().unwrap(), "--dt");
    let (plan, samples) = nominal_walk::<f64>(&c.model, &c.gait, rows.dt.rational()).unwrap();
    assert!(samples.iter().all(|s| (s.t - 0.95).abs() >= 0.05));
    for s in &samples {
        let m = &s.state.motion;
        let k = matrix_conditioning(&plan.model, &m.y, &m.c, plan.standing(s.phase))[0]
            .expect("C regular at the rows");
        assert!(k < MAX_CONDITION / 1e6, "κ₁(C) = {k} at t = {}", s.t);
    }
}

/// spec/02 §2.6–2.7: an explicit start pose must put the footprints s apart.
#[test]
fn an_explicit_pose_with_uneven_footprints_is_an_error() {
    // The old fixed default pose with s = 0.3: footprints 0.25, 0.35, 0.25, … apart.
    assert_one(
        "[gait]\ns = 0.3\n[pose]\nx_stance0 = 0.075\nx_swing0 = -0.175\n",
        "my.toml:4: x_stance0 = 0.075 and my.toml:5: x_swing0 = -0.175: the footprints would \
         alternate 0.25 and 0.35 m apart",
        &[
            "x_stance0 - x_swing0 = s = 0.3 (my.toml:2)",
            "set x_swing0 = -0.225",
        ],
    );
    // The same pose s apart is accepted, and so is either key alone (the other follows).
    checks("[gait]\ns = 0.3\n[pose]\nx_stance0 = 0.075\nx_swing0 = -0.225\n");
    checks("[gait]\ns = 0.3\n[pose]\nx_stance0 = 0.075\n");
    checks("[gait]\ns = 0.3\n");
}

#[test]
fn conditioning_along_the_walk_is_reported_and_bounded() {
    let ch = checks("");
    let names: Vec<&str> = ch.conditioning.iter().map(|c| c.matrix.name()).collect();
    assert_eq!(names, ["C", "D_c B^T", "M", "C_c M^-1 C_c^T"]);
    for c in &ch.conditioning {
        // Measured for Table 1: κ(C) 40, κ(D_c Bᵀ) 12, κ(M) 7.0e3, κ(C_c M⁻¹ C_cᵀ) 850; an
        // order of magnitude of headroom flags a regression without pinning rounding.
        assert!(c.max > 1.0 && c.max < 1e5, "{c:?}");
        assert!(c.min >= 1.0 && c.min <= c.max, "{c:?}");
        assert!(!c.at().phase.is_empty());
    }
    // Six congruence classes, each at the 129 points of the grid and 2 × 7 around its switches.
    assert_eq!(ch.conditioning_instants, 6 * (129 + 14));
    assert_eq!(CONDITION.points(), 129 + 14);
    // A massless-inertia foot (c3 = 0, J3 = 1e-12) makes M and C_c M⁻¹ C_cᵀ ill-conditioned.
    let p = problems("[model]\nc3 = 0\nJ3 = 1e-12\n");
    assert_eq!(p.len(), 2, "{p:#?}");
    assert!(p[0].starts_with("the matrix M of Eq. (1) is ill-conditioned: condition number"));
    assert!(p[1].starts_with("the matrix C_c M^-1 C_c^T of Eq. (6) is ill-conditioned"));
    for m in &p {
        assert!(
            m.contains(&format!("over the limit {MAX_CONDITION:.3e}")) && m.contains(" at t = "),
            "{m}"
        );
    }
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_impactless"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("impactless-val-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn command_line_errors_exit_2_one_line_per_problem_and_leave_no_file() {
    let dir = scratch("cli");
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "[model]\nm1 = -5.3\nc2 = 0.5\n[gait]\nv0 = 0\n").unwrap();
    let out = dir.join("walk.csv");
    let o = bin()
        .args(["walk", "--config"])
        .arg(&bad)
        .args(["--dt", "0", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(o.stdout.is_empty());
    let err = String::from_utf8(o.stderr).unwrap();
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 5, "{err}");
    for l in &lines {
        assert!(l.starts_with("impactless: error: "), "{l}");
    }
    assert!(lines[0].contains("bad.toml:2: m1 = -5.3"), "{err}");
    assert!(
        lines[4].contains("--dt 0: the sampling interval must be positive"),
        "{err}"
    );
    assert!(!out.exists(), "no output file on error");

    // An existing output file is left untouched by a failing run.
    std::fs::write(&out, "previous").unwrap();
    let o = bin()
        .args(["walk", "--config"])
        .arg(dir.join("missing.toml"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8(o.stderr).unwrap();
    assert!(err.contains("missing.toml: cannot read the file"), "{err}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "previous");
    // No temporary file left behind either.
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");

    // A syntax error names the line and the key.
    std::fs::write(&bad, "[gait]\nv0 = 0.5.1\n").unwrap();
    let o = bin().args(["walk", "--config"]).arg(&bad).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8(o.stderr).unwrap();
    assert!(
        err.starts_with("impactless: error: ") && err.contains("bad.toml:2: v0: TOML syntax error"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn config_default_prints_a_file_that_walks_like_the_defaults() {
    let dir = scratch("default");
    let o = bin().args(["config", "--default"]).output().unwrap();
    assert!(o.status.success());
    let file = dir.join("my.toml");
    std::fs::write(&file, &o.stdout).unwrap();
    let from_file = bin()
        .arg("walk")
        .arg("--config")
        .arg(&file)
        .output()
        .unwrap();
    let built_in = bin().arg("walk").output().unwrap();
    assert!(from_file.status.success() && built_in.status.success());
    assert_eq!(from_file.stdout, built_in.stdout, "identical CSV");
    // Edit, then walk: the "Done when".
    let edited = String::from_utf8(o.stdout)
        .unwrap()
        .replace("steps = 6 ", "steps = 2 ")
        .replace("v0 = 0.5 ", "v0 = 0.4 ");
    std::fs::write(&file, edited).unwrap();
    let o = bin()
        .args(["walk", "--summary", "--config"])
        .arg(&file)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    // T0 = 2 s0/v0 = 0.75 s, T_d = 0.25 s: SS0, DS1, SS1 end at 1.75 s.
    assert!(text.contains("| SS1 | 1 | 1.75 |"), "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// What the conditioning limit promises (spec/05 §5.1, README "Validation"): an f64 solve keeps
/// 6 digits of each solved system's solution as a whole, not of every component relative to
/// its own peak. At g = 1e12 (accepted: the matrices do not involve g) the reactions keep 14
/// digits relative to their largest component, F_y ≈ m g, while F_x, eleven orders smaller
/// (in single support m ẍ_G, independent of g), keeps 2.9 relative to its own peak (issue 25 item 7); at
/// the paper's g both hold. Both sides of the 10⁻⁶ of 6 digits.
#[test]
fn the_six_digits_are_those_of_each_solved_system_as_a_whole() {
    use impactless::analysis::drift_report;
    use impactless::sample::Group;
    for (g, per_column) in [("9.81", true), ("1e12", false)] {
        let text = format!("[model]\ng = {g}\n[gait]\nsteps = 2\n[output]\ndt = 0.05\n");
        checks(&text);
        let c = cfg(&text);
        let input = config::WalkInput {
            model: c.model,
            gait: c.gait,
            dt: c.dt,
            foot: c.foot,
            ground: c.ground,
        };
        let report = drift_report(&input, 256, &impactless::progress::Quiet).unwrap();
        let lambda: Vec<_> = report
            .columns
            .iter()
            .filter(|c| c.group == Group::Lambda)
            .collect();
        let largest = lambda.iter().map(|c| c.peak).fold(0.0, f64::max);
        let worst_abs = lambda.iter().map(|c| c.max_abs).fold(0.0, f64::max);
        assert!(
            worst_abs / largest <= 1e-6,
            "g = {g}: {worst_abs} of {largest}"
        );
        let fx = lambda.iter().find(|c| c.column == "F_Rx").unwrap();
        assert_eq!(
            fx.max_rel <= 1e-6,
            per_column,
            "g = {g}: F_Rx {}",
            fx.max_rel
        );
    }
}

/// `impactless simulate` (and the commands that read less of the file) on bad and borderline
/// settings (issue 25): the status, the error lines (every problem of a run, each naming the
/// file, line and keys), and no output file on a refusal.
fn simulate_with(
    dir: &std::path::Path,
    config: &str,
    args: &[&str],
) -> (Option<i32>, String, String) {
    let file = dir.join("my.toml");
    std::fs::write(&file, config).unwrap();
    let csv = dir.join("sim.csv");
    let _ = std::fs::remove_file(&csv);
    let o = bin()
        .arg("simulate")
        .args(args)
        .arg("--config")
        .arg(&file)
        .arg("--out")
        .arg(&csv)
        .current_dir(dir)
        .output()
        .unwrap();
    let err = String::from_utf8(o.stderr).unwrap();
    assert!(!err.contains("panicked"), "{err}");
    if o.status.code() != Some(0) {
        assert!(!csv.exists(), "no CSV on a refusal or failure: {err}");
    }
    (o.status.code(), err, String::from_utf8(o.stdout).unwrap())
}

/// Asserts exit 2 with exactly the `fragments` lines, in order (each line one problem).
fn refused(dir: &std::path::Path, config: &str, args: &[&str], fragments: &[&[&str]]) {
    let (code, err, _) = simulate_with(dir, config, args);
    assert_eq!(code, Some(2), "{config:?} {args:?}: {err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), fragments.len(), "{config:?} {args:?}: {err}");
    for (line, words) in lines.iter().zip(fragments) {
        assert!(line.starts_with("impactless: error: "), "{line}");
        for w in *words {
            assert!(line.contains(w), "`{line}` should contain `{w}`");
        }
    }
}

/// Asserts exit 0 (a walk, or a fall reported in the summary) and returns the summary.
fn accepted(dir: &std::path::Path, config: &str, args: &[&str]) -> String {
    let (code, err, out) = simulate_with(dir, config, args);
    assert_eq!(code, Some(0), "{config:?} {args:?}: {err}");
    assert!(!out.contains("inf") && !out.contains("NaN"), "{out}");
    out
}

#[test]
fn simulate_reports_every_problem_of_its_sections_with_file_and_line() {
    let dir = scratch("sim-all");
    // Four bad [feedback] keys: four lines (the sign rules, then the bounds).
    refused(
        &dir,
        "[feedback]\nomega = -1\nK_f = -2\nK_f0 = -1\nforce_delay = 2\n",
        &["--steps", "2"],
        &[
            &["my.toml:2: omega = -1", "must not be negative"],
            &["my.toml:4: K_f0 = -1", "must not be negative"],
            &["my.toml:5: force_delay = 2", "0 (exact) or 1"],
            &["my.toml:3: K_f = -2", "must be > -1"],
        ],
    );
    // Six bad [perturbation] keys: six lines.
    refused(
        &dir,
        "[perturbation]\nhip_offset = 1\ntrunk_offset = 90\ntrunk_mass_scale = -1\n\
         push_force = 1e5\npush_duration = -1\nnoise_yd = 1e6\n",
        &["--steps", "2"],
        &[
            &["my.toml:4: trunk_mass_scale = -1", "positive"],
            &["my.toml:6: push_duration = -1", "must not be negative"],
            &["my.toml:2: hip_offset = 1", "≤ 0.1 m"],
            &["my.toml:3: trunk_offset = 90", "≤ 45 deg"],
            &["my.toml:5: push_force = 1e5", "≤ 10000 N"],
            &["my.toml:7: noise_yd = 1e6", "must be ≤ 1"],
        ],
    );
    // A named scenario replaces the file's [perturbation]: not read, not checked.
    accepted(
        &dir,
        "[perturbation]\nhip_offset = 1\n",
        &["--steps", "2", "--scenario", "offset"],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn noise_has_an_upper_bound_checked_on_both_sides() {
    let dir = scratch("sim-noise");
    // At the bounds (spec/06 §6.11) the noisy walk runs; beyond them it is refused (issue 25
    // item 4: σ_ẏ = 1e6 made NaN rows and a "fall").
    for (key, at, beyond) in [
        ("noise_y", "0.1", "1e12"),
        ("noise_yd", "1", "1e6"),
        ("noise_lambda", "10000", "10001"),
    ] {
        let out = accepted(
            &dir,
            &format!("[perturbation]\n{key} = {at}\n"),
            &["--steps", "2"],
        );
        assert!(out.contains("did not fall"), "{key} = {at}: {out}");
        refused(
            &dir,
            &format!("[perturbation]\n{key} = {beyond}\n"),
            &["--steps", "2"],
            &[&[
                &format!("my.toml:2: {key} = {beyond}"),
                "noise standard deviation must be ≤",
            ]],
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_force_integral_rate_is_checked_against_rk4s_limit_on_both_sides() {
    let dir = scratch("sim-kf");
    // Rate K_f0/(1 + K_f) with K_f0 = 30 /s, h* = 1/300 s: the limit 2.7853 is crossed at
    // K_f = 30/(300·2.7853) − 1 = −0.96410. K_f = −0.96 (rate·h = 2.5) walks, −0.964 (2.78)
    // is accepted, −0.965 (2.86) and −0.97 (3.33, where RK4 diverged) are refused.
    let out = accepted(&dir, "[feedback]\nK_f = -0.96\n", &[]);
    assert!(out.contains("did not fall"), "{out}");
    accepted(&dir, "[feedback]\nK_f = -0.964\n", &["--steps", "2"]);
    for kf in ["-0.965", "-0.97"] {
        refused(
            &dir,
            &format!("[feedback]\nK_f = {kf}\n"),
            &["--steps", "2"],
            &[&[
                "K_f0 = 30 (default)",
                &format!("my.toml:2: K_f = {kf}"),
                "K_f0/(1 + K_f)",
                "h = 0.003333 s",
                "stability limit 2.7853",
            ]],
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_step_is_compared_with_the_dynamics_time_scale_on_both_sides() {
    let dir = scratch("sim-scale");
    // Gravity: the thigh's pendulum √(m1 g c1/J1) = 6.745 /s at g = 9.81, so rate·h ≤ 1 with
    // h* = 1/300 s holds up to g = 9.81·(300/6.745)² = 19 406 m/s².
    accepted(&dir, "[model]\ng = 19000\n", &["--steps", "2"]);
    for g in ["20000", "1e12"] {
        refused(
            &dir,
            &format!("[model]\ng = {g}\n"),
            &["--steps", "2"],
            &[&[
                "time scale",
                "the thigh's pendulum",
                &format!("my.toml:2: g = {g}"),
            ]],
        );
    }
    // Motion: the swing ankle's peak speed 3.75 s/T_s over the shorter link (0.3 m), K = 6.
    // v0 = 10: 208 /s, h* = 1/300 s: 0.69; v0 = 20: 417 /s, h* = 3.75 ms: 1.56.
    accepted(&dir, "[gait]\nv0 = 10\n", &[]);
    for v0 in ["20", "1000"] {
        refused(
            &dir,
            &format!("[gait]\nv0 = {v0}\n"),
            &[],
            &[&[
                "time scale",
                "swing ankle's peak speed",
                &format!("my.toml:2: v0 = {v0}"),
            ]],
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn only_what_a_run_uses_is_checked_and_the_documented_step_range_holds() {
    let dir = scratch("sim-uses");
    // The whole documented range (0, 0.05] with the default gains: the step taken is
    // h* = min(h, dt-interval) (0.01 s at dt = 0.01; 0.05 s at dt = 0.05: ω h = 1, rate 20 /s).
    accepted(&dir, "", &["--steps", "2", "--step", "0.05"]);
    accepted(
        &dir,
        "",
        &["--steps", "2", "--step", "0.05", "--dt", "0.05"],
    );
    // Gains that are not used are not checked: K_f0 = 500 /s (rate 500/1.5 = 333 /s, times
    // h* = 0.01 s: 3.3) is too fast with feedback, and irrelevant without it.
    accepted(
        &dir,
        "[feedback]\nK_f0 = 500\n",
        &["--steps", "2", "--step", "0.05", "--no-feedback"],
    );
    refused(
        &dir,
        "[feedback]\nK_f0 = 500\n",
        &["--steps", "2", "--step", "0.05"],
        &[&[
            "my.toml:2: K_f0 = 500",
            "K_f = 0.5 (default)",
            "h = 0.010000 s",
        ]],
    );
    // ω h ≤ 1 exactly at the step taken: ω = 300 /s with h* = 1/300 s is accepted, 301 not.
    accepted(&dir, "[feedback]\nomega = 300\n", &["--steps", "2"]);
    refused(
        &dir,
        "[feedback]\nomega = 301\n",
        &["--steps", "2"],
        &[&["my.toml:2: omega = 301", "omega·h ≤ 1"]],
    );
    // walk, dynamics and export do not read [feedback] or [perturbation]; dynamics and export
    // not the gait either (a walk's reach or conditioning does not concern them).
    let cfg = dir.join("other.toml");
    std::fs::write(
        &cfg,
        "[gait]\nh_A = 0.5\n[feedback]\nK_f = -2\n[perturbation]\nhip_offset = 1\n",
    )
    .unwrap();
    let states = dir.join("states.csv");
    std::fs::write(
        &states,
        "x_H,y_H,th_R1,th_R2,th_R3,th_L1,th_L2,th_L3,th_T,d_x_H,d_y_H,d_th_R1,d_th_R2,d_th_R3,d_th_L1,d_th_L2,d_th_L3,d_th_T\n\
         0,0.55,0.1,-0.1,1.5707963267948966,0.1,-0.1,1.5707963267948966,0,0,0,0,0,0,0,0,0,0\n",
    )
    .unwrap();
    // The command with the file; its status and standard error.
    let with_cfg = |args: &[&str]| {
        let o = bin()
            .args(args)
            .arg("--config")
            .arg(&cfg)
            .current_dir(&dir)
            .output()
            .unwrap();
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    for args in [
        vec!["dynamics", "--states", "states.csv"],
        vec!["export", "--format", "urdf"],
        vec!["export", "--format", "mjcf"],
    ] {
        let (code, err) = with_cfg(&args);
        assert_eq!(code, Some(0), "{args:?}: {err}");
    }
    std::fs::write(
        &cfg,
        "[feedback]\nK_f = -2\n[perturbation]\nhip_offset = 1\n",
    )
    .unwrap();
    let (code, err) = with_cfg(&["walk", "--steps", "2"]);
    assert_eq!(code, Some(0), "{err}");
    // A bad model is refused by each of them, with its line.
    std::fs::write(&cfg, "[model]\nm1 = -1\n").unwrap();
    for args in [
        vec!["dynamics", "--states", "states.csv"],
        vec!["export", "--format", "urdf"],
        vec!["walk"],
    ] {
        let (code, err) = with_cfg(&args);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains("other.toml:2: m1 = -1"), "{args:?}: {err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn unmeasured_steps_are_null_and_a_long_precision_is_refused() {
    let dir = scratch("sim-fall");
    // The feedforward-only walk falls in its fifth step (README "Closed loop"): the steps it
    // never reached have no figures — null in JSON, "—" in Markdown, never inf or 0.
    let (code, err, out) = simulate_with(&dir, "", &["--no-feedback", "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    let t_fall = json["fell"]["t"].as_f64().expect("falls");
    let steps = json["steps"].as_array().unwrap();
    let mut unmeasured = 0;
    for s in steps {
        let reached = s["start"].as_f64().unwrap() <= t_fall;
        for key in [
            "max_phi_star",
            "max_delta_lambda",
            "max_delta_tau",
            "max_y_error",
            "min_fy",
            "max_friction",
        ] {
            assert_eq!(
                s[key].is_null(),
                !reached,
                "step {}: {key} = {}",
                s["step"],
                s[key]
            );
        }
        unmeasured += usize::from(!reached);
    }
    assert!(unmeasured >= 1, "{out}");
    let md = accepted(&dir, "", &["--no-feedback"]);
    assert!(md.contains("| — | — |"), "{md}");
    // --precision: the estimated work against the limit (spec/06 §6.8).
    refused(
        &dir,
        "",
        &["--precision", "65536"],
        &[&["--precision 65536", "over the limit of 10000000 f64 steps"]],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
