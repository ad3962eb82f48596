//! The report in Markdown (`impactless walk --feasibility`; its per-phase table and verdicts
//! are also a section of `--summary` and of the certificate): every table through
//! [`crate::markdown::Table`], every number in the format of its purpose.

use super::{Cause, Excursion, Extreme, FeasibilityReport, Role, LOAD_FRACTION};
use crate::markdown::{sig4, time_column, Table};
use std::fmt;
use std::io::{self, Write};

/// A value and its time as two cells, `-` for none.
fn extreme_cells(e: &Option<Extreme>) -> [String; 2] {
    match e {
        Some(e) => [sig4(e.value), time_column(e.t)],
        None => ["-".into(), "-".into()],
    }
}

/// The per-phase table (also the `--summary` section).
pub fn write_table(out: &mut dyn Write, r: &FeasibilityReport) -> io::Result<()> {
    let mut table = Table::new([
        "phase",
        "foot",
        "role",
        "min F_y N",
        "at t s",
        "max abs(F_x)/F_y",
        "at t s",
        "CoP min m",
        "at t s",
        "CoP max m",
        "at t s",
        "unloaded instants",
    ]);
    for f in &r.feet {
        let [fr, frt] = extreme_cells(&f.max_friction);
        let [cmin, cmint] = extreme_cells(&f.cop_min);
        let [cmax, cmaxt] = extreme_cells(&f.cop_max);
        table.row([
            f.phase.clone(),
            f.leg.name().into(),
            f.role.name().into(),
            sig4(f.min_fy.value),
            time_column(f.min_fy.t),
            fr,
            frt,
            cmin,
            cmint,
            cmax,
            cmaxt,
            format!("{} of {}", f.unloaded, f.instants),
        ]);
    }
    out.write_all(table.finish().as_bytes())
}

/// A few lines that state the verdicts.
pub fn write_verdicts(out: &mut dyn Write, r: &FeasibilityReport) -> io::Result<()> {
    let pulling = r.pulling();
    if pulling.is_empty() {
        writeln!(
            out,
            "- F_y >= 0 on every loaded foot (to the load threshold {} N).",
            sig4(r.load_threshold)
        )?;
    } else {
        for f in pulling {
            writeln!(
                out,
                "- F_y < 0 on foot {} in {}: {} N at t = {} s (the ground would have to pull).",
                f.leg.name(),
                f.phase,
                sig4(f.min_fy.value),
                time_column(f.min_fy.t)
            )?;
        }
    }
    if let Some((f, e)) = r.max_friction() {
        writeln!(
            out,
            "- Largest friction ratio abs(F_x)/F_y = {} (foot {}, {}, t = {} s): the friction coefficient the ground must offer.",
            sig4(e.value),
            f.leg.name(),
            f.phase,
            time_column(e.t)
        )?;
    }
    if let Some(td) = r.touchdowns.first() {
        let at = |a: f64| td.probes.iter().find(|p| p.after == a).and_then(|p| p.cop);
        if let (Some(c1), Some(c2)) = (at(1e-6), at(1e-3)) {
            writeln!(
                out,
                "- Touchdown: the new standing foot's CoP is {} m ahead of the ankle 1 µs after touchdown, {} m after 1 ms (F_y = {} N of m g = {} N); see the touchdown table.",
                sig4(c1),
                sig4(c2),
                sig4(td.probes.iter().find(|p| p.after == 1e-3).map_or(f64::NAN, |p| p.fy)),
                sig4(r.weight)
            )?;
        }
    }
    if r.foot.is_given() {
        let total: f64 = r.excursions.iter().map(Excursion::duration).sum();
        writeln!(
            out,
            "- The CoP leaves the foot (heel {}, toe {}) {} times, {} ms in all.",
            r.foot.heel.map_or("-".into(), |h| format!("{h} m")),
            r.foot.toe.map_or("-".into(), |t| format!("{t} m")),
            r.excursions.len(),
            sig4(total * 1e3)
        )?;
        if !r.excursions.is_empty() {
            let [program, liftoff, motion] = r.time_outside_by_cause();
            writeln!(
                out,
                "- Why: {} ms in {}; {} ms in double support with loads that no sharing of the moments between the feet could carry (before lift-off: the ZMP is off the landing foot and the trailing foot too lightly loaded to help; the motion's, lengthened by a slow unloading); {} ms in double support that another sharing of the moments could avoid (the force program's).",
                sig4(motion * 1e3),
                Cause::Motion.name(),
                sig4(liftoff * 1e3),
                sig4(program * 1e3),
            )?;
        }
    }
    Ok(())
}

/// The load transfer of every double support: where each foot's CoP is as it takes or gives
/// up the load, and the whole-body ZMP at lift-off (the standing foot's CoP there).
pub fn write_transfers(out: &mut dyn Write, r: &FeasibilityReport) -> io::Result<()> {
    let mut table = Table::new([
        "phase",
        "landing foot",
        "first loaded after touchdown ms",
        "its CoP m",
        "trailing foot",
        "last loaded before lift-off ms",
        "its CoP m",
        "ZMP at lift-off from the landing ankle m",
    ]);
    // Milliseconds to the microsecond: the first probe is 1 µs after touchdown.
    let ms = |x: f64| format!("{:.3}", x * 1e3);
    for landing in r.feet.iter().filter(|f| f.role == Role::Standing) {
        let Some(trailing) = r
            .feet
            .iter()
            .find(|f| f.phase_index == landing.phase_index && f.role == Role::Managed)
        else {
            continue;
        };
        let (first, first_cop) = landing.first_loaded.map_or(("-".into(), "-".into()), |e| {
            (ms(e.t - landing.start), sig4(e.value))
        });
        let (last, last_cop) = trailing.last_loaded.map_or(("-".into(), "-".into()), |e| {
            (ms(trailing.end - e.t), sig4(e.value))
        });
        let zmp = landing
            .last_loaded
            .filter(|e| e.t == landing.end)
            .map_or("-".into(), |e| sig4(e.value));
        table.row([
            landing.phase.clone(),
            landing.leg.name().into(),
            first,
            first_cop,
            trailing.leg.name().into(),
            last,
            last_cop,
            zmp,
        ]);
    }
    out.write_all(table.finish().as_bytes())
}

/// The landing foot at the probes after every touchdown.
fn probe_table(r: &FeasibilityReport) -> String {
    let mut table = Table::new([
        "phase",
        "foot",
        "touchdown t s",
        "after s",
        "F_x N",
        "F_y N",
        "M N m",
        "CoP m",
        "abs(F_x)/F_y",
    ]);
    for td in &r.touchdowns {
        for p in &td.probes {
            table.row([
                td.phase.clone(),
                td.leg.name().into(),
                time_column(td.t),
                p.after.to_string(),
                sig4(p.fx),
                sig4(p.fy),
                sig4(p.m),
                p.cop.map_or("-".into(), sig4),
                p.friction.map_or("-".into(), sig4),
            ]);
        }
    }
    table.finish()
}

/// When each landing foot's CoP comes within each distance for good.
fn settle_table(r: &FeasibilityReport) -> String {
    let mut table = Table::new(["phase", "foot", "condition", "from (after touchdown) ms"]);
    for td in &r.touchdowns {
        for (name, t) in &td.within {
            table.row([
                td.phase.clone(),
                td.leg.name().into(),
                name.clone(),
                t.map_or("not within the phase".into(), |t| sig4(t * 1e3)),
            ]);
        }
    }
    table.finish()
}

/// Every excursion of a CoP off its foot.
fn excursion_table(r: &FeasibilityReport) -> String {
    let mut table = Table::new([
        "phase",
        "foot",
        "role",
        "side",
        "from t s",
        "to t s",
        "duration ms",
        "farthest CoP m",
        "at t s",
    ]);
    for e in &r.excursions {
        table.row([
            e.phase.clone(),
            e.leg.name().into(),
            e.role.name().into(),
            e.side.name().into(),
            time_column(e.start),
            time_column(e.end),
            sig4(e.duration() * 1e3),
            sig4(e.extreme.value),
            time_column(e.extreme.t),
        ]);
    }
    table.finish()
}

/// The full report of `impactless walk --feasibility` (Markdown).
pub fn write_report(out: &mut dyn Write, r: &FeasibilityReport) -> io::Result<()> {
    writeln!(out, "# Feasibility of the ground reactions")?;
    writeln!(out)?;
    writeln!(
        out,
        "Loaded feet: the standing foot, and in double support also the managed (trailing) foot. \
         F at the ankle, M on the foot counter-clockwise; CoP = M/F_y relative to the ankle \
         (positive ahead). Ratios only where F_y > {} N ({:e} m g); {} instants evaluated.",
        sig4(r.load_threshold),
        LOAD_FRACTION,
        r.instants
    )?;
    writeln!(out)?;
    write_verdicts(out, r)?;
    writeln!(out)?;
    writeln!(out, "## Per phase and loaded foot")?;
    writeln!(out)?;
    write_table(out, r)?;
    writeln!(out)?;
    writeln!(out, "## Touchdown: the new standing foot")?;
    writeln!(out)?;
    out.write_all(probe_table(r).as_bytes())?;
    writeln!(out)?;
    out.write_all(settle_table(r).as_bytes())?;
    writeln!(out)?;
    writeln!(out, "## Load transfer in double support")?;
    writeln!(out)?;
    write_transfers(out, r)?;
    if r.foot.is_given() {
        writeln!(out)?;
        writeln!(out, "## Centre of pressure outside the foot")?;
        writeln!(out)?;
        if r.excursions.is_empty() {
            writeln!(out, "The CoP stays on the foot at every loaded instant.")?;
        } else {
            out.write_all(excursion_table(r).as_bytes())?;
        }
    }
    Ok(())
}

impl fmt::Display for FeasibilityReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut buf = Vec::new();
        write_report(&mut buf, self).map_err(|_| fmt::Error)?;
        f.write_str(&String::from_utf8_lossy(&buf))
    }
}
