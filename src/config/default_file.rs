//! The default configuration file (`impactless config --default`), generated from the
//! parameter table.

use super::table::{Section, Slot};
use super::Config;

/// The default configuration file: every key with its default value, unit and meaning.
/// Loading it back gives exactly [`Config::default`].
pub fn default_toml() -> String {
    let defaults = Config::default();
    let mut out = String::new();
    out.push_str(
        "# impactless configuration: the model, gait and output of the nominal impactless walk\n\
         # of Blajer & Schiehlen (1992). Use it with `impactless walk --config FILE` (or any\n\
         # command that computes a walk); print this file with `impactless config --default`.\n\
         #\n\
         # Every key is optional: a key left out keeps the default shown here. Numbers are read\n\
         # as the exact decimals written (5.3 is 53/10, never the nearest binary double), so\n\
         # the reference precision sees exactly these values. Units are SI. The command-line\n\
         # flags --steps and --dt override this file. Unknown keys are errors.\n",
    );
    for section in Section::ALL {
        out.push_str(&format!("\n# {}\n[{section}]\n", section.about()));
        out.push_str(notes(section));
        for k in section.params() {
            let unit = if k.unit.is_empty() {
                String::new()
            } else {
                format!(", {}", k.unit)
            };
            // A key without a value of its own is shown commented out: a derived key with the
            // value it takes for the default gait, an optional one with an example.
            let (prefix, value) = match (defaults.value_text(k.key), k.slot) {
                (Some(v), _) => ("", v),
                (None, Slot::Derived(_, _, derive)) => ("# ", derive(&defaults).to_string()),
                (None, Slot::Optional(_, _, example)) => ("# ", example.to_string()),
                (None, _) => unreachable!("{k:?} has a value"),
            };
            let assignment = format!("{prefix}{} = {value}", k.key);
            out.push_str(&format!("{assignment:<22} # {}{unit}\n", k.doc));
        }
        if section.params().next().is_none() {
            out.push_str("# (empty)\n");
        }
    }
    out
}

/// The comment lines under a section header.
fn notes(section: Section) -> &'static str {
    match section {
        Section::Model => {
            "# Moments of inertia J are about the proximal joint (hip, knee, ankle; trunk: hip)\n\
             # and must be at least m c^2 (positive inertia about the centre of mass).\n"
        }
        Section::Gait => {
            "# T0 = 2 s0 / v0 (first and last step), T_d = s_d / v0, T_s = (s - s_d) / v0.\n"
        }
        Section::Pose => {
            "# The first swing moves the R ankle by 2 s; footprints are then s apart. Left out,\n\
             # the pose follows the gait: the L ankle (s - s_d)/2 ahead of the hip and the R\n\
             # ankle s behind the L one (shown: the values for the default gait). Given, they\n\
             # must satisfy x_stance0 - x_swing0 = s.\n"
        }
        Section::Foot => {
            "# Optional. When given, `impactless walk --feasibility` reports where and for how\n\
             # long the centre of pressure leaves the foot. Example values (uncomment to use):\n"
        }
        Section::Ground => {
            "# mu bounds the friction ratio abs(F_x)/F_y a standing foot can be given.\n"
        }
        Section::Plant => {
            "# impactless simulate: unilateral feet stand on the [foot] sole (heel 0.05, toe 0.15\n\
             # when left out) and may lift, rotate about heel or toe and slip (spec/06 6.14);\n\
             # bilateral glues each standing foot to its footprint, as the paper does.\n"
        }
        Section::Feedback => {
            "# impactless simulate: tau = tau_n + dtau (Eq. 11); spec/06-feedback-and-simulation.md.\n"
        }
        Section::Perturbation => {
            "# impactless simulate --scenario NAME replaces this section by a named scenario.\n"
        }
        Section::Output => "",
    }
}
