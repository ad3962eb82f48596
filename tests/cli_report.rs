//! `impactless report` as a process: the files it writes, its exit status (0 certified, 1 a
//! property failed, 2 bad input), and the HTML as headless Chromium renders it (no console
//! message, a page that is not blank, the verdict visibly green or red).
//!
//! Chromium is Debian's `chromium` package; CI installs it (`.ci/ensure-chromium`). Without
//! it the rendering test fails and says how to install it (it is a certified property of the
//! report, not an optional extra).
//!
//! Short walks (K = 2, dt = 0.05 s) keep this file to a few seconds.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

/// The figures `plot` writes, which the report writes too.
const FIGURES: [&str; 7] = impactless::figures::FILES;
const CERTIFICATE_FIGURES: [&str; 3] = impactless::certify::certificate::CERTIFICATE_FIGURES;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("impactless-report-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn report(out: &Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_impactless"))
        .args(["report", "--steps", "2", "--dt", "0.05", "--out"])
        .arg(out)
        .args(extra)
        .output()
        .expect("run impactless")
}

/// (directory, output) of the default and the printed-Appendix report, made once.
fn made() -> &'static [(PathBuf, Output); 2] {
    static MADE: OnceLock<[(PathBuf, Output); 2]> = OnceLock::new();
    MADE.get_or_init(|| {
        let d = scratch("derived");
        let p = scratch("printed");
        let od = report(&d, &[]);
        let op = report(&p, &["--forces", "printed-appendix"]);
        [(d, od), (p, op)]
    })
}

#[test]
fn report_writes_html_markdown_and_figures_and_exits_by_the_verdict() {
    let [(d, od), (p, op)] = made();
    assert_eq!(
        od.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&od.stderr)
    );
    assert_eq!(
        op.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&op.stderr)
    );
    // Certified, not a terminal: nothing on standard error.
    assert!(
        od.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&od.stderr)
    );
    // Not certified: the verdict and where the certificate is, one line on standard error.
    let err = String::from_utf8_lossy(&op.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("impactless: FAILED: 2 of "), "{err}");
    let html = p.join("certificate.html");
    assert!(
        err.trim_end().ends_with(&format!("`{}`", html.display())),
        "{err}"
    );
    for (dir, out) in [(d, od), (p, op)] {
        // Nothing on standard output.
        assert!(out.stdout.is_empty());
        let mut written: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        written.sort();
        let mut expected: Vec<String> = FIGURES
            .iter()
            .chain(&CERTIFICATE_FIGURES)
            .chain(&["certificate.html", "certificate.md"])
            .map(|s| s.to_string())
            .collect();
        expected.sort();
        assert_eq!(written, expected, "exactly the set, no temporary file");
        for f in ["certificate.html", "certificate.md"]
            .iter()
            .chain(&FIGURES)
        {
            let bytes = std::fs::read(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
            assert!(bytes.len() > 1000, "{f}: {} bytes", bytes.len());
        }
        // The Markdown references the SVG files written beside it.
        let md = std::fs::read_to_string(dir.join("certificate.md")).unwrap();
        for f in FIGURES {
            assert!(md.contains(&format!("]({f})")), "{f}");
        }
    }
    let md = std::fs::read_to_string(p.join("certificate.md")).unwrap();
    assert!(md.contains("**FAILED: 2 of"), "printed-appendix verdict");
    assert!(md.contains("| **FAILED** |"));
    let md = std::fs::read_to_string(d.join("certificate.md")).unwrap();
    assert!(md.contains("**CERTIFIED: all"));
    assert!(!md.contains("FAILED"));
}

#[test]
fn report_refuses_bad_input_with_exit_2_and_writes_nothing() {
    let dir = scratch("bad");
    for args in [
        &["--forces", "newtonian"][..],
        &["--dt", "-1"][..],
        &["--steps", "1"][..],
    ] {
        let out = report(&dir, args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("impactless: error: "), "{err}");
        assert!(!dir.exists(), "{args:?} left {}", dir.display());
    }
    let out = report(&dir, &["--forces", "newtonian"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("derived") && err.contains("printed-appendix"),
        "{err}"
    );
}

/// Runs headless Chromium on `page`: (console lines, the screenshot's RGBA rows).
fn chromium(page: &Path, shot: &Path) -> (Vec<String>, png::OutputInfo, Vec<u8>) {
    let out = Command::new("chromium")
        .args([
            "--headless",
            "--disable-gpu",
            "--no-sandbox",
            "--hide-scrollbars",
            "--enable-logging=stderr",
            "--v=0",
            "--window-size=1280,900",
        ])
        .arg(format!("--screenshot={}", shot.display()))
        .arg(format!("file://{}", page.display()))
        .output()
        .unwrap_or_else(|e| {
            panic!("cannot run chromium ({e}): install it with `bash .ci/ensure-chromium` (Debian's chromium package)")
        });
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Chromium logs every console message (console.error, uncaught exceptions, failed
    // loads reported by the page) as `…:CONSOLE:…` lines.
    let console = String::from_utf8_lossy(&out.stderr)
        .lines()
        .filter(|l| l.contains(":CONSOLE"))
        .map(str::to_string)
        .collect();
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(shot).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (console, info, buf)
}

/// Share of pixels (RGB or RGBA rows) in the rows `rows` for which `pred(r, g, b)` holds.
fn share(
    info: &png::OutputInfo,
    buf: &[u8],
    rows: std::ops::Range<u32>,
    pred: impl Fn(u8, u8, u8) -> bool,
) -> f64 {
    let channels = info.color_type.samples();
    assert!(
        channels >= 3 && info.bit_depth == png::BitDepth::Eight,
        "{:?}",
        info.color_type
    );
    let (mut hit, mut all) = (0usize, 0usize);
    for y in rows {
        let row = &buf[y as usize * info.line_size..(y as usize + 1) * info.line_size];
        for px in row.chunks(channels) {
            all += 1;
            hit += usize::from(pred(px[0], px[1], px[2]));
        }
    }
    hit as f64 / all as f64
}

/// The verdict's colours (CSS of the report): red text on pink for FAILED, green on pale
/// green for CERTIFIED; "near" allows for antialiasing.
fn reddish(r: u8, g: u8, b: u8) -> bool {
    r > 150 && g < 80 && b < 80
}
fn greenish(r: u8, g: u8, b: u8) -> bool {
    g > 70 && r < 60 && b < 60
}

#[test]
fn chromium_renders_the_report_without_console_messages_and_shows_the_verdict() {
    let [(d, _), (p, _)] = made();
    // The detector works: a page with a console error and an uncaught exception is caught.
    let bad_dir = scratch("chromium-bad");
    std::fs::create_dir_all(&bad_dir).unwrap();
    let bad = bad_dir.join("bad.html");
    std::fs::write(
        &bad,
        "<!DOCTYPE html><html><body><p>x</p><script>console.error('boom'); no_such_fn();</script></body></html>",
    )
    .unwrap();
    // The three pages render in parallel (Chromium is mostly waiting on its own start-up).
    let pages = [
        (bad.clone(), bad_dir.join("bad.png")),
        // The screenshots go beside the bad page, not into the reports' directories, which the
        // file-set test lists while this one runs.
        (d.join("certificate.html"), bad_dir.join("derived.png")),
        (p.join("certificate.html"), bad_dir.join("printed.png")),
    ];
    let mut shots = std::thread::scope(|s| {
        let handles: Vec<_> = pages
            .iter()
            .map(|(page, shot)| s.spawn(move || chromium(page, shot)))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap())
            .collect::<Vec<_>>()
    })
    .into_iter();
    let (console, info, buf) = shots.next().unwrap();
    assert!(
        console.len() >= 2,
        "console messages of the bad page: {console:?}"
    );
    // An almost empty page is almost all white: the blank-page check below would catch it.
    let white = |r: u8, g: u8, b: u8| r > 245 && g > 245 && b > 245;
    assert!(share(&info, &buf, 0..info.height, white) > 0.99);

    for certified in [true, false] {
        let (console, info, buf) = shots.next().unwrap();
        assert!(console.is_empty(), "console messages: {console:?}");
        assert_eq!((info.width, info.height), (1280, 900));
        // Not blank: text, tables and rules cover a few percent of the first screen.
        let ink = 1.0 - share(&info, &buf, 0..info.height, white);
        assert!(ink > 0.03, "only {ink:.4} of the page is not white");
        // The verdict box sits near the top (below the title and one paragraph): red for a
        // failed report, green for a certified one, and never the other colour there.
        let top = 0..320;
        let (red, green) = (
            share(&info, &buf, top.clone(), reddish),
            share(&info, &buf, top, greenish),
        );
        eprintln!("certified {certified}: ink {ink:.3}, verdict red {red:.4}, green {green:.4}");
        if certified {
            assert!(green > 0.002 && red == 0.0, "green {green}, red {red}");
        } else {
            assert!(red > 0.002 && green == 0.0, "green {green}, red {red}");
        }
    }
}

/// The report's row limit (issue 25 item 2) on both sides, checked before anything is
/// computed: a walk at the limit is accepted, one row more refused, naming the limit.
#[test]
fn the_report_row_limit_holds_on_both_sides() {
    use impactless::app::input::InputOptions;
    use impactless::app::report::check;
    use impactless::certify::certificate::{ForceLaw, MAX_REPORT_ROWS};
    use impactless::validation::row_count;
    let at_walk = |dt: &str| {
        impactless::app::plot::prepare(&InputOptions {
            dt: Some(dt.parse().unwrap()),
            ..Default::default()
        })
        .unwrap()
        .walk
    };
    let at = |dt: &str| {
        let input = impactless::app::plot::prepare(&InputOptions {
            dt: Some(dt.parse().unwrap()),
            ..Default::default()
        })
        .unwrap();
        let rows = row_count(&input.walk.gait, input.walk.dt.rational());
        (rows, check(&input, ForceLaw::Derived))
    };
    // 0.00069 s: 4954 rows; 0.00068 s: 5026 (the default walk, 3.4 s).
    let (below, ok) = at("0.00069");
    let (above, refused) = at("0.00068");
    assert!(
        below <= MAX_REPORT_ROWS && above > MAX_REPORT_ROWS,
        "{below} {above}"
    );
    assert!(ok.is_ok());
    let e = refused.unwrap_err().0;
    assert!(e.contains("report's limit of 5000"), "{e}");
    // The library states the limit in the parameter's name; `report` says which flag fixes it.
    assert!(e.ends_with("; take a larger --dt or fewer steps"), "{e}");
    let library = impactless::certify::certificate::check_report_size(&at_walk("0.00068"))
        .unwrap_err()
        .to_string();
    assert!(
        library.contains("dt = 0.00068 s") && !library.contains("--"),
        "{library}"
    );
    assert!(impactless::certify::certificate::check_report_size(&at_walk("0.00069")).is_ok());
}

/// The certificate's math is MathML that Chromium lays out as math (issue 24): a copy of the
/// certificate with a probe script added (the certificate itself has none) measures the
/// first `<math>` element's box and the first fraction's parts, and Chromium's DOM dump
/// carries the numbers out. Without MathML layout a `<math>` would be an unknown inline
/// element and a fraction's numerator would sit beside its denominator, not above it.
#[test]
fn chromium_lays_out_the_certificates_math_as_mathml() {
    let [(d, _), _] = made();
    let html = std::fs::read_to_string(d.join("certificate.html")).unwrap();
    assert!(!html.contains("<script"), "the certificate runs no script");
    let maths = html.matches("<math").count();
    assert!(
        maths >= 50,
        "{maths} <math> elements (the errata's formulas)"
    );
    let probe = r#"<script>
const m = document.querySelectorAll('math');
const r = m[0].getBoundingClientRect();
const f = document.querySelector('mfrac');
const num = f.children[0].getBoundingClientRect(), den = f.children[1].getBoundingClientRect();
const out = document.createElement('pre');
out.id = 'probe';
out.textContent = ['PROBE', m.length, m[0] instanceof MathMLElement, r.width, r.height,
  num.bottom <= den.top + 1, 'END'].join(' ');
document.body.appendChild(out);
</script>"#;
    let dir = scratch("mathml");
    std::fs::create_dir_all(&dir).unwrap();
    let page = dir.join("probe.html");
    std::fs::write(&page, html.replace("</body>", &format!("{probe}</body>"))).unwrap();
    let out = Command::new("chromium")
        .args([
            "--headless",
            "--disable-gpu",
            "--no-sandbox",
            "--window-size=1280,900",
            "--dump-dom",
        ])
        .arg(format!("file://{}", page.display()))
        .output()
        .unwrap_or_else(|e| {
            panic!("cannot run chromium ({e}): install it with `bash .ci/ensure-chromium`")
        });
    let dom = String::from_utf8_lossy(&out.stdout);
    let line = dom
        .split("PROBE ")
        .nth(1)
        .and_then(|s| s.split(" END").next())
        .unwrap_or_else(|| panic!("no probe output: {}", String::from_utf8_lossy(&out.stderr)));
    let v: Vec<&str> = line.split(' ').collect();
    eprintln!("MathML probe: {line}");
    assert_eq!(v[0].parse::<usize>().unwrap(), maths, "{line}");
    assert_eq!(v[1], "true", "a MathMLElement: {line}");
    let (w, h): (f64, f64) = (v[2].parse().unwrap(), v[3].parse().unwrap());
    assert!(w > 0.0 && h > 0.0, "the first formula's box {w} × {h}");
    assert_eq!(
        v[4], "true",
        "a fraction's numerator above its denominator: {line}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Gains the closed loops cannot run (ω·h* > 1 at the default step, h* = 1/300 s; spec/06
/// §6.8) are bad input for `plot` and `report`, as for `simulate`: exit 2, named by the
/// file's line, the step by its key (no flag of these commands), nothing written. ω = 300 is
/// the edge (ω·h* = 1, accepted), 301 just over it.
#[test]
fn gains_the_closed_loop_cannot_run_are_bad_input_on_both_sides() {
    use impactless::app::input::InputOptions;
    let dir = scratch("gains");
    std::fs::create_dir_all(&dir).unwrap();
    let config = |omega: &str| {
        let file = dir.join(format!("omega-{omega}.toml"));
        std::fs::write(&file, format!("[feedback]\nomega = {omega}\n")).unwrap();
        file
    };
    let prepared = |omega: &str| {
        impactless::app::plot::prepare(&InputOptions {
            config: Some(config(omega)),
            steps: Some(2),
            ..Default::default()
        })
    };
    assert!(prepared("300").is_ok());
    let e = prepared("301").err().expect("refused").0;
    assert!(e.contains("omega-301.toml:2: omega = 301: too fast"), "{e}");
    assert!(
        e.contains("(step 0.004 s, dt 0.01 s)") && !e.contains("--step"),
        "{e}"
    );
    for command in ["plot", "report"] {
        let out_dir = dir.join(command);
        let out = Command::new(env!("CARGO_BIN_EXE_impactless"))
            .args([command, "--steps", "2", "--config"])
            .arg(config("301"))
            .arg("--out")
            .arg(&out_dir)
            .output()
            .expect("run impactless");
        assert_eq!(out.status.code(), Some(2), "{command}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains("omega = 301: too fast"), "{err}");
        assert!(!out_dir.exists(), "{command} wrote {}", out_dir.display());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_gait_map_is_the_sweep_of_the_gaits_around_the_configured_one() {
    // The certificate's 5 x 5 map around v0 = 0.5, s = 0.25 (v0 (1 + k/10), s (1 + k/25)),
    // both programs: its counts are those of `impactless sweep` over the same grid (the same
    // walk options; the default sole), and its maps are inline in the HTML.
    let [(d, _), _] = made();
    let md = std::fs::read_to_string(d.join("certificate.md")).unwrap();
    let section = md
        .split("## Gaits around this one")
        .nth(1)
        .expect("the section")
        .split("\n## ")
        .next()
        .unwrap();
    assert!(
        section.contains("v0 (0.4:0.6:5) and s (0.23:0.27:5)"),
        "{section}"
    );
    let sweep = Command::new(env!("CARGO_BIN_EXE_impactless"))
        .args(["sweep", "--steps", "2", "--dt", "0.05"])
        .args([
            "--vary",
            "gait.v0=0.4:0.6:5",
            "--vary",
            "gait.s=0.23:0.27:5",
        ])
        .output()
        .unwrap();
    assert!(sweep.status.success());
    let text = String::from_utf8(sweep.stdout).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 50);
    for program in ["paper", "zmp-blend"] {
        let mine: Vec<&Vec<&str>> = rows
            .iter()
            .filter(|r| r[at("gait.force_program")] == program)
            .collect();
        let count = |c: &str| mine.iter().filter(|r| r[at(c)] == "true").count();
        let row = format!(
            "| {program} | {} of 25 | {} | {} | {} |",
            count("valid"),
            count("feasible"),
            count("feasible_steady"),
            count("feasible_ground")
        );
        assert!(section.contains(&row), "{row} not in\n{section}");
        // A map of something: valid points, and on this walk some that the ground carries.
        assert!(
            count("valid") > 0 && count("feasible_ground") > 0,
            "{program}"
        );
    }
    let html = std::fs::read_to_string(d.join("certificate.html")).unwrap();
    assert!(
        html.matches("gait.force_program=").count() >= 2,
        "both maps inline"
    );
}
