//! `impactless sweep` (issue 22, spec/05 §5.3): a point equals the single walk of the same
//! configuration, the reach boundary is the validation's closed form to the grid spacing, a
//! refused point carries walk's message, a resumed file is the uninterrupted run's bytes, a
//! SIGINT leaves complete rows, bad input is refused with exit status 2.

use std::fs;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_impactless");

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("impactless-sweep-{name}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .output()
        .expect("the binary runs")
}

fn ok(args: &[&str]) -> String {
    let o = run(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

/// (header, rows) of a CSV text.
fn csv(text: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let h = r.headers().unwrap().iter().map(str::to_string).collect();
    let rows = r
        .records()
        .map(|x| x.unwrap().iter().map(str::to_string).collect())
        .collect();
    (h, rows)
}

fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

#[test]
fn a_point_is_the_single_walk_of_the_same_config() {
    let d = dir("point");
    let base = d.join("base.toml");
    fs::write(&base, "[foot]\nheel = 0.05\ntoe = 0.15\n").unwrap();
    let point = d.join("point.toml");
    fs::write(
        &point,
        "[gait]\nv0 = 0.45\ns = 0.3\n[foot]\nheel = 0.05\ntoe = 0.15\n",
    )
    .unwrap();
    let sweep = ok(&[
        "sweep",
        "--config",
        base.to_str().unwrap(),
        "--vary",
        "gait.v0=0.45",
        "--vary",
        "gait.s=0.3",
    ]);
    let (h, rows) = csv(&sweep);
    // Neither varied nor set in the file: both force programs, the configured one first.
    assert_eq!(rows.len(), 2);
    let fp = col(&h, "gait.force_program");
    assert_eq!((&*rows[0][fp], &*rows[1][fp]), ("paper", "zmp-blend"));
    let row = &rows[0];
    let get = |name: &str| -> f64 { row[col(&h, name)].parse().unwrap() };
    assert_eq!(row[col(&h, "valid")], "true");
    // The walk's CSV of the same configuration: the figures recomputed from its rows.
    let walk = ok(&["walk", "--config", point.to_str().unwrap()]);
    let (wh, wrows) = csv(&walk);
    let w = |r: &Vec<String>, name: &str| -> f64 { r[col(&wh, name)].parse().unwrap() };
    for j in ["R1", "R2", "R3", "L1", "L2", "L3"] {
        let name = format!("tau_{j}");
        let (mut best, mut at) = (0.0f64, 0.0f64);
        for r in &wrows {
            let v = w(r, &name).abs();
            if v > best {
                (best, at) = (v, w(r, "t"));
            }
        }
        // The same f64 walk, rows printed without loss: equal to the bit.
        assert_eq!(get(&format!("max_abs_tau_{j}")), best, "{j}");
        assert_eq!(get(&format!("t_max_abs_tau_{j}")), at, "{j}");
    }
    let max_fy = wrows
        .iter()
        .map(|r| w(r, "F_Ry").max(w(r, "F_Ly")))
        .fold(0.0, f64::max);
    assert_eq!(get("max_Fy"), max_fy);
    assert_eq!(get("duration"), w(wrows.last().unwrap(), "t"));
    // Positive work from the CSV: joint velocities B ẏ, power τ ω, trapezoid over the rows.
    let mut work = 0.0;
    let mut last: Option<(f64, [f64; 6])> = None;
    for r in &wrows {
        let mut p = [0.0; 6];
        for (k, leg) in ["R", "L"].iter().enumerate() {
            let th = |i: usize| w(r, &format!("d_th_{leg}{i}"));
            let omega = [th(1) + w(r, "d_th_T"), th(2) - th(1), th(3) - th(2)];
            for i in 0..3 {
                p[3 * k + i] = (w(r, &format!("tau_{leg}{}", i + 1)) * omega[i]).max(0.0);
            }
        }
        let t = w(r, "t");
        if let Some((t0, p0)) = last {
            work += (0..6).map(|j| 0.5 * (p0[j] + p[j]) * (t - t0)).sum::<f64>();
        }
        last = Some((t, p));
    }
    // Same operations on the same (loss-free) numbers; 1e-12 leaves room for a different
    // summation order only.
    assert!(
        (get("work_positive") - work).abs() <= 1e-12 * work,
        "{work}"
    );
    let dx = w(wrows.last().unwrap(), "x_H") - w(&wrows[0], "x_H");
    let cot = work / (303.129 * dx);
    // m g = 303.129 N is printed to 6 digits in the README: 1e-5 relative.
    assert!((get("cost_of_transport") - cot).abs() <= 1e-5 * cot);
    // The feasibility report's figures, to the digits it prints.
    let feas = ok(&["walk", "--feasibility", "--config", point.to_str().unwrap()]);
    let friction = format!("abs(F_x)/F_y = {:.4} ", get("max_friction"));
    assert!(feas.contains(&friction), "{friction} not in the report");
    let summary = ok(&["walk", "--summary", "--config", point.to_str().unwrap()]);
    let kappa = format!("{:.4e}", get("kappa_M"));
    assert!(summary.contains(&kappa), "{kappa} not in the summary");
    let _ = fs::remove_dir_all(d);
}

#[test]
fn the_fold_boundary_is_the_closed_form_to_the_grid_spacing() {
    // Mid-swing of a steady step the swing ankle is under the hip at h_A: r = h0 - h_A
    // (spec/05 §5.1), so the fold margin r > |l1 - l2| + 0.01 (l1 + l2) holds exactly for
    // h_A < h0 - |l1 - l2| - 0.01 (l1 + l2) = 0.55 - 0.05 - 0.0065 = 0.4935 (Table 1).
    let closed = 0.55 - 0.05 - 0.01 * 0.65;
    let out = ok(&["sweep", "--vary", "gait.h_A=0.480:0.500:21"]);
    let (h, rows) = csv(&out);
    let (hc, vc, mc) = (col(&h, "gait.h_A"), col(&h, "valid"), col(&h, "message"));
    let ha = |r: &Vec<String>| -> f64 { r[hc].parse().unwrap() };
    let last_valid = rows
        .iter()
        .filter(|r| r[vc] == "true")
        .map(ha)
        .fold(0.0, f64::max);
    let first_invalid = rows
        .iter()
        .filter(|r| r[vc] == "false")
        .map(ha)
        .fold(1.0, f64::min);
    // Both sides of the boundary are in the grid, one spacing (0.001) apart around it.
    assert_eq!(last_valid, 0.493);
    assert_eq!(first_invalid, 0.494);
    assert!(last_valid < closed && closed < first_invalid);
    assert!(first_invalid - last_valid <= 0.001 + 1e-12);
    for r in rows.iter().filter(|r| r[vc] == "false") {
        assert!(
            r[mc].contains("the knee would fold completely"),
            "{}",
            r[mc]
        );
    }
}

#[test]
fn a_refused_point_carries_the_message_walk_gives() {
    let d = dir("message");
    let point = d.join("p.toml");
    fs::write(&point, "[gait]\ns = 0.35\n").unwrap();
    let o = run(&["walk", "--config", point.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let walk = String::from_utf8(o.stderr).unwrap();
    let walk = walk.trim().strip_prefix("impactless: error: ").unwrap();
    let sweep = ok(&["sweep", "--vary", "gait.s=0.35"]);
    let (h, rows) = csv(&sweep);
    assert_eq!(rows[0][col(&h, "valid")], "false");
    // The same words; only where s was set differs (the file's line, or the flag).
    let origin = format!("s ({}:2)", point.display());
    assert_eq!(
        rows[0][col(&h, "message")].replace("s (--vary gait.s)", &origin),
        walk
    );
    let _ = fs::remove_dir_all(d);
}

fn sweep_to(out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "sweep",
        "--vary",
        "gait.v0=0.4:0.6:5",
        "--vary",
        "gait.force_program=paper,zmp-blend",
        "--vary",
        "gait.s=0.25:0.35:3",
        "--steps",
        "2",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    run(&args)
}

#[test]
fn a_resumed_file_is_the_uninterrupted_runs_bytes() {
    let d = dir("resume");
    let full = d.join("full.csv");
    assert!(sweep_to(&full, &[]).status.success());
    let bytes = fs::read(&full).unwrap();
    let lines = bytes.iter().filter(|b| **b == b'\n').count();
    assert_eq!(lines, 1 + 30);
    // Cut in the middle of a row (and after the header alone): resumed, the same bytes.
    for cut in [
        bytes.len() / 2,
        bytes.iter().position(|b| *b == b'\n').unwrap() + 1,
    ] {
        let part = d.join("part.csv");
        fs::write(&part, &bytes[..cut]).unwrap();
        let o = sweep_to(&part, &["--resume"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(fs::read(&part).unwrap() == bytes, "cut at {cut}");
    }
    // A file of another sweep is refused, and left as it was.
    let other = d.join("other.csv");
    let text = String::from_utf8(bytes.clone())
        .unwrap()
        .replace("0.45", "0.46");
    fs::write(&other, &text).unwrap();
    let o = sweep_to(&other, &["--resume"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8(o.stderr).unwrap();
    assert!(err.contains("is not this sweep's"), "{err}");
    assert_eq!(fs::read_to_string(&other).unwrap(), text);
    let _ = fs::remove_dir_all(d);
}

#[test]
fn sigint_leaves_complete_rows_that_resume_continues() {
    let d = dir("sigint");
    let out = d.join("s.csv");
    let args = [
        "sweep",
        "--vary",
        "gait.v0=0.4:0.6:201",
        "--steps",
        "2",
        "--out",
        out.to_str().unwrap(),
    ];
    let mut child = Command::new(BIN)
        .args(args)
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Wait for some rows, then interrupt.
    let start = Instant::now();
    while fs::read(&out).map_or(0, |b| b.iter().filter(|c| **c == b'\n').count()) < 3 {
        assert!(start.elapsed() < Duration::from_secs(60), "no rows");
        std::thread::sleep(Duration::from_millis(5));
    }
    // SAFETY: kill(2) of our own child.
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let status = child.wait().unwrap();
    assert_eq!(status.signal(), Some(2), "dies of SIGINT: {status:?}");
    let text = fs::read_to_string(&out).unwrap();
    assert!(text.ends_with('\n'), "a cut row");
    let (h, rows) = csv(&text);
    assert!(rows.len() < 402, "stopped before the end: {}", rows.len());
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), h.len());
        assert_eq!(r[0], i.to_string());
    }
    let o = run(&[&args[..], &["--resume"]].concat());
    assert!(o.status.success());
    let resumed = fs::read(&out).unwrap();
    let fresh = d.join("fresh.csv");
    let mut fresh_args = args.to_vec();
    let f = fresh.to_str().unwrap().to_string();
    *fresh_args.last_mut().unwrap() = &f;
    assert!(run(&fresh_args).status.success());
    assert_eq!(resumed, fs::read(&fresh).unwrap());
    let _ = fs::remove_dir_all(d);
}

#[test]
fn bad_input_is_refused_with_exit_status_2() {
    let cases: &[(&[&str], &str)] = &[
        (&["--vary", "gait.vv=0:1:2"], "no key vv"),
        (&["--vary", "v0=0.3:0.8:11"], "did you mean `gait.v0`"),
        (&["--vary", "foot.v0=0.3:0.8:11"], "v0 is a key of [gait]"),
        (&["--vary", "gait.v0=0.3:0.8:0"], "COUNT must be at least 1"),
        (
            &["--vary", "gait.v0=0.3:0.8:1000001"],
            "over the limit of 1000000",
        ),
        (
            &[
                "--vary",
                "gait.v0=0.3:0.8:1000",
                "--vary",
                "gait.s=0.2:0.3:1000",
                "--vary",
                "gait.h0=0.5:0.6:11",
            ],
            "over the limit of 10000000",
        ),
        (&["--vary", "gait.v0=0.8:0.3:11"], "STOP is below START"),
        (&["--vary", "gait.force_program=0:1:2"], "takes no range"),
        (
            &["--vary", "gait.force_program=paper,zmp"],
            "unknown choice",
        ),
        (&["--vary", "gait.v0=abc:1:2"], "is not a decimal number"),
        (&["--vary", "gait.steps=2:3:3"], "are not whole"),
        (&["--vary", "gait.v0=0.3:0.8"], "three fields"),
        (
            &["--vary", "gait.v0=0.3:0.8:2", "--vary", "gait.v0=0.5"],
            "varied twice",
        ),
    ];
    for (args, expected) in cases {
        let o = run(&[&["sweep"], *args].concat());
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8(o.stderr).unwrap();
        assert!(
            err.starts_with("impactless: error: --vary"),
            "{args:?}: {err}"
        );
        assert!(err.contains(expected), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn plot_draws_a_set_of_maps_per_force_program() {
    let d = dir("plot");
    let out = d.join("s.csv");
    let maps = d.join("maps");
    let o = sweep_to(&out, &["--plot", maps.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for program in ["paper", "zmp-blend"] {
        for figure in [
            "max_abs_tau",
            "work",
            "cost_of_transport",
            "min_fy",
            "friction",
            "cop_off",
            "cop_off_steady",
            "heel_needed",
            "toe_needed",
            "heel_needed_steady",
            "toe_needed_steady",
            "kappa",
        ] {
            let path = maps.join(format!("{program}_{figure}.svg"));
            let svg = fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
            let doc = roxmltree::Document::parse(&svg).expect("well-formed SVG");
            let text: String = doc.descendants().filter_map(|n| n.text()).collect();
            assert!(
                text.contains(&format!("gait.force_program={program}")),
                "{path:?}"
            );
            // One cell per point (5 x 3), refused ones grey among them.
            let rects = doc.descendants().filter(|n| n.has_tag_name("rect")).count();
            assert!(rects >= 15, "{path:?}: {rects} rects");
        }
    }
    // Two numeric keys are needed.
    let o = run(&[
        "sweep",
        "--vary",
        "gait.v0=0.4:0.5:2",
        "--steps",
        "2",
        "--out",
        out.to_str().unwrap(),
        "--plot",
        maps.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--plot needs two varied numeric keys"));
    let _ = fs::remove_dir_all(d);
}

#[test]
fn the_issues_command_maps_both_programs_on_the_default_sole() {
    // The done-when command of issue 22 (on a smaller grid, two steps): no --out, no config,
    // no force program named. The rows go to DIR/sweep.csv, both programs are swept and
    // mapped, and the CoP is judged on the default sole (heel 0.05, toe 0.15).
    let d = dir("issue");
    let maps = d.join("maps");
    let vary = [
        "sweep",
        "--vary",
        "gait.v0=0.4:0.5:2",
        "--vary",
        "gait.s=0.24:0.26:2",
        "--steps",
        "2",
    ];
    let o = run(&[&vary[..], &["--plot", maps.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = fs::read_to_string(maps.join("sweep.csv")).unwrap();
    let (h, rows) = csv(&text);
    assert_eq!(rows.len(), 8);
    let fp = col(&h, "gait.force_program");
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r[fp], ["paper", "zmp-blend"][i % 2]);
        assert!(!r[col(&h, "feasible")].is_empty(), "judged on a sole");
    }
    for program in ["paper", "zmp-blend"] {
        assert!(maps.join(format!("{program}_cop_off_steady.svg")).exists());
    }
    // The same rows as with the default sole and both programs written out.
    let foot = d.join("foot.toml");
    fs::write(&foot, "[foot]\nheel = 0.05\ntoe = 0.15\n").unwrap();
    let explicit = ok(&[
        &vary[..],
        &[
            "--config",
            foot.to_str().unwrap(),
            "--vary",
            "gait.force_program=paper,zmp-blend",
        ],
    ]
    .concat());
    assert_eq!(explicit, text);
    // A program set in the file is the one swept: no program column.
    let fixed = d.join("fixed.toml");
    fs::write(&fixed, "[gait]\nforce_program = \"zmp-blend\"\n").unwrap();
    let one = ok(&[&vary[..], &["--config", fixed.to_str().unwrap()]].concat());
    let (h1, rows1) = csv(&one);
    assert_eq!(rows1.len(), 4);
    assert!(!h1.iter().any(|c| c == "gait.force_program"));
    let _ = fs::remove_dir_all(d);
}

#[test]
fn the_sole_needed_is_where_the_cop_condition_changes() {
    // The ZMP blend at the default gait needs heel 0.1322 m and toe 0.1772 m (its CoP range,
    // spec/05 §5.3): on a 0.18 m toe the whole walk is feasible with a 0.14 m heel and not
    // with 0.13 m, on both sides of heel_needed.
    let d = dir("sole");
    let base = d.join("base.toml");
    fs::write(
        &base,
        "[gait]\nforce_program = \"zmp-blend\"\n[foot]\ntoe = 0.18\n",
    )
    .unwrap();
    let out = ok(&[
        "sweep",
        "--config",
        base.to_str().unwrap(),
        "--vary",
        "foot.heel=0.13,0.14",
    ]);
    let (h, rows) = csv(&out);
    let get = |r: &Vec<String>, c: &str| r[col(&h, c)].clone();
    let needed: f64 = get(&rows[0], "heel_needed").parse().unwrap();
    let toe: f64 = get(&rows[0], "toe_needed").parse().unwrap();
    assert!(0.13 < needed && needed < 0.14, "{needed}");
    assert!(toe < 0.18, "{toe}");
    assert_eq!(get(&rows[0], "feasible_ground"), "true");
    assert_eq!(get(&rows[0], "feasible"), "false");
    assert_eq!(get(&rows[1], "feasible"), "true");
    // The CoP condition and the sole agree: feasible iff heel and toe cover what is needed.
    assert!(get(&rows[0], "cop_off_total").parse::<f64>().unwrap() > 0.0);
    assert_eq!(get(&rows[1], "cop_off_total"), "0");
    let _ = fs::remove_dir_all(d);
}
