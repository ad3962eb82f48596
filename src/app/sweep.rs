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
    let grid = grid_of(&request.vary)?;
    let header = csv_header(&grid);
    let (mut out, name, start) = open_output(request, &grid, &header)?;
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
    grid: &Grid,
    header: &str,
) -> Result<(Out, String, u64), Failure> {
    let Some(path) = &request.out else {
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

/// The points of the `--vary` texts, each as its (`section.key`, value text) pairs: what the
/// Python package maps over a cluster ([`point_of`] computes one).
pub fn grid_points(vary: &[String]) -> Result<Vec<Vec<(String, String)>>, BadInput> {
    let grid = grid_of(vary)?;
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

/// The CSV header of a sweep over `vary` (without newline).
pub fn header_of(vary: &[String]) -> Result<String, BadInput> {
    Ok(csv_header(&grid_of(vary)?))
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
