//! The shared layout of the time plots: stacked panels over one time axis, double-support
//! phases shaded, each phase labelled with its name and standing leg, the legend in a column
//! to the right of the plots (never on the data).

use super::FigureError;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Colour of the right leg in every figure.
pub const COLOR_R: RGBColor = RGBColor(214, 39, 40);
/// Colour of the left leg in every figure.
pub const COLOR_L: RGBColor = RGBColor(31, 119, 180);

/// Series with at most this many points are events (one per touchdown): drawn with markers.
const MARKED_POINTS: usize = 40;

/// Width of the legend column, px.
const LEGEND_W: u32 = 250;

/// One phase of the walk on the time axis.
pub struct PhaseBand {
    pub start: f64,
    pub end: f64,
    /// e.g. `DS1 R`: the phase and its standing leg.
    pub label: String,
    pub double: bool,
}

/// The walk's time axis: its phases, in order.
pub struct TimeAxis {
    pub phases: Vec<PhaseBand>,
}

/// A data series: NaN values are gaps (e.g. a foot that is not loaded).
pub struct Series {
    pub label: String,
    pub color: RGBColor,
    pub points: Vec<(f64, f64)>,
}

/// One panel: a title, the quantity and unit of its y axis, its series.
pub struct Panel {
    pub title: String,
    pub y_desc: String,
    pub series: Vec<Series>,
    pub log: bool,
    /// A fixed y range (values outside are clipped by the caller, which says so in the title);
    /// `None`: the data's own range.
    pub range: Option<(f64, f64)>,
}

/// (min, max) of finite values; (0, 1) for none.
pub fn min_max(v: &[f64]) -> (f64, f64) {
    let finite = v.iter().copied().filter(|x| x.is_finite());
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    if lo > hi {
        (0.0, 1.0)
    } else {
        (lo, hi)
    }
}

/// A tick value as a reader writes it: at most 6 decimals, no trailing zeros, no "-0".
fn tick(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

/// The y range of a panel: the data's min and max with 6 % margins (a flat series gets ±1).
fn y_range(panel: &Panel) -> (f64, f64) {
    let all: Vec<f64> = panel
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .collect();
    let (lo, hi) = min_max(&all);
    if hi - lo <= 0.0 {
        return (lo - 1.0, hi + 1.0);
    }
    let pad = 0.06 * (hi - lo);
    (lo - pad, hi + pad)
}

/// Splits a series at its NaN gaps into drawable runs.
fn runs(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut out = vec![Vec::new()];
    for p in points {
        if p.1.is_finite() {
            out.last_mut().expect("non-empty").push(*p);
        } else if !out.last().expect("non-empty").is_empty() {
            out.push(Vec::new());
        }
    }
    out.retain(|r| !r.is_empty());
    out
}

/// Panels stacked over one time axis, each with the data's own y range.
pub fn time_figure(
    axis: &TimeAxis,
    panels: &[Panel],
    width: u32,
    height: u32,
) -> Result<String, FigureError> {
    time_figure_with_range(axis, panels, width, height, None)
}

/// As [`time_figure`], with a fixed y range for every panel (values outside are clipped by the
/// caller, which says so in the title).
pub fn time_figure_with_range(
    axis: &TimeAxis,
    panels: &[Panel],
    width: u32,
    height: u32,
    range: Option<(f64, f64)>,
) -> Result<String, FigureError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        let e = |e: DrawingAreaErrorKind<_>| FigureError(format!("{e:?}"));
        root.fill(&WHITE).map_err(e)?;
        let (plots, legend) = root.split_horizontally(width - LEGEND_W);
        let areas = plots.split_evenly((panels.len(), 1));
        for (area, panel) in areas.iter().zip(panels) {
            draw_panel(area, axis, panel, range).map_err(e)?;
        }
        draw_legend(&legend, panels).map_err(e)?;
        root.present().map_err(e)?;
    }
    Ok(svg)
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    axis: &TimeAxis,
    panel: &Panel,
    range: Option<(f64, f64)>,
) -> DrawResult<DB> {
    let t0 = axis.phases.first().map_or(0.0, |p| p.start);
    let t1 = axis.phases.last().map_or(1.0, |p| p.end);
    let (y0, y1) = panel.range.or(range).unwrap_or_else(|| y_range(panel));
    let mut builder = ChartBuilder::on(area);
    builder
        .caption(&panel.title, ("sans-serif", 18))
        .margin(10)
        .margin_top(6)
        .x_label_area_size(45)
        .y_label_area_size(80);
    if panel.log {
        let mut chart = builder.build_cartesian_2d(t0..t1, (y0..y1).log_scale())?;
        chart
            .configure_mesh()
            .x_desc("time t (s)")
            .y_desc(&panel.y_desc)
            .y_labels(16)
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 15))
            .light_line_style(WHITE)
            .draw()?;
        shade(&mut chart, axis, y0, y1)?;
        for s in &panel.series {
            for run in runs(&s.points) {
                chart.draw_series(LineSeries::new(run.clone(), s.color.stroke_width(2)))?;
                // A series of a few events (a point per touchdown) shows its points.
                if s.points.len() <= MARKED_POINTS {
                    chart.draw_series(
                        run.into_iter().map(|p| Circle::new(p, 4, s.color.filled())),
                    )?;
                }
            }
        }
    } else {
        let mut chart = builder.build_cartesian_2d(t0..t1, y0..y1)?;
        chart
            .configure_mesh()
            .x_desc("time t (s)")
            .y_desc(&panel.y_desc)
            .y_label_formatter(&|v| tick(*v))
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 15))
            .light_line_style(WHITE)
            .draw()?;
        shade(&mut chart, axis, y0, y1)?;
        if y0 < 0.0 && y1 > 0.0 {
            chart.draw_series(LineSeries::new(
                vec![(t0, 0.0), (t1, 0.0)],
                BLACK.mix(0.4).stroke_width(1),
            ))?;
        }
        for s in &panel.series {
            for run in runs(&s.points) {
                chart.draw_series(LineSeries::new(run, s.color.stroke_width(2)))?;
            }
        }
    }
    Ok(())
}

/// Shades the double-support phases and writes every phase's label at the top of the panel.
fn shade<DB: DrawingBackend, X, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    axis: &TimeAxis,
    y0: f64,
    y1: f64,
) -> DrawResult<DB>
where
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
{
    for p in &axis.phases {
        if p.double {
            chart.draw_series(std::iter::once(Rectangle::new(
                [(p.start, y0), (p.end, y1)],
                RGBColor(225, 225, 225).filled(),
            )))?;
        }
        let grey = BLACK.mix(0.75);
        let style = TextStyle::from(("sans-serif", 13).into_font())
            .color(&grey)
            .pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Top,
            ));
        chart.draw_series(std::iter::once(
            EmptyElement::at(((p.start + p.end) / 2.0, y1))
                + Text::new(p.label.clone(), (0, 3), style),
        ))?;
    }
    Ok(())
}

fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panels: &[Panel],
) -> DrawResult<DB> {
    let mut y = 40;
    let mut shown: Vec<(&str, RGBColor)> = Vec::new();
    for (i, panel) in panels.iter().enumerate() {
        if i > 0
            && panel
                .series
                .iter()
                .any(|s| !shown.contains(&(s.label.as_str(), s.color)))
        {
            y += 10;
        }
        for s in &panel.series {
            // Panels that repeat a series (same label and colour) share its legend entry.
            if shown.contains(&(s.label.as_str(), s.color)) {
                continue;
            }
            shown.push((&s.label, s.color));
            area.draw(&PathElement::new(
                vec![(8, y), (38, y)],
                s.color.stroke_width(3),
            ))?;
            area.draw(&Text::new(
                s.label.clone(),
                (46, y - 7),
                ("sans-serif", 15).into_font(),
            ))?;
            y += 24;
        }
    }
    area.draw(&Rectangle::new(
        [(8, y + 4), (38, y + 18)],
        RGBColor(225, 225, 225).filled(),
    ))?;
    area.draw(&Text::new(
        "double support".to_string(),
        (46, y + 4),
        ("sans-serif", 15).into_font(),
    ))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn ticks_print_as_a_reader_writes_them() {
        assert_eq!(super::tick(0.09999999999999999), "0.1");
        assert_eq!(super::tick(-0.0), "0");
        assert_eq!(super::tick(-1e-12), "0");
        assert_eq!(super::tick(350.0), "350");
        assert_eq!(super::tick(-0.25), "-0.25");
    }
}
