//! `impactless export`, `walk --coordinates joint` and `dynamics` (spec/07-interoperability.md):
//! the files are well-formed XML with the tree of §7.1 and the exact decimals of the config,
//! the tree read back from the file puts the ankles where the crate's kinematics does, the
//! command line's errors are one line, and the default walk CSV is unchanged by the flag.
//! (The dynamics against Pinocchio and MuJoCo: tests/python, §7.6.)

use impactless::export::{from_joint, mjcf, to_joint, urdf, JOINT_NAMES};
use impactless::model::{ankle, Coords, Leg, ModelSpec};
use std::collections::HashMap;
use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_impactless"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("impactless-export-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A joint of the URDF: parent link, child link, origin z, axis.
struct UrdfJoint {
    parent: String,
    child: String,
    z: f64,
    axis: String,
    kind: String,
}

fn urdf_joints(text: &str) -> HashMap<String, UrdfJoint> {
    let doc = roxmltree::Document::parse(text).expect("the URDF is well-formed XML");
    let mut out = HashMap::new();
    for j in doc.descendants().filter(|n| n.has_tag_name("joint")) {
        let child_attr = |tag: &str, attr: &str| {
            j.children()
                .find(|n| n.has_tag_name(tag))
                .and_then(|n| n.attribute(attr))
                .map(str::to_string)
        };
        let xyz = child_attr("origin", "xyz").unwrap();
        let z: f64 = xyz.split(' ').nth(2).unwrap().parse().unwrap();
        out.insert(
            j.attribute("name").unwrap().to_string(),
            UrdfJoint {
                parent: child_attr("parent", "link").unwrap(),
                child: child_attr("child", "link").unwrap(),
                z,
                axis: child_attr("axis", "xyz").unwrap_or_default(),
                kind: j.attribute("type").unwrap().to_string(),
            },
        );
    }
    out
}

#[test]
fn urdf_tree_puts_the_ankles_where_the_crate_does() {
    let spec = ModelSpec::default();
    let joints = urdf_joints(&urdf(&spec));
    for name in JOINT_NAMES {
        assert!(joints.contains_key(name), "joint {name}");
    }
    assert_eq!(joints["hip_x"].kind, "prismatic");
    assert_eq!(joints["hip_x"].axis, "1 0 0");
    assert_eq!(joints["hip_z"].axis, "0 0 1");
    for name in &JOINT_NAMES[2..] {
        assert_eq!(
            joints[*name].kind, "revolute",
            "{name}: revolute, not continuous"
        );
        assert_eq!(joints[*name].axis, "0 -1 0", "{name}");
    }
    // Walk the chain hip → knee → ankle in the x–z plane: a hinge about −y at angle φ turns
    // the child counter-clockwise; origins lie on the parent's z axis.
    let y =
        Coords::<f64>::from_column_slice(&[0.3, 0.55, 0.35, -0.15, 1.62, -0.4, -0.6, 1.5, 0.08]);
    let q = to_joint(&y);
    let angle = |name: &str| q[JOINT_NAMES.iter().position(|n| *n == name).unwrap()];
    for leg in [Leg::R, Leg::L] {
        let l = leg.name();
        let (mut x, mut z, mut phi) = (q[0], q[1], angle("trunk_angle"));
        let mut link = "trunk".to_string();
        for hinge in ["hip", "knee", "ankle"] {
            let j = &joints[&format!("{l}_{hinge}")];
            assert_eq!(j.parent, link);
            // Origin (0, 0, z_o) in the parent frame, turned by the parent's angle φ.
            x += -phi.sin() * j.z;
            z += phi.cos() * j.z;
            phi += angle(&format!("{l}_{hinge}"));
            link = j.child.clone();
        }
        let frame = &joints[&format!("{l}_ankle_frame_fixed")];
        assert_eq!((frame.parent.as_str(), frame.z), (link.as_str(), 0.0));
        let a = ankle(&spec.to_model::<f64>(), &y, leg);
        // Three rotations and additions of O(1) lengths: 1e-15 m is a few ulps.
        assert!(
            (x - a[0]).abs() < 1e-15 && (z - a[1]).abs() < 1e-15,
            "{l}: ({x}, {z}) vs {a}"
        );
        // The foot's absolute angle is θ_i3.
        let th3 = y[leg.angles()[2]];
        assert!((phi - th3).abs() < 1e-15, "{l}: {phi} vs {th3}");
    }
    let back = from_joint(&q);
    // Up to four rounded sums of angles below 2 rad: a few ulps.
    assert!((back - y).amax() < 1e-15);
}

#[test]
fn both_files_carry_the_exact_decimals_of_the_config() {
    let spec = ModelSpec {
        m1: "5.31".parse().unwrap(),
        g: "9.80665".parse().unwrap(),
        ..ModelSpec::default()
    };
    let u = urdf(&spec);
    let m = mjcf(&spec).unwrap();
    roxmltree::Document::parse(&m).expect("the MJCF is well-formed XML");
    // J_c1 = 0.08 − 5.31·0.07² = 0.053981 exactly; trunk 0.9 − 14.8·0.2² = 0.308.
    assert_eq!(u.matches(r#"<mass value="5.31"/>"#).count(), 2);
    assert_eq!(u.matches(r#"ixx="0.053981""#).count(), 2);
    assert!(u.contains(r#"<origin xyz="0 0 -0.07" rpy="0 0 0"/>"#));
    assert!(u.contains("Gravity: (0, 0, -9.80665)"));
    assert!(!u.contains("<collision"));
    assert!(m.contains(r#"<option gravity="0 0 -9.80665"/>"#));
    assert!(m.contains(r#"inertiafromgeom="false""#));
    assert_eq!(
        m.matches(r#"mass="5.31" diaginertia="0.053981 0.053981 0.053981""#)
            .count(),
        2
    );
    assert!(m.contains(r#"mass="14.8" diaginertia="0.308 0.308 0.308""#));
    assert_eq!(m.matches(r#"contype="0" conaffinity="0""#).count(), 7);
    for site in ["R_ankle_frame", "L_ankle_frame"] {
        assert!(m.contains(&format!(r#"<site name="{site}""#)));
    }
}

/// A link drawn to zero length (c_T = 0, c3 = 0: its centre of mass on its joint) is a ball
/// in both files: MuJoCo refuses a capsule whose `fromto` points coincide ("fromto points too
/// close in geom"; the MuJoCo and Pinocchio loads of such models: tests/python). Every other
/// geom keeps two distinct points.
#[test]
fn links_of_zero_drawn_length_are_balls_not_degenerate_capsules() {
    for (spec, balls) in [
        (ModelSpec::default(), 0),
        (
            ModelSpec {
                c_t: "0".parse().unwrap(),
                ..ModelSpec::default()
            },
            1,
        ),
        (
            ModelSpec {
                c3: "0".parse().unwrap(),
                ..ModelSpec::default()
            },
            2,
        ),
    ] {
        let m = mjcf(&spec).unwrap();
        roxmltree::Document::parse(&m).expect("the MJCF is well-formed XML");
        assert_eq!(m.matches(r#"<geom type="sphere""#).count(), balls);
        assert_eq!(m.matches(r#"<geom type="capsule""#).count(), 7 - balls);
        assert!(!m.contains(r#"fromto="0 0 0 0 0 0""#));
        let u = urdf(&spec);
        assert_eq!(u.matches("<sphere ").count(), balls);
        assert!(!u.contains(r#"length="0""#));
        // A ball sits at its joint: no negative zero in its visual origin.
        assert!(!u.contains(r#"xyz="0 0 -0""#), "{u}");
    }
}

/// Each link is drawn along its length from its joint (spec/07 §7.1): thigh l1, shank l2,
/// trunk and foot twice their centre-of-mass distance (c_T, c3), so a drawn foot ends as far
/// beyond its centre of mass as the ankle is before it. Read back from both files for a model
/// whose six lengths all differ (the reference is the spec's rule applied to these decimals).
#[test]
fn every_link_is_drawn_to_the_length_spec_07_gives_it() {
    let spec = ModelSpec {
        l1: "0.31".parse().unwrap(),
        l2: "0.34".parse().unwrap(),
        c3: "0.06".parse().unwrap(),
        c_t: "0.21".parse().unwrap(),
        ..ModelSpec::default()
    };
    let expect = [
        ("trunk", "0.42"),
        ("R_thigh", "0.31"),
        ("R_shank", "0.34"),
        ("R_foot", "0.12"),
        ("L_thigh", "0.31"),
        ("L_shank", "0.34"),
        ("L_foot", "0.12"),
    ];
    let u = urdf(&spec);
    let doc = roxmltree::Document::parse(&u).unwrap();
    let m = mjcf(&spec).unwrap();
    let mdoc = roxmltree::Document::parse(&m).unwrap();
    for (link, length) in expect {
        let node = doc
            .descendants()
            .find(|n| n.has_tag_name("link") && n.attribute("name") == Some(link))
            .unwrap_or_else(|| panic!("no link {link}"));
        let cylinder = node
            .descendants()
            .find(|n| n.has_tag_name("cylinder"))
            .unwrap_or_else(|| panic!("{link} has no cylinder"));
        assert_eq!(cylinder.attribute("length"), Some(length), "URDF {link}");
        // The cylinder's centre halfway along it: up from the hip for the trunk, down the leg
        // for the others.
        let origin = node
            .descendants()
            .find(|n| n.has_tag_name("visual"))
            .and_then(|v| v.children().find(|n| n.has_tag_name("origin")))
            .and_then(|o| o.attribute("xyz"))
            .unwrap_or_else(|| panic!("{link} has no visual origin"));
        let z: f64 = origin.split(' ').nth(2).unwrap().parse().unwrap();
        let half = length.parse::<f64>().unwrap() / 2.0;
        let want = if link == "trunk" { half } else { -half };
        // The file's decimal of l/2 against the f64 of l, halved: one rounding apart.
        assert!((z - want).abs() <= 1e-15, "URDF {link} visual at {origin}");
        let body = mdoc
            .descendants()
            .find(|n| n.has_tag_name("body") && n.attribute("name") == Some(link))
            .unwrap_or_else(|| panic!("no body {link}"));
        let capsule = body
            .children()
            .find(|n| n.has_tag_name("geom") && n.attribute("type") == Some("capsule"))
            .unwrap_or_else(|| panic!("{link} has no capsule"));
        let fromto = capsule.attribute("fromto").unwrap();
        let end = fromto.split(' ').nth(5).unwrap().trim_start_matches('-');
        assert_eq!(end, length, "MJCF {link}: {fromto}");
    }
}

/// A format's name is the `--format` value that names it: Display and FromStr are inverses
/// (the Python package and a script building the flag both rely on it).
#[test]
fn a_formats_name_parses_back_to_it() {
    use impactless::export::Format;
    for (format, name) in [(Format::Urdf, "urdf"), (Format::Mjcf, "mjcf")] {
        assert_eq!(format.to_string(), name);
        assert!(name.parse::<Format>().unwrap() == format, "{name}");
    }
    assert!("URDF".parse::<Format>().is_err());
}

#[test]
fn mjcf_refuses_a_zero_inertia_about_the_centre_of_mass() {
    let spec = ModelSpec {
        j3: "0.00125".parse().unwrap(), // = m3 c3² = 0.5 · 0.05²
        ..ModelSpec::default()
    };
    let e = mjcf(&spec).unwrap_err();
    assert!(e.0.contains("R_foot has J - m c^2 = 0"), "{e}");
    assert!(
        urdf(&spec).contains(r#"ixx="0""#),
        "Pinocchio takes a zero inertia"
    );
}

#[test]
fn export_command_line_writes_files_and_refuses_bad_input_in_one_line() {
    let dir = scratch("cli");
    let out = dir.join("biped.urdf");
    let o = bin()
        .args(["export", "--format", "urdf", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        urdf(&ModelSpec::default())
    );
    let o = bin().args(["export", "--format", "sdf"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8(o.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("expected `urdf` or `mjcf`, got `sdf`"),
        "{err}"
    );
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "[model]\nm1 = -5.3\n").unwrap();
    let o = bin()
        .args(["export", "--format", "mjcf", "--config"])
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8(o.stderr).unwrap().contains("m1 = -5.3"));
}

#[test]
fn walk_coordinates_flag_keeps_the_default_csv_and_adds_the_joint_one() {
    let run = |args: &[&str]| {
        let o = bin().args(args).output().unwrap();
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        String::from_utf8(o.stdout).unwrap()
    };
    let plain = run(&["walk", "--steps", "2", "--dt", "0.05"]);
    assert_eq!(
        plain,
        run(&[
            "walk",
            "--steps",
            "2",
            "--dt",
            "0.05",
            "--coordinates",
            "absolute"
        ])
    );
    let joint = run(&[
        "walk",
        "--steps",
        "2",
        "--dt",
        "0.05",
        "--coordinates",
        "joint",
    ]);
    assert_eq!(joint.lines().count(), plain.lines().count());
    let header: Vec<&str> = joint.lines().next().unwrap().split(',').collect();
    assert_eq!(header.len(), 3 + 42);
    assert_eq!(header[3], "q_hip_x");
    assert_eq!(header[44], "my_L_ankle");
    // The reference path writes it too, and agrees with f64 to f64's rounding.
    let mp = run(&[
        "walk",
        "--steps",
        "2",
        "--dt",
        "0.05",
        "--coordinates",
        "joint",
        "--precision",
        "128",
    ]);
    for (a, b) in joint.lines().zip(mp.lines()).skip(1) {
        for (x, y) in a.split(',').zip(b.split(',')).skip(3) {
            let (x, y): (f64, f64) = (x.parse().unwrap(), y.parse().unwrap());
            // f64's walk drifts ~1e-12 relative from the reference (README drift report).
            assert!((x - y).abs() <= 1e-9 * (1.0 + y.abs()), "{x} vs {y}");
        }
    }
    let o = bin()
        .args(["walk", "--coordinates", "joint", "--summary"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn dynamics_command_reads_states_and_reports_bad_ones() {
    let dir = scratch("dyn");
    let states = dir.join("states.csv");
    std::fs::write(&states, "x_H,y_H\n1,2\n").unwrap();
    let o = bin()
        .args(["dynamics", "--states"])
        .arg(&states)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8(o.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("the first line must be the header"), "{err}");
    let o = bin()
        .args(["dynamics", "--states"])
        .arg(dir.join("missing.csv"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

/// `export --format mjcf --contact` (spec/07 §7.8): well-formed, the sole of `[foot]` (the
/// table's example values when left out) and `[ground] mu`; only the MJCF has it (URDF: exit 2,
/// one line); a config the walk refuses is refused here too (the file is for the walk).
#[test]
fn the_contact_mjcf_carries_foot_and_ground_and_only_mjcf_has_it() {
    let out = bin()
        .args(["export", "--format", "mjcf", "--contact"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("the MJCF is well-formed XML");
    let geom = |name: &str| {
        doc.descendants()
            .find(|n| n.has_tag_name("geom") && n.attribute("name") == Some(name))
            .unwrap_or_else(|| panic!("no geom {name}"))
    };
    for leg in ["R", "L"] {
        assert_eq!(
            geom(&format!("{leg}_heel")).attribute("pos"),
            Some("0.005 0 0.05")
        );
        assert_eq!(
            geom(&format!("{leg}_toe")).attribute("pos"),
            Some("0.005 0 -0.15")
        );
    }
    assert_eq!(geom("ground").attribute("friction"), Some("0.8 0 0"));
    // Without --contact nothing collides and no ground is written (unchanged).
    let plain = bin().args(["export", "--format", "mjcf"]).output().unwrap();
    let plain = String::from_utf8(plain.stdout).unwrap();
    assert!(!plain.contains("ground") && !plain.contains("heel"));
    // [foot] and [ground] of a config.
    let d = scratch("contact");
    let config = d.join("foot.toml");
    let default = bin().args(["config", "--default"]).output().unwrap().stdout;
    let text = String::from_utf8(default)
        .unwrap()
        .replace("# heel = 0.05", "heel = 0.12")
        .replace("mu = 0.8 ", "mu = 0.6 ");
    std::fs::write(&config, &text).unwrap();
    let out = bin()
        .args(["export", "--format", "mjcf", "--contact", "--config"])
        .arg(&config)
        .output()
        .unwrap();
    let got = String::from_utf8(out.stdout).unwrap();
    assert!(got.contains(r#"name="R_heel" type="sphere" pos="0.005 0 0.12""#));
    assert!(got.contains(r#"friction="0.6 0 0""#) && !got.contains(r#"friction="0.8 0 0""#));
    // URDF has no contact parameters: refused, one line, exit 2.
    let out = bin()
        .args(["export", "--format", "urdf", "--contact"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.lines().count(), 1);
    assert!(err.contains("--contact is for --format mjcf"));
    // A gait the walk refuses (v0 = 0 cannot walk): refused with --contact, exported without.
    let bad = d.join("gait.toml");
    std::fs::write(&bad, text.replace("v0 = ", "v0 = 0 # ")).unwrap();
    let with = bin()
        .args(["export", "--format", "mjcf", "--contact", "--config"])
        .arg(&bad)
        .output()
        .unwrap();
    let without = bin()
        .args(["export", "--format", "mjcf", "--config"])
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(with.status.code(), Some(2));
    assert!(without.status.success());
    std::fs::remove_dir_all(&d).ok();
}
