//! The certificate as Markdown (for a pull request, figures as the SVG files beside it) and as
//! one self-contained HTML file (figures inline, no external resource: no script, font,
//! stylesheet or image from elsewhere). The HTML is made from the Markdown by pulldown-cmark
//! (CommonMark, tables, `$…$` math), the math as MathML Core by pulldown-latex, which browsers
//! render natively. The HTML is also well-formed XML (every element closed), so tests can
//! parse it.

use super::certificate::{Certificate, ForceLaw, Property};
use crate::markdown::{cell, sci};
use crate::program::PhaseKind;
use pulldown_cmark::Event;
use std::fmt::Write as _;

/// The section headings of the certificate, in order (both renderings).
pub const SECTIONS: [&str; 12] = [
    "Verdict",
    "Parameters",
    "Program of motion",
    "Certified properties",
    "Errata",
    "Precision drift",
    "Conditioning",
    "Feasibility",
    "Force programs",
    "Closed loop",
    "Build",
    "Figures",
];

/// Marks of a property's result (the HTML colours cells holding them).
const PASS: &str = "certified";
const FAIL: &str = "**FAILED**";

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

fn property_row(i: usize, p: &Property) -> String {
    format!(
        "| {} | {} | {} | {} | {} | {} | {} | {} |\n",
        i + 1,
        cell(&with_math(p.name)),
        p.spec,
        sci(p.measured),
        sci(p.tolerance),
        cell(&p.at),
        cell(&p.reason),
        if p.pass { PASS } else { FAIL }
    )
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
        let w = &mut s;
        writeln!(w, "# Certificate of the impactless walk\n").unwrap();
        writeln!(
            w,
            "Blajer & Schiehlen (1992), computed by impactless {} with h = {} (`--forces {}`). \
             Every value below was measured when this report was made.\n",
            env!("CARGO_PKG_VERSION"),
            self.forces.describe(),
            self.forces.name()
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

        writeln!(w, "## Parameters\n").unwrap();
        writeln!(
            w,
            "Exact decimals as given (the reference reads them exactly). Fingerprint (SHA-256 of \
             these lines, first 16 hex digits, as in the goldens): `{}`.\n",
            self.fingerprint
        )
        .unwrap();
        writeln!(w, "| parameters | exact values |\n|---|---|").unwrap();
        for (k, v) in &self.parameters {
            writeln!(w, "| {k} | `{}` |", cell(v)).unwrap();
        }
        writeln!(w).unwrap();

        let pr = &self.program;
        writeln!(w, "## Program of motion\n").unwrap();
        writeln!(
            w,
            "Periods (exact): T0 = {} s (first and last step), T_s = {} s (single support), \
             T_d = {} s (double support).\n",
            pr.t0, pr.t_s, pr.t_d
        )
        .unwrap();
        writeln!(
            w,
            "| phase | kind | start s | end s | standing leg |\n|---|---|---|---|---|"
        )
        .unwrap();
        for p in &pr.phases {
            let kind = match p.kind {
                PhaseKind::Single => "single support",
                PhaseKind::Double => "double support",
            };
            writeln!(
                w,
                "| {} | {kind} | {} | {} | {} |",
                p.name,
                p.start,
                p.end,
                p.standing.name()
            )
            .unwrap();
        }
        writeln!(w, "\nFootprints (ankle x, m):\n\n| foot | x m |\n|---|---|").unwrap();
        for (leg, x) in &pr.footprints {
            writeln!(w, "| {} | {x:.6} |", leg.name()).unwrap();
        }
        writeln!(w).unwrap();

        writeln!(w, "## Certified properties\n").unwrap();
        writeln!(
            w,
            "Each property measured on this model and walk; residuals are relative unless the \
             reason says otherwise; a property passes when measured ≤ tolerance.\n"
        )
        .unwrap();
        writeln!(
            w,
            "| # | property | spec | measured | tolerance | worst at | why the tolerance | result |\n|---|---|---|---|---|---|---|---|"
        )
        .unwrap();
        for (i, p) in self.properties.iter().enumerate() {
            w.push_str(&property_row(i, p));
        }
        writeln!(w).unwrap();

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
        let mut header = true;
        for line in self.errata_h.lines() {
            if let Some(c) = line.strip_prefix("# ") {
                // The golden's regenerate/update commands are for the compiled-in defaults.
                if !c.starts_with("regenerate:") && !c.starts_with("update:") {
                    writeln!(w, "- {}", cell(c)).unwrap();
                }
                continue;
            }
            if header {
                writeln!(w).unwrap();
            }
            let cells: Vec<&str> = line.split(',').collect();
            writeln!(w, "| {} |", cells.join(" | ")).unwrap();
            if header {
                writeln!(w, "|{}", "---|".repeat(cells.len())).unwrap();
                header = false;
            }
        }
        writeln!(w).unwrap();

        let d = &self.drift;
        writeln!(w, "## Precision drift\n").unwrap();
        writeln!(
            w,
            "f64 against the {}-bit MPFR reference: {} steps, dt = {} s, {} rows; relative to each \
             column's peak.\n",
            d.reference_bits, d.steps, d.dt, d.rows
        )
        .unwrap();
        writeln!(
            w,
            "| group | worst | digits | column | at t s | phase |\n|---|---|---|---|---|---|"
        )
        .unwrap();
        for g in &d.groups {
            writeln!(
                w,
                "| {} | {} | {:.1} | {} | {} | {} |",
                g.group,
                sci(g.max_rel),
                g.digits,
                g.column,
                g.t,
                g.phase
            )
            .unwrap();
        }
        writeln!(w, "\nThe reference's own convergence (the ladder):\n\n| bits | against | worst relative difference | column |\n|---|---|---|---|").unwrap();
        for r in &d.ladder {
            let (v, c) = r.worst.as_ref().map_or(("—".into(), "—".into()), |c| {
                (sci(c.max_rel), c.column.clone())
            });
            writeln!(w, "| {} | {} | {v} | {c} |", r.bits_low, r.bits_high).unwrap();
        }
        writeln!(w, "\nGrowth from the first to the last step:\n\n| step | starts s | worst f64 relative difference | abs(x_H error) at end m |\n|---|---|---|---|").unwrap();
        for g in &d.growth {
            writeln!(
                w,
                "| {} | {} | {} | {} |",
                g.phase,
                g.start,
                g.worst.as_ref().map_or("—".into(), |c| sci(c.max_rel)),
                sci(g.hip_x_abs_error_at_end)
            )
            .unwrap();
        }
        writeln!(w, "\nPer column:\n").unwrap();
        w.push_str(&crate::analysis::table::drift_markdown(&d.columns));
        writeln!(w).unwrap();

        writeln!(w, "## Conditioning\n").unwrap();
        writeln!(w, "κ₁ of the matrices solved at every sample, along the walk (an f64 solve loses about log10 κ digits).\n").unwrap();
        writeln!(w, "| matrix | Eq. | min κ₁ | max κ₁ | at t s | phase | f64 digits at risk |\n|---|---|---|---|---|---|---|").unwrap();
        for c in &d.conditioning {
            writeln!(
                w,
                "| {} | ({}) | {} | {} | {} | {} | {:.1} |",
                c.matrix,
                c.matrix.equation(),
                sci(c.min),
                sci(c.max),
                c.t,
                c.phase,
                c.max.log10()
            )
            .unwrap();
        }
        writeln!(w).unwrap();

        writeln!(w, "## Feasibility\n").unwrap();
        writeln!(w, "Ground feasibility of the reactions (diagnostics, not certified properties: the paper's walk is not required to be feasible; spec/05-validation-and-feasibility.md §5.2).\n").unwrap();
        w.push_str(&self.feasibility);
        writeln!(w).unwrap();

        writeln!(w, "## Force programs\n").unwrap();
        w.push_str(&self.force_programs);
        writeln!(w).unwrap();

        writeln!(w, "## Closed loop\n").unwrap();
        writeln!(w, "The feedback law of Eqs. (10)–(13) on the simulated biped of this model, every scenario with and without feedback (f64, RK4 step ≤ 4 ms; spec/06-feedback-and-simulation.md). Measured results, not certified properties.\n").unwrap();
        writeln!(w, "| scenario | feedback | fell | max touchdown impulse N·s | decay to 1 % s | min F_y N | max abs(F_x)/F_y | max abs(y − y_n) |\n|---|---|---|---|---|---|---|---|").unwrap();
        for r in &self.closed_loop {
            let o = &r.outcome;
            writeln!(
                w,
                "| {} | {} | {} | {} | {} | {:.3} | {:.3} | {} |",
                r.scenario.name(),
                if r.feedback { "on" } else { "off" },
                o.fell
                    .as_ref()
                    .map_or("no".to_string(), |f| format!("yes, t = {:.3} s", f.t)),
                sci(o.max_impulse),
                o.decay_time.map_or("—".to_string(), |d| format!("{d:.3}")),
                o.min_fy,
                o.max_friction,
                sci(o.max_y_error)
            )
            .unwrap();
        }
        writeln!(w).unwrap();

        writeln!(w, "## Build\n\n| component | version |\n|---|---|").unwrap();
        for (k, v) in &self.build {
            writeln!(w, "| {k} | {} |", cell(v)).unwrap();
        }
        writeln!(w).unwrap();

        writeln!(w, "## Figures\n").unwrap();
        for f in &self.figures {
            writeln!(w, "![{}]({})\n", figure_caption(f.file), f.file).unwrap();
        }
        s
    }

    /// One self-contained HTML file: the Markdown's content, figures inline.
    pub fn html(&self) -> String {
        let md = self.markdown();
        let figures: Vec<(&str, &str)> = self
            .figures
            .iter()
            .map(|f| (f.file, f.svg.as_str()))
            .collect();
        let body = markdown_to_html(&md, &figures);
        let status = if self.certified() { "pass" } else { "fail" };
        format!(
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n\
             <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/>\n\
             <title>impactless certificate: {}</title>\n<style>\n{CSS}</style>\n</head>\n\
             <body class=\"{status}\">\n<main>\n{body}</main>\n</body>\n</html>\n",
            escape(&self.verdict())
        )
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
        _ => "Figure",
    }
}

const CSS: &str = "body { font-family: sans-serif; margin: 0; color: #111; background: #fff; }
main { max-width: 1200px; margin: 0 auto; padding: 1em 2em; }
h1 { border-bottom: 2px solid #444; }
h2 { border-bottom: 1px solid #bbb; margin-top: 2em; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.2em 0.5em; vertical-align: top; text-align: left; }
th { background: #eee; }
code { font-family: monospace; background: #f4f4f4; overflow-wrap: anywhere; }
td.pass { background: #d8f5d8; color: #0a5a0a; font-weight: bold; }
td.fail, p.fail, strong.fail { background: #ffd6d6; color: #b00000; font-weight: bold; }
p.verdict { font-size: 1.3em; padding: 0.5em; border: 2px solid; }
body.pass p.verdict { background: #d8f5d8; color: #0a5a0a; }
body.fail p.verdict { background: #ffd6d6; color: #b00000; }
figure { margin: 1em 0; }
figure svg { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-style: italic; }
";

/// Escapes HTML text.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The MathML of the LaTeX `tex` (pulldown-latex, MathML Core: rendered by the browser, no
/// script or font from elsewhere); `None` if it is not LaTeX pulldown-latex reads.
pub fn mathml(tex: &str, display: bool) -> Option<String> {
    use pulldown_latex::{config::DisplayMode, push_mathml, Parser, RenderConfig, Storage};
    let storage = Storage::new();
    let events: Vec<_> = Parser::new(tex, &storage).collect();
    if events.iter().any(Result::is_err) {
        return None;
    }
    let config = RenderConfig {
        display_mode: if display {
            DisplayMode::Block
        } else {
            DisplayMode::Inline
        },
        ..RenderConfig::default()
    };
    let mut out = String::new();
    push_mathml(&mut out, events.into_iter(), config).ok()?;
    Some(space_attributes(&out))
}

/// `markup` made well-formed XML where pulldown-latex 0.7 leaves it to HTML's error recovery:
/// a space between an attribute's closing quote and the next attribute (it writes
/// `stretchy="true"minsize="1.2em"` for `\big(`), and `<`, `>` of the text escaped (it writes
/// `<mo><</mo>` for `<`). The certificate is also well-formed XML.
fn space_attributes(markup: &str) -> String {
    let mut out = String::with_capacity(markup.len() + 16);
    let (mut in_tag, mut in_value, mut closed) = (false, false, false);
    let mut chars = markup.chars().peekable();
    while let Some(c) = chars.next() {
        if closed && c.is_ascii_alphabetic() {
            out.push(' ');
        }
        closed = false;
        match c {
            '<' if !in_tag => {
                if chars
                    .peek()
                    .is_some_and(|n| n.is_ascii_alphabetic() || *n == '/')
                {
                    in_tag = true;
                } else {
                    out.push_str("&lt;");
                    continue;
                }
            }
            '>' if !in_tag => {
                out.push_str("&gt;");
                continue;
            }
            '>' if !in_value => in_tag = false,
            '"' if in_tag => {
                closed = in_value;
                in_value = !in_value;
            }
            _ => {}
        }
        out.push(c);
    }
    out
}

/// The text of the events between a start tag at `events[i]` and its end, if they are all
/// text.
fn text_inside(events: &[Event<'_>], i: usize) -> String {
    let mut s = String::new();
    for e in &events[i + 1..] {
        match e {
            Event::Text(t) | Event::Code(t) => s.push_str(t),
            Event::Start(_) => {}
            Event::End(_) => break,
            _ => {}
        }
    }
    s
}

/// The HTML of the certificate's Markdown (pulldown-cmark: CommonMark with tables and
/// `$…$` math): math as MathML; a paragraph that is only `![caption](file)` becomes the
/// inline SVG of `file` from `figures`; the verdict paragraph, the result cells and the
/// FAILED marks get the classes the stylesheet colours; raw HTML in the text is shown as
/// text (the certificate loads and runs nothing).
fn markdown_to_html(md: &str, figures: &[(&str, &str)]) -> String {
    use pulldown_cmark::{html, CowStr, Options, Parser, Tag, TagEnd};
    let options = Options::ENABLE_TABLES | Options::ENABLE_MATH;
    let events: Vec<Event<'_>> = Parser::new_ext(md, options).collect();
    let mut out: Vec<Event<'_>> = Vec::with_capacity(events.len());
    let raw = |s: String| Event::Html(CowStr::from(s));
    // A body cell opened as raw HTML (with its class) closes so too.
    let mut raw_cell_end = false;
    let mut i = 0;
    while i < events.len() {
        match &events[i] {
            Event::Start(Tag::Paragraph) => {
                // A figure: the paragraph is exactly one image.
                if let (Some(Event::Start(Tag::Image { dest_url, .. })), Some(close)) = (
                    events.get(i + 1),
                    events[i + 1..]
                        .iter()
                        .position(|e| matches!(e, Event::End(TagEnd::Image))),
                ) {
                    if matches!(
                        events.get(i + 2 + close),
                        Some(Event::End(TagEnd::Paragraph))
                    ) {
                        let caption = text_inside(&events, i + 1);
                        let file: &str = dest_url;
                        out.push(raw(match figures.iter().find(|(f, _)| *f == file) {
                            Some((_, svg)) => format!(
                                "<figure>\n{}\n<figcaption>{}</figcaption>\n</figure>\n",
                                inline_svg(svg),
                                escape(&caption)
                            ),
                            None => format!("<p>{}</p>\n", escape(&caption)),
                        }));
                        i += close + 3;
                        continue;
                    }
                }
                let verdict = matches!(events.get(i + 1), Some(Event::Start(Tag::Strong)))
                    && matches!(events.get(i + 2), Some(Event::Text(t))
                        if t.starts_with("CERTIFIED") || t.starts_with("FAILED:"));
                out.push(if verdict {
                    raw("<p class=\"verdict\">".into())
                } else {
                    events[i].clone()
                });
            }
            Event::Start(Tag::TableCell) => {
                let class = match (events.get(i + 1), events.get(i + 2)) {
                    (Some(Event::Text(t)), Some(Event::End(TagEnd::TableCell))) if &**t == PASS => {
                        Some("pass")
                    }
                    (Some(Event::Start(Tag::Strong)), Some(Event::Text(t))) if &**t == "FAILED" => {
                        Some("fail")
                    }
                    _ => None,
                };
                // Header cells keep the writer's <th>; the classes are on body cells only.
                let in_head = out.iter().rev().find_map(|e| match e {
                    Event::Start(Tag::TableHead) => Some(true),
                    Event::End(TagEnd::TableHead) | Event::Start(Tag::Table(_)) => Some(false),
                    _ => None,
                });
                match class {
                    Some(c) if in_head == Some(false) => {
                        out.push(raw(format!("<td class=\"{c}\">")));
                        raw_cell_end = true;
                    }
                    _ => out.push(events[i].clone()),
                }
            }
            Event::Start(Tag::Strong) if matches!(events.get(i + 1), Some(Event::Text(t)) if &**t == "FAILED") =>
            {
                out.push(raw("<strong class=\"fail\">".into()));
                out.push(events[i + 1].clone());
                out.push(raw("</strong>".into()));
                i += 3;
                continue;
            }
            Event::InlineMath(tex) | Event::DisplayMath(tex) => {
                let display = matches!(events[i], Event::DisplayMath(_));
                out.push(match mathml(tex, display) {
                    Some(m) => Event::InlineHtml(CowStr::from(m)),
                    None => Event::Code(tex.clone()),
                });
            }
            // The writer's cell count only aligns columns; none is aligned.
            Event::End(TagEnd::TableCell) if raw_cell_end => {
                out.push(raw("</td>".into()));
                raw_cell_end = false;
            }
            Event::Html(t) | Event::InlineHtml(t) => out.push(Event::Text(t.clone())),
            e => out.push(e.clone()),
        }
        i += 1;
    }
    let mut html_out = String::new();
    html::push_html(&mut html_out, out.into_iter());
    html_out
}

/// An SVG document as an element of the HTML: the namespace declaration is implied there.
fn inline_svg(svg: &str) -> String {
    let svg = svg.trim_start();
    let svg = match svg.strip_prefix("<?xml") {
        Some(rest) => rest.split_once("?>").map_or(rest, |(_, r)| r).trim_start(),
        None => svg,
    };
    svg.replacen(" xmlns=\"http://www.w3.org/2000/svg\"", "", 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn math_becomes_mathml_with_spaced_attributes() {
        let m = mathml(r"c_0 = \big(\partial(C\dot y)/\partial y\big)\dot y", false).unwrap();
        assert!(m.starts_with("<math"), "{m}");
        assert!(!m.contains("\"true\"minsize"), "{m}");
        assert!(m.contains("stretchy=\"true\" minsize"), "{m}");
        assert_eq!(
            space_attributes("<a b=\"1\"c=\"2\">x\"y</a>"),
            "<a b=\"1\" c=\"2\">x\"y</a>"
        );
        assert_eq!(
            space_attributes("<mo><</mo><mo>></mo>"),
            "<mo>&lt;</mo><mo>&gt;</mo>"
        );
        assert!(
            mathml(r"\frac{1}{", false).is_none(),
            "unbalanced braces are refused"
        );
    }

    #[test]
    fn the_certificates_markdown_keeps_its_marks_in_html() {
        let md = "# T\n\n**CERTIFIED: all 2 properties pass.**\n\n| a | result |\n|---|---|\n\
                  | x \\| y | certified |\n| z | **FAILED** |\n\nraw <b>bold</b> and $x^2$\n";
        let html = markdown_to_html(md, &[]);
        assert!(
            html.contains("<p class=\"verdict\"><strong>CERTIFIED"),
            "{html}"
        );
        assert!(
            html.contains("<td>x | y</td><td class=\"pass\">certified</td>"),
            "{html}"
        );
        assert!(
            html.contains("<td class=\"fail\"><strong class=\"fail\">FAILED</strong></td>"),
            "{html}"
        );
        assert!(html.contains("raw &lt;b&gt;bold&lt;/b&gt;"), "{html}");
        assert!(html.contains("<math"), "{html}");
    }
}
