//! `impactless sweep` (spec/05 §5.3, notes/README-sweep.md): the axes parsed and the grid
//! checked before anything is opened; the rows written to `--out` in place as they finish,
//! with SIGINT, SIGTERM and SIGHUP held so that a signal stops the run after a complete row
//! (the file keeps every complete row; `--resume` continues it) and then ends the process
//! as the signal would have; the heat maps of `--plot` drawn from the finished file.

use super::input::{load_config, InputOptions};
use super::output::cleanup::{holding_signals, signal_held};
use super::progress::{on_terminal, Bars};
use crate::config::{Param, Source, PARAMS};
use crate::failure::{BadInput, Failure};
use crate::sweep::{
    cells, columns, csv_header, csv_line, json_line, parse_axis, run_sweep, Grid, PointOptions,
};
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::OnceLock;

/// What `impactless sweep` is asked for.
#[derive(Clone, Debug)]
pub struct SweepRequest {
    /// The keys not varied: the file, `--steps`, `--dt`, `--max-rows`.
    pub input: InputOptions,
    /// The `--vary` texts, in order.
    pub vary: Vec<String>,
    /// The output file; standard output when `None`.
    pub out: Option<PathBuf>,
    /// JSON lines instead of CSV.
    pub json: bool,
    /// Continue `out`.
    pub resume: bool,
    /// The drift against BITS at every Nth point.
    pub drift: Option<(u32, u64)>,
    /// The torque limit of the feasible region, N·m.
    pub tau_max: Option<f64>,
    /// Heat maps into this directory.
    pub plot: Option<PathBuf>,
}

/// Where a varied key was set, for the messages of validation: `--vary gait.v0 0.3: …`.
pub fn vary_source(p: &'static Param) -> Source {
    static NAMES: OnceLock<Vec<String>> = OnceLock::new();
    let names = NAMES.get_or_init(|| {
        PARAMS
            .iter()
            .map(|q| format!("--vary {}.{}", q.section, q.key))
            .collect()
    });
    let i = PARAMS
        .iter()
        .position(|q| q.key == p.key)
        .expect("a key of the table");
    Source::Flag(names[i].as_str())
}

/// The grid of the `--vary` texts (each refusal worded with its flag).
pub fn grid_of(vary: &[String]) -> Result<Grid, BadInput> {
    let mut axes = Vec::new();
    let mut problems = Vec::new();
    for v in vary {
        match parse_axis(v) {
            Ok(a) => axes.push(a),
            Err(e) => problems.push(format!("--vary {v}: {e}")),
        }
    }
    if !problems.is_empty() {
        return Err(BadInput(problems.join("\n")));
    }
    Grid::new(axes).map_err(|e| BadInput(format!("--vary: {e}")))
}

/// The grid of a sweep over `vary` on `base` (README "impactless sweep", spec/05 §5.3): the
/// `--vary` axes and, when `gait.force_program` is neither varied nor set in the `--config`
/// file, every force program as a last axis — a sweep compares the programs unless told
/// which one to use.
pub fn sweep_grid(vary: &[String], base: &crate::config::Config) -> Result<Grid, BadInput> {
    let mut grid = grid_of(vary)?;
    let program = crate::config::param("force_program").expect("a key of the table");
    let varied = grid.axes.iter().any(|a| a.param.key == program.key);
    if !varied && *base.sources.get(program.key) == Source::Default {
        let crate::config::Slot::Choice(c) = program.slot else {
            unreachable!("force_program is a choice")
        };
        let all = c.names().collect::<Vec<_>>().join(",");
        let axis = parse_axis(&format!("{}.{}={all}", program.section, program.key))
            .expect("the table's own spellings");
        let mut axes = grid.axes;
        axes.push(axis);
        grid = Grid::new(axes).map_err(|e| BadInput(format!("--vary: {e}")))?;
    }
    Ok(grid)
}

/// Where the rows go: `--out FILE`; with `--plot DIR` and no `--out`, `DIR/sweep.csv` (the
/// maps are drawn from the file); standard output otherwise.
fn rows_file(request: &SweepRequest) -> Option<PathBuf> {
    request
        .out
        .clone()
        .or_else(|| request.plot.as_ref().map(|d| d.join(SWEEP_CSV)))
}

/// The rows' file in the `--plot` directory when no `--out` is given.
pub const SWEEP_CSV: &str = "sweep.csv";

/// The options of every point of `request`.
fn point_options(request: &SweepRequest) -> PointOptions {
    PointOptions {
        limit: request.input.row_limit(),
        tau_max: request.tau_max,
        drift_bits: request.drift.map(|d| d.0),
    }
}

/// Runs `impactless sweep`.
pub fn sweep(request: &SweepRequest) -> Result<ExitCode, Failure> {
    let base = load_config(&request.input)?;
    let grid = sweep_grid(&request.vary, &base)?;
    if request.plot.is_some() {
        map_axes(&grid)?;
    }
    let header = csv_header(&grid);
    let file = rows_file(request);
    if let (None, Some(dir)) = (&request.out, &request.plot) {
        std::fs::create_dir_all(dir).map_err(|e| {
            BadInput(format!(
                "cannot create the directory `{}`: {e}",
                dir.display()
            ))
        })?;
    }
    let (mut out, name, start) = open_output(request, file.as_deref(), &grid, &header)?;
    let keys: Vec<String> = grid.axes.iter().map(|a| a.name.clone()).collect();
    let names = columns(&keys);
    if !request.resume && !request.json {
        write_line(&mut out, &name, &format!("{header}\n"))?;
    }
    let options = point_options(request);
    let bars = Bars::new(on_terminal(), "");
    let every = request.drift.map(|d| d.1);
    // Signals are held: the run stops after the chunk in flight, every row it handed over
    // written whole, and the signal ends the process when the run returns.
    let result = holding_signals(|| {
        run_sweep(
            &base,
            &grid,
            start,
            &options,
            every,
            &vary_source,
            &bars,
            &signal_held,
            |row| {
                let c = cells(row);
                let line = if request.json {
                    json_line(&names, &c)
                } else {
                    csv_line(&c)
                };
                write_line(&mut out, &name, &line)
            },
        )
    })?;
    if result.is_err() {
        // Stopped without a signal (cannot happen from the command line): say so.
        return Err(BadInput("the sweep was stopped; --resume continues it".into()).into());
    }
    if let (Some(dir), Some(file)) = (&request.plot, &file) {
        sweep_maps(file, dir, &grid, &base)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Where the rows go.
enum Out {
    Stdout(std::io::Stdout),
    File(File),
}

fn write_line(out: &mut Out, name: &str, line: &str) -> Result<(), Failure> {
    let r = match out {
        Out::Stdout(s) => s.lock().write_all(line.as_bytes()),
        Out::File(f) => f.write_all(line.as_bytes()),
    };
    r.map_err(|e| BadInput(format!("cannot write {name}: {e}")).into())
}

/// Opens the output: standard output; `--out FILE` created (or emptied); with `--resume`
/// the existing FILE checked against this sweep and cut after its last complete row. Returns
/// the first point to compute.
fn open_output(
    request: &SweepRequest,
    file: Option<&Path>,
    grid: &Grid,
    header: &str,
) -> Result<(Out, String, u64), Failure> {
    let Some(path) = file else {
        return Ok((Out::Stdout(std::io::stdout()), "standard output".into(), 0));
    };
    let name = format!("`{}`", path.display());
    let cannot = |e: std::io::Error| BadInput(format!("cannot write {name}: {e}"));
    if !request.resume {
        let f = File::create(path).map_err(cannot)?;
        return Ok((Out::File(f), name, 0));
    }
    let mut f = OpenOptions::new()
        .read(true)
        .write(true)
        .open(path)
        .map_err(|e| BadInput(format!("--resume: cannot open {name}: {e}")))?;
    let mut text = Vec::new();
    f.read_to_end(&mut text)
        .map_err(|e| BadInput(format!("--resume: cannot read {name}: {e}")))?;
    let (keep, rows) = check_resumed(&text, grid, header).map_err(|why| {
        BadInput(format!(
            "--resume: {name} is not this sweep's: {why}; remove it, or run without --resume \
             to start again"
        ))
    })?;
    f.set_len(keep as u64).map_err(cannot)?;
    f.seek(SeekFrom::End(0)).map_err(cannot)?;
    Ok((Out::File(f), name, rows))
}

/// The bytes of `text` to keep (the header and the complete rows) and how many rows they
/// hold; refused unless the header is `header` and every row's point and values are the
/// grid's.
fn check_resumed(text: &[u8], grid: &Grid, header: &str) -> Result<(usize, u64), String> {
    // Complete lines only: a row cut by the end of the file is dropped.
    let keep = text.iter().rposition(|b| *b == b'\n').map_or(0, |i| i + 1);
    if keep == 0 {
        return if text.is_empty() {
            Err("it is empty".into())
        } else {
            Err("it has no complete header line".into())
        };
    }
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(&text[..keep]);
    let got = reader
        .headers()
        .map_err(|e| format!("its header cannot be read ({e})"))?
        .iter()
        .collect::<Vec<_>>()
        .join(",");
    if got != header {
        return Err(format!(
            "its header is `{}`, this sweep's `{}`",
            short(&got),
            short(header)
        ));
    }
    let mut rows = 0u64;
    for record in reader.records() {
        let r = record.map_err(|e| format!("row {} cannot be read ({e})", rows + 1))?;
        if rows >= grid.len() {
            return Err(format!("it has more rows than the {} points", grid.len()));
        }
        let texts = grid.texts(rows);
        let point = rows.to_string();
        let same = r.get(0) == Some(point.as_str())
            && texts
                .iter()
                .enumerate()
                .all(|(k, t)| r.get(k + 1) == Some(t.as_str()));
        if !same {
            return Err(format!(
                "row {} is point {} with {}, this sweep's point {rows} has {}",
                rows + 1,
                r.get(0).unwrap_or(""),
                (1..=texts.len())
                    .map(|k| r.get(k).unwrap_or(""))
                    .collect::<Vec<_>>()
                    .join(", "),
                texts.join(", ")
            ));
        }
        rows += 1;
    }
    Ok((keep, rows))
}

fn short(s: &str) -> String {
    if s.chars().count() > 80 {
        format!("{}…", s.chars().take(80).collect::<String>())
    } else {
        s.to_string()
    }
}

/// The rows of a finished sweep file (for the maps), as (header, records).
pub fn read_rows(file: &Path) -> Result<(Vec<String>, Vec<Vec<String>>), BadInput> {
    let mut reader = csv::Reader::from_path(file)
        .map_err(|e| BadInput(format!("cannot read `{}`: {e}", file.display())))?;
    let header = reader
        .headers()
        .map_err(|e| BadInput(format!("cannot read `{}`: {e}", file.display())))?
        .iter()
        .map(str::to_string)
        .collect();
    let mut rows = Vec::new();
    for r in reader.records() {
        let r = r.map_err(|e| BadInput(format!("cannot read `{}`: {e}", file.display())))?;
        rows.push(r.iter().map(str::to_string).collect());
    }
    Ok((header, rows))
}

/// The points of a sweep over the `--vary` texts on `input` ([`sweep_grid`]: both force
/// programs unless varied or set in the file), each as its (`section.key`, value text) pairs:
/// what the Python package maps over a cluster ([`point_of`] computes one).
pub fn grid_points(
    vary: &[String],
    input: &InputOptions,
) -> Result<Vec<Vec<(String, String)>>, Failure> {
    let grid = sweep_grid(vary, &load_config(input)?)?;
    Ok((0..grid.len())
        .map(|i| {
            grid.axes
                .iter()
                .map(|a| a.name.clone())
                .zip(grid.texts(i))
                .collect()
        })
        .collect())
}

/// The CSV header of a sweep over `vary` on `input` (without newline).
pub fn header_of(vary: &[String], input: &InputOptions) -> Result<String, Failure> {
    Ok(csv_header(&sweep_grid(vary, &load_config(input)?)?))
}

/// The row of one point, `overrides` ((`section.key`, value text) in column order) on the
/// resolved `input`, as point `point` of a sweep with `tau_max` and the drift against
/// `drift_bits` (`None`: none): the columns and the cells, exactly the CLI's row.
pub fn point_of(
    input: &InputOptions,
    overrides: &[(String, String)],
    point: u64,
    tau_max: Option<f64>,
    drift_bits: Option<u32>,
) -> Result<(Vec<crate::sweep::Column>, Vec<crate::sweep::Cell>), BadInput> {
    let base = load_config(input)?;
    let mut assignments = Vec::new();
    for (name, text) in overrides {
        let (p, v) = crate::sweep::parse_value(name, text).map_err(|e| BadInput(e.to_string()))?;
        if assignments
            .iter()
            .any(|(q, _, _): &(&Param, _, _)| q.key == p.key)
        {
            return Err(BadInput(format!("{name} is given twice")));
        }
        let text = crate::sweep::value_text(p, &v);
        assignments.push((p, v, text));
    }
    let options = PointOptions {
        limit: input.row_limit(),
        tau_max,
        drift_bits,
    };
    let row = crate::sweep::sweep_point(
        &base,
        &assignments,
        &vary_source,
        point,
        &options,
        drift_bits.is_some(),
    );
    let keys: Vec<String> = overrides.iter().map(|(k, _)| k.clone()).collect();
    Ok((columns(&keys), cells(&row)))
}

/// The figures mapped by `--plot`: file stem, column (`max_abs_tau`: the largest of the six
/// joints' columns), title.
const MAPPED: [(&str, &str, &str); 12] = [
    (
        "max_abs_tau",
        "max_abs_tau",
        "largest |tau| of any joint, N m",
    ),
    ("work", "work_positive", "positive mechanical work, J"),
    (
        "cost_of_transport",
        "cost_of_transport",
        "cost of transport",
    ),
    ("min_fy", "min_Fy", "smallest F_y of a loaded foot, N"),
    (
        "friction",
        "max_friction",
        "largest friction ratio |F_x|/F_y",
    ),
    (
        "cop_off",
        "cop_off_total",
        "time with a CoP off its foot, s",
    ),
    (
        "cop_off_steady",
        "cop_off_steady",
        "time with a CoP off its foot in the steady steps, s",
    ),
    (
        "heel_needed",
        "heel_needed",
        "heel the whole walk's CoPs need, m",
    ),
    (
        "toe_needed",
        "toe_needed",
        "toe the whole walk's CoPs need, m",
    ),
    (
        "heel_needed_steady",
        "heel_needed_steady",
        "heel the steady steps' CoPs need, m",
    ),
    (
        "toe_needed_steady",
        "toe_needed_steady",
        "toe the steady steps' CoPs need, m",
    ),
    (
        "kappa",
        "kappa_CcMinvCcT",
        "worst kappa_1 of C_c M^-1 C_c^T (Eq. 6)",
    ),
];

/// At most this many sets of maps (one per combination of the keys not on the axes).
const MAX_MAP_SETS: usize = 16;

/// The axes of the maps: the first two varied numeric keys with at least two values each.
fn map_axes(grid: &Grid) -> Result<(usize, usize), BadInput> {
    use crate::config::KeyKind;
    let numeric: Vec<usize> = (0..grid.axes.len())
        .filter(|&k| {
            let a = &grid.axes[k];
            a.count() >= 2
                && matches!(
                    a.param.kind(),
                    KeyKind::Number | KeyKind::Derived | KeyKind::OptionalNumber | KeyKind::Integer
                )
        })
        .take(2)
        .collect();
    match numeric[..] {
        [kx, ky] => Ok((kx, ky)),
        _ => Err(BadInput(
            "--plot needs two varied numeric keys (each with at least two values)".into(),
        )),
    }
}

/// The heat maps of the finished sweep `file` over `grid` into `dir` (README "impactless
/// sweep", `--plot`): the first two numeric keys are x and y, every combination of the other
/// keys (e.g. each force program) a set of files `<values>_<figure>.svg`.
pub fn sweep_maps(
    file: &Path,
    dir: &Path,
    grid: &Grid,
    base: &crate::config::Config,
) -> Result<Vec<String>, Failure> {
    use crate::figures::sweep_map::{sweep_map, SweepMap};
    let (kx, ky) = map_axes(grid)?;
    let others: Vec<usize> = (0..grid.axes.len())
        .filter(|k| *k != kx && *k != ky)
        .collect();
    let (header, rows) = read_rows(file)?;
    let at = |name: &str| header.iter().position(|h| h == name);
    let num = |text: &str| -> Option<f64> { text.parse::<f64>().ok() };
    let axis_values = |k: usize| -> Vec<f64> {
        (0..grid.axes[k].count())
            .map(|i| {
                let v = grid.axes[k].value(i);
                match v {
                    crate::sweep::Value::Number(d) => d.to_f64(),
                    crate::sweep::Value::Whole(n) => f64::from(n),
                    crate::sweep::Value::Choice(c) => c as f64,
                }
            })
            .collect()
    };
    let (xs, ys) = (axis_values(kx), axis_values(ky));
    // The sets: each combination of the other keys' texts, in point order.
    let mut sets: Vec<Vec<String>> = Vec::new();
    for r in &rows {
        let key: Vec<String> = others.iter().map(|k| r[k + 1].clone()).collect();
        if !sets.contains(&key) {
            sets.push(key);
        }
    }
    if sets.len() > MAX_MAP_SETS {
        return Err(BadInput(format!(
            "--plot: the keys not on the axes give {} sets of maps, over the limit of \
             {MAX_MAP_SETS}; vary fewer keys",
            sets.len()
        ))
        .into());
    }
    let feasible_col = at("feasible").expect("a sweep column");
    let steady_col = at("feasible_steady").expect("a sweep column");
    let ground_col = at("feasible_ground").expect("a sweep column");
    let sole = |side: &Option<crate::scalar::Decimal>, default: &str| {
        side.as_ref()
            .map_or_else(|| default.to_string(), |d| d.text().to_string())
    };
    let foot = format!(
        "the CoP on the foot\n(heel {}, toe {} m)",
        sole(&base.foot.heel, crate::model::DEFAULT_SOLE.0),
        sole(&base.foot.toe, crate::model::DEFAULT_SOLE.1)
    );
    let limits = "F_y >= 0, friction <= mu,\n|tau| <= --tau-max";
    let regions = [
        format!("the whole walk feasible:\n{limits},\n{foot}"),
        "the steady steps feasible (all\nbut the start from rest and\nthe stop step): the same"
            .to_string(),
        format!("the whole walk:\n{limits}\n(the CoP not judged)"),
    ];
    let value_of = |r: &Vec<String>, col: &str| -> Option<f64> {
        if col == "max_abs_tau" {
            let js = ["R1", "R2", "R3", "L1", "L2", "L3"];
            js.iter()
                .map(|j| at(&format!("max_abs_tau_{j}")).and_then(|c| num(&r[c])))
                .try_fold(0.0f64, |m, v| v.map(|v| m.max(v)))
        } else {
            at(col).and_then(|c| num(&r[c]))
        }
    };
    let mut names = Vec::new();
    let mut svgs = Vec::new();
    let marker = [kx, ky].map(|k| grid.axes[k].param.effective(base).map(|d| d.to_f64()));
    for set in &sets {
        let in_set: Vec<&Vec<String>> = rows
            .iter()
            .filter(|r| others.iter().zip(set).all(|(k, t)| &r[k + 1] == t))
            .collect();
        let prefix: String = others
            .iter()
            .zip(set)
            .map(|(k, t)| format!("{}={t}", grid.axes[*k].name))
            .collect::<Vec<_>>()
            .join(", ");
        let stem: String = set
            .iter()
            .map(|t| {
                t.replace(
                    |c: char| !c.is_ascii_alphanumeric() && c != '.' && c != '-',
                    "_",
                )
            })
            .map(|t| format!("{t}_"))
            .collect();
        for (file_stem, col, title) in MAPPED {
            let mut cells = vec![(None, [false; 3]); xs.len() * ys.len()];
            for r in &in_set {
                let point: u64 = r[0].parse().unwrap_or(0);
                let values = grid.point(point);
                let index = |k: usize| -> usize {
                    (0..grid.axes[k].count())
                        .position(|i| grid.axes[k].value(i) == values[k])
                        .unwrap_or(0)
                };
                let (i, j) = (index(kx), index(ky));
                let flags = [feasible_col, steady_col, ground_col].map(|c| r[c] == "true");
                cells[j * xs.len() + i] = (value_of(r, col), flags);
            }
            let map = SweepMap {
                title: if prefix.is_empty() {
                    title.to_string()
                } else {
                    format!("{title} ({prefix})")
                },
                x_name: grid.axes[kx].name.clone(),
                xs: xs.clone(),
                y_name: grid.axes[ky].name.clone(),
                ys: ys.clone(),
                cells,
                regions: regions.clone(),
                marker: match marker {
                    [Some(x), Some(y)] => Some((x, y)),
                    _ => None,
                },
            };
            svgs.push(sweep_map(&map)?);
            names.push(format!("{stem}{file_stem}.svg"));
        }
    }
    // The set's names live as long as the process (a few dozen, once).
    let static_names: Vec<&'static str> = names
        .iter()
        .map(|n| &*Box::leak(n.clone().into_boxed_str()))
        .collect();
    let mut set = super::output::FileSet::open(dir, &static_names)?;
    for (n, svg) in static_names.iter().zip(&svgs) {
        set.write(n, svg.as_bytes())?;
    }
    set.commit()?;
    Ok(names)
}
