//! Certifies the reference mode (spec/04-numerics.md): the MPFR instantiation of the one
//! generic implementation converges with precision, keeps exact decimals exact, carries its
//! precision into worker threads, and bounds the f64 drift.
//!
//! Independent references: the reference at a higher precision (512 bits) for the reference
//! itself; exact rational arithmetic (rug::Rational) for the parameters; the 256-bit
//! reference for f64.

use impactless::analysis::{column_drift, worst, Lift, Table};
use impactless::model::ModelSpec;
use impactless::program::GaitSpec;
use impactless::reference::{with_precision, Mp};
use impactless::sample::{group_values, values, Group};
use impactless::scalar::{Decimal, Real};
use impactless::walk::{nominal_walk, Sample, WalkPlan};
use rug::{Float, Rational};

fn dt() -> Rational {
    Rational::from((1, 100))
}

fn table<S: Real + Lift>(plan: &WalkPlan<S>, samples: &[Sample<S>], bits: u32) -> Table {
    let names: Vec<String> = plan.timeline.phases.iter().map(|p| p.name()).collect();
    Table::from_samples(samples, &names, bits)
}

fn walk_table_mp(bits: u32, hold: u32) -> Table {
    with_precision(bits, || {
        let (plan, samples) =
            nominal_walk::<Mp>(&ModelSpec::default(), &GaitSpec::default(), &dt()).unwrap();
        table(&plan, &samples, hold)
    })
}

/// The CSV `impactless walk` writes for `input`, in the scalar S.
fn walk_csv<S: Real>(input: &impactless::config::WalkInput) -> String {
    let (plan, samples) =
        nominal_walk::<S>(&input.model, &input.gait, input.dt.rational()).unwrap();
    let mut csv = Vec::new();
    impactless::report::write_csv(&mut csv, &plan, &samples).unwrap();
    String::from_utf8(csv).unwrap()
}

#[test]
fn f64_walk_agrees_with_256_bit_reference() {
    let (plan, samples) =
        nominal_walk::<f64>(&ModelSpec::default(), &GaitSpec::default(), &dt()).unwrap();
    let f = table(&plan, &samples, 256);
    let r = walk_table_mp(256, 256);
    let cols = column_drift(&f, &r, None);
    let w = worst(&cols).unwrap();
    // The chained solves of one sample (C for ÿ, then D_c Bᵀ, then M and C_c M⁻¹ C_cᵀ) have
    // κ₁ ≤ 40, 12 and 850 along the walk (impactless drift); ε·40·850 ≈ 7.5e-12 < 1e-11.
    assert!(
        w.max_rel < 1e-11,
        "worst column {} differs by {:e} at t = {} ({})",
        w.column,
        w.max_rel,
        w.t,
        w.phase
    );
    // And f64 is not trivially equal: the comparison must see rounding (guards a broken lift).
    assert!(
        w.max_rel > 1e-17,
        "f64 and reference identical to {:e}: comparison broken",
        w.max_rel
    );
}

#[test]
fn reference_at_256_bits_agrees_with_512_bits_to_1e_70() {
    let lo = walk_table_mp(256, 512);
    let hi = walk_table_mp(512, 512);
    let cols = column_drift(&lo, &hi, None);
    let w = worst(&cols).unwrap();
    // 2^-256 ≈ 8.6e-78 times the κ ≈ 3.4e4 of the chained solves, times a few hundred
    // roundings, is ~1e-71: 1e-70 is what 256 bits guarantees here.
    assert!(
        w.max_rel < 1e-70,
        "256 vs 512 bits: {} differs by {:e} at t = {}",
        w.column,
        w.max_rel,
        w.t
    );
}

#[test]
fn reference_is_continuous_at_every_switch_to_1e_60() {
    with_precision(256, || {
        let (plan, samples) =
            nominal_walk::<Mp>(&ModelSpec::default(), &GaitSpec::default(), &dt()).unwrap();
        // The quantities continuous at a switch: ÿ, τ, λ.
        let continuous = [Group::Ydd, Group::Tau, Group::Lambda];
        let continuous_values =
            |s: &Sample<Mp>| -> Vec<Mp> { group_values(&s.state, &continuous).cloned().collect() };
        let mut peaks = vec![Mp::from_int(0); 21];
        for s in &samples {
            for (p, v) in peaks.iter_mut().zip(continuous_values(s)) {
                if v.abs() > *p {
                    *p = v.abs();
                }
            }
        }
        let mut switches = 0;
        for w in samples.windows(2) {
            if w[0].t == w[1].t {
                switches += 1;
                for (k, (a, b)) in continuous_values(&w[0])
                    .into_iter()
                    .zip(continuous_values(&w[1]))
                    .enumerate()
                {
                    let jump = (a - b).abs();
                    let scale = if peaks[k].0.is_zero() {
                        Mp::from_int(1)
                    } else {
                        peaks[k].clone()
                    };
                    // Continuity is exact by construction (spec/03 §3.7); at 256 bits the two
                    // one-sided evaluations differ by roundings only, ~1e-74 relative.
                    assert!(
                        (jump.clone() / scale).to_f64() < 1e-60,
                        "switch {} at t = {}: value {k} jumps by {}",
                        plan.timeline.phases[w[1].phase].name(),
                        w[0].t.to_f64(),
                        jump.to_f64()
                    );
                }
            }
        }
        // K = 6 steps: 6 SS + 5 DS phases, 10 switches.
        assert_eq!(switches, 10);
    });
}

#[test]
fn decimal_parameters_reach_the_reference_exactly() {
    with_precision(256, || {
        let model = ModelSpec::default().to_model::<Mp>();
        // m1 = 5.3 kg. Its f64 value is 5.29999999999999982236431605997495353221893310546875.
        let f64_value = Float::with_val(256, 5.3f64);
        let diff = Float::with_val(256, &model.m1.0 - &f64_value);
        // The f64 error of 5.3 is 1.7763568394002505e-16 (exactly 5.3 − f64(5.3)).
        assert!(
            (diff.to_f64() - 1.7763568394002505e-16).abs() < 1e-30,
            "m1 − f64(5.3) = {}",
            diff
        );
        // And the reference's 5.3 is 53/10 to 256 bits: |10·m1 − 53| ≤ 53·2^-256.
        let err = Float::with_val(256, &model.m1.0 * 10u32) - 53u32;
        assert!(err.abs() <= Float::with_val(256, Float::i_exp(53, -256)));
        // The 17th significant digit is where they part (5.299999999999999822… vs 5.300000…).
        let text = model.m1.to_text();
        assert!(
            text.starts_with(
                "5.300000000000000000000000000000000000000000000000000000000000000000000000000"
            ),
            "{text}"
        );
        // A derived constant is rounded once from its exact rational: μ1 = 5.3·0.07 + 2.75·0.3.
        let mu1 = Rational::from((53, 10)) * Rational::from((7, 100))
            + Rational::from((275, 100)) * Rational::from((3, 10));
        assert_eq!(model.mu1.0, Float::with_val(256, &mu1));
    });
}

#[test]
fn decimal_text_round_trips_through_the_reference_print() {
    with_precision(256, || {
        let d: Decimal = "0.145".parse().unwrap();
        let v = Mp::from_decimal(&d);
        // 79 significant digits print a 256-bit float without loss: parse back, same value.
        let back = Float::with_val(256, Float::parse(v.to_text()).unwrap());
        assert_eq!(back, v.0);
    });
}

#[test]
fn parallel_runs_at_different_precisions_do_not_interfere() {
    // Two threads walk at 128 and 512 bits at the same time, each on rayon workers; every
    // number each produces must carry its own thread's precision.
    let run = |bits: u32| {
        std::thread::spawn(move || {
            with_precision(bits, || {
                let (_, samples) = nominal_walk::<Mp>(
                    &ModelSpec::default(),
                    &GaitSpec {
                        steps: 2,
                        ..GaitSpec::default()
                    },
                    &Rational::from((1, 20)),
                )
                .unwrap();
                samples
                    .iter()
                    .flat_map(|s| values(&s.state).map(|v| v.0.prec()).collect::<Vec<_>>())
                    .collect::<Vec<u32>>()
            })
        })
    };
    let (a, b) = (run(128), run(512));
    let (a, b) = (a.join().unwrap(), b.join().unwrap());
    assert!(!a.is_empty() && a.iter().all(|p| *p == 128));
    assert!(!b.is_empty() && b.iter().all(|p| *p == 512));
}

#[test]
fn compare_reports_a_deliberate_perturbation_at_its_row_and_column() {
    use impactless::analysis::compare;
    use impactless::config::{Precision, WalkInput};
    let input = WalkInput {
        model: ModelSpec::default(),
        gait: GaitSpec {
            steps: 3,
            ..GaitSpec::default()
        },
        dt: "0.05".parse().unwrap(),
        ..WalkInput::default()
    };
    let text = walk_csv::<f64>(&input);
    // Unperturbed f64 output agrees with the reference (f64 drift is ~1e-14, see above).
    let clean = compare(&text, "clean.csv", &input, Precision::Bits(256), 1e-9).unwrap();
    assert!(clean.pass, "{:?}", clean.worst);
    // Perturb F_Ly by 1e-6 of its value on a row past the start where L carries load.
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    let col = header.iter().position(|c| *c == "F_Ly").unwrap();
    let row = (10..lines.len())
        .find(|i| {
            lines[*i]
                .split(',')
                .nth(col)
                .unwrap()
                .parse::<f64>()
                .unwrap()
                > 100.0
        })
        .unwrap();
    let mut fields: Vec<String> = lines[row].split(',').map(String::from).collect();
    let t_expected: f64 = fields[0].parse().unwrap();
    let v: f64 = fields[col].parse().unwrap();
    fields[col] = format!("{}", v * (1.0 + 1e-6));
    lines[row] = fields.join(",");
    let bad = compare(
        &lines.join("\n"),
        "bad.csv",
        &input,
        Precision::Bits(256),
        1e-9,
    )
    .unwrap();
    assert!(!bad.pass);
    let w = bad.worst.unwrap();
    assert_eq!(w.column, "F_Ly");
    assert_eq!(w.t, t_expected);
    assert_eq!(w.phase, fields[1]);
    // The reported size is the perturbation relative to the column peak (|v|·1e-6 / peak).
    let expected = v.abs() * 1e-6 / w.peak;
    assert!(
        (w.max_rel - expected).abs() < 1e-3 * expected,
        "{} vs {}",
        w.max_rel,
        expected
    );
}

#[test]
fn compare_rejects_a_file_that_is_not_a_walk() {
    use impactless::analysis::compare;
    use impactless::config::{Precision, WalkInput};
    let input = WalkInput {
        model: ModelSpec::default(),
        gait: GaitSpec {
            steps: 2,
            ..GaitSpec::default()
        },
        dt: "0.1".parse().unwrap(),
        ..WalkInput::default()
    };
    let missing = compare(
        "t,phase,x_H\n0,SS0,0\n",
        "m.csv",
        &input,
        Precision::F64,
        1e-9,
    )
    .err()
    .unwrap();
    let missing = missing.to_string();
    assert!(
        missing.contains("missing column(s)") && missing.contains("tau_R1"),
        "{missing}"
    );
    let text = walk_csv::<f64>(&input);
    // Move the first data row to a time that is not in its phase (SS0 spans [0, 0.6]).
    let shifted = text.replacen("\n0,SS0,", "\n0.7,SS0,", 1);
    let off = compare(&shifted, "off.csv", &input, Precision::F64, 1e-9)
        .err()
        .unwrap();
    let off = off.to_string();
    assert!(
        off.contains("off.csv:2") && off.contains("not in phase SS0"),
        "{off}"
    );
}

#[test]
fn reference_csv_at_256_bits_certifies_against_512_bits() {
    use impactless::analysis::compare;
    use impactless::config::{Precision, WalkInput};
    let input = WalkInput {
        model: ModelSpec::default(),
        gait: GaitSpec {
            steps: 2,
            ..GaitSpec::default()
        },
        dt: "0.1".parse().unwrap(),
        ..WalkInput::default()
    };
    let text = with_precision(256, || walk_csv::<Mp>(&input));
    // The printed switch times (0.6 prints as 0.6000…035 at 256 bits) must still be on the walk.
    let report = compare(&text, "w256.csv", &input, Precision::Bits(512), 1e-70).unwrap();
    // 79 printed digits carry the 256-bit values exactly; 256 vs 512 bits differ by ~1e-75
    // (reference_at_256_bits_agrees_with_512_bits_to_1e_70).
    assert!(report.pass, "{:?}", report.worst);
    assert!(
        report.worst.unwrap().max_rel > 0.0,
        "256 and 512 bits cannot agree exactly"
    );
}

/// spec/04-numerics.md §4.4: an operation on values of two precisions is a bug that debug
/// builds catch (rug would silently keep the left operand's precision).
#[test]
#[cfg(debug_assertions)]
fn mixing_precisions_is_caught_in_debug_builds() {
    use impactless::reference::{with_precision, Mp};
    use impactless::Real;
    let a = with_precision(128, || Mp::from_int(3));
    let b = with_precision(256, || Mp::from_int(5));
    // Same precision: fine.
    let c = with_precision(256, || Mp::from_int(7));
    assert_eq!((b.clone() + c).to_f64(), 12.0);
    let mixed = std::panic::catch_unwind(move || a + b);
    assert!(mixed.is_err(), "a 128-bit + 256-bit sum was not caught");
}
