//! The certificate (`impactless report`; src/certify/certificate.rs): every property of the
//! default model is certified with a stated tolerance and reason, the printed Appendix h
//! (errata E1, E2) fails the energy identity and only it, and both renderings hold every
//! section and figure, the HTML with nothing loaded from elsewhere.
//!
//! A short walk (K = 2, dt = 0.05 s: 31 rows) keeps these tests to about a second; every
//! property is computed the same way for any walk.

use impactless::app::input::InputOptions;
use impactless::app::report::certificate;
use impactless::certify::certificate::{Certificate, ForceLaw};
use impactless::certify::certificate_render::{FORMULAS, SECTIONS};
use impactless::progress::Quiet;
use std::sync::OnceLock;

fn short() -> InputOptions {
    InputOptions {
        steps: Some(2),
        dt: Some("0.05".parse().unwrap()),
        ..InputOptions::default()
    }
}

fn derived() -> &'static Certificate {
    static C: OnceLock<Certificate> = OnceLock::new();
    C.get_or_init(|| certificate(&short(), ForceLaw::Derived, &Quiet).expect("certificate"))
}

fn printed() -> &'static Certificate {
    static C: OnceLock<Certificate> = OnceLock::new();
    C.get_or_init(|| certificate(&short(), ForceLaw::PrintedAppendix, &Quiet).expect("certificate"))
}

const ENERGY: &str = "energy identity";

#[test]
fn every_property_of_the_default_model_is_certified_with_tolerance_and_reason() {
    let c = derived();
    assert!(
        c.properties.len() >= 11,
        "{} properties",
        c.properties.len()
    );
    for p in &c.properties {
        eprintln!("{:.3e} <= {:.3e}: {}", p.measured, p.tolerance, p.name);
        assert!(
            p.pass,
            "{} failed: {:e} > {:e}",
            p.name, p.measured, p.tolerance
        );
        assert!(p.measured.is_finite() && p.measured >= 0.0, "{}", p.name);
        assert!(p.tolerance.is_finite() && p.tolerance >= 0.0, "{}", p.name);
        assert!(p.reason.len() > 20, "{}: reason `{}`", p.name, p.reason);
        assert!(
            p.spec.starts_with("spec/") && p.spec.contains('§'),
            "{}: {}",
            p.name,
            p.spec
        );
    }
    assert!(c.certified());
    assert!(c.verdict().starts_with("CERTIFIED"), "{}", c.verdict());
    // Every property the brief names is there.
    for name in [
        "energy identity",
        "D_c C_cᵀ = 0",
        "equation of motion (3)",
        "continuity",
        "static check at t = 0",
        "exactly 0 at lift-off",
        "ends at rest",
        "central differences",
        "f64 agrees",
        "512 bits",
    ] {
        assert!(
            c.properties.iter().any(|p| p.name.contains(name)),
            "no property `{name}`"
        );
    }
    // The program of a 2-step walk: SS0, DS1, SS1, exact periods.
    let names: Vec<&str> = c.program.phases.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["SS0", "DS1", "SS1"]);
    assert_eq!(
        (c.program.t0.to_string(), c.program.t_d.to_string()),
        ("0.6".into(), "0.2".into())
    );
    assert_eq!(c.fingerprint.len(), 16);
}

#[test]
fn printed_appendix_h_fails_the_energy_identity_and_only_it() {
    let (d, p) = (derived(), printed());
    assert!(!p.certified());
    let failed: Vec<&str> = p.failed().iter().map(|f| f.name).collect();
    assert_eq!(failed.len(), 2, "{failed:?}");
    assert!(failed.iter().all(|n| n.contains(ENERGY)), "{failed:?}");
    // Both sides of the threshold, far from it: the derived h's residual is rounding of the
    // 256-bit differences (≤ 1e-45), the printed h's is O(0.1) of the power scale (−½ẏᵀṀẏ,
    // erratum E1; tests/certify_dynamics.rs measures a median 0.44 of the kinetic part).
    for (a, b) in d.properties.iter().zip(&p.properties) {
        assert_eq!(a.name, b.name);
        if a.name.contains(ENERGY) {
            assert!(a.measured <= 1e-45, "{}: {:e}", a.name, a.measured);
            assert!(b.measured >= 1e-3, "{}: {:e}", b.name, b.measured);
            assert_eq!(a.tolerance, b.tolerance);
        }
    }
    assert!(p.verdict().starts_with("FAILED: 2 of"), "{}", p.verdict());
    let md = p.markdown();
    assert_eq!(
        md.matches("**FAILED**").count(),
        2,
        "one mark per failed property"
    );
    assert!(d.markdown().matches("**FAILED**").count() == 0);
    assert!(md.contains("printed Appendix h"));
}

/// The HTML parsed as XML (it is written well-formed): the element names and text in order.
fn parse(html: &str) -> roxmltree::Document<'_> {
    let opts = roxmltree::ParsingOptions {
        allow_dtd: true,
        ..Default::default()
    };
    roxmltree::Document::parse_with_options(html, opts).expect("well-formed HTML")
}

fn headings(doc: &roxmltree::Document<'_>, tag: &str) -> Vec<String> {
    doc.descendants()
        .filter(|n| n.has_tag_name(tag))
        .map(|n| {
            n.descendants()
                .filter(|t| t.is_text())
                .filter_map(|t| t.text())
                .collect::<String>()
        })
        .collect()
}

#[test]
fn both_renderings_hold_every_section_and_figure_and_the_html_loads_nothing() {
    for c in [derived(), printed()] {
        let md = c.markdown();
        for s in SECTIONS {
            assert!(
                md.contains(&format!("\n## {s}\n")),
                "markdown lacks `## {s}`"
            );
        }
        for f in &c.figures {
            assert!(
                md.contains(&format!("]({})", f.file)),
                "markdown lacks {}",
                f.file
            );
        }
        let html = c.html();
        let doc = parse(&html);
        assert_eq!(headings(&doc, "h2"), SECTIONS, "h2 sections in order");
        let svgs: Vec<_> = doc
            .descendants()
            .filter(|n| n.has_tag_name("svg"))
            .collect();
        assert_eq!(
            svgs.len(),
            10,
            "ten inline figures (Figs. 2, 4, 5, swing, CoP, drift, closed loop, CoP of both force programs, the gait map of each program)"
        );
        for svg in &svgs {
            // Each figure is a real plot: many drawn elements.
            assert!(svg.descendants().filter(|n| n.is_element()).count() > 50);
        }
        // Nothing from elsewhere: no script, stylesheet link, frame, image or object element,
        // no attribute naming a URL, no CSS import or url().
        for n in doc.descendants().filter(|n| n.is_element()) {
            let tag = n.tag_name().name();
            assert!(
                !["script", "link", "iframe", "img", "object", "embed", "image", "use"]
                    .contains(&tag),
                "<{tag}> element"
            );
            for a in n.attributes() {
                let v = a.value().to_ascii_lowercase();
                assert!(
                    !(v.contains("http:") || v.contains("https:") || v.contains("//")),
                    "<{tag} {}=\"{}\">",
                    a.name(),
                    a.value()
                );
                assert!(!["src", "href"].contains(&a.name()), "<{tag} {}>", a.name());
            }
        }
        assert!(!html.contains("@import") && !html.contains("url("));
        // Every property is a row with its result cell.
        let results: Vec<String> = doc
            .descendants()
            .filter(|n| {
                n.has_tag_name("td") && matches!(n.attribute("class"), Some("pass") | Some("fail"))
            })
            .map(|n| {
                n.descendants()
                    .filter(|t| t.is_text())
                    .filter_map(|t| t.text())
                    .collect()
            })
            .collect();
        assert_eq!(results.len(), c.properties.len());
        let failed = results.iter().filter(|r| r.as_str() == "FAILED").count();
        assert_eq!(failed, c.failed().len());
        // The verdict at the top, coloured by the body's class.
        let body = doc.descendants().find(|n| n.has_tag_name("body")).unwrap();
        assert_eq!(
            body.attribute("class"),
            Some(if c.certified() { "pass" } else { "fail" })
        );
        let first_p = doc
            .descendants()
            .find(|n| n.has_tag_name("p") && n.attribute("class") == Some("verdict"))
            .expect("verdict paragraph");
        let text: String = first_p
            .descendants()
            .filter(|t| t.is_text())
            .filter_map(|t| t.text())
            .collect();
        assert_eq!(text, c.verdict());
    }
}

#[test]
fn the_certificate_is_deterministic() {
    // No date or random seed from the clock: the same input gives the same bytes.
    let again = certificate(&short(), ForceLaw::Derived, &Quiet).unwrap();
    assert_eq!(again.markdown(), derived().markdown());
    assert_eq!(again.html(), derived().html());
}

#[test]
fn the_fingerprint_names_the_model_certified() {
    // Same parameters, another h: another model, another fingerprint; the parameter lines
    // differ only in `forces`.
    let (d, p) = (derived(), printed());
    assert_ne!(d.fingerprint, p.fingerprint);
    let differ: Vec<&str> = d
        .parameters
        .iter()
        .zip(&p.parameters)
        .filter(|(a, b)| a != b)
        .map(|(a, _)| a.0)
        .collect();
    assert_eq!(differ, ["forces"]);
}

/// The properties' formulas are math in the certificate (issue 24): each formula text of
/// `FORMULAS` is in exactly one property's name, its cell in the Markdown has the `$…$` form,
/// and the HTML's property table holds MathML for it.
#[test]
fn the_properties_formulas_are_mathml_in_the_html() {
    let c = derived();
    let md = c.markdown();
    let html = c.html();
    for (text, with_math) in FORMULAS {
        let n = c
            .properties
            .iter()
            .filter(|p| p.name.contains(text))
            .count();
        assert_eq!(n, 1, "`{text}` is in {n} property names");
        assert!(md.contains(with_math), "{with_math}");
        // The verdict and JSON keep the Unicode name; the table does not.
        assert!(!md.contains(text), "`{text}` left as text in the Markdown");
    }
    let doc = parse(&html);
    let table = doc
        .descendants()
        .find(|n| {
            n.has_tag_name("table")
                && n.descendants()
                    .any(|t| t.text() == Some("why the tolerance"))
        })
        .expect("the properties' table");
    let maths = table
        .descendants()
        .filter(|n| n.has_tag_name("math"))
        .count();
    assert!(
        maths >= FORMULAS.len(),
        "{maths} formulas in the properties' table"
    );
}

/// The certificate quotes the command texts its caller gives it and lists the parameters of
/// the walk it is given (issue 17: the library words no flag). Made with other texts, it
/// differs from `report`'s only in them; `report`'s texts are the command line's, for either
/// law.
#[test]
fn the_command_texts_and_the_parameters_come_from_the_caller() {
    use impactless::app::report::command_texts;
    use impactless::certify::certificate::CommandTexts;
    let prepared = impactless::app::plot::prepare(&short()).unwrap();
    let texts = CommandTexts {
        forces: "law derived".into(),
        every_excursion: "list the excursions".into(),
    };
    let c = impactless::certify::certificate(
        &prepared.walk,
        &prepared.gains,
        ForceLaw::Derived,
        texts,
        &Quiet,
    )
    .unwrap();
    let md = c.markdown();
    assert!(md.contains("(`law derived`)"), "{md}");
    assert!(md.contains("`list the excursions` gives every excursion"));
    assert!(!md.contains("--forces") && !md.contains("--feasibility"));
    let as_report = md
        .replace("`law derived`", "`--forces derived`")
        .replace("`list the excursions`", "`walk --feasibility`");
    assert_eq!(as_report, derived().markdown());
    // The parameter lines are of the walk given (K = 2, dt = 0.05 s), not of the defaults.
    let line = |c: &Certificate, key: &str| {
        c.parameters
            .iter()
            .find(|(k, _)| *k == key)
            .map(|(_, v)| v.clone())
            .unwrap()
    };
    assert_eq!(line(&c, "sampling"), "dt=0.05");
    assert!(
        line(&c, "gait").ends_with(" steps=2"),
        "{}",
        line(&c, "gait")
    );
    assert_eq!(line(printed(), "forces"), "printed-appendix");
    for law in ForceLaw::ALL {
        let t = command_texts(law);
        assert_eq!(t.forces, format!("--forces {}", law.name()));
        assert_eq!(t.every_excursion, "walk --feasibility");
    }
    assert!(printed()
        .markdown()
        .contains("(`--forces printed-appendix`)"));
}

/// The certificate judges friction against the input's `[ground] mu`, not a default one: the
/// gait map names it and its "F_y >= 0, friction <= mu" counts follow it, and the closed-loop
/// table's runs carry it into their "on real ground" verdict. Both sides of the default walk's
/// largest friction ratio (0.461, spec/06 §6.12): μ = 0.8 (the default) carries it, μ = 0.05
/// carries no gait of the map and no run of the table.
#[test]
fn the_certificate_judges_friction_against_the_inputs_ground() {
    use impactless::certify::gait_map::gait_map;
    use impactless::config::WalkInput;
    use impactless::model::GroundSpec;
    use impactless::simulation::output::scenario_run;
    use impactless::simulation::scenario::Scenario;
    let input = |mu: &str| {
        let mut w = WalkInput {
            ground: GroundSpec {
                mu: mu.parse().unwrap(),
            },
            dt: "0.05".parse().unwrap(),
            ..WalkInput::default()
        };
        w.gait.steps = 2;
        w
    };
    // The count of gaits the ground carries (the table's last column) for `program`.
    let carried = |markdown: &str, program: &str| -> usize {
        let row = markdown
            .lines()
            .find(|l| l.starts_with(&format!("| {program} |")))
            .unwrap_or_else(|| panic!("no row for {program}:\n{markdown}"));
        row.split('|').nth(5).unwrap().trim().parse().unwrap()
    };
    let high = gait_map(&input("0.8")).unwrap().markdown;
    let low = gait_map(&input("0.05")).unwrap().markdown;
    assert!(high.contains("mu = 0.8 (`[ground] mu`)"), "{high}");
    assert!(low.contains("mu = 0.05 (`[ground] mu`)"), "{low}");
    for program in ["paper", "zmp-blend"] {
        assert!(carried(&high, program) > 0, "{high}");
        assert_eq!(carried(&low, program), 0, "{low}");
    }
    let w = WalkInput::default();
    let gains = Default::default();
    for (mu, beyond) in [("0.8", false), ("0.05", true)] {
        let ground = GroundSpec {
            mu: mu.parse().unwrap(),
        };
        let run =
            scenario_run(&w.model, &w.gait, &gains, &ground, Scenario::Nominal, true).unwrap();
        let glued = run.outcome.glued_feet.expect("the bilateral plant");
        assert_eq!(glued.beyond_friction, beyond, "mu = {mu}");
    }
}
