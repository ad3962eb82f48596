//! The figures (`impactless plot`) hold the walk they claim to show.
//!
//! Reference: the samples of the walk itself (computed here through the library's walk, not
//! through the figure code) and the SVG as a browser reads it (parsed with roxmltree). The
//! checks read only what a reader sees — polylines of the series' colours, the shaded
//! double-support rectangles, the text — so they do not depend on how plotters lays them out.

use impactless::config::WalkInput;
use impactless::figures::{self, Figure};
use impactless::program::PhaseKind;
use impactless::walk::{nominal_walk, Sample, WalkPlan};
use rug::Rational;

/// The figures' own sampling (1 ms) of the default walk.
fn walk() -> (WalkPlan<f64>, Vec<Sample<f64>>) {
    let input = WalkInput::default();
    nominal_walk::<f64>(
        &input.model,
        &input.gait,
        &Rational::from(figures::FIGURE_DT),
    )
    .unwrap()
}

/// A polyline: its stroke colour and its points in pixels.
struct Line {
    stroke: String,
    width: String,
    points: Vec<(f64, f64)>,
}

struct Svg {
    lines: Vec<Line>,
    /// Filled rectangles: fill, x, y, width, height.
    rects: Vec<(String, f64, f64, f64, f64)>,
    texts: Vec<String>,
    triangles: Vec<String>,
}

fn parse(fig: &Figure) -> Svg {
    let doc = roxmltree::Document::parse(&fig.svg)
        .unwrap_or_else(|e| panic!("{} is not valid XML: {e}", fig.file));
    assert_eq!(doc.root_element().tag_name().name(), "svg", "{}", fig.file);
    let num = |n: &roxmltree::Node, a: &str| n.attribute(a).unwrap().parse::<f64>().unwrap();
    let mut svg = Svg {
        lines: vec![],
        rects: vec![],
        texts: vec![],
        triangles: vec![],
    };
    for n in doc.descendants() {
        match n.tag_name().name() {
            "polyline" => svg.lines.push(Line {
                stroke: n.attribute("stroke").unwrap_or("").to_string(),
                width: n.attribute("stroke-width").unwrap_or("").to_string(),
                points: n
                    .attribute("points")
                    .unwrap()
                    .split_whitespace()
                    .map(|p| {
                        let (x, y) = p.split_once(',').unwrap();
                        (x.parse().unwrap(), y.parse().unwrap())
                    })
                    .collect(),
            }),
            "rect" => svg.rects.push((
                n.attribute("fill").unwrap_or("").to_string(),
                num(&n, "x"),
                num(&n, "y"),
                num(&n, "width"),
                num(&n, "height"),
            )),
            "text" => svg.texts.push(n.text().unwrap_or("").trim().to_string()),
            "polygon" => svg
                .triangles
                .push(n.attribute("fill").unwrap_or("").to_string()),
            _ => {}
        }
    }
    svg
}

const TORQUE_COLOURS: [&str; 6] = [
    "#D62728", "#FF7F0E", "#8C564B", "#1F77B4", "#17BECF", "#9467BD",
];
const SHADE: &str = "#E1E1E1";

/// The data lines: stroke width 2 (axes, ticks and grid are thinner).
fn data_lines<'a>(svg: &'a Svg, colour: &str) -> Vec<&'a Line> {
    svg.lines
        .iter()
        .filter(|l| l.stroke == colour && l.width == "2")
        .collect()
}

#[test]
fn torque_figure_holds_six_series_over_the_whole_walk_inside_its_axes() {
    let (plan, samples) = walk();
    let fig = figures::torques(&plan, &samples).unwrap();
    let svg = parse(&fig);
    // Shaded double-support phases: one per DS phase, all of the plot's full height.
    let ds: Vec<_> = plan
        .timeline
        .phases
        .iter()
        .filter(|p| p.kind == PhaseKind::Double)
        .collect();
    let shades: Vec<_> = svg
        .rects
        .iter()
        .filter(|r| r.0 == SHADE && r.4 > 100.0)
        .collect();
    assert_eq!(shades.len(), ds.len(), "one shaded band per DS phase");
    let (top, bottom) = (shades[0].2, shades[0].2 + shades[0].4);
    let mut x_span = None;
    for colour in TORQUE_COLOURS {
        let lines = data_lines(&svg, colour);
        assert_eq!(lines.len(), 1, "{colour}: one continuous series");
        let pts = &lines[0].points;
        assert_eq!(pts.len(), samples.len(), "{colour}: a point per sample");
        let (x0, x1) = (pts[0].0, pts[pts.len() - 1].0);
        // Every series spans the same pixels: the walk's whole time range.
        assert_eq!(*x_span.get_or_insert((x0, x1)), (x0, x1), "{colour}");
        // Nothing outside the axes (1 px: plotters rounds to whole pixels).
        for p in pts {
            assert!(
                p.1 >= top - 1.0 && p.1 <= bottom + 1.0,
                "{colour}: {p:?} off the axes"
            );
        }
    }
    // The axis range contains the data's min and max and is not much wider: the highest and
    // lowest torque lie within the outer 10 % of the plot height (the figure pads by 6 %).
    let all: Vec<f64> = TORQUE_COLOURS
        .iter()
        .flat_map(|c| data_lines(&svg, c)[0].points.iter().map(|p| p.1))
        .collect();
    let h = bottom - top;
    let (hi, lo) = all
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), y| (a.min(*y), b.max(*y)));
    assert!(
        hi - top < 0.1 * h && bottom - lo < 0.1 * h,
        "{hi} {lo} in [{top}, {bottom}]"
    );
    // Independently: the largest torque of the samples is the highest point of the figure,
    // in its own series at its own row.
    let (j, i) = (0..6)
        .flat_map(|j| (0..samples.len()).map(move |i| (j, i)))
        .max_by(|a, b| samples[a.1].state.tau[a.0].total_cmp(&samples[b.1].state.tau[b.0]))
        .unwrap();
    assert_eq!(data_lines(&svg, TORQUE_COLOURS[j])[0].points[i].1, hi);
    // Time axis: DS bands sit where their phase times map linearly onto the series' span.
    let (x0, x1) = x_span.unwrap();
    let t_end: f64 = impactless::Real::from_rational(&plan.timeline.end());
    for (band, phase) in shades.iter().zip(&ds) {
        let t0: f64 = impactless::Real::from_rational(&phase.start);
        let expected = x0 + (x1 - x0) * t0 / t_end;
        assert!(
            (band.1 - expected).abs() <= 1.5,
            "{}: {} vs {expected}",
            phase.name(),
            band.1
        );
    }
    // Labelled: every phase with its standing leg, the axes with quantity and unit.
    for p in &plan.timeline.phases {
        let label = format!("{} {}", p.name(), p.standing.name());
        assert!(svg.texts.contains(&label), "missing phase label {label}");
    }
    assert!(svg.texts.iter().any(|t| t == "time t (s)"));
    assert!(svg.texts.iter().any(|t| t == "torque (N·m)"));
    for name in ["tau_R1 (hip)", "tau_L3 (ankle)"] {
        assert!(svg.texts.iter().any(|t| t == name), "legend {name}");
    }
}

#[test]
fn reaction_figure_has_three_panels_of_both_feet() {
    let (plan, samples) = walk();
    let svg = parse(&figures::reactions(&plan, &samples).unwrap());
    // R and L series in each of F_x, F_y, M: three continuous lines per leg colour.
    for colour in ["#D62728", "#1F77B4"] {
        let lines = data_lines(&svg, colour);
        assert_eq!(lines.len(), 3, "{colour}");
        assert!(lines.iter().all(|l| l.points.len() == samples.len()));
    }
    let shades = svg
        .rects
        .iter()
        .filter(|r| r.0 == SHADE && r.4 > 100.0)
        .count();
    assert_eq!(shades, 3 * 5, "five DS bands in each of three panels");
    for unit in [
        "horizontal force F_x (N)",
        "vertical force F_y (N)",
        "moment on the foot M (N·m)",
    ] {
        assert!(svg.texts.iter().any(|t| t == unit), "{unit}");
    }
}

#[test]
fn walk_figure_draws_a_biped_every_tenth_of_a_second_and_the_footprints() {
    let (plan, samples) = walk();
    let svg = parse(&figures::walk(&plan, &samples, figures::STICK_EVERY).unwrap());
    // 3.4 s every 0.1 s: 35 figures, each with one R and one L leg (hip, knee, ankle, toe).
    let legs = |c: &str| {
        svg.lines
            .iter()
            .filter(|l| l.stroke == c && l.width == "1" && l.points.len() == 4)
            .count()
    };
    assert_eq!(legs("#D62728"), 35);
    assert_eq!(legs("#1F77B4"), 35);
    // The footprints: the two start positions and one per step (K = 6), as the timeline's
    // footprints say: 8, alternating legs from the right foot's at −0.175 m.
    assert_eq!(svg.triangles.len(), 8);
    let prints = figures::footprints(&plan, &samples);
    let mut xs: Vec<f64> = prints.iter().map(|p| p.1).collect();
    xs.sort_by(f64::total_cmp);
    for (k, x) in xs.iter().enumerate() {
        let expected = -0.175 + 0.25 * k as f64;
        assert!(
            (x - expected).abs() < 1e-9,
            "footprint {k}: {x} vs {expected}"
        );
    }
}

#[test]
fn cop_and_swing_and_drift_figures_hold_their_series() {
    let (plan, samples) = walk();
    let cop = parse(&figures::centre_of_pressure(&plan, &samples, Default::default()).unwrap());
    // Each foot is loaded in several separate intervals (a gap where it swings).
    assert!(data_lines(&cop, "#D62728").len() >= 3);
    assert!(data_lines(&cop, "#1F77B4").len() >= 3);
    assert!(cop
        .texts
        .iter()
        .any(|t| t.contains("far ahead just after touchdown")));
    let swing = parse(&figures::swing(&plan, &samples).unwrap());
    // Height and position panels; each leg swings in K/2 = 3 of the 6 SS phases.
    assert_eq!(data_lines(&swing, "#D62728").len(), 2 * 3);
    assert_eq!(data_lines(&swing, "#1F77B4").len(), 2 * 3);
    let input = WalkInput {
        gait: impactless::program::GaitSpec {
            steps: 2,
            ..Default::default()
        },
        dt: "0.05".parse().unwrap(),
        ..WalkInput::default()
    };
    let all = figures::all_figures(&input, &Default::default(), 128).unwrap();
    let names: Vec<&str> = all.iter().map(|f| f.file).collect();
    // Exactly the files `plot` and `report` open before computing, in that order.
    assert_eq!(names, figures::FILES);
    let drift = parse(&all[5]);
    // Five groups (y, ẏ, ÿ, τ, λ), each one line over every row of the 0.05 s walk.
    let rows = impactless::walk::sample_times(
        &impactless::program::Timeline::new(&input.gait),
        input.dt.rational(),
    )
    .len();
    let groups: Vec<&Line> = svg_lines_with_points(&drift, rows);
    assert_eq!(groups.len(), 5, "one line per column group");
}

fn svg_lines_with_points(svg: &Svg, n: usize) -> Vec<&Line> {
    svg.lines
        .iter()
        .filter(|l| l.width == "2" && l.points.len() == n)
        .collect()
}

/// The closed-loop figure (spec/06-feedback-and-simulation.md) against the runs it shows, computed
/// here through the library's simulation: |φ*| with feedback over the whole walk, without it until
/// the fall, and a marker per touchdown of each run.
#[test]
fn closed_loop_figure_shows_both_runs_and_every_touchdown() {
    use impactless::simulation::Setup;
    let (plan, _) = walk();
    let (with, without) = both_runs(Setup {
        perturbation: figures::CLOSED_LOOP_SCENARIO.perturbation(),
        ..Setup::default()
    });
    assert!(
        with.outcome.fell.is_none(),
        "with feedback the offset biped walks"
    );
    assert!(
        without.outcome.fell.is_some(),
        "without it, it falls (README table)"
    );
    let svg = parse(
        &figures::closed_loop(&plan, figures::CLOSED_LOOP_SCENARIO.name(), &with, &without)
            .unwrap(),
    );
    let phi = |c: &str| {
        data_lines(&svg, c)
            .into_iter()
            .max_by_key(|l| l.points.len())
            .unwrap()
            .points
            .clone()
    };
    let (on, off) = (phi("#1F77B4"), phi("#D62728"));
    assert_eq!(on.len(), with.phi.len(), "a point per row with feedback");
    assert_eq!(
        off.len(),
        without.phi.len(),
        "a point per row until the fall"
    );
    // The run that falls stops earlier on the time axis.
    assert!(off.last().unwrap().0 < on.last().unwrap().0);
    // Both start at the same |φ*| (same perturbed start); with feedback it ends far lower
    // (higher pixel y): the decay the figure is for.
    assert_eq!(on[0].1, off[0].1);
    assert!(on.last().unwrap().1 > off.last().unwrap().1 + 100.0);
    let touchdowns = |o: &impactless::simulation::Outcome| {
        o.steps.iter().filter(|s| s.touchdown.is_some()).count()
    };
    let circles = roxmltree::Document::parse(&svg_text(&plan, &with, &without))
        .unwrap()
        .descendants()
        .filter(|n| n.has_tag_name("circle"))
        .count();
    assert_eq!(
        circles,
        touchdowns(&with.outcome) + touchdowns(&without.outcome)
    );
}

fn svg_text(
    plan: &WalkPlan<f64>,
    with: &figures::LoopTrace,
    without: &figures::LoopTrace,
) -> String {
    figures::closed_loop(plan, figures::CLOSED_LOOP_SCENARIO.name(), with, without)
        .unwrap()
        .svg
}

/// A walk of more than [`figures::MAX_POINTS`] samples is thinned ([`figures::Thinning`]): at
/// most the stated bound of samples, in time order, every phase's first and last sample and
/// every stick-figure instant, and in every time bucket the extremes of each plotted
/// quantity (here τ and the hip, checked bucket by bucket against the whole walk); a walk of
/// at most that many keeps every sample.
#[test]
fn long_walks_are_thinned_keeping_every_extreme() {
    use figures::{Thinning, BUCKETS, MAX_POINTS, QUANTITIES};
    let gait = impactless::program::GaitSpec {
        steps: 24,
        ..Default::default()
    };
    let (plan, all) = nominal_walk::<f64>(
        &Default::default(),
        &gait,
        &Rational::from(figures::FIGURE_DT),
    )
    .unwrap();
    assert!(all.len() as u64 > 2 * MAX_POINTS, "{} samples", all.len());
    let mut thinning = Thinning::new(&plan, all.len() as u64);
    for s in &all {
        thinning.add(s);
    }
    let kept = thinning.finish();
    let sticks = all
        .iter()
        .filter(|s| {
            (s.t / figures::STICK_EVERY - (s.t / figures::STICK_EVERY).round()).abs() < 1e-7
        })
        .count();
    let bound = (2 + 2 * QUANTITIES) * BUCKETS + 2 * plan.timeline.phases.len() + sticks;
    assert!(
        kept.len() <= bound && kept.len() < all.len() / 2,
        "{} kept",
        kept.len()
    );
    // A subsequence of the walk, in order.
    let mut rest = all.iter();
    for k in &kept {
        assert!(
            rest.any(|s| s.t == k.t && s.phase == k.phase && s.t_local == k.t_local),
            "out of order at t = {}",
            k.t
        );
    }
    let boundaries = |v: &[Sample<f64>]| v.iter().filter(|s| s.t_local == 0.0).count();
    assert_eq!(boundaries(&kept), boundaries(&all), "every phase start");
    assert_eq!(
        kept.last().unwrap().t,
        all.last().unwrap().t,
        "the last sample"
    );
    let end = all.last().unwrap().t;
    let bucket = |t: f64| ((t / end * BUCKETS as f64) as usize).min(BUCKETS - 1);
    let quantity = |s: &Sample<f64>, q: usize| {
        if q < 6 {
            s.state.tau[q]
        } else {
            s.state.motion.y[q - 6]
        }
    };
    for q in 0..8 {
        let extremes = |v: &[Sample<f64>]| {
            let mut e = vec![(f64::INFINITY, f64::NEG_INFINITY); BUCKETS];
            for s in v {
                let b = &mut e[bucket(s.t)];
                let x = quantity(s, q);
                *b = (b.0.min(x), b.1.max(x));
            }
            e
        };
        assert_eq!(extremes(&kept), extremes(&all), "quantity {q}");
    }
    // A short walk: every sample.
    let mut thinning = Thinning::new(&plan, MAX_POINTS);
    for s in &all[..100] {
        thinning.add(s);
    }
    assert_eq!(thinning.finish().len(), 100);
}

/// The drift figure's rows ([`figures::DriftPoints`]): every row of a walk of at most
/// [`figures::MAX_POINTS`] rows; beyond, at most [`figures::BUCKETS`] rows holding each
/// column's largest difference over its bucket, so the overall largest survives; the peaks are
/// those of every row.
#[test]
fn drift_points_keep_every_column_maximum() {
    use figures::{DriftPoints, BUCKETS, MAX_POINTS};
    use impactless::sample::COLUMNS;
    let rows = 3 * MAX_POINTS as usize;
    // A deterministic, irregular sequence of differences.
    let value = |i: usize, c: usize| (((i * 7919 + c * 104_729) % 1009) as f64).powi(3);
    for (n, thinned) in [(MAX_POINTS as usize, false), (rows, true)] {
        let mut points = DriftPoints::new(n as u64, 10.0);
        for i in 0..n {
            let t = 10.0 * i as f64 / (n - 1) as f64;
            let reference: Vec<f64> = (0..COLUMNS).map(|c| -value(i + 1, c)).collect();
            points.add(t, &reference, (0..COLUMNS).map(|c| value(i, c)).collect());
        }
        assert_eq!(points.rows.len(), if thinned { BUCKETS } else { n });
        for c in 0..COLUMNS {
            let max = (0..n).map(|i| value(i, c)).fold(0.0, f64::max);
            let kept = points.rows.iter().map(|r| r.1[c]).fold(0.0, f64::max);
            assert_eq!(kept, max, "column {c}");
            let peak = (0..n).map(|i| value(i + 1, c)).fold(0.0, f64::max);
            assert_eq!(points.peaks[c], peak);
        }
    }
}

/// The closed-loop figure runs the config's `[feedback]` gains, the gains of the report's
/// closed-loop table (issue 17: it ran the default gains beside a table of the configured
/// ones): a config with ω = 8 draws the figure of runs with ω = 8, and not the default one.
#[test]
fn the_closed_loop_figure_runs_the_configured_gains() {
    use impactless::simulation::Setup;
    let dir = std::env::temp_dir().join(format!("impactless-figures-gains-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("slow.toml");
    std::fs::write(&config, "[feedback]\nomega = 8\n[gait]\nsteps = 2\n").unwrap();
    let input = impactless::app::plot::prepare(&impactless::app::input::InputOptions {
        config: Some(config),
        dt: Some("0.05".parse().unwrap()),
        ..Default::default()
    })
    .unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    assert_ne!(input.gains, Default::default(), "the file's gains are read");
    let drawn = figures::all_figures(&input.walk, &input.gains, 64).unwrap();
    let plan = WalkPlan::<f64>::new(&input.walk.model, &input.walk.gait).unwrap();
    let figure_of = |gains: &impactless::feedback::GainSpec| {
        let (with, without) = both_runs(Setup {
            gait: input.walk.gait.clone(),
            gains: gains.clone(),
            perturbation: figures::CLOSED_LOOP_SCENARIO.perturbation(),
            ..Setup::default()
        });
        figures::closed_loop(&plan, figures::CLOSED_LOOP_SCENARIO.name(), &with, &without)
            .unwrap()
            .svg
    };
    assert_eq!(drawn[6].svg, figure_of(&input.gains));
    assert_ne!(drawn[6].svg, figure_of(&Default::default()));
}

/// The runs of `setup` with and without the feedback.
fn both_runs(setup: impactless::simulation::Setup) -> (figures::LoopTrace, figures::LoopTrace) {
    let with = figures::loop_trace(&setup).unwrap();
    let without = figures::loop_trace(&impactless::simulation::Setup {
        feedback: false,
        ..setup
    })
    .unwrap();
    (with, without)
}

/// The pixel map of one panel: px = a + b·value, fitted by least squares to every point of
/// the lines given with their values; returns (a, b, the largest residual in pixels).
fn pixel_map(series: &[(&Line, Vec<f64>)], axis: fn(&(f64, f64)) -> f64) -> (f64, f64, f64) {
    let pairs: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|(line, values)| {
            assert_eq!(line.points.len(), values.len());
            line.points.iter().map(axis).zip(values.iter().copied())
        })
        .map(|(px, v)| (v, px))
        .collect();
    let n = pairs.len() as f64;
    let (mv, mp) = pairs
        .iter()
        .fold((0.0, 0.0), |(a, b), (v, p)| (a + v / n, b + p / n));
    let (cov, var) = pairs.iter().fold((0.0, 0.0), |(c, s), (v, p)| {
        (c + (v - mv) * (p - mp), s + (v - mv) * (v - mv))
    });
    let b = cov / var;
    let a = mp - b * mv;
    let worst = pairs
        .iter()
        .map(|(v, p)| (p - (a + b * v)).abs())
        .fold(0.0, f64::max);
    (a, b, worst)
}

/// plotters writes whole pixels: each point is its exact position rounded, so a line that
/// draws the series it names fits its panel's linear map to within 1 px; another series
/// misses it by a good part of the panel's height.
const PIXEL: f64 = 1.0;

/// Each panel draws the column its title and legend name, read back from the SVG: every
/// point's pixel height is the panel's one linear map of that column's value (R and L, or the
/// six torques, sharing it), and every point's horizontal pixel the time axis' map of its t.
#[test]
fn every_panel_draws_the_series_its_title_names() {
    let (plan, samples) = walk();
    let t: Vec<f64> = samples.iter().map(|s| s.t).collect();
    let x = |p: &(f64, f64)| p.0;
    let y = |p: &(f64, f64)| p.1;
    // Torques: one panel, six series, one map.
    let svg = parse(&figures::torques(&plan, &samples).unwrap());
    let series: Vec<(&Line, Vec<f64>)> = TORQUE_COLOURS
        .iter()
        .enumerate()
        .map(|(j, c)| {
            let line = data_lines(&svg, c)[0];
            (line, samples.iter().map(|s| s.state.tau[j]).collect())
        })
        .collect();
    let (_, b, worst) = pixel_map(&series, y);
    assert!(worst <= PIXEL && b < 0.0, "torques: {worst} px, slope {b}");
    for (line, _) in &series {
        let (_, bt, wt) = pixel_map(&[(line, t.clone())], x);
        assert!(wt <= PIXEL && bt > 0.0, "torque time axis: {wt} px");
    }
    // A series swapped with its neighbour is seen: τ_R1 drawn where τ_R2 is named.
    let swapped = [
        (series[0].0, series[1].1.clone()),
        (series[1].0, series[0].1.clone()),
    ];
    assert!(pixel_map(&swapped, y).2 > 10.0 * PIXEL);
    // Reactions: panels F_x, F_y, M in that order, R and L in each.
    let svg = parse(&figures::reactions(&plan, &samples).unwrap());
    let (r, l) = (data_lines(&svg, "#D62728"), data_lines(&svg, "#1F77B4"));
    let mut maps = Vec::new();
    for (k, what) in ["F_x", "F_y", "M"].iter().enumerate() {
        let value = |leg: usize| -> Vec<f64> {
            samples.iter().map(|s| s.state.reactions[leg][k]).collect()
        };
        let panel = [(r[k], value(0)), (l[k], value(1))];
        let (a, b, worst) = pixel_map(&panel, y);
        assert!(worst <= PIXEL && b < 0.0, "{what}: {worst} px, slope {b}");
        maps.push((a, b));
        // R's line against L's values (the feet swapped) misses.
        let crossed = [(r[k], value(1)), (l[k], value(0))];
        assert!(pixel_map(&crossed, y).2 > 10.0 * PIXEL, "{what} crossed");
    }
    // Three panels, three maps: F_y's scale is not F_x's.
    assert!((maps[0].1 - maps[1].1).abs() > 1e-3 * maps[0].1.abs());
    // The swing figure: height and position panels, each leg's swings drawn against its
    // ankle A = H + l1 e(θ1) + l2 e(θ2), e(θ) = (sin θ, −cos θ) (spec/01 §1.1, written here).
    let svg = parse(&figures::swing(&plan, &samples).unwrap());
    let m = &plan.model;
    for (colour, leg, first) in [
        ("#D62728", impactless::model::Leg::R, 2),
        ("#1F77B4", impactless::model::Leg::L, 5),
    ] {
        let ankle = |s: &Sample<f64>| {
            let y = &s.state.motion.y;
            (
                y[0] + m.l1 * y[first].sin() + m.l2 * y[first + 1].sin(),
                y[1] - m.l1 * y[first].cos() - m.l2 * y[first + 1].cos(),
            )
        };
        // The rows of each of the leg's swings, in order.
        let mut swings: Vec<Vec<usize>> = Vec::new();
        for (i, s) in samples.iter().enumerate() {
            if plan.timeline.phases[s.phase].swing() != Some(leg) {
                continue;
            }
            match swings.last_mut() {
                Some(g) if g.last() == Some(&(i - 1)) => g.push(i),
                _ => swings.push(vec![i]),
            }
        }
        let lines = data_lines(&svg, colour);
        assert_eq!(lines.len(), 2 * swings.len());
        for (panel, coord) in [(0, 1), (1, 0)] {
            let series: Vec<(&Line, Vec<f64>)> = swings
                .iter()
                .enumerate()
                .map(|(k, rows)| {
                    let a = |i: &usize| {
                        let (ax, ay) = ankle(&samples[*i]);
                        if coord == 0 {
                            ax
                        } else {
                            ay
                        }
                    };
                    (
                        lines[panel * swings.len() + k],
                        rows.iter().map(a).collect(),
                    )
                })
                .collect();
            let (_, b, worst) = pixel_map(&series, y);
            assert!(
                worst <= PIXEL && b < 0.0,
                "swing {colour} panel {panel}: {worst} px"
            );
        }
    }
}
