//! The force-program section of the certificate (spec/03-inverse-dynamics.md §3.13): the
//! paper's Eq. (19) against the ZMP blend on the same walk, what the feasibility report
//! measures for each (a table), and the centre of pressure of both (a figure).

use crate::analysis::feasibility::{feasibility, FeasibilityReport, FootExtent, Role};
use crate::config::WalkInput;
use crate::failure::Failure;
use crate::figures::{fine_walk, force_programs_cop, Figure};
use crate::force_program::ForceProgramKind;
use crate::markdown::Table;
use crate::walk::{Sample, WalkPlan};

/// The figures of the certificate beyond `impactless plot`'s ([`crate::figures::FILES`]).
pub const CERTIFICATE_FIGURES: [&str; 3] = [
    "cop_programs.svg",
    super::gait_map::GAIT_MAP_FIGURES[0],
    super::gait_map::GAIT_MAP_FIGURES[1],
];

/// The example foot of the force-program comparison when the input gives none, m (README
/// "Ground feasibility").
pub const EXAMPLE_FOOT: (f64, f64) = (0.05, 0.15);

/// The section: its Markdown and its figure.
pub struct ForcePrograms {
    /// The paragraph, the table and the closing note.
    pub markdown: String,
    /// The CoP of both programs ([`CERTIFICATE_FIGURES`]).
    pub figure: Figure,
}

/// The walk of the input's own force program, already computed: its plan, its 1 ms samples
/// ([`crate::figures::fine_walk`]) and its feasibility report with the input's foot.
pub type ConfiguredWalk<'a> = (&'a WalkPlan<f64>, &'a [Sample<f64>], &'a FeasibilityReport);

/// The header of the section's table.
const HEADER: [&str; 9] = [
    "force program",
    "landing CoP 1 µs after touchdown",
    "first loaded landing CoP",
    "trailing CoP at lift-off",
    "CoP off the foot in double support ms",
    "of it, with loads no moment sharing carries ms",
    "in single support ms (the CoP is the ZMP)",
    "min F_y N",
    "max abs(F_x)/F_y",
];

/// Both force programs on the walk of `input`. The foot is the input's, or [`EXAMPLE_FOOT`];
/// the input's own program reuses `configured` (its feasibility report only where the foot
/// is the input's); the other program is walked here. `every_excursion` is the command that
/// lists every excursion (the caller's words).
pub fn force_programs(
    input: &WalkInput,
    configured: ConfiguredWalk<'_>,
    every_excursion: &str,
) -> Result<ForcePrograms, Failure> {
    let given = FootExtent::of(&input.foot);
    let foot = if given.is_given() {
        given
    } else {
        FootExtent {
            heel: Some(EXAMPLE_FOOT.0),
            toe: Some(EXAMPLE_FOOT.1),
        }
    };
    let mut md = format!(
        "The paper's Eq. (19) against the ZMP blend ({}), on this walk with a foot {} m behind and {} m ahead of the ankle{}. Landing CoP: at the first loaded instant after touchdown; trailing CoP: at the last before lift-off (m ahead of the ankle).\n\n",
        input.gait.force.blend_words().join(", "),
        foot.heel.unwrap_or(0.0),
        foot.toe.unwrap_or(0.0),
        if given.is_given() { "" } else { " (an example: the input gives none)" }
    );
    let mut table = Table::new(HEADER);
    let mut others = Vec::new();
    for kind in ForceProgramKind::ALL {
        if kind == input.gait.force.kind {
            continue;
        }
        let mut gait = input.gait.clone();
        gait.force.kind = kind;
        let plan = WalkPlan::<f64>::new(&input.model, &gait)?;
        let report = feasibility(&plan, input.dt.rational(), foot)?;
        let samples = fine_walk(&plan, &gait)?;
        others.push((kind, plan, report, samples));
    }
    let (plan, samples, report) = configured;
    let own = (!given.is_given())
        .then(|| feasibility(plan, input.dt.rational(), foot))
        .transpose()?;
    let mut walks = Vec::new();
    for kind in ForceProgramKind::ALL {
        let (plan, samples, report) = if kind == input.gait.force.kind {
            (plan, samples, own.as_ref().unwrap_or(report))
        } else {
            let (_, p, r, s) = others.iter().find(|o| o.0 == kind).expect("walked above");
            (p, s.as_slice(), r)
        };
        table.row(measured(kind, report));
        walks.push((kind.name(), plan, samples));
    }
    md.push_str(&table.finish());
    md.push_str(&format!(
        "\nIn single support the standing foot's CoP is the whole-body ZMP whatever the program; before lift-off the landing foot's must reach it (spec/03 §3.13, spec/05 §5.2; `{}` gives every excursion).\n",
        every_excursion
    ));
    let figure = force_programs_cop(&walks, foot)?;
    Ok(ForcePrograms {
        markdown: md,
        figure,
    })
}

/// The row of the section's table for `kind`: what its feasibility report `r` measured.
fn measured(kind: ForceProgramKind, r: &FeasibilityReport) -> [String; 9] {
    let td = r.touchdowns.first();
    let probe = td
        .and_then(|t| t.probes.iter().find(|p| p.after == 1e-6))
        .and_then(|p| p.cop)
        .map_or("unloaded".into(), |c| format!("{c:.4}"));
    let first = |role| {
        r.feet
            .iter()
            .find(|f| f.role == role && f.phase.starts_with("DS"))
    };
    let landing = first(Role::Standing)
        .and_then(|f| f.first_loaded)
        .map_or("-".into(), |e| format!("{:.4}", e.value));
    let trailing = first(Role::Managed)
        .and_then(|f| f.last_loaded)
        .map_or("-".into(), |e| format!("{:.4}", e.value));
    let [program, forced, motion] = r.time_outside_by_cause();
    let min_fy = r
        .feet
        .iter()
        .map(|f| f.min_fy.value)
        .fold(f64::INFINITY, f64::min);
    let friction = r.max_friction().map_or(0.0, |(_, e)| e.value);
    [
        kind.name().to_string(),
        probe,
        landing,
        trailing,
        format!("{:.1}", (program + forced) * 1e3),
        format!("{:.1}", forced * 1e3),
        format!("{:.1}", motion * 1e3),
        format!("{min_fy:.3e}"),
        format!("{friction:.4}"),
    ]
}
