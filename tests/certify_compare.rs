//! `compare` at its threshold. A file that differs from the reference by 2× the tolerance
//! (relative to the column's peak) must DIFFER, one at 0.5× must AGREE, and so must the
//! pair 1.001× / 0.999×: a `compare` that accepted errors 10× its tolerance, or measured
//! against the wrong scale, fails here. The verdict line the command prints must agree with
//! its exit status (0 AGREES, 1 DIFFERS) and with the `pass` of its JSON.
//!
//! The file is the 256-bit reference's own CSV (79 digits: it carries the 256-bit values
//! exactly), so before the perturbation it agrees with the 256-bit reference to ~1e-75, far
//! below the 1e-3·tol resolution the threshold test needs. The perturbation is exact decimal
//! arithmetic on the printed value: δ = f · tol · peak, with peak the column's max |value|.

use impactless::analysis::compare;
use impactless::config::Precision;
use impactless::config::WalkInput;
use impactless::model::ModelSpec;
use impactless::program::GaitSpec;
use impactless::reference::{with_precision, Mp};
use impactless::walk::nominal_walk;
use impactless::Decimal;
use rug::Rational;
use std::process::Command;

/// The tolerance under test, as the command line spells it.
const TOL: &str = "1e-6";

/// One column of each group (y, ẏ, ÿ, τ, λ).
const COLUMNS: [&str; 5] = ["th_R1", "d_x_H", "dd_th_R2", "tau_R3", "F_Ly"];

fn input() -> WalkInput {
    WalkInput {
        model: ModelSpec::default(),
        gait: GaitSpec {
            steps: 2,
            ..GaitSpec::default()
        },
        dt: "0.1".parse().unwrap(),
        ..WalkInput::default()
    }
}

/// The 256-bit reference walk as `impactless walk --precision 256` writes it.
fn reference_csv(input: &WalkInput) -> String {
    with_precision(256, || {
        let (plan, samples) =
            nominal_walk::<Mp>(&input.model, &input.gait, input.dt.rational()).unwrap();
        let mut csv = Vec::new();
        impactless::report::write_csv(&mut csv, &plan, &samples).unwrap();
        String::from_utf8(csv).unwrap()
    })
}

/// `text` with column `name` moved by `factor`·tol·peak on the row of its peak (exactly).
fn perturbed(text: &str, name: &str, factor: Rational) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let col = lines[0].split(',').position(|c| c == name).unwrap();
    let value = |l: &str| l.split(',').nth(col).unwrap().parse::<Decimal>().unwrap();
    let (row, peak) = (1..lines.len())
        .map(|i| (i, Rational::from(value(&lines[i]).rational().abs_ref())))
        .max_by(|a, b| a.1.cmp(&b.1))
        .unwrap();
    assert!(peak > 0, "{name} is identically zero");
    let tol = TOL.parse::<Decimal>().unwrap().rational().clone();
    let delta = factor * tol * &peak;
    let mut fields: Vec<String> = lines[row].split(',').map(String::from).collect();
    let moved: Rational = value(&lines[row]).rational() + delta;
    fields[col] = Decimal::from_rational(moved).to_string();
    lines[row] = fields.join(",");
    lines.join("\n") + "\n"
}

fn factor(num: i32, den: i32) -> Rational {
    Rational::from((num, den))
}

#[test]
fn compare_differs_at_twice_and_agrees_at_half_the_tolerance() {
    let input = input();
    let text = reference_csv(&input);
    let tol: f64 = TOL.parse().unwrap();
    let clean = compare(&text, "clean.csv", &input, Precision::Bits(256), tol).unwrap();
    let base = clean.worst.as_ref().unwrap().max_rel;
    eprintln!("unperturbed 256-bit CSV against the 256-bit reference: {base:.3e}");
    // 79 printed digits of 256-bit values: agreement to the last bits.
    assert!(clean.pass && base <= 1e-70, "{base:e}");
    for name in COLUMNS {
        for (f, pass) in [
            (factor(2, 1), false),
            (factor(1, 2), true),
            (factor(1001, 1000), false),
            (factor(999, 1000), true),
            (factor(-2, 1), false),
            (factor(-1, 2), true),
        ] {
            let r = compare(
                &perturbed(&text, name, f.clone()),
                "p.csv",
                &input,
                Precision::Bits(256),
                tol,
            )
            .unwrap();
            let w = r.worst.unwrap();
            eprintln!(
                "{name} moved by {:.3}·tol·peak: worst {} {:.6e} → {}",
                f.to_f64(),
                w.column,
                w.max_rel,
                if r.pass { "AGREES" } else { "DIFFERS" }
            );
            assert_eq!(r.pass, pass, "{name}, factor {f}: {:e}", w.max_rel);
            assert_eq!(w.column, name);
            // The measured difference is the perturbation (relative to the column's peak,
            // which moved by at most 2·tol of itself when the peak row was moved): 1e-5.
            let want = f.to_f64().abs() * tol;
            assert!(
                (w.max_rel - want).abs() <= 1e-5 * want,
                "{name}: measured {:e}, put in {want:e}",
                w.max_rel
            );
        }
    }
}

/// Runs `impactless compare FILE --steps 2 --dt 0.1 --tol TOL [extra]`.
fn run(file: &std::path::Path, extra: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_impactless"))
        .arg("compare")
        .arg(file)
        .args(["--steps", "2", "--dt", "0.1", "--tol", TOL])
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn verdict_line_agrees_with_exit_status() {
    let input = input();
    let text = reference_csv(&input);
    let dir = std::env::temp_dir().join(format!("impactless-compare-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (f, agrees) in [(factor(2, 1), false), (factor(1, 2), true)] {
        let path = dir.join(format!("walk-{}.csv", f.to_f64()));
        std::fs::write(&path, perturbed(&text, "F_Ly", f.clone())).unwrap();
        let out = run(&path, &[]);
        let stdout = String::from_utf8(out.stdout).unwrap();
        let stderr = String::from_utf8(out.stderr).unwrap();
        let verdict = stdout.lines().rev().find(|l| !l.is_empty()).unwrap();
        eprintln!(
            "factor {f}: exit {:?}, verdict: {verdict}",
            out.status.code()
        );
        let (word, code) = if agrees {
            ("AGREES", 0)
        } else {
            ("DIFFERS", 1)
        };
        assert_eq!(out.status.code(), Some(code), "{stdout}{stderr}");
        assert!(
            verdict.starts_with(&format!("{word}: worst column F_Ly ")),
            "{verdict}"
        );
        // The number in the verdict is the measured difference, and it is on the side of
        // the tolerance the word says.
        let rel: f64 = verdict
            .split(": ")
            .nth(2)
            .and_then(|s| s.split(' ').next())
            .unwrap()
            .parse()
            .unwrap();
        let tol: f64 = TOL.parse().unwrap();
        assert_eq!(rel <= tol, agrees, "{verdict}");
        assert!((rel - f.to_f64() * tol).abs() <= 1e-3 * tol, "{verdict}");
        // The same verdict on stderr, for scripts that discard stdout.
        assert!(stderr.contains(verdict), "{stderr}");
        // --json: `pass` says the same as the exit status.
        let out = run(&path, &["--json"]);
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(out.status.code(), Some(code));
        assert_eq!(json["pass"], serde_json::Value::Bool(agrees), "{json}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The library names what the command line words as flags by their parameters: the row
/// limit `max_rows` (or as its caller names it), the tolerance `tol`, and another command's
/// CSV by what asks for it (`coordinates = joint`); `impactless compare` says `--max-rows`
/// and `--coordinates joint` (tests/cli_bad_input.rs).
#[test]
fn compare_errors_name_the_parameter() {
    use impactless::analysis::{compare_reader, CompareError, OtherCsv};
    use impactless::config::RowLimit;
    let input = input();
    let text = reference_csv(&input);
    let rows = text.lines().count() as u64 - 1;
    let limited = |limit: RowLimit| {
        compare_reader(
            text.as_bytes(),
            "w.csv",
            &input,
            Precision::F64,
            1e-9,
            limit,
        )
        .unwrap_err()
        .to_string()
    };
    let e = limited(RowLimit::new(rows - 1));
    assert!(
        e.starts_with(&format!(
            "w.csv:{}: more than {} data rows",
            rows + 1,
            rows - 1
        )) && e.ends_with("raise it with max_rows"),
        "{e}"
    );
    let e = limited(RowLimit::new(rows - 1).named("--max-rows"));
    assert!(e.ends_with("raise it with --max-rows"), "{e}");
    assert!(compare_reader(
        text.as_bytes(),
        "w.csv",
        &input,
        Precision::F64,
        1e-9,
        RowLimit::new(rows)
    )
    .is_ok());
    let e = compare(&text, "w.csv", &input, Precision::F64, -1.0).unwrap_err();
    assert!(
        e.to_string().starts_with("tol = -1: the tolerance is"),
        "{e}"
    );
    // A joint-coordinate CSV: typed, and worded by the library or by its caller.
    let joint = impactless::export::joint_csv_header() + "\n";
    let e = compare(&joint, "j.csv", &input, Precision::F64, 1e-9).unwrap_err();
    assert_eq!(
        e,
        CompareError::OtherCsv {
            file: "j.csv".into(),
            line: 1,
            csv: OtherCsv::JointCoordinates
        }
    );
    assert!(e.to_string().starts_with(
        "j.csv:1: this is the joint-coordinate CSV of `impactless walk` with coordinates = joint; \
         compare takes"
    ));
    let worded = e.worded(|_| "`X`".into()).to_string();
    assert!(worded.starts_with("j.csv:1: this is the joint-coordinate CSV of `X`; compare takes"));
}
