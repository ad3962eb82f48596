//! The bad-input suite (issue 9): the binary run on hostile and edge inputs — command-line
//! flags, configuration files, CSV files for `compare`, output targets (device nodes made
//! with mknod, FIFOs, sockets, long names, read-only directories, a closed pipe), signals
//! while writing and runs under a memory limit. Every case asserts the exit status (README
//! "Exit status"), a single `impactless: error: …` line naming the flag, key, file and line
//! where there is one, no panic or backtrace, and no stray file in its directory.
//!
//! Tests run as root here: device nodes are made with mknod (a case fails if it cannot
//! make one), and the read-only directory is tested by running the binary as `nobody`.

use std::fs;
use std::io::{Read, Write};
use std::os::unix::fs::{FileTypeExt, PermissionsExt};
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_impactless");

/// Removes the directories of a test that passed (a failed one keeps them to look at).
struct Cleanup(Vec<PathBuf>);

impl Drop for Cleanup {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            for d in &self.0 {
                let _ = fs::remove_dir_all(d);
            }
        }
    }
}

/// A fresh directory for one case.
fn scratch(name: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let d = std::env::temp_dir().join(format!(
        "impactless-bad-{}-{}-{name}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

/// The names in `dir`.
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn mknod(path: &Path, major: u32, minor: u32) {
    let c = std::ffi::CString::new(path.as_os_str().as_encoded_bytes()).unwrap();
    // SAFETY: a plain mknod(2) call on a path we own.
    let rc = unsafe {
        libc::mknod(
            c.as_ptr(),
            libc::S_IFCHR | 0o666,
            libc::makedev(major, minor),
        )
    };
    assert_eq!(
        rc,
        0,
        "mknod {} failed: {} (this suite needs to make device nodes)",
        path.display(),
        std::io::Error::last_os_error()
    );
}

fn mkfifo(path: &Path) {
    let c = std::ffi::CString::new(path.as_os_str().as_encoded_bytes()).unwrap();
    // SAFETY: a plain mkfifo(3) call on a path we own.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o666) }, 0, "mkfifo");
}

/// What a case expects.
#[derive(Clone, Copy)]
enum Expect {
    /// Exit status 0 and nothing on standard error.
    Success,
    /// Exit status `code`, one error line containing every fragment.
    Error(i32, &'static [&'static str]),
}

/// Runs the binary in `dir` and checks the outcome (status, the one line, no panic, no stray
/// file: the directory holds exactly `before` plus `creates`).
fn check(name: &str, dir: &Path, mut cmd: Command, expect: Expect, creates: &[&str]) -> Output {
    let before = listing(dir);
    let out = cmd.current_dir(dir).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !err.contains("panicked") && !err.to_lowercase().contains("backtrace"),
        "{name}: panic or backtrace: {err}"
    );
    match expect {
        Expect::Success => {
            assert!(out.status.success(), "{name}: {:?}: {err}", out.status);
            assert!(err.is_empty(), "{name}: stderr not empty: {err}");
        }
        Expect::Error(code, fragments) => {
            assert_eq!(out.status.code(), Some(code), "{name}: {err}");
            let lines: Vec<&str> = err.lines().collect();
            assert_eq!(lines.len(), 1, "{name}: one line expected: {err}");
            let line = lines[0];
            assert!(line.starts_with("impactless: error: "), "{name}: {line}");
            assert!(
                line.len() < 600,
                "{name}: the line is {} bytes long",
                line.len()
            );
            for f in fragments {
                assert!(line.contains(f), "{name}: `{line}` should contain `{f}`");
            }
        }
    }
    let mut after_expected = before.clone();
    after_expected.extend(creates.iter().map(|s| s.to_string()));
    after_expected.sort();
    after_expected.dedup();
    assert_eq!(
        listing(dir),
        after_expected,
        "{name}: stray or missing file"
    );
    out
}

fn bin(args: &[&str]) -> Command {
    let mut c = Command::new(BIN);
    c.args(args).stdin(Stdio::null());
    c
}

/// `bin(args)` with the case's own `--out`, so nothing floods the test output.
fn walk_out(args: &[&str]) -> Command {
    let mut v = vec!["walk"];
    v.extend_from_slice(args);
    v.extend_from_slice(&["--out", "out.csv"]);
    bin(&v)
}

#[test]
fn command_line_flags() {
    let long_dt = format!("0.{}1", "0".repeat(20_000));
    let long_garbage = format!("x{}", "9".repeat(20_000));
    let cases: Vec<(&str, Vec<&str>, Expect)> = vec![
        (
            "no command",
            vec![],
            Expect::Error(2, &["a command is required", "walk"]),
        ),
        (
            "unknown command",
            vec!["strut"],
            Expect::Error(2, &["unrecognized subcommand", "strut"]),
        ),
        (
            "unknown flag",
            vec!["walk", "--bogus"],
            Expect::Error(2, &["--bogus"]),
        ),
        (
            "steps negative",
            vec!["walk", "--steps", "-3"],
            Expect::Error(2, &["--steps", "negative", "from 2 to 4294967295"]),
        ),
        (
            "steps=negative",
            vec!["walk", "--steps=-3"],
            Expect::Error(2, &["--steps", "negative", "from 2 to"]),
        ),
        (
            "steps fractional",
            vec!["walk", "--steps", "1.5"],
            Expect::Error(2, &["--steps", "not a whole number"]),
        ),
        (
            "steps text",
            vec!["walk", "--steps", "abc"],
            Expect::Error(2, &["--steps", "not a number"]),
        ),
        (
            "steps too large",
            vec!["walk", "--steps", "99999999999"],
            Expect::Error(2, &["--steps", "out of range", "from 2 to 4294967295"]),
        ),
        (
            "steps beyond u64",
            vec!["walk", "--steps", "99999999999999999999999999"],
            Expect::Error(2, &["--steps", "out of range", "from 2 to 4294967295"]),
        ),
        (
            "steps at the top of the range (accepted by the parser, refused by the row limit)",
            vec!["walk", "--steps", "4294967295"],
            Expect::Error(2, &["--steps 4294967295"]),
        ),
        (
            "seed at the top of its range",
            vec!["simulate", "--steps", "2", "--seed", "18446744073709551615"],
            Expect::Success,
        ),
        (
            "seed beyond u64",
            vec!["simulate", "--seed", "18446744073709551616"],
            Expect::Error(
                2,
                &["--seed", "out of range", "from 0 to 18446744073709551615"],
            ),
        ),
        (
            "steps empty",
            vec!["walk", "--steps", ""],
            Expect::Error(2, &["--steps"]),
        ),
        (
            "steps 1",
            vec!["walk", "--steps", "1"],
            Expect::Error(2, &["--steps 1: a walk needs at least 2 steps"]),
        ),
        (
            "steps 0",
            vec!["walk", "--steps", "0"],
            Expect::Error(2, &["--steps 0"]),
        ),
        (
            "steps huge",
            vec!["walk", "--steps", "4294967295"],
            Expect::Error(2, &["--steps 4294967295", "phases", "--max-rows"]),
        ),
        (
            "steps many",
            vec!["walk", "--steps", "100000"],
            Expect::Error(2, &["--steps 100000", "fewer steps", "--max-rows"]),
        ),
        (
            "dt negative",
            vec!["walk", "--dt", "-0.01"],
            Expect::Error(2, &["--dt -0.01", "positive"]),
        ),
        (
            "dt negative exp",
            vec!["walk", "--dt", "-1e-3"],
            Expect::Error(2, &["--dt -1e-3", "positive"]),
        ),
        (
            "dt zero",
            vec!["walk", "--dt", "0"],
            Expect::Error(2, &["--dt 0", "positive"]),
        ),
        (
            "dt text",
            vec!["walk", "--dt", "abc"],
            Expect::Error(2, &["--dt", "`abc` is not a decimal number"]),
        ),
        (
            "dt nan",
            vec!["walk", "--dt", "nan"],
            Expect::Error(2, &["--dt", "not a decimal number"]),
        ),
        (
            "dt hex",
            vec!["walk", "--dt", "0x10"],
            Expect::Error(2, &["--dt", "not a decimal number"]),
        ),
        (
            "dt tiny magnitude",
            vec!["walk", "--dt", "1e-9999"],
            Expect::Error(2, &["--dt", "out of the supported range"]),
        ),
        (
            "dt 20000 digits",
            vec!["walk", "--dt", &long_dt],
            Expect::Error(
                2,
                &["--dt", "(20003 characters)", "out of the supported range"],
            ),
        ),
        (
            "dt 20000 garbage",
            vec!["walk", "--dt", &long_garbage],
            Expect::Error(2, &["--dt", "(20001 characters)", "not a decimal"]),
        ),
        (
            "dt too fine",
            vec!["walk", "--dt", "0.0000001"],
            Expect::Error(2, &["--dt 0.0000001", "rows", "larger dt", "--max-rows"]),
        ),
        (
            "max-rows negative",
            vec!["walk", "--max-rows", "-1"],
            Expect::Error(2, &["--max-rows", "negative"]),
        ),
        (
            "max-rows zero",
            vec!["walk", "--max-rows", "0"],
            Expect::Error(2, &["--max-rows", "at least 1"]),
        ),
        (
            "max-rows low",
            vec!["walk", "--max-rows", "30"],
            Expect::Error(2, &["--max-rows 30", "363 rows", "raise the limit"]),
        ),
        (
            "max-rows below the phases",
            vec!["walk", "--max-rows", "10"],
            Expect::Error(2, &["--max-rows 10", "11 phases", "raise the limit"]),
        ),
        (
            "precision negative",
            vec!["walk", "--precision", "-1"],
            Expect::Error(2, &["--precision", "53 to 65536"]),
        ),
        (
            "precision 52",
            vec!["walk", "--precision", "52"],
            Expect::Error(2, &["--precision", "53 to 65536"]),
        ),
        (
            "precision 65537",
            vec!["walk", "--precision", "65537"],
            Expect::Error(2, &["--precision", "53 to 65536"]),
        ),
        (
            "precision f32",
            vec!["walk", "--precision", "f32"],
            Expect::Error(2, &["--precision", "`f32`"]),
        ),
        (
            "summary and feasibility",
            vec!["walk", "--summary", "--feasibility"],
            Expect::Error(2, &["--summary", "--feasibility"]),
        ),
        (
            "drift precision f64",
            vec!["drift", "--precision", "f64"],
            Expect::Error(2, &["--precision", "bits from 53 to 65536"]),
        ),
        (
            "drift precision 40",
            vec!["drift", "--precision", "40"],
            Expect::Error(2, &["--precision", "bits from 53 to 65536"]),
        ),
        (
            "compare without file",
            vec!["compare"],
            Expect::Error(2, &["required", "<FILE>"]),
        ),
        (
            "golden without name",
            vec!["golden"],
            Expect::Error(2, &["required", "<NAME>"]),
        ),
        (
            "golden unknown",
            vec!["golden", "bogus"],
            Expect::Error(2, &["no golden `bogus`", "default-walk"]),
        ),
        (
            "config without --default",
            vec!["config"],
            Expect::Error(2, &["nothing to do", "--default"]),
        ),
        (
            "compare tol negative",
            vec!["compare", "x.csv", "--tol", "-1"],
            Expect::Error(2, &["--tol", "non-negative"]),
        ),
        (
            "compare tol nan",
            vec!["compare", "x.csv", "--tol", "nan"],
            Expect::Error(2, &["--tol", "finite"]),
        ),
        (
            "compare against f32",
            vec!["compare", "x.csv", "--against", "f32"],
            Expect::Error(2, &["--against", "`f32`"]),
        ),
        (
            "missing config",
            vec!["walk", "--config", "missing.toml"],
            Expect::Error(2, &["missing.toml", "cannot read"]),
        ),
        (
            "compare missing file",
            vec!["compare", "missing.csv"],
            Expect::Error(2, &["missing.csv", "cannot read"]),
        ),
        (
            "simulate step negative",
            vec!["simulate", "--step", "-1"],
            Expect::Error(2, &["--step", "must be in (0, 0.05]"]),
        ),
        (
            "simulate step huge",
            vec!["simulate", "--step", "1e9"],
            Expect::Error(2, &["--step", "must be in (0, 0.05]"]),
        ),
        (
            "simulate seed negative",
            vec!["simulate", "--seed", "-5"],
            Expect::Error(2, &["--seed", "negative", "noise seed"]),
        ),
        (
            "simulate unknown scenario",
            vec!["simulate", "--scenario", "sideways", "--out", "sim.csv"],
            Expect::Error(2, &["unknown scenario `sideways`"]),
        ),
        (
            "plot a walk too long to draw",
            vec!["plot", "--steps", "500", "--out", "figs"],
            Expect::Error(2, &["1 ms", "over the limit of 200000"]),
        ),
        (
            "report a walk too long to draw",
            vec!["report", "--steps", "500", "--out", "cert"],
            Expect::Error(2, &["1 ms", "over the limit of 200000"]),
        ),
        (
            "report a walk of too many rows (the limit is checked before computing)",
            vec!["report", "--dt", "0.0001", "--out", "cert"],
            Expect::Error(2, &["34023 rows", "report's limit of 5000", "--dt"]),
        ),
        (
            "report --dt 0.00001 (was 3.7 GB after 90 s)",
            vec!["report", "--dt", "0.00001", "--out", "cert"],
            Expect::Error(2, &["report's limit of 5000"]),
        ),
        (
            "dynamics states from /dev/zero",
            vec!["dynamics", "--states", "/dev/zero"],
            Expect::Error(2, &["/dev/zero:1: the line is longer than 4194304 bytes"]),
        ),
        (
            "export unknown format",
            vec!["export", "--format", "stl"],
            Expect::Error(2, &["--format", "`stl`"]),
        ),
    ];
    let dir = scratch("flags");
    let _cleanup_dir = Cleanup(vec![dir.clone()]);
    for (name, args, expect) in cases {
        let mut v: Vec<&str> = args.clone();
        if v.first() == Some(&"walk") {
            v.extend_from_slice(&["--out", "out.csv"]);
        }
        check(name, &dir, bin(&v), expect, &[]);
    }
}

/// `impactless` alone names every command clap knows, exactly those, in the order of
/// `impactless --help` (the message is built from clap's list; this reads the list from the
/// help text, where a new command shows up by itself).
/// `impactless` alone names every command clap knows, in the order of `--help`: the whole
/// message, from `Cli::command()` (so a command added there cannot be left out of it), and
/// the same commands as the help's listing.
#[test]
fn the_missing_command_message_lists_every_command() {
    use clap::CommandFactory;
    let cli = impactless::cli::Cli::command();
    let known: Vec<&str> = cli
        .get_subcommands()
        .map(|c| c.get_name())
        .filter(|n| *n != "help")
        .collect();
    let (last, rest) = known.split_last().expect("commands");
    let expected = format!(
        "impactless: error: a command is required: {} or {last} (`impactless --help` describes \
         them)\n",
        rest.join(", ")
    );
    let out = bin(&[]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    assert_eq!(String::from_utf8(out.stderr).unwrap(), expected);
    let help = bin(&["--help"]).output().unwrap();
    let help = String::from_utf8(help.stdout).unwrap();
    let listed: Vec<&str> = help
        .split("Commands:\n")
        .nth(1)
        .expect("a Commands section")
        .lines()
        .take_while(|l| !l.trim().is_empty())
        .filter(|l| l.starts_with("  ") && !l.starts_with("   "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .collect();
    assert_eq!(listed, known, "{help}");
}

/// Writes `text` to `dir/name`.
fn file(dir: &Path, name: &str, text: impl AsRef<[u8]>) {
    fs::write(dir.join(name), text).unwrap();
}

#[test]
fn configuration_files() {
    let dir = scratch("config");
    let _cleanup_dir = Cleanup(vec![dir.clone()]);
    let big = format!("# padding\n{}", "#".repeat(3 << 20));
    let many_digits = format!("[model]\nm1 = 5.{}\n", "3".repeat(20_000));
    let five_zeros = format!("[model]\nm1 = 5.3{}\n", "0".repeat(5000));
    let cases: Vec<(&str, Vec<u8>, Expect)> = vec![
        (
            "negative mass",
            b"[model]\nm1 = -5.3\n".to_vec(),
            Expect::Error(2, &["my.toml:2: m1 = -5.3", "positive"]),
        ),
        (
            "unknown key",
            b"[model]\nj2 = 1\n".to_vec(),
            Expect::Error(2, &["my.toml:2", "j2", "unknown key", "J2"]),
        ),
        (
            "nan",
            b"[model]\ng = nan\n".to_vec(),
            Expect::Error(2, &["my.toml:2", "g", "not a number"]),
        ),
        (
            "quoted number",
            b"[model]\nm2 = \"2.25\"\n".to_vec(),
            Expect::Error(2, &["my.toml:2", "m2", "without quotes"]),
        ),
        (
            "syntax",
            b"[model\nm1 = 1\n".to_vec(),
            Expect::Error(2, &["my.toml:1", "TOML syntax error"]),
        ),
        (
            "duplicate key",
            b"[model]\nm1 = 5\nm1 = 6\n".to_vec(),
            Expect::Error(2, &["my.toml:3"]),
        ),
        (
            "not UTF-8",
            b"[model]\nm1 = 5.3 # \xff\xfe\n".to_vec(),
            Expect::Error(2, &["my.toml:2", "not UTF-8"]),
        ),
        (
            "feedback key",
            b"[feedback]\nkp = 1\n".to_vec(),
            Expect::Error(2, &["my.toml:2", "kp"]),
        ),
        (
            "folded knee",
            b"[gait]\nh_A = 0.5\n".to_vec(),
            Expect::Error(2, &["fold completely", "h_A = 0.5"]),
        ),
        (
            "slow walk",
            b"[gait]\nv0 = 1e-12\n".to_vec(),
            Expect::Error(2, &["my.toml:2: v0 = 1e-12", "larger v0", "--max-rows"]),
        ),
        (
            "long steps",
            b"[gait]\ns = 1e12\n".to_vec(),
            Expect::Error(2, &["my.toml:2: s = 1e12", "rows"]),
        ),
        (
            "3 MB file",
            big.into_bytes(),
            Expect::Error(2, &["my.toml", "more than 1048576 bytes"]),
        ),
        (
            "20000 digits",
            many_digits.into_bytes(),
            Expect::Error(
                2,
                &[
                    "my.toml:2",
                    "m1",
                    "(20002 characters)",
                    "significant digits",
                ],
            ),
        ),
        (
            "5000 zeros are 5.3",
            five_zeros.into_bytes(),
            Expect::Success,
        ),
        (
            "byte-order mark",
            b"\xef\xbb\xbf[gait]\nsteps = 2\n".to_vec(),
            Expect::Success,
        ),
        ("empty file", Vec::new(), Expect::Success),
    ];
    for (name, text, expect) in cases {
        file(&dir, "my.toml", &text);
        let creates: &[&str] = match expect {
            Expect::Success => &["out.csv"],
            Expect::Error(..) => &[],
        };
        check(
            name,
            &dir,
            walk_out(&["--config", "my.toml", "--dt", "0.1"]),
            expect,
            creates,
        );
        let _ = fs::remove_file(dir.join("out.csv"));
    }
    // Odd models export files their tools load (issue 25 item 6; the loads: tests/python): a
    // centre of mass on its joint is drawn as a ball, never a capsule of zero length.
    for key in ["cT", "c3"] {
        file(&dir, "odd.toml", format!("[model]\n{key} = 0\n"));
        check(
            &format!("export mjcf with {key} = 0"),
            &dir,
            bin(&[
                "export", "--format", "mjcf", "--config", "odd.toml", "--out", "odd.xml",
            ]),
            Expect::Success,
            &["odd.xml"],
        );
        let xml = fs::read_to_string(dir.join("odd.xml")).unwrap();
        assert!(xml.contains(r#"<geom type="sphere""#), "{key}");
        assert!(!xml.contains(r#"fromto="0 0 0 0 0 0""#), "{key}");
        fs::remove_file(dir.join("odd.xml")).unwrap();
    }
    fs::remove_file(dir.join("odd.toml")).unwrap();
    // Configuration files that are not regular files: read with the same bound.
    let special = scratch("config-special");
    let _cleanup_special = Cleanup(vec![special.clone()]);
    fs::create_dir(special.join("adir")).unwrap();
    check(
        "config directory",
        &special,
        walk_out(&["--config", "adir"]),
        Expect::Error(2, &["adir", "is a directory"]),
        &[],
    );
    mknod(&special.join("zero"), 1, 5);
    check(
        "config /dev/zero",
        &special,
        walk_out(&["--config", "zero"]),
        Expect::Error(2, &["zero", "more than 1048576 bytes"]),
        &[],
    );
    // 3 MB through a pipe (standard input).
    let mut cmd = walk_out(&["--config", "/dev/stdin"]);
    cmd.stdin(Stdio::piped())
        .stderr(Stdio::piped())
        .stdout(Stdio::piped());
    let mut child = cmd.current_dir(&special).spawn().unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let feeder = std::thread::spawn(move || {
        let _ = stdin.write_all(&vec![b'#'; 3 << 20]);
    });
    let out = child.wait_with_output().unwrap();
    feeder.join().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "config pipe: {err}");
    assert!(
        err.contains("/dev/stdin") && err.contains("more than 1048576 bytes"),
        "{err}"
    );
    // 3 MB through a FIFO.
    mkfifo(&special.join("fifo.toml"));
    let fifo = special.join("fifo.toml");
    let feeder = std::thread::spawn(move || {
        if let Ok(mut f) = fs::OpenOptions::new().write(true).open(fifo) {
            let _ = f.write_all(&vec![b'#'; 3 << 20]);
        }
    });
    check(
        "config FIFO",
        &special,
        walk_out(&["--config", "fifo.toml"]),
        Expect::Error(2, &["fifo.toml", "more than 1048576 bytes"]),
        &[],
    );
    feeder.join().unwrap();
}

/// The small walk the CSV cases use, and its CSV.
const SMALL: [&str; 4] = ["--steps", "2", "--dt", "0.3"];

fn small_csv(dir: &Path) -> String {
    let mut args = vec!["walk"];
    args.extend_from_slice(&SMALL);
    let out = bin(&args).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    file(dir, "good.csv", &text);
    text
}

fn compare_cmd(file: &str, extra: &[&str]) -> Command {
    let mut args = vec!["compare", file];
    args.extend_from_slice(&SMALL);
    args.extend_from_slice(&["--against", "f64"]);
    args.extend_from_slice(extra);
    let mut c = bin(&args);
    c.stdout(Stdio::null());
    c
}

#[test]
fn csv_files_for_compare() {
    let dir = scratch("csv");
    let _cleanup_dir = Cleanup(vec![dir.clone()]);
    let good = small_csv(&dir);
    let lines: Vec<&str> = good.lines().collect();
    let with = |f: &dyn Fn(usize, &str) -> String| -> String {
        lines
            .iter()
            .enumerate()
            .map(|(i, l)| f(i, l) + "\n")
            .collect()
    };
    // The file with field `col` of its third line (the second data row) replaced by `value`.
    let field = |col: usize, value: &str| -> Vec<u8> {
        with(&|i, l| {
            if i == 2 {
                let mut f: Vec<&str> = l.split(',').collect();
                f[col] = value;
                f.join(",")
            } else {
                l.to_string()
            }
        })
        .into_bytes()
    };
    let rows = lines.len() - 1;
    let tripled = format!("{}\n{}", lines[0], lines[1..].repeat(3).join("\n"));
    let (limit_below, limit_at) = ((3 * rows - 1).to_string(), (3 * rows).to_string());
    let header_only = format!("{}\n", lines[0]);
    let cases: Vec<(&str, Vec<u8>, Vec<&str>, Expect)> = vec![
        ("good", good.clone().into_bytes(), vec![], Expect::Success),
        (
            "byte-order mark",
            format!("\u{feff}{good}").into_bytes(),
            vec![],
            Expect::Success,
        ),
        (
            "CRLF",
            good.replace('\n', "\r\n").into_bytes(),
            vec![],
            Expect::Success,
        ),
        (
            "blank lines",
            good.replace('\n', "\n\n").into_bytes(),
            vec![],
            Expect::Success,
        ),
        (
            "duplicate column",
            with(&|i, l| {
                if i == 0 {
                    format!("{l},x_H")
                } else {
                    format!("{l},999")
                }
            })
            .into_bytes(),
            vec![],
            Expect::Error(
                2,
                &[
                    "x.csv:1:43: ",
                    "column `x_H` appears twice (fields 4 and 43)",
                ],
            ),
        ),
        (
            "unknown column",
            with(&|i, l| {
                if i == 0 {
                    format!("{l},foo")
                } else {
                    format!("{l},1")
                }
            })
            .into_bytes(),
            vec![],
            Expect::Error(2, &["x.csv:1:43: unknown column `foo`; the columns are"]),
        ),
        (
            "missing column",
            with(&|_, l| l.rsplit_once(',').unwrap().0.to_string()).into_bytes(),
            vec![],
            Expect::Error(2, &["x.csv:1: missing column(s): M_L"]),
        ),
        (
            "not UTF-8",
            {
                let mut b = with(&|i, l| {
                    if i == 2 {
                        format!("{l}\u{1}")
                    } else {
                        l.to_string()
                    }
                })
                .into_bytes();
                let p = b.iter().position(|&c| c == 1).unwrap();
                b[p] = 0xff;
                b
            },
            vec![],
            Expect::Error(2, &["x.csv:3:42: not UTF-8"]),
        ),
        (
            "truncated row",
            with(&|i, l| {
                if i == 2 {
                    l.split(',').take(6).collect::<Vec<_>>().join(",")
                } else {
                    l.to_string()
                }
            })
            .into_bytes(),
            vec![],
            Expect::Error(2, &["x.csv:3: 6 fields, the header has 42"]),
        ),
        (
            "malformed number",
            field(3, "abc"),
            vec![],
            Expect::Error(2, &["x.csv:3:4: column x_H", "`abc`"]),
        ),
        (
            "1e999",
            field(3, "1e999"),
            vec![],
            Expect::Error(
                2,
                &[
                    "x.csv:3:4: column x_H",
                    "`1e999`",
                    "beyond the range of f64",
                ],
            ),
        ),
        (
            "45000-digit value",
            field(3, &format!("1.{}", "7".repeat(45_000))),
            vec![],
            Expect::Error(
                2,
                &[
                    "x.csv:3:4: column x_H",
                    "(45002 characters)",
                    "significant digits",
                ],
            ),
        ),
        (
            "phase off the walk",
            with(&|i, l| {
                if i == 2 {
                    l.replacen("SS0", "SS9", 1)
                } else {
                    l.to_string()
                }
            })
            .into_bytes(),
            vec![],
            Expect::Error(2, &["x.csv:3:2: phase `SS9` is not on this walk"]),
        ),
        (
            "t outside its phase",
            field(0, "2.5"),
            vec![],
            Expect::Error(2, &["x.csv:3:1: t = `2.5` is not in phase SS0"]),
        ),
        (
            "wrong standing leg",
            with(&|i, l| {
                if i == 2 {
                    l.replacen(",L,", ",R,", 1)
                } else {
                    l.to_string()
                }
            })
            .into_bytes(),
            vec![],
            Expect::Error(
                2,
                &["x.csv:3:3: standing_leg `R` but phase SS0 stands on L"],
            ),
        ),
        (
            "empty file",
            Vec::new(),
            vec![],
            Expect::Error(2, &["x.csv:1: empty file"]),
        ),
        (
            "header only",
            header_only.into_bytes(),
            vec![],
            Expect::Error(2, &["x.csv:2", "no data rows"]),
        ),
        // Three copies of the rows (any instants may be compared): over the limit by one,
        // and at it.
        (
            "row limit",
            tripled.clone().into_bytes(),
            vec!["--max-rows", &limit_below],
            Expect::Error(
                2,
                &["x.csv:", "data rows, over the row limit", "--max-rows"],
            ),
        ),
        (
            "row limit exact",
            tripled.clone().into_bytes(),
            vec!["--max-rows", &limit_at],
            Expect::Success,
        ),
        (
            "5 MB line",
            vec![b'1'; 5 << 20],
            vec![],
            Expect::Error(2, &["x.csv:1: the line is longer than 4194304 bytes"]),
        ),
        (
            "perturbed",
            with(&|i, l| {
                if i == 3 {
                    let mut f: Vec<String> = l.split(',').map(String::from).collect();
                    f[30] = format!("{}", f[30].parse::<f64>().unwrap() * 1.001 + 1e-3);
                    f.join(",")
                } else {
                    l.to_string()
                }
            })
            .into_bytes(),
            vec![],
            Expect::Error(1, &[]),
        ),
    ];
    for (name, bytes, extra, expect) in cases {
        file(&dir, "x.csv", &bytes);
        match expect {
            Expect::Error(1, _) => {
                // DIFFERS: status 1, the verdict on standard error, no "error:".
                let out = check_status(&dir, compare_cmd("x.csv", &extra));
                assert_eq!(out.status.code(), Some(1), "{name}");
                let err = String::from_utf8_lossy(&out.stderr);
                assert!(
                    err.starts_with("DIFFERS: worst column tau_R1"),
                    "{name}: {err}"
                );
            }
            Expect::Success => {
                let out = check_status(&dir, compare_cmd("x.csv", &extra));
                assert!(
                    out.status.success(),
                    "{name}: {}",
                    String::from_utf8_lossy(&out.stderr)
                );
                assert!(
                    String::from_utf8_lossy(&out.stderr).starts_with("AGREES"),
                    "{name}"
                );
            }
            Expect::Error(..) => {
                check(name, &dir, compare_cmd("x.csv", &extra), expect, &[]);
            }
        }
    }
    // Another command's CSV is named once, in one line (issue 25 item 26), and so is a CSV
    // with many unknown columns.
    let mut joint = vec!["walk", "--coordinates", "joint"];
    joint.extend_from_slice(&SMALL);
    let out = bin(&joint).output().unwrap();
    assert!(out.status.success());
    file(&dir, "joint.csv", &out.stdout);
    check(
        "a joint-coordinate CSV",
        &dir,
        compare_cmd("joint.csv", &[]),
        Expect::Error(
            2,
            &[
                "joint.csv:1: this is the joint-coordinate CSV of `impactless walk --coordinates joint`",
                "compare takes the CSV of `impactless walk`",
            ],
        ),
        &[],
    );
    let out = bin(&["simulate", "--steps", "2", "--out", "sim.csv"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    check(
        "a simulate CSV",
        &dir,
        compare_cmd("sim.csv", &[]),
        Expect::Error(
            2,
            &[
                "sim.csv:1: this is the CSV of `impactless simulate`",
                "compare takes",
            ],
        ),
        &[],
    );
    file(&dir, "other.csv", b"time,a,b,c\n0,1,2,3\n");
    check(
        "a CSV of something else",
        &dir,
        compare_cmd("other.csv", &[]),
        Expect::Error(
            2,
            &["other.csv:1:1: 4 unknown columns, the first `time`: this is not a CSV of `impactless walk`"],
        ),
        &[],
    );
    // Not regular files: a directory, /dev/zero (no line end, ever), a FIFO.
    fs::create_dir(dir.join("adir")).unwrap();
    check(
        "compare a directory",
        &dir,
        compare_cmd("adir", &[]),
        Expect::Error(2, &["adir", "cannot read"]),
        &[],
    );
    mknod(&dir.join("zero"), 1, 5);
    check(
        "compare /dev/zero",
        &dir,
        compare_cmd("zero", &[]),
        Expect::Error(2, &["zero:1", "longer than 4194304 bytes"]),
        &[],
    );
    mkfifo(&dir.join("pipe.csv"));
    let fifo = dir.join("pipe.csv");
    let text = good.clone();
    let feeder = std::thread::spawn(move || {
        let mut f = fs::OpenOptions::new().write(true).open(fifo).unwrap();
        f.write_all(text.as_bytes()).unwrap();
    });
    let out = check_status(&dir, compare_cmd("pipe.csv", &[]));
    feeder.join().unwrap();
    assert!(
        out.status.success(),
        "FIFO: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Runs without the one-line check (for the success and DIFFERS cases), still no panic.
fn check_status(dir: &Path, mut cmd: Command) -> Output {
    let out = cmd.current_dir(dir).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    out
}

/// `compare` reads what `walk` writes, at any precision (issue 9 item 4: 8192 bits failed).
#[test]
fn compare_reads_high_precision_output() {
    let dir = scratch("precision");
    let _cleanup_dir = Cleanup(vec![dir.clone()]);
    for (bits, steps, dt) in [("8192", "2", "0.3"), ("65536", "2", "0.7")] {
        let out = bin(&[
            "walk",
            "--precision",
            bits,
            "--steps",
            steps,
            "--dt",
            dt,
            "--out",
            "q.csv",
        ])
        .current_dir(&dir)
        .output()
        .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut c = bin(&[
            "compare",
            "q.csv",
            "--steps",
            steps,
            "--dt",
            dt,
            "--against",
            "f64",
        ]);
        c.stdout(Stdio::null());
        let out = check_status(&dir, c);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            out.status.success() && err.starts_with("AGREES"),
            "{bits} bits: {err}"
        );
    }
}

#[test]
fn output_targets() {
    let dir = scratch("targets");
    let _cleanup_dir = Cleanup(vec![dir.clone()]);
    let expected = {
        let out = bin(&["walk"]).output().unwrap();
        out.stdout
    };
    // A device that discards: written in place, still a device.
    mknod(&dir.join("null"), 1, 3);
    check(
        "--out null device",
        &dir,
        bin(&["walk", "--out", "null"]),
        Expect::Success,
        &[],
    );
    assert!(fs::metadata(dir.join("null"))
        .unwrap()
        .file_type()
        .is_char_device());
    // A full device: the error names it; still a device.
    mknod(&dir.join("full"), 1, 7);
    check(
        "--out full device",
        &dir,
        bin(&["walk", "--out", "full"]),
        Expect::Error(2, &["cannot write `full`", "No space left on device"]),
        &[],
    );
    assert!(fs::metadata(dir.join("full"))
        .unwrap()
        .file_type()
        .is_char_device());
    // Standard output onto the full device.
    let mut c = bin(&["walk"]);
    c.stdout(
        fs::OpenOptions::new()
            .write(true)
            .open(dir.join("full"))
            .unwrap(),
    );
    check(
        "stdout full device",
        &dir,
        c,
        Expect::Error(
            2,
            &["cannot write standard output", "No space left on device"],
        ),
        &[],
    );
    let mut c = bin(&["config", "--default"]);
    c.stdout(
        fs::OpenOptions::new()
            .write(true)
            .open(dir.join("full"))
            .unwrap(),
    );
    check(
        "config stdout full",
        &dir,
        c,
        Expect::Error(2, &["standard output", "No space left"]),
        &[],
    );
    // A FIFO with a reader: written in place, the reader gets the whole CSV.
    mkfifo(&dir.join("fifo"));
    let fifo = dir.join("fifo");
    let reader = std::thread::spawn(move || {
        let mut v = Vec::new();
        fs::File::open(fifo).unwrap().read_to_end(&mut v).unwrap();
        v
    });
    check(
        "--out FIFO",
        &dir,
        bin(&["walk", "--out", "fifo"]),
        Expect::Success,
        &[],
    );
    assert_eq!(
        reader.join().unwrap(),
        expected,
        "the FIFO's reader gets the CSV"
    );
    // A socket cannot be opened for writing.
    let _sock = std::os::unix::net::UnixListener::bind(dir.join("sock")).unwrap();
    check(
        "--out socket",
        &dir,
        bin(&["walk", "--out", "sock"]),
        Expect::Error(2, &["cannot write `sock`"]),
        &[],
    );
    // /dev/stdout: the pipe to this test, written in place; the link stays.
    let out = check(
        "--out /dev/stdout",
        &dir,
        {
            let mut c = bin(&["walk", "--out", "/dev/stdout"]);
            c.stdout(Stdio::piped());
            c
        },
        Expect::Success,
        &[],
    );
    assert_eq!(out.stdout, expected);
    assert!(fs::symlink_metadata("/dev/stdout")
        .unwrap()
        .file_type()
        .is_symlink());
    // A directory.
    fs::create_dir(dir.join("adir")).unwrap();
    check(
        "--out directory",
        &dir,
        bin(&["walk", "--out", "adir"]),
        Expect::Error(2, &["cannot write `adir`", "directory"]),
        &[],
    );
    // No such directory.
    check(
        "--out missing directory",
        &dir,
        bin(&["walk", "--out", "nowhere/x.csv"]),
        Expect::Error(2, &["nowhere/x.csv", "No such file or directory"]),
        &[],
    );
    // Names of 255 bytes (NAME_MAX) work; 256 bytes are refused, nothing left.
    let n255 = format!("{}.csv", "a".repeat(251));
    check(
        "--out 255-byte name",
        &dir,
        bin(&["walk", "--steps", "2", "--out", &n255]),
        Expect::Success,
        &[&n255],
    );
    let n256 = format!("{}.csv", "b".repeat(252));
    check(
        "--out 256-byte name",
        &dir,
        bin(&["walk", "--steps", "2", "--out", &n256]),
        Expect::Error(2, &["File name too long"]),
        &[],
    );
    // A symbolic link to a regular file: the file is replaced, the link stays.
    file(&dir, "real.csv", "old");
    std::os::unix::fs::symlink("real.csv", dir.join("link.csv")).unwrap();
    check(
        "--out symlink",
        &dir,
        bin(&["walk", "--out", "link.csv"]),
        Expect::Success,
        &[],
    );
    assert!(fs::symlink_metadata(dir.join("link.csv"))
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(fs::read(dir.join("real.csv")).unwrap(), expected);
    // An existing file: replaced whole on success, untouched on an error.
    file(&dir, "keep.csv", "previous");
    check(
        "--out existing, bad input",
        &dir,
        bin(&["walk", "--dt", "0", "--out", "keep.csv"]),
        Expect::Error(2, &["--dt 0"]),
        &[],
    );
    assert_eq!(fs::read(dir.join("keep.csv")).unwrap(), b"previous");
    check(
        "--out existing",
        &dir,
        bin(&["walk", "--out", "keep.csv"]),
        Expect::Success,
        &[],
    );
    assert_eq!(fs::read(dir.join("keep.csv")).unwrap(), expected);
    // A read-only directory (as an unprivileged user: root writes anywhere).
    let ro = scratch("readonly");
    let _cleanup_ro = Cleanup(vec![ro.clone()]);
    fs::set_permissions(&ro, fs::Permissions::from_mode(0o755)).unwrap();
    let mut c = bin(&["walk", "--out", ro.join("x.csv").to_str().unwrap()]);
    // SAFETY: only async-signal-safe calls between fork and exec.
    if unsafe { libc::geteuid() } == 0 {
        // `nobody` runs a copy of the binary in the scratch directory: the checkout (and its
        // target/) may live where `nobody` cannot go, e.g. under root's 0700 home.
        if !traversable_by_all(&ro) {
            eprintln!(
                "SKIPPED: --out read-only directory: `{}` is not traversable by every user, so \
                 `nobody` cannot run a binary there (set TMPDIR to a world-readable directory)",
                ro.display()
            );
            return;
        }
        let exe = ro.join("impactless");
        fs::copy(BIN, &exe).unwrap();
        fs::set_permissions(&exe, fs::Permissions::from_mode(0o755)).unwrap();
        c = Command::new(&exe);
        c.args(["walk", "--out", ro.join("x.csv").to_str().unwrap()])
            .stdin(Stdio::null());
        unsafe {
            c.pre_exec(|| {
                if libc::setgid(65534) != 0 || libc::setuid(65534) != 0 {
                    return Err(std::io::Error::last_os_error());
                }
                Ok(())
            });
        }
    } else {
        fs::set_permissions(&ro, fs::Permissions::from_mode(0o555)).unwrap();
    }
    check(
        "--out read-only directory",
        &ro,
        c,
        Expect::Error(
            2,
            &["x.csv", "cannot create a file in", "Permission denied"],
        ),
        &[],
    );
}

/// Whether every user may traverse `dir` and each directory above it (mode o+x).
fn traversable_by_all(dir: &Path) -> bool {
    dir.ancestors().all(|d| {
        d.as_os_str().is_empty()
            || fs::metadata(d).is_ok_and(|m| m.permissions().mode() & 0o001 != 0)
    })
}

/// The files of `plot` and `report` are a set (README "impactless plot"): `--out` naming a
/// file, or a target that is a directory, is refused before anything is computed; a run
/// killed while computing leaves the directory as it was; a run that finishes writes every
/// file, each of them named in `plot --help`.
#[test]
fn plot_and_report_write_their_files_as_a_set() {
    let dir = scratch("sets");
    let _cleanup_dir = Cleanup(vec![dir.clone()]);
    file(&dir, "f", "previous");
    for cmd in ["plot", "report"] {
        let start = Instant::now();
        check(
            &format!("{cmd} --out a regular file"),
            &dir,
            bin(&[cmd, "--out", "f"]),
            Expect::Error(2, &["`f`", "it is a file, not a directory"]),
            &[],
        );
        // Refused before the walk is computed (the default report takes seconds).
        assert!(start.elapsed() < Duration::from_millis(1500), "{cmd}");
        assert_eq!(fs::read(dir.join("f")).unwrap(), b"previous");
    }
    // A target that is a directory: refused first, nothing else written.
    let taken = dir.join("taken");
    fs::create_dir_all(taken.join("drift.svg")).unwrap();
    for cmd in ["plot", "report"] {
        let what = format!("{cmd} with a directory where drift.svg goes");
        let expect = Expect::Error(2, &["drift.svg", "it is a directory"]);
        check(&what, &taken, bin(&[cmd, "--out", "."]), expect, &[]);
    }
    // Bad input: no directory is made.
    check(
        "plot bad input",
        &dir,
        bin(&["plot", "--dt", "0", "--out", "new"]),
        Expect::Error(2, &["--dt 0"]),
        &[],
    );
    // Killed while computing: the previous figure stays, no temporary file, no new figure.
    let old = dir.join("old");
    fs::create_dir_all(&old).unwrap();
    file(&old, "torques.svg", "old");
    let mut child = bin(&["plot", "--steps", "40", "--out", "."])
        .current_dir(&old)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while listing(&old).iter().filter(|n| n.ends_with(".tmp")).count() < 7 {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "no temporary files"
        );
        std::thread::sleep(Duration::from_millis(1));
    }
    // SAFETY: a signal to our own child.
    assert_eq!(unsafe { libc::kill(child.id() as i32, libc::SIGTERM) }, 0);
    let status = child.wait().unwrap();
    assert_eq!(status.signal(), Some(libc::SIGTERM), "dies of the signal");
    assert_eq!(listing(&old), ["torques.svg"], "the directory as it was");
    assert_eq!(fs::read(old.join("torques.svg")).unwrap(), b"old");
    // A finished plot: the whole set, every file named in the help.
    let out = check(
        "plot the shortest walk",
        &old,
        bin(&["plot", "--steps", "2", "--dt", "0.05", "--out", "."]),
        Expect::Success,
        &impactless::figures::FILES,
    );
    assert!(out.stdout.is_empty());
    assert_ne!(fs::read(old.join("torques.svg")).unwrap(), b"old");
    let help = bin(&["plot", "--help"]).output().unwrap();
    let help = String::from_utf8_lossy(&help.stdout).into_owned();
    for name in listing(&old) {
        assert!(help.contains(&name), "`plot --help` does not name {name}");
    }
}

#[test]
fn closed_pipe_stops_quietly() {
    for args in [
        vec!["walk"],
        vec!["walk", "--precision", "113"],
        vec!["config", "--default"],
        vec!["golden", "long-walk"],
    ] {
        let mut child = bin(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut stdout = child.stdout.take().unwrap();
        let mut first = [0u8; 16];
        stdout.read_exact(&mut first).unwrap();
        drop(stdout);
        let out = child.wait_with_output().unwrap();
        assert_eq!(out.status.code(), Some(0), "{args:?}");
        assert!(
            out.stderr.is_empty(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

/// A signal while the output is written removes the temporary file: nothing is left.
#[test]
fn signals_during_writing_leave_nothing() {
    for (signal, name) in [
        (libc::SIGINT, "SIGINT"),
        (libc::SIGTERM, "SIGTERM"),
        (libc::SIGHUP, "SIGHUP"),
    ] {
        let dir = scratch(name);
        let _cleanup = Cleanup(vec![dir.clone()]);
        let mut child = bin(&["walk", "--dt", "0.00001", "--out", "x.csv"])
            .current_dir(&dir)
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let start = Instant::now();
        let tmp = loop {
            if let Some(t) = listing(&dir).into_iter().find(|n| n.ends_with(".tmp")) {
                break t;
            }
            assert!(
                start.elapsed() < Duration::from_secs(20),
                "{name}: no temporary file"
            );
            std::thread::sleep(Duration::from_millis(1));
        };
        assert!(tmp.starts_with(".x.csv~"), "{tmp}");
        // SAFETY: a signal to our own child.
        assert_eq!(unsafe { libc::kill(child.id() as i32, signal) }, 0);
        let status = child.wait().unwrap();
        assert_eq!(status.signal(), Some(signal), "{name}: dies of the signal");
        assert_eq!(listing(&dir), Vec::<String>::new(), "{name}: stray file");
        let mut err = String::new();
        child
            .stderr
            .take()
            .unwrap()
            .read_to_string(&mut err)
            .unwrap();
        assert!(!err.contains("panicked"), "{err}");
    }
}

/// Runs `args` under an address-space limit of `kib` KiB (`ulimit -v`).
fn limited(dir: &Path, kib: u64, args: &[&str]) -> Command {
    let mut line = format!("ulimit -v {kib} && exec '{BIN}'");
    for a in args {
        line.push_str(&format!(" '{a}'"));
    }
    let mut c = Command::new("sh");
    c.arg("-c").arg(line).current_dir(dir).stdin(Stdio::null());
    c
}

/// Streaming keeps memory bounded: walks whose samples alone would take ~400 MB run under
/// a 200 MB address-space limit (the batch implementation aborted there with exit 134).
#[test]
fn long_walks_run_in_bounded_memory() {
    let dir = scratch("memory");
    let _cleanup_dir = Cleanup(vec![dir.clone()]);
    let cases: Vec<(&str, Vec<&str>, &[&str])> = vec![
        (
            "walk 340k rows",
            vec!["walk", "--dt", "0.00001", "--out", "x.csv"],
            &["x.csv"],
        ),
        (
            "walk --summary 34k rows",
            vec!["walk", "--dt", "0.0001", "--summary", "--out", "s.txt"],
            &["s.txt"],
        ),
        (
            "walk --feasibility 34k rows",
            vec!["walk", "--dt", "0.0001", "--feasibility", "--out", "f.txt"],
            &["f.txt"],
        ),
    ];
    for (name, args, creates) in cases {
        check(
            name,
            &dir,
            limited(&dir, 200_000, &args),
            Expect::Success,
            creates,
        );
    }
    let rows = fs::read_to_string(dir.join("x.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows, 340_012, "header + 340 001 grid rows + 10 switch rows");
    // compare streams a 34k-row file under the same limit (the batch reader took 25–40
    // times the file's 18 MB).
    check(
        "walk 34k rows",
        &dir,
        limited(&dir, 200_000, &["walk", "--dt", "0.0001", "--out", "y.csv"]),
        Expect::Success,
        &["y.csv"],
    );
    let mut c = limited(
        &dir,
        200_000,
        &["compare", "y.csv", "--dt", "0.0001", "--against", "f64"],
    );
    c.stdout(Stdio::null());
    let out = check_status(&dir, c);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Runs the binary with `args` in `dir` and returns its exit status and peak resident set in
/// KiB: the child's `VmHWM` (/proc/PID/status, the kernel's high-water mark of its resident
/// memory), read every 5 ms until it exits, not a timing. (`wait4`'s `ru_maxrss` would not
/// do: it keeps the high-water mark of the forked copy of this test process.) The mark only
/// rises, so a read misses at most what the last 5 ms add.
fn peak_rss(dir: &Path, args: &[&str]) -> (Option<i32>, u64) {
    let mut child = bin(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let status_file = format!("/proc/{}/status", child.id());
    let mut peak = 0;
    loop {
        if let Ok(text) = fs::read_to_string(&status_file) {
            let hwm = text
                .lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok());
            peak = peak.max(hwm.unwrap_or(0));
        }
        if let Some(status) = child.try_wait().unwrap() {
            return (status.code(), peak);
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Peak memory of `plot` and `report` does not grow with `--dt` or the walk (issue 25 items 1,
/// 2, 9): the figures stream their walks and keep at most 1024 time buckets of samples, the
/// report refuses more than 5000 rows before computing. Each bound is 64 MB: the default
/// `plot` peaks at 15 MB and `report` at 28 MB here; before the thinning `plot --dt 0.0005`
/// took 150 MB and `plot --steps 60` 124 MB (and `--dt 0.000001` 11.5 GB, growing).
#[test]
fn plot_and_report_run_in_bounded_memory() {
    let dir = scratch("plot-memory");
    let _cleanup_dir = Cleanup(vec![dir.clone()]);
    const BOUND_KIB: u64 = 64 * 1024;
    for args in [
        // 6801 rows at --dt: the drift figure thinned.
        &["plot", "--dt", "0.0005", "--out", "a"][..],
        // 60 steps, 25 000 samples at 1 ms: every figure thinned.
        &["plot", "--steps", "60", "--out", "b"],
        &["report", "--steps", "2", "--out", "c"],
        // Refused before computing: its memory is that of validation.
        &["report", "--dt", "0.00001", "--out", "d"],
    ] {
        let (code, kib) = peak_rss(&dir, args);
        let refused = args.contains(&"0.00001");
        assert_eq!(code, Some(if refused { 2 } else { 0 }), "{args:?}");
        assert!(
            kib < BOUND_KIB,
            "{args:?}: peak resident memory {kib} KiB over {BOUND_KIB}"
        );
    }
}

/// The default commands run under a 100 MB address-space limit (issue 25 item 18: `plot`
/// aborted there, its 19 MB resident beside glibc's 64 MB reservation per malloc arena; under
/// a limit the binary keeps to one arena).
#[test]
fn default_commands_run_under_a_100_mb_address_space_limit() {
    let dir = scratch("ulimit");
    let _cleanup_dir = Cleanup(vec![dir.clone()]);
    for (args, creates) in [
        (&["plot", "--out", "p"][..], &["p"][..]),
        (&["report", "--out", "r"], &["r"]),
        (&["walk", "--out", "w.csv"], &["w.csv"]),
        (&["simulate", "--out", "s.csv"], &["s.csv"]),
        (&["drift", "--json"], &[]),
    ] {
        let mut c = limited(&dir, 100_000, args);
        c.stdout(Stdio::null());
        check(
            &format!("{args:?} under 100 MB"),
            &dir,
            c,
            Expect::Success,
            creates,
        );
    }
}

/// A FIFO that no process writes to, as `--config`, `--states` or compare's file: refused
/// after the wait (README "Input files"), not waited on forever (issue 25 item 23). The three
/// run at once, so the test waits the 5 s once.
#[test]
fn fifos_without_a_writer_are_refused() {
    let dir = scratch("fifo-no-writer");
    let _cleanup_dir = Cleanup(vec![dir.clone()]);
    for f in ["c.toml", "s.csv", "w.csv"] {
        mkfifo(&dir.join(f));
    }
    let started = Instant::now();
    let runs: Vec<(&str, Command)> = vec![
        (
            "config",
            bin(&["walk", "--config", "c.toml", "--out", "o.csv"]),
        ),
        ("states", bin(&["dynamics", "--states", "s.csv"])),
        ("compare", compare_cmd("w.csv", &[])),
    ];
    let children: Vec<(&str, std::process::Child)> = runs
        .into_iter()
        .map(|(name, mut c)| {
            c.current_dir(&dir)
                .stdout(Stdio::null())
                .stderr(Stdio::piped());
            (name, c.spawn().unwrap())
        })
        .collect();
    for (name, child) in children {
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert_eq!(err.lines().count(), 1, "{name}: {err}");
        assert!(
            err.contains("a FIFO that no process wrote to within 5 s"),
            "{name}: {err}"
        );
    }
    // Each waited the 5 s and not much more (the children ran side by side).
    let waited = started.elapsed();
    assert!(
        waited >= Duration::from_secs(5) && waited < Duration::from_secs(60),
        "{waited:?}"
    );
    assert_eq!(listing(&dir), ["c.toml", "s.csv", "w.csv"]);
}

/// `dynamics --states`: the CSV reader's convention (BOM, CRLF, `FILE:LINE:COLUMN`), and a
/// state whose forces overflow f64 is an error, not `inf` with exit 0 (issue 25 items 3, 21).
#[test]
fn states_files_for_dynamics() {
    let dir = scratch("states");
    let _cleanup_dir = Cleanup(vec![dir.clone()]);
    let header = "x_H,y_H,th_R1,th_R2,th_R3,th_L1,th_L2,th_L3,th_T,\
                  d_x_H,d_y_H,d_th_R1,d_th_R2,d_th_R3,d_th_L1,d_th_L2,d_th_L3,d_th_T";
    let state = |rate: &str| format!("0,0.9,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,{rate}");
    let dynamics = |f: &str| bin(&["dynamics", "--states", f, "--out", "m.csv"]);
    file(&dir, "good.csv", format!("{header}\n{}\n", state("1e150")));
    check(
        "finite",
        &dir,
        dynamics("good.csv"),
        Expect::Success,
        &["m.csv"],
    );
    let plain = fs::read(dir.join("m.csv")).unwrap();
    fs::remove_file(dir.join("m.csv")).unwrap();
    file(
        &dir,
        "dos.csv",
        format!("\u{feff}{header}\r\n{}\r\n", state("1e150")),
    );
    check(
        "BOM and CRLF",
        &dir,
        dynamics("dos.csv"),
        Expect::Success,
        &["m.csv"],
    );
    assert_eq!(fs::read(dir.join("m.csv")).unwrap(), plain);
    fs::remove_file(dir.join("m.csv")).unwrap();
    let cases: Vec<(&str, Vec<u8>, &[&str])> = vec![
        (
            "overflow",
            format!("{header}\n{}\n{}\n", state("1"), state("1.5e154")).into_bytes(),
            &["x.csv:3: h_", "beyond the range of f64", "d_th_T = 1.5e154"],
        ),
        (
            "not UTF-8",
            {
                let mut b = format!("{header}\n{}\n", state("1")).into_bytes();
                let n = b.len();
                b[n - 2] = 0xff;
                b
            },
            &["x.csv:2:18: not UTF-8"],
        ),
        (
            "not a number",
            format!("{header}\n{}\n", state("fast")).into_bytes(),
            &["x.csv:2:18: `fast` is not a finite number"],
        ),
        (
            "wrong header",
            format!("{}\n{}\n", header.replace("th_T,", "th_X,"), state("1")).into_bytes(),
            &["x.csv:1:9: the first line must be the header"],
        ),
    ];
    for (name, bytes, fragments) in cases {
        file(&dir, "x.csv", &bytes);
        // Nothing is left of the output: the temporary file is removed.
        check(
            name,
            &dir,
            dynamics("x.csv"),
            Expect::Error(2, fragments),
            &[],
        );
    }
}

/// Peak resident memory (VmHWM, kB) of a running process, from /proc.
fn peak_rss_kb(pid: u32) -> u64 {
    let status = fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmHWM in /proc/PID/status")
}

/// `dynamics --states` streams (issue 25 item 8: a 16 MiB file took 281 MB and 10 s before
/// the first line): 16 MiB of short lines through a FIFO, the output already flowing while
/// the input is still open, and the child's peak RSS, read from /proc while it waits for the
/// rest of its input, far below the file's size.
#[test]
fn dynamics_streams_its_states_in_bounded_memory() {
    let dir = scratch("states-big");
    let _cleanup_dir = Cleanup(vec![dir.clone()]);
    mkfifo(&dir.join("big.csv"));
    let mut child = bin(&["dynamics", "--states", "big.csv"])
        .current_dir(&dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let got = std::sync::Arc::new(std::sync::atomic::AtomicU64::new(0));
    let counter = got.clone();
    let reader = std::thread::spawn(move || {
        let mut buf = vec![0u8; 1 << 16];
        while let Ok(k @ 1..) = stdout.read(&mut buf) {
            counter.fetch_add(k as u64, Ordering::Relaxed);
        }
    });
    let mut w = fs::OpenOptions::new()
        .write(true)
        .open(dir.join("big.csv"))
        .unwrap();
    w.write_all(
        b"x_H,y_H,th_R1,th_R2,th_R3,th_L1,th_L2,th_L3,th_T,\
          d_x_H,d_y_H,d_th_R1,d_th_R2,d_th_R3,d_th_L1,d_th_L2,d_th_L3,d_th_T\n",
    )
    .unwrap();
    // 16 MiB: 1 MiB of states (27 000 rows, 14 MB of output), then short blank lines.
    let row = b"0,0.9,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,1\n";
    let rows = (1 << 20) / row.len();
    w.write_all(&row.repeat(rows)).unwrap();
    w.write_all(&b" \n".repeat((15 << 20) / 2)).unwrap();
    // All but the FIFO's buffer (64 kB) has been read: the child holds the rest of nothing.
    let peak = peak_rss_kb(child.id());
    // The rows' output (some 1.2 kB each) arrived before the input ended.
    let early = got.load(Ordering::Relaxed);
    drop(w);
    let status = child.wait().unwrap();
    reader.join().unwrap();
    let bytes = got.load(Ordering::Relaxed);
    assert!(status.success());
    // Every row's output line (300 bytes and more) came out, and all but the buffers on the
    // way (the writer's 64 kB, the pipe's 64 kB) before the input ended.
    assert!(bytes > rows as u64 * 300, "{bytes} bytes of output");
    assert!(
        bytes - early < 1 << 18,
        "{early} of {bytes} bytes before the end of the input"
    );
    // 20 MB: the binary with its buffers measured 7.5 MB here; the old reader held the 16 MiB
    // file (and then the whole output, 14 MB) above that, so 23.5 MB at the least.
    assert!(peak < 20_000, "peak RSS {peak} kB");
    eprintln!("dynamics of 16 MiB of states: peak RSS {peak} kB, {bytes} bytes out");
}
