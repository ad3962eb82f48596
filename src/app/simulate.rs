//! `impactless simulate` (README "Closed loop"): resolve and validate the configuration (with
//! its `[feedback]` and `[perturbation]` sections), apply the scenario and the flags, run the
//! closed loop in the requested arithmetic with a bar over its rows, render the summary and
//! the CSV. The library names the run's parameters by their keys; this file words them as the
//! flags that set them (`--step`, `--dt`, `--steps`, `--precision`).

use crate::app::input::{resolve_walk, InputOptions};
use crate::app::progress::Bars;
use crate::config::Precision;
use crate::failure::{BadInput, Failure};
use crate::progress::{Progress, Quiet};
use crate::report::WalkColumns;
use crate::scalar::Decimal;
use crate::simulation::output::{run_columns, run_streaming, summary_text};
use crate::simulation::{validate_run, Perturbation, RunParam, Scenario, Setup};
use crate::validation::Scope;

/// What `impactless simulate` was asked.
#[derive(Clone, Debug, Default)]
pub struct SimulateOptions {
    /// Model, gait, dt, gains and perturbation: defaults, `--config`, `--steps`, `--dt`.
    pub input: InputOptions,
    /// A named scenario (replaces the file's `[perturbation]`).
    pub scenario: Option<String>,
    /// `--no-feedback`: τ_n only.
    pub no_feedback: bool,
    /// Integrator step bound, s (default [`Setup::default`]'s).
    pub step: Option<Decimal>,
    /// `--precision` (f64 if `None`).
    pub precision: Option<Precision>,
    /// `--seed` of the noise.
    pub seed: Option<u64>,
    /// The summary as JSON instead of Markdown.
    pub json: bool,
}

/// The results in memory: the summary (Markdown or JSON) and the rows as typed columns.
pub struct SimulateOutput {
    /// The summary (Markdown or JSON).
    pub summary: Vec<u8>,
    /// The CSV's columns, computed values (never re-read from CSV text).
    pub columns: WalkColumns,
}

/// The flag that sets a run parameter: `--step`, `--dt`, `--steps`, `--precision`.
pub fn flag(param: RunParam) -> String {
    format!("--{}", param.key())
}

/// Runs `impactless simulate` and collects its results in memory (the Python package; the
/// command line streams with [`simulate_to`]).
pub fn simulate_output(opts: &SimulateOptions) -> Result<SimulateOutput, Failure> {
    let run = planned_run(opts)?;
    let (outcome, columns) = run_columns(&run.setup, run.bits, &Quiet)?;
    Ok(SimulateOutput {
        summary: summary_text(&run.name, &outcome, opts.json).into_bytes(),
        columns,
    })
}

/// The run `opts` asks for, resolved and validated as `impactless simulate` resolves it (the
/// same messages), with its scenario's name: the Python package's `Controller` and `scenario`.
pub fn resolved_setup(opts: &SimulateOptions) -> Result<(String, Setup), Failure> {
    let run = planned_run(opts)?;
    Ok((run.name, run.setup))
}

/// A run resolved, validated and ready: the setup, its scenario's name, the arithmetic and
/// the number of rows it will produce.
struct PlannedRun {
    setup: Setup,
    name: String,
    bits: Option<u32>,
    rows: u64,
}

/// The scenario's name and perturbation: the named scenario, else the file's
/// `[perturbation]` (`nominal` when it perturbs nothing).
fn perturbation_of(
    opts: &SimulateOptions,
    file: &Perturbation,
) -> Result<(String, Perturbation), Failure> {
    Ok(match &opts.scenario {
        Some(text) => {
            let sc = Scenario::parse(text).map_err(|e| BadInput(e.0))?;
            (sc.name().to_string(), sc.perturbation())
        }
        None if *file == Perturbation::default() => {
            ("nominal".to_string(), Perturbation::default())
        }
        None => ("[perturbation]".to_string(), file.clone()),
    })
}

/// Runs `impactless simulate`: bad configuration, gains, scenario or perturbation is
/// [`Failure::BadInput`] (one line per problem, the flags named), a failed computation
/// [`Failure::Computation`]; a fall is a result (in the summary), not a failure. The CSV rows
/// stream to `csv` (when given) as the closed loop produces them; `progress` counts them (a
/// bar labelled "closed loop `NAME`" with [`Bars`]). Returns the summary (Markdown or JSON).
pub fn simulate_to(
    opts: &SimulateOptions,
    csv: Option<&mut dyn std::io::Write>,
    progress: &dyn Progress,
) -> Result<Vec<u8>, Failure> {
    let run = planned_run(opts)?;
    progress.stage(
        &format!("closed loop `{}`", run.name),
        Some(run.rows),
        "rows",
    );
    let outcome = run_streaming(&run.setup, run.bits, csv, progress);
    progress.finish();
    Ok(summary_text(&run.name, &outcome?, opts.json).into_bytes())
}

/// Resolves and validates what `opts` asks (bad input is [`Failure::BadInput`], the flags
/// named) into a run ready to start.
fn planned_run(opts: &SimulateOptions) -> Result<PlannedRun, Failure> {
    // Checked: what this run reads — the gains only with feedback, the file's perturbation
    // only when no named scenario replaces it.
    let scope = Scope::ClosedLoop {
        feedback: !opts.no_feedback,
        perturbation: opts.scenario.is_none(),
    };
    let (config, checks) = resolve_walk(&opts.input, scope)?;
    let (name, perturbation) = perturbation_of(opts, &config.perturbation)?;
    let defaults = Setup::default();
    let setup = Setup {
        model: config.model,
        gait: config.gait,
        gains: config.feedback,
        feedback: !opts.no_feedback,
        perturbation,
        dt: config.dt,
        step: opts.step.clone().unwrap_or(defaults.step),
        seed: opts.seed.unwrap_or(defaults.seed),
        baumgarte: defaults.baumgarte,
        contact: config.plant.contact,
        foot: config.foot,
        ground: config.ground,
        sources: Some(config.sources),
        sampled: None,
    };
    let bits = match opts.precision.unwrap_or(Precision::F64) {
        Precision::F64 => None,
        Precision::Bits(b) => Some(b),
    };
    validate_run(&setup, bits).map_err(|e| e.into_failure(&flag))?;
    Ok(PlannedRun {
        setup,
        name,
        bits,
        rows: checks.rows,
    })
}

/// [`simulate_to`] with a bar on standard error when `show` (and it is a terminal).
pub fn simulate_with_bar(
    opts: &SimulateOptions,
    csv: Option<&mut dyn std::io::Write>,
    show: bool,
) -> Result<Vec<u8>, Failure> {
    simulate_to(opts, csv, &Bars::new(show, ""))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What a run tells its progress: one stage named after the scenario, its length the
    /// validation's bound on the rows (`Checks::rows`, an upper bound), one unit per CSV row,
    /// then the end of the stage.
    #[test]
    fn progress_counts_every_row_of_the_csv() {
        use std::sync::Mutex;
        /// The stages (label, length), the units advanced, the stages finished.
        #[derive(Default)]
        struct Told {
            stages: Vec<(String, u64)>,
            advanced: u64,
            finished: u32,
        }
        #[derive(Default)]
        struct Counted(Mutex<Told>);
        impl Progress for Counted {
            fn stage(&self, label: &str, len: Option<u64>, unit: &'static str) {
                let len = len.expect("a counted stage");
                let stage = (format!("{label} ({unit})"), len);
                self.0.lock().unwrap().stages.push(stage);
            }
            fn advance(&self, n: u64) {
                self.0.lock().unwrap().advanced += n;
            }
            fn finish(&self) {
                self.0.lock().unwrap().finished += 1;
            }
        }
        let opts = SimulateOptions {
            scenario: Some("push".into()),
            input: InputOptions {
                steps: Some(2),
                ..InputOptions::default()
            },
            ..SimulateOptions::default()
        };
        let counted = Counted::default();
        let mut csv = Vec::new();
        simulate_to(&opts, Some(&mut csv), &counted).unwrap();
        let rows = String::from_utf8(csv).unwrap().lines().count() as u64 - 1;
        let Told {
            stages,
            advanced,
            finished,
        } = counted.0.into_inner().unwrap();
        assert_eq!(stages.len(), 1);
        assert_eq!(stages[0].0, "closed loop `push` (rows)");
        assert!(stages[0].1 >= rows, "{} < {rows}", stages[0].1);
        assert_eq!((advanced, finished), (rows, 1));
    }

    /// The library names the parameter by its key; the command line words the flag, as it
    /// always printed it.
    #[test]
    fn a_bad_step_names_the_flag_here_and_the_key_below() {
        let setup = Setup {
            step: "0".parse().unwrap(),
            ..Setup::default()
        };
        let e = validate_run(&setup, None).unwrap_err();
        assert_eq!(e.to_string(), "step 0 s must be in (0, 0.05]");
        let opts = SimulateOptions {
            step: Some("0".parse().unwrap()),
            ..SimulateOptions::default()
        };
        match simulate_output(&opts) {
            Err(Failure::BadInput(BadInput(m))) => assert_eq!(m, "--step 0 s must be in (0, 0.05]"),
            other => panic!("{:?}", other.err()),
        }
    }
}
