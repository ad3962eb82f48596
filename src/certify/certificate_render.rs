//! The certificate as Markdown (for a pull request, figures as the SVG files beside it),
//! section by section ([`SECTIONS`]), every table through [`crate::markdown::Table`]. The
//! HTML is made from this Markdown: [`super::certificate_html`].

use super::certificate::{Certificate, ForceLaw, Property};
use crate::markdown::{cell, sci, Table};
use crate::program::PhaseKind;
use std::fmt::Write as _;

/// The section headings of the certificate, in order (both renderings).
pub const SECTIONS: [&str; 13] = [
    "Verdict",
    "Parameters",
    "Program of motion",
    "Certified properties",
    "Errata",
    "Precision drift",
    "Conditioning",
    "Feasibility",
    "Force programs",
    "Gaits around this one",
    "Closed loop",
    "Build",
    "Figures",
];

/// Marks of a property's result (the HTML colours cells holding them).
pub(super) const PASS: &str = "certified";
pub(super) const FAIL: &str = "**FAILED**";

/// The formulas in the properties' names (Unicode text, as the verdict prints them) and the
/// same text with `$…$` LaTeX, which the certificate's table shows instead (MathML in the HTML;
/// GitHub renders the Markdown's `$…$` too). Each text occurs in one property's name (tested).
pub const FORMULAS: [(&str, &str); 9] = [
    (
        "ẏᵀh + ½ẏᵀṀẏ + ∂V/∂y·ẏ = 0",
        r"$\dot y^T h + \tfrac12 \dot y^T \dot M \dot y + \partial V/\partial y \cdot \dot y = 0$",
    ),
    ("D_c C_cᵀ = 0", r"$D_c C_c^T = 0$"),
    (
        "M ÿ − h − Bᵀτ − C_cᵀλ_c − C_bᵀλ_b = 0",
        r"$M \ddot y - h - B^T \tau - C_c^T \lambda_c - C_b^T \lambda_b = 0$",
    ),
    ("of τ, λ, ÿ at", r"of $\tau, \lambda, \ddot y$ at"),
    ("F_y = m g and F_x = 0", r"$F_y = m g$ and $F_x = 0$"),
    ("rest: ẏ and ÿ at", r"rest: $\dot y$ and $\ddot y$ at"),
    (
        "ẏ_n, ÿ_n equal 256-bit central differences of y_n, ẏ_n (δ = 1e-20;",
        r"$\dot y_n, \ddot y_n$ equal 256-bit central differences of $y_n, \dot y_n$ ($\delta = 10^{-20}$;",
    ),
    ("check of c₀,", r"check of $c_0$,"),
    ("(relative to m g)", r"(relative to $m g$)"),
];

/// A property's name with its formulas as `$…$` LaTeX ([`FORMULAS`]).
fn with_math(name: &str) -> String {
    FORMULAS
        .iter()
        .fold(name.to_string(), |s, (text, md)| s.replacen(text, md, 1))
}

/// A property's row of the properties table.
fn property_row(i: usize, p: &Property) -> [String; 8] {
    [
        (i + 1).to_string(),
        cell(&with_math(p.name)),
        p.spec.to_string(),
        sci(p.measured),
        sci(p.tolerance),
        cell(&p.at),
        cell(&p.reason),
        (if p.pass { PASS } else { FAIL }).to_string(),
    ]
}

/// Shifts every Markdown heading of `text` down by `by` levels.
fn demote(text: &str, by: usize) -> String {
    text.lines()
        .map(|l| {
            if l.starts_with('#') {
                format!("{}{l}", "#".repeat(by))
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

impl Certificate {
    /// The one-line verdict.
    pub fn verdict(&self) -> String {
        let n = self.properties.len();
        let failed = self.failed();
        if failed.is_empty() {
            format!("CERTIFIED: all {n} properties pass.")
        } else {
            format!(
                "FAILED: {} of {n} properties did not pass: {}.",
                failed.len(),
                failed.iter().map(|p| p.name).collect::<Vec<_>>().join("; ")
            )
        }
    }

    /// The Markdown certificate; figures referenced as the SVG files written beside it.
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        self.write_head(&mut s);
        self.write_parameters(&mut s);
        self.write_program(&mut s);
        self.write_properties(&mut s);
        self.write_errata(&mut s);
        self.write_drift(&mut s);
        self.write_conditioning(&mut s);
        self.write_diagnostics(&mut s);
        self.write_closed_loop(&mut s);
        self.write_build_and_figures(&mut s);
        s
    }

    /// The title, the law (with the command that asks for it) and the verdict.
    fn write_head(&self, w: &mut String) {
        writeln!(w, "# Certificate of the impactless walk\n").unwrap();
        writeln!(
            w,
            "Blajer & Schiehlen (1992), computed by impactless {} with h = {} (`{}`). \
             Every value below was measured when this report was made.\n",
            env!("CARGO_PKG_VERSION"),
            self.forces.describe(),
            self.commands.forces
        )
        .unwrap();
        if self.forces != ForceLaw::Derived {
            writeln!(
                w,
                "Properties that involve h use this h (τ and λ recomputed from it by Eqs. (9), (6) \
                 and the force program (19)); the drift, feasibility and figures are of the \
                 library's walk, which uses the derived h.\n"
            )
            .unwrap();
        }
        writeln!(w, "## Verdict\n").unwrap();
        writeln!(w, "**{}**\n", self.verdict()).unwrap();
    }

    fn write_parameters(&self, w: &mut String) {
        writeln!(w, "## Parameters\n").unwrap();
        writeln!(
            w,
            "Exact decimals as given (the reference reads them exactly). Fingerprint (SHA-256 of \
             these lines, first 16 hex digits, as in the goldens): `{}`.\n",
            self.fingerprint
        )
        .unwrap();
        let mut t = Table::new(["parameters", "exact values"]);
        for (k, v) in &self.parameters {
            t.row([k.to_string(), format!("`{}`", cell(v))]);
        }
        w.push_str(&t.finish());
        writeln!(w).unwrap();
    }

    fn write_program(&self, w: &mut String) {
        let pr = &self.program;
        writeln!(w, "## Program of motion\n").unwrap();
        writeln!(
            w,
            "Periods (exact): T0 = {} s (first and last step), T_s = {} s (single support), \
             T_d = {} s (double support).\n",
            pr.t0, pr.t_s, pr.t_d
        )
        .unwrap();
        let mut t = Table::new(["phase", "kind", "start s", "end s", "standing leg"]);
        for p in &pr.phases {
            let kind = match p.kind {
                PhaseKind::Single => "single support",
                PhaseKind::Double => "double support",
            };
            t.row([
                p.name.clone(),
                kind.to_string(),
                p.start.to_string(),
                p.end.to_string(),
                p.standing.name().to_string(),
            ]);
        }
        w.push_str(&t.finish());
        writeln!(w, "\nFootprints (ankle x, m):\n").unwrap();
        let mut t = Table::new(["foot", "x m"]);
        for (leg, x) in &pr.footprints {
            t.row([leg.name().to_string(), format!("{x:.6}")]);
        }
        w.push_str(&t.finish());
        writeln!(w).unwrap();
    }

    fn write_properties(&self, w: &mut String) {
        writeln!(w, "## Certified properties\n").unwrap();
        writeln!(
            w,
            "Each property measured on this model and walk; residuals are relative unless the \
             reason says otherwise; a property passes when measured ≤ tolerance.\n"
        )
        .unwrap();
        let mut t = Table::new([
            "#",
            "property",
            "spec",
            "measured",
            "tolerance",
            "worst at",
            "why the tolerance",
            "result",
        ]);
        for (i, p) in self.properties.iter().enumerate() {
            t.row(property_row(i, p));
        }
        w.push_str(&t.finish());
        writeln!(w).unwrap();
    }

    /// spec/errata.md, then the errata golden: its comments as a list, its CSV as a table.
    fn write_errata(&self, w: &mut String) {
        writeln!(w, "## Errata\n").unwrap();
        writeln!(
            w,
            "The printed paper against the derivation, spec/errata.md as it is:\n"
        )
        .unwrap();
        w.push_str(&demote(
            self.errata
                .trim_start_matches("# Errata: printed paper vs. derivation\n"),
            2,
        ));
        writeln!(
            w,
            "\n### Printed against derived h at the probe state (erratum E1, E2; 256 bits)\n"
        )
        .unwrap();
        let (comments, csv): (Vec<&str>, Vec<&str>) =
            self.errata_h.lines().partition(|l| l.starts_with("# "));
        for c in comments.iter().filter_map(|l| l.strip_prefix("# ")) {
            // The golden's regenerate/update commands are for the compiled-in defaults.
            if !c.starts_with("regenerate:") && !c.starts_with("update:") {
                writeln!(w, "- {}", cell(c)).unwrap();
            }
        }
        if let Some((header, rows)) = csv.split_first() {
            writeln!(w).unwrap();
            let mut t = Table::new(header.split(','));
            for row in rows {
                t.row(row.split(','));
            }
            w.push_str(&t.finish());
        }
        writeln!(w).unwrap();
    }

    /// f64 against the reference, the ladder, the growth and every column.
    fn write_drift(&self, w: &mut String) {
        let d = &self.drift;
        writeln!(w, "## Precision drift\n").unwrap();
        writeln!(
            w,
            "f64 against the {}-bit MPFR reference: {} steps, dt = {} s, {} rows; relative to each \
             column's peak.\n",
            d.reference_bits, d.steps, d.dt, d.rows
        )
        .unwrap();
        let mut t = Table::new(["group", "worst", "digits", "column", "at t s", "phase"]);
        for g in &d.groups {
            t.row([
                g.group.to_string(),
                sci(g.max_rel),
                format!("{:.1}", g.digits),
                g.column.to_string(),
                g.t.to_string(),
                g.phase.to_string(),
            ]);
        }
        w.push_str(&t.finish());
        writeln!(w, "\nThe reference's own convergence (the ladder):\n").unwrap();
        let mut t = Table::new(["bits", "against", "worst relative difference", "column"]);
        for r in &d.ladder {
            let (v, c) = r.worst.as_ref().map_or(("—".into(), "—".into()), |c| {
                (sci(c.max_rel), c.column.clone())
            });
            t.row([r.bits_low.to_string(), r.bits_high.to_string(), v, c]);
        }
        w.push_str(&t.finish());
        writeln!(w, "\nGrowth from the first to the last step:\n").unwrap();
        let mut t = Table::new([
            "step",
            "starts s",
            "worst f64 relative difference",
            "abs(x_H error) at end m",
        ]);
        for g in &d.growth {
            t.row([
                g.phase.clone(),
                g.start.to_string(),
                g.worst.as_ref().map_or("—".into(), |c| sci(c.max_rel)),
                sci(g.hip_x_abs_error_at_end),
            ]);
        }
        w.push_str(&t.finish());
        writeln!(w, "\nPer column:\n").unwrap();
        w.push_str(&crate::analysis::table::drift_markdown(&d.columns));
        writeln!(w).unwrap();
    }

    fn write_conditioning(&self, w: &mut String) {
        writeln!(w, "## Conditioning\n").unwrap();
        writeln!(w, "κ₁ of the matrices solved at every sample, along the walk (an f64 solve loses about log10 κ digits).\n").unwrap();
        let mut t = Table::new([
            "matrix",
            "Eq.",
            "min κ₁",
            "max κ₁",
            "at t s",
            "phase",
            "f64 digits at risk",
        ]);
        for c in &self.drift.conditioning {
            t.row([
                c.matrix.to_string(),
                format!("({})", c.matrix.equation()),
                sci(c.min),
                sci(c.max),
                c.t.to_string(),
                c.phase.to_string(),
                format!("{:.1}", c.max.log10()),
            ]);
        }
        w.push_str(&t.finish());
        writeln!(w).unwrap();
    }

    /// The feasibility diagnostics and the force programs side by side.
    fn write_diagnostics(&self, w: &mut String) {
        writeln!(w, "## Feasibility\n").unwrap();
        writeln!(w, "Ground feasibility of the reactions (diagnostics, not certified properties: the paper's walk is not required to be feasible; spec/05-validation-and-feasibility.md §5.2).\n").unwrap();
        w.push_str(&self.feasibility);
        writeln!(w).unwrap();

        writeln!(w, "## Force programs\n").unwrap();
        w.push_str(&self.force_programs);
        writeln!(w).unwrap();

        writeln!(w, "## Gaits around this one\n").unwrap();
        w.push_str(&self.gait_map);
        writeln!(w).unwrap();
    }

    fn write_closed_loop(&self, w: &mut String) {
        writeln!(w, "## Closed loop\n").unwrap();
        writeln!(w, "The feedback law of Eqs. (10)–(13) on the simulated biped of this model, every scenario with and without feedback (f64, RK4 step ≤ 4 ms; spec/06-feedback-and-simulation.md). Measured results, not certified properties.\n").unwrap();
        let mut t = Table::new([
            "scenario",
            "feedback",
            "fell",
            "on real ground",
            "max touchdown impulse N·s",
            "decay to 1 % s",
            "min F_y N",
            "max abs(F_x)/F_y",
            "max abs(y − y_n)",
        ]);
        for r in &self.closed_loop {
            let o = &r.outcome;
            t.row([
                r.scenario.name().to_string(),
                (if r.feedback { "on" } else { "off" }).to_string(),
                o.fell
                    .as_ref()
                    .map_or("no".to_string(), |f| format!("yes, t = {:.3} s", f.t)),
                real_ground(o),
                sci(o.max_impulse),
                o.decay_time.map_or("—".to_string(), |d| format!("{d:.3}")),
                format!("{:.3}", o.min_fy),
                format!("{:.3}", o.max_friction),
                sci(o.max_y_error),
            ]);
        }
        w.push_str(&t.finish());
        writeln!(w).unwrap();
    }

    fn write_build_and_figures(&self, w: &mut String) {
        writeln!(w, "## Build\n").unwrap();
        let mut t = Table::new(["component", "version"]);
        for (k, v) in &self.build {
            t.row([k.to_string(), cell(v)]);
        }
        w.push_str(&t.finish());
        writeln!(w).unwrap();

        writeln!(w, "## Figures\n").unwrap();
        for f in &self.figures {
            writeln!(w, "![{}]({})\n", figure_caption(f.file), f.file).unwrap();
        }
    }
}

fn figure_caption(file: &str) -> &'static str {
    match file {
        "torques.svg" => "Nominal control torques (paper Fig. 4)",
        "reactions.svg" => "Ground reactions (paper Fig. 5)",
        "walk.svg" => "Walking pattern (paper Fig. 2)",
        "swing.svg" => "Swing ankle per step",
        "cop.svg" => "Centre of pressure",
        "drift.svg" => "f64 drift against the MPFR reference",
        "closed_loop.svg" => "The closed loop, scenario offset, with and without feedback",
        "gait_map_paper.svg" => "The gaits around this one, Eq. (19)",
        "gait_map_zmp-blend.svg" => "The gaits around this one, the ZMP blend",
        _ => "Figure",
    }
}

/// Whether a closed-loop run that did not fall walks on a real ground (spec/06 §6.12): the
/// glued plant's pulls and friction against μ, the unilateral plant's unplanned events.
fn real_ground(o: &crate::simulation::summary::Outcome) -> String {
    if o.fell.is_some() {
        return "—".to_string();
    }
    if let Some(c) = &o.contact {
        return if c.walks {
            "walks".to_string()
        } else {
            format!("{} unplanned contact events", c.unplanned)
        };
    }
    match &o.glued_feet {
        Some(g) if g.pulled => format!("no: a glued foot pulled (min F_y {:.3} N)", o.min_fy),
        Some(g) if g.beyond_friction => format!("no: friction ratio above mu = {}", g.mu),
        _ => "loads admissible on glued feet (CoP not checked)".to_string(),
    }
}
