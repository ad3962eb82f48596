//! The streaming report against the batch computation it replaced (all instants evaluated
//! first, then each foot's points walked through as slices): the same report, field for
//! field; and the report's rows are the walk's own (one sample schedule).

use super::bisect::{bisect, point_at, Point};
use super::schedule::{probes_inside, zoom_instants, EvaluationInstants};
use super::*;
use super::{ZOOM_STEP, ZOOM_WINDOW};
use crate::model::Leg;
use crate::program::{PhaseKind, Timeline};
use crate::scalar::Decimal;
use crate::walk::{evaluate_all, sample_times};
use std::collections::BTreeMap;

/// The zoom grids and probes of phase `p` (local times), increasing, without duplicates, in
/// rationals throughout: the reference for `schedule::zoom_instants`.
fn zoom_locals(timeline: &Timeline, p: usize) -> Vec<Rational> {
    let Some(phase) = timeline.phases.get(p) else {
        return Vec::new();
    };
    let step = Rational::from(ZOOM_STEP);
    let window = Rational::from_f64(ZOOM_WINDOW).expect("finite");
    let dur = &phase.duration;
    let w = if Rational::from(&window * 2u32) < *dur {
        window.clone()
    } else {
        Rational::from(dur / 2u32)
    };
    // Four increasing runs — the grid after the start, the grid before the end, the probes
    // after the start, the probes before the end — sorted by one stable sort, which merges
    // runs (a few comparisons per instant, not log n: this runs once per phase of every walk).
    let mut grid = Vec::new();
    let mut k = Rational::from(&step);
    while k <= w {
        grid.push(k.clone());
        k += &step;
    }
    let probes = probes_inside(dur);
    let mut locals = Vec::with_capacity(2 * (grid.len() + probes.len()));
    locals.extend(grid.iter().rev().map(|k| Rational::from(dur - k)));
    locals.extend(probes.iter().rev().map(|q| Rational::from(dur - q)));
    locals.extend(grid);
    locals.extend(probes);
    locals.sort();
    locals.dedup();
    locals
}

/// The evaluation instants: the walk's sample times at `dt` plus the zoom grids and probes,
/// per phase in increasing local time, without duplicates.
fn batch_instants<S: Real>(plan: &WalkPlan<S>, dt: &Rational) -> Vec<SampleTime> {
    let mut per_phase: Vec<BTreeMap<Rational, Rational>> =
        vec![BTreeMap::new(); plan.timeline.phases.len()];
    for st in sample_times(&plan.timeline, dt) {
        per_phase[st.phase].insert(st.local, st.t);
    }
    // The same zoom grids and probes as the streamed report: what this test certifies
    // is the streaming (order, merging, per-phase state), not the choice of instants.
    for (p, phase) in plan.timeline.phases.iter().enumerate() {
        let locals = zoom_locals(&plan.timeline, p);
        for local in locals {
            let t = Rational::from(&phase.start + &local);
            per_phase[p].insert(local, t);
        }
    }
    per_phase
        .into_iter()
        .enumerate()
        .flat_map(|(phase, m)| {
            m.into_iter()
                .map(move |(local, t)| SampleTime { phase, t, local })
        })
        .collect()
}

/// The feasibility report of `plan`, sampled at the walk's instants for `dt` plus the fine
/// windows near every switch (see the module documentation).
fn batch_feasibility<S: Real>(
    plan: &WalkPlan<S>,
    dt: &Rational,
    foot: FootExtent,
) -> Result<FeasibilityReport, WalkError> {
    let times = batch_instants(plan, dt);
    let samples = evaluate_all(plan, &times)?;
    let weight = (plan.model.mass.clone() * plan.model.g.clone()).to_f64();
    let threshold = LOAD_FRACTION * weight;
    let phase_start: Vec<f64> = plan
        .timeline
        .phases
        .iter()
        .map(|p| f64::from_rational(&p.start))
        .collect();

    // Points per (phase, leg), in time order.
    let mut series: BTreeMap<(usize, usize), Vec<Point>> = BTreeMap::new();
    for (st, s) in times.iter().zip(&samples) {
        for leg in Leg::BOTH {
            if Role::of(&plan.timeline.phases[st.phase], leg).is_none() {
                continue;
            }
            let r = &s.state.reactions[leg.index()];
            series
                .entry((st.phase, leg.index()))
                .or_default()
                .push(Point {
                    local: f64::from_rational(&st.local),
                    t: f64::from_rational(&st.t),
                    fx: r[0].to_f64(),
                    fy: r[1].to_f64(),
                    m: r[2].to_f64(),
                });
        }
    }

    let mut feet = Vec::new();
    let mut excursions = Vec::new();
    for (&(p, li), pts) in &series {
        let leg = Leg::BOTH[li];
        let role = Role::of(&plan.timeline.phases[p], leg).expect("loaded");
        let phase = &plan.timeline.phases[p];
        let mut fp = FootPhase {
            phase: phase.name(),
            phase_index: p,
            leg,
            role,
            start: phase_start[p],
            end: f64::from_rational(&phase.end()),
            min_fy: Extreme {
                value: f64::INFINITY,
                t: 0.0,
            },
            max_friction: None,
            cop_min: None,
            cop_max: None,
            first_loaded: None,
            last_loaded: None,
            instants: pts.len(),
            unloaded: 0,
        };
        for pt in pts {
            if pt.fy < fp.min_fy.value {
                fp.min_fy = Extreme {
                    value: pt.fy,
                    t: pt.t,
                };
            }
            if !pt.loaded(threshold) {
                fp.unloaded += 1;
                continue;
            }
            let fr = pt.fx.abs() / pt.fy;
            let cop = pt.cop();
            let e = |value| Some(Extreme { value, t: pt.t });
            if fp.max_friction.is_none_or(|x| fr > x.value) {
                fp.max_friction = e(fr);
            }
            if fp.cop_min.is_none_or(|x| cop < x.value) {
                fp.cop_min = e(cop);
            }
            if fp.cop_max.is_none_or(|x| cop > x.value) {
                fp.cop_max = e(cop);
            }
        }
        let loaded = || pts.iter().filter(|pt| pt.loaded(threshold));
        let at = |pt: &Point| Extreme {
            value: pt.cop(),
            t: pt.t,
        };
        fp.first_loaded = loaded().next().map(at);
        fp.last_loaded = loaded().next_back().map(at);
        let end = fp.end;
        feet.push(fp);
        if foot.is_given() {
            // The last instant of the phase at which its loaded feet carry their loads.
            let carried = |i: usize| {
                let loads: Vec<(f64, f64)> = Leg::BOTH
                    .iter()
                    .filter_map(|l| series.get(&(p, l.index())))
                    .map(|q| (q[i].fy, q[i].m))
                    .collect();
                foot.carries(&loads)
            };
            let last_carried = (0..pts.len()).rev().find(|&i| carried(i)).map(|i| pts[i].t);
            for mut e in foot_excursions(plan, p, leg, role, pts, foot, threshold)? {
                e.forced = e.forced_part(end, last_carried);
                excursions.push(e);
            }
        }
    }

    let mut touchdowns = Vec::new();
    for (p, phase) in plan.timeline.phases.iter().enumerate() {
        if phase.kind != PhaseKind::Double {
            continue;
        }
        let leg = phase.standing;
        let dur = f64::from_rational(&phase.duration);
        let mut probes = Vec::new();
        for after in TOUCHDOWN_PROBES.into_iter().filter(|&a| a < dur) {
            let pt = point_at(plan, p, leg, after)?;
            let loaded = pt.loaded(threshold);
            probes.push(Probe {
                after,
                fx: pt.fx,
                fy: pt.fy,
                m: pt.m,
                cop: loaded.then(|| pt.cop()),
                friction: loaded.then(|| pt.fx.abs() / pt.fy),
            });
        }
        let pts = &series[&(p, leg.index())];
        let mut within = Vec::new();
        for d in WITHIN {
            let name = format!("abs(CoP) <= {d} m");
            let inside = move |pt: &Point| pt.loaded(threshold) && pt.cop().abs() <= d;
            within.push((name, settle_time(plan, p, leg, pts, &inside)?));
        }
        if let Some(toe) = foot.toe {
            let inside = move |pt: &Point| pt.loaded(threshold) && pt.cop() <= toe;
            let name = format!("CoP behind the toe (<= {toe} m)");
            within.push((name, settle_time(plan, p, leg, pts, &inside)?));
        }
        touchdowns.push(LandingFoot {
            phase: phase.name(),
            leg,
            t: phase_start[p],
            probes,
            within,
        });
    }

    Ok(FeasibilityReport {
        feet,
        touchdowns,
        excursions,
        foot,
        load_threshold: threshold,
        weight,
        instants: times.len(),
    })
}

/// Time after the phase start from which `inside` holds at every later sample of the phase
/// (refined by bisection at the last crossing); `None` if it does not hold at the phase end.
fn settle_time<S: Real>(
    plan: &WalkPlan<S>,
    p: usize,
    leg: Leg,
    pts: &[Point],
    inside: &dyn Fn(&Point) -> bool,
) -> Result<Option<f64>, WalkError> {
    let Some(last_out) = pts.iter().rposition(|pt| !inside(pt)) else {
        return Ok(Some(0.0));
    };
    if last_out + 1 == pts.len() {
        return Ok(None);
    }
    let (a, b) = (pts[last_out].local, pts[last_out + 1].local);
    Ok(Some(bisect(plan, p, leg, a, b, inside)?))
}

/// The intervals of the phase during which the CoP of a loaded `leg` is outside the foot.
fn foot_excursions<S: Real>(
    plan: &WalkPlan<S>,
    p: usize,
    leg: Leg,
    role: Role,
    pts: &[Point],
    foot: FootExtent,
    threshold: f64,
) -> Result<Vec<Excursion>, WalkError> {
    let start = f64::from_rational(&plan.timeline.phases[p].start);
    let side_of = |pt: &Point| {
        if pt.loaded(threshold) {
            foot.outside(pt.cop())
        } else {
            None
        }
    };
    let mut out = Vec::new();
    let mut i = 0;
    while i < pts.len() {
        let Some(side) = side_of(&pts[i]) else {
            i += 1;
            continue;
        };
        let mut j = i;
        let mut extreme = Extreme {
            value: pts[i].cop(),
            t: pts[i].t,
        };
        while j + 1 < pts.len() && side_of(&pts[j + 1]) == Some(side) {
            j += 1;
            let c = pts[j].cop();
            let farther = match side {
                Side::AheadOfToe => c > extreme.value,
                Side::BehindHeel => c < extreme.value,
            };
            if farther {
                extreme = Extreme {
                    value: c,
                    t: pts[j].t,
                };
            }
        }
        let out_side =
            move |pt: &Point| pt.loaded(threshold) && foot.outside(pt.cop()) == Some(side);
        // Start: the previous sample is inside (bisect) or unloaded/none (the excursion starts
        // as soon as the foot is loaded, i.e. at that sample).
        let t0 = if i > 0 && pts[i - 1].loaded(threshold) {
            start + bisect(plan, p, leg, pts[i - 1].local, pts[i].local, &out_side)?
        } else if i > 0 {
            pts[i - 1].t
        } else {
            pts[i].t
        };
        let t1 = if j + 1 < pts.len() && pts[j + 1].loaded(threshold) {
            start + bisect(plan, p, leg, pts[j + 1].local, pts[j].local, &out_side)?
        } else if j + 1 < pts.len() {
            pts[j + 1].t
        } else {
            pts[j].t
        };
        out.push(Excursion {
            phase: plan.timeline.phases[p].name(),
            leg,
            role,
            side,
            start: t0,
            end: t1,
            extreme,
            cause: Cause::of(plan.timeline.phases[p].kind, role, j + 1 == pts.len()),
            forced: 0.0,
        });
        i = j + 1;
    }
    Ok(out)
}

fn both(dt: &str, foot: FootExtent, steps: u32) {
    let gait = crate::program::GaitSpec {
        steps,
        ..Default::default()
    };
    let plan = WalkPlan::<f64>::new(&crate::model::ModelSpec::default(), &gait).unwrap();
    let dt: Rational = dt.parse::<Decimal>().unwrap().rational().clone();
    let streamed = feasibility(&plan, &dt, foot).unwrap();
    let batch = batch_feasibility(&plan, &dt, foot).unwrap();
    assert_eq!(streamed, batch);
    assert!(!streamed.feet.is_empty() && !streamed.touchdowns.is_empty());
    if foot.is_given() {
        assert!(
            !streamed.excursions.is_empty(),
            "the foot case has excursions"
        );
    }
}

#[test]
fn streaming_report_equals_the_batch_report() {
    let foot = FootExtent {
        heel: Some(0.05),
        toe: Some(0.15),
    };
    both("0.01", FootExtent::default(), 6);
    both("0.01", foot, 6);
    // Rows across several chunks, the zoom grids merged with a grid that hits them.
    both("0.0005", foot, 3);
    both("0.0037", foot, 2);
    // A heel only and a toe only: excursions on one side.
    both(
        "0.01",
        FootExtent {
            heel: Some(0.02),
            toe: None,
        },
        3,
    );
    both(
        "0.01",
        FootExtent {
            heel: None,
            toe: Some(0.05),
        },
        3,
    );
}

#[test]
fn the_reports_rows_are_the_walks_sample_times() {
    // The instants flagged as rows are exactly walk::SampleTimes, in order, at sampling
    // intervals that divide the phases, that do not, that hit the zoom grid (1/10000 s
    // multiples) and that exceed a phase; the other instants are not rows.
    let timeline = crate::program::Timeline::new(&crate::program::GaitSpec {
        steps: 3,
        ..Default::default()
    });
    for dt in ["0.01", "0.0037", "0.0005", "0.3", "1000"] {
        let dt: Rational = dt.parse::<Decimal>().unwrap().rational().clone();
        let (rows, extra): (Vec<_>, Vec<_>) =
            EvaluationInstants::new(&timeline, &dt).partition(|(_, is_row)| *is_row);
        let rows: Vec<SampleTime> = rows.into_iter().map(|(st, _)| st).collect();
        assert_eq!(rows, sample_times(&timeline, &dt), "dt = {dt}");
        assert!(extra.iter().all(|(st, _)| !rows.contains(st)), "dt = {dt}");
    }
}

#[test]
fn the_instants_in_machine_integers_are_the_rational_instants() {
    // The streamed instants (their local times compared and their walk times formed in
    // u128 where the fractions fit) are exactly the rational construction's, in order, for
    // decimal gaits whose phase durations are small fractions, and for a v0 whose durations
    // leave u64 (the rational fallback throughout), at dts on and off the zoom grid.
    let gait = |v0: &str| crate::program::GaitSpec {
        steps: 3,
        v0: v0.parse().unwrap(),
        ..Default::default()
    };
    for v0 in ["0.5", "0.37", "0.333333333333333333333333333"] {
        let g = gait(v0);
        let plan = WalkPlan::<f64>::new(&crate::model::ModelSpec::default(), &g).unwrap();
        let durations_fit = plan
            .timeline
            .phases
            .iter()
            .all(|p| p.duration.denom().to_u64().is_some());
        assert_eq!(
            durations_fit,
            v0 != "0.333333333333333333333333333",
            "v0 = {v0}"
        );
        for dt in ["0.01", "0.0037", "0.0005"] {
            let dt: Rational = dt.parse::<Decimal>().unwrap().rational().clone();
            let streamed: Vec<SampleTime> = EvaluationInstants::new(&plan.timeline, &dt)
                .map(|(st, _)| st)
                .collect();
            assert_eq!(streamed, batch_instants(&plan, &dt), "v0 = {v0}, dt = {dt}");
        }
    }
}

#[test]
fn the_zoom_instants_in_machine_integers_are_the_rational_construction() {
    // Every phase's zoom instants (formed in u128 where the duration fits u64) are the
    // rational construction's, in order, each with its own small fraction: phases longer
    // than two windows, shorter (w = duration / 2: a 0.03 s double support), shorter than
    // the last probes (0.05 s, 0.1 s), and durations past u64 (the rational path).
    for (v0, s_d) in [
        ("0.5", "0.05"),
        ("0.37", "0.011"),
        ("0.8", "0.024"),
        ("0.333333333333333333333333333", "0.05"),
    ] {
        let gait = crate::program::GaitSpec {
            steps: 3,
            v0: v0.parse().unwrap(),
            s_d: s_d.parse().unwrap(),
            ..Default::default()
        };
        let timeline = Timeline::new(&gait);
        for p in 0..timeline.phases.len() {
            let fast = zoom_instants(&timeline, p);
            let exact = zoom_locals(&timeline, p);
            let locals: Vec<Rational> = fast.iter().map(|(q, _)| q.clone()).collect();
            assert_eq!(locals, exact, "v0 = {v0}, s_d = {s_d}, phase {p}");
            for (q, small) in &fast {
                let parts = q.numer().to_u64().zip(q.denom().to_u64());
                assert_eq!(*small, parts, "{q}");
            }
        }
    }
}
