//! The certificate's map of the gaits around the configured one (spec/05 §5.3): a 5 × 5 sweep
//! over `gait.v0` and `gait.s`, v0 (1 + k/10) and s (1 + k/25) for k = −2 … 2, for both force
//! programs, each point computed as `impactless sweep` computes it ([`crate::sweep`]) and
//! drawn by the sweep's own map ([`crate::figures::sweep_map`]), the feasible regions outlined.
//! Its cost is bounded: 50 walks with the diagnostics, 0.7 s of CPU for the default walk and
//! 0.2 s for K = 2 (measured; a walk the report accepts has at most its row limit of rows).

use crate::config::{Config, RowLimit, Source, WalkInput};
use crate::failure::Failure;
use crate::figures::sweep_map::{sweep_map, SweepMap};
use crate::figures::Figure;
use crate::markdown::Table;
use crate::scalar::Decimal;
use crate::sweep::{parse_axis, run_sweep, Grid, Outcome, PointOptions, SweepRow};
use rug::Rational;

/// The map's files, one per force program (in the order of the program's spellings).
pub const GAIT_MAP_FIGURES: [&str; 2] = ["gait_map_paper.svg", "gait_map_zmp-blend.svg"];

/// Values per axis, centred on the configured value.
const SIDE: i32 = 5;

/// The relative spacing of v0 and of s.
const SPACING: [(i32, i32); 2] = [(1, 10), (1, 25)];

/// The section: its Markdown and its figures.
pub struct GaitMap {
    /// The paragraph and the table of counts.
    pub markdown: String,
    /// One map per force program.
    pub figures: Vec<Figure>,
}

/// `value` (1 + k·num/den) for k = −2 … 2, as a range axis of `key`.
fn axis(key: &str, value: &Decimal, (num, den): (i32, i32)) -> String {
    let at = |k: i32| {
        let f = Rational::from((den + k * num, den));
        Decimal::from_rational(Rational::from(value.rational() * &f))
            .text()
            .to_string()
    };
    let half = SIDE / 2;
    format!("{key}={}:{}:{SIDE}", at(-half), at(half))
}

/// The map of the gaits around `input`'s.
pub fn gait_map(input: &WalkInput) -> Result<GaitMap, Failure> {
    let base = Config {
        model: input.model.clone(),
        gait: input.gait.clone(),
        dt: input.dt.clone(),
        foot: input.foot.clone(),
        ground: input.ground.clone(),
        ..Config::default()
    };
    let axes = [
        axis("gait.v0", &input.gait.v0, SPACING[0]),
        axis("gait.s", &input.gait.s, SPACING[1]),
        "gait.force_program=paper,zmp-blend".to_string(),
    ];
    let grid = Grid::new(
        axes.iter()
            .map(|a| parse_axis(a).expect("an axis of the table's keys"))
            .collect(),
    )
    .expect("50 points");
    let options = PointOptions {
        limit: RowLimit::default(),
        tau_max: None,
        drift_bits: None,
    };
    let mut rows: Vec<SweepRow> = Vec::new();
    run_sweep::<Failure>(
        &base,
        &grid,
        0,
        &options,
        None,
        &|_| Source::Default,
        &crate::progress::Quiet,
        &|| false,
        |r| {
            rows.push(r.clone());
            Ok(())
        },
    )?
    .expect("never stopped");
    let values = |k: usize| -> Vec<f64> {
        (0..grid.axes[k].count())
            .map(|i| match grid.axes[k].value(i) {
                crate::sweep::Value::Number(d) => d.to_f64(),
                _ => unreachable!("a number axis"),
            })
            .collect()
    };
    let (xs, ys) = (values(0), values(1));
    let n = (SIDE * SIDE) as usize;
    let mut figures = Vec::new();
    let mut table = Table::new([
        "force program",
        "valid",
        "whole walk feasible",
        "steady steps feasible",
        "F_y >= 0, friction <= mu",
    ]);
    for (p, file) in GAIT_MAP_FIGURES.iter().enumerate() {
        let program = grid.axes[2].text(&grid.axes[2].value(p as u64));
        // Point i·10 + j·2 + p: v0 index i, s index j (the grid's order).
        let mut cells = vec![(None, [false; 3]); n];
        let mut counts = [0usize; 4];
        for r in rows.iter().filter(|r| r.point % 2 == p as u64) {
            let q = r.point / 2;
            let (i, j) = ((q / SIDE as u64) as usize, (q % SIDE as u64) as usize);
            if let Outcome::Walk(f) = &r.outcome {
                let flags = [
                    f.feasible() == Some(true),
                    f.feasible_steady() == Some(true),
                    f.ground_and_torque(),
                ];
                counts[0] += 1;
                for (c, flag) in counts[1..].iter_mut().zip(flags) {
                    *c += usize::from(flag);
                }
                cells[j * SIDE as usize + i] = (Some(f.cop_off.iter().sum()), flags);
            }
        }
        table.row([
            program.clone(),
            format!("{} of {n}", counts[0]),
            counts[1].to_string(),
            counts[2].to_string(),
            counts[3].to_string(),
        ]);
        let sole = sole_text(input);
        let map = SweepMap {
            title: format!("time with a CoP off its foot, s (gait.force_program={program})"),
            x_name: "gait.v0".into(),
            xs: xs.clone(),
            y_name: "gait.s".into(),
            ys: ys.clone(),
            cells,
            regions: [
                format!("the whole walk feasible:\nF_y >= 0, friction <= mu,\n{sole}"),
                "the steady steps feasible (all\nbut the start from rest and\nthe stop step)"
                    .into(),
                "F_y >= 0, friction <= mu\n(the CoP not judged)".into(),
            ],
            marker: Some((input.gait.v0.to_f64(), input.gait.s.to_f64())),
        };
        figures.push(Figure {
            file,
            svg: sweep_map(&map)?,
        });
    }
    let markdown = format!(
        "The gaits around this one: a 5 × 5 sweep of v0 ({}) and s ({}), both force programs, \
         each point as `impactless sweep` computes it (measured results, not certified \
         properties; spec/05-validation-and-feasibility.md §5.3). The CoP is judged on {} and \
         friction against mu = {} (`[ground] mu`); no torque limit.\n\n{}\n\
         The maps (gait_map_*.svg) colour each point by its time with a CoP off the foot and \
         outline the regions counted here; the red x is this gait.\n",
        axes[0].trim_start_matches("gait.v0="),
        axes[1].trim_start_matches("gait.s="),
        sole_text(input),
        base.ground.mu.text(),
        table.finish()
    );
    Ok(GaitMap { markdown, figures })
}

/// The sole the points are judged on: `[foot]`, each side it leaves out the default sole's.
fn sole_text(input: &WalkInput) -> String {
    let side = |v: &Option<Decimal>, d: &str| {
        v.as_ref()
            .map_or_else(|| d.to_string(), |x| x.text().to_string())
    };
    format!(
        "the sole heel {} m, toe {} m",
        side(&input.foot.heel, crate::model::DEFAULT_SOLE.0),
        side(&input.foot.toe, crate::model::DEFAULT_SOLE.1)
    )
}
