//! The motion loop's errors decay at the rate spec/06 §6.3 states (issue 18: the stability of
//! every stabilising term, shown on its own): with K_p = ω², K_c = 2ω each program error of
//! rows (a) — hip x, hip height, trunk angle — is critically damped,
//! e(t) = (e₀ + (ė₀ + ω e₀) t) e^{−ωt}.
//!
//! Reference: that closed form, with e₀, ė₀ read from the run's first row; the run is the
//! closed loop of `impactless simulate --scenario offset` (plant = model, exact force loop),
//! whose rows are compared with it over the first single support. Both sides: the same rows
//! against the closed form with ω 20 % off miss it by far more than the tolerance.

use impactless::feedback::GainSpec;
use impactless::model::{TH_T, X_H, Y_H};
use impactless::simulation::{simulate, Row, Scenario, Setup};

fn run(omega: &str) -> (f64, Vec<Row<f64>>) {
    let setup = Setup {
        perturbation: Scenario::Offset.perturbation(),
        feedback: true,
        gains: GainSpec {
            omega: omega.parse().unwrap(),
            ..GainSpec::default()
        },
        ..Setup::default()
    };
    let mut rows = Vec::new();
    simulate::<f64>(&setup, &mut |r| rows.push(r.clone())).unwrap();
    (omega.parse().unwrap(), rows)
}

/// The largest |e(t) − closed form| over the rows of the first single support, relative to
/// the largest |e|, for the error of coordinate `c` with the closed form's rate `omega`.
fn misfit(rows: &[Row<f64>], c: usize, omega: f64) -> (f64, f64) {
    let e = |r: &Row<f64>| r.y[c] - r.y_nominal[c];
    let first = &rows[0];
    let (e0, t0) = (e(first), first.t);
    // ė₀: the plant starts at rest, as the nominal walk does (ẏ_n(0) = 0).
    let ed0 = first.yd[c];
    let ss0: Vec<&Row<f64>> = rows.iter().take_while(|r| r.phase == 0).collect();
    let scale = ss0.iter().map(|r| e(r).abs()).fold(0.0, f64::max);
    let worst = ss0
        .iter()
        .map(|r| {
            let t = r.t - t0;
            let form = (e0 + (ed0 + omega * e0) * t) * (-omega * t).exp();
            (e(r) - form).abs()
        })
        .fold(0.0, f64::max);
    (worst / scale, scale)
}

#[test]
fn program_errors_are_critically_damped_at_omega() {
    for omega in ["20", "35"] {
        let (w, rows) = run(omega);
        assert!(rows.len() > 100 && rows[0].t == 0.0);
        for (c, name) in [(X_H, "x_H"), (TH_T, "th_T")] {
            let (fit, scale) = misfit(&rows, c, w);
            let (slow, _) = misfit(&rows, c, 0.8 * w);
            let (fast, _) = misfit(&rows, c, 1.2 * w);
            eprintln!(
                "omega {w}: {name} error peak {scale:.3e}, off the closed form by {fit:.2e} of it (ω·0.8: {slow:.2e}, ω·1.2: {fast:.2e})"
            );
            // The law decouples to first order about the nominal state (spec/06 §6.4): the
            // closed form holds to second order in the offset, a few % of the error at the
            // scenario's offsets; a rate 20 % off is wrong by tens of %.
            assert!(scale > 1e-3, "{name}: the offset must be there to decay");
            assert!(fit < 0.05, "{name} at omega {w}: {fit:.3e}");
            assert!(
                slow > 3.0 * fit && fast > 3.0 * fit,
                "{name}: {slow:e} {fast:e} vs {fit:e}"
            );
        }
        // The hip height starts on its program (the offset is horizontal): the loop keeps it
        // there to second order, (1 cm)² / (l1 + l2) ≈ 1.5e-4 m at most.
        let (_, y_peak) = misfit(&rows, Y_H, w);
        eprintln!("omega {w}: y_H error peak {y_peak:.3e}");
        assert!(y_peak < 1.5e-4, "{y_peak:e}");
    }
}
