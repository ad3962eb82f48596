//! The heat map of one figure of a sweep over two keys (spec/05 §5.3): one cell per point,
//! coloured by the figure's value, refused points grey, the feasible region's border drawn
//! around its cells and the configured gait marked. It draws the values it is given (the
//! sweep's rows) and computes nothing.

use super::FigureError;
use plotters::prelude::*;

/// What a map shows: a grid of `xs.len()` × `ys.len()` cells (x varying fastest in `cells`).
pub struct SweepMap {
    /// The title (figure, unit, the other keys' values).
    pub title: String,
    /// The x key and its values (increasing).
    pub x_name: String,
    /// The x values.
    pub xs: Vec<f64>,
    /// The y key.
    pub y_name: String,
    /// The y values (increasing).
    pub ys: Vec<f64>,
    /// Per cell (index y·nx + x): the value (`None`: refused by validation, or no value), and
    /// whether the point is in each of the [`REGIONS`] (white, magenta, black outline).
    pub cells: Vec<(Option<f64>, [bool; 3])>,
    /// What each outline encloses, for the legend, in the order of [`REGIONS`].
    pub regions: [String; 3],
    /// The configured gait (x, y), marked when inside the map.
    pub marker: Option<(f64, f64)>,
}

/// The outlines, drawn in this order (the widest first, so that coinciding borders all
/// show): their legend name, colour and width.
pub const REGIONS: [(&str, RGBColor, u32); 3] = [
    ("white border:", WHITE, 7),
    ("magenta border:", RGBColor(230, 0, 200), 4),
    ("black border:", BLACK, 2),
];

/// A colour of the viridis-like scale for u in [0, 1].
fn scale(u: f64) -> RGBColor {
    const STOPS: [(f64, (f64, f64, f64)); 5] = [
        (0.0, (68.0, 1.0, 84.0)),
        (0.25, (59.0, 82.0, 139.0)),
        (0.5, (33.0, 145.0, 140.0)),
        (0.75, (94.0, 201.0, 98.0)),
        (1.0, (253.0, 231.0, 37.0)),
    ];
    let u = u.clamp(0.0, 1.0);
    let k = STOPS
        .windows(2)
        .position(|w| u <= w[1].0)
        .unwrap_or(STOPS.len() - 2);
    let ((u0, a), (u1, b)) = (STOPS[k], STOPS[k + 1]);
    let f = (u - u0) / (u1 - u0);
    let mix = |p: f64, q: f64| (p + f * (q - p)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The edges of cell (i, j) of a grid with cell bounds `bx`, `by`.
fn bounds(v: &[f64], i: usize) -> (f64, f64) {
    let n = v.len();
    if n == 1 {
        return (v[0] - 0.5, v[0] + 0.5);
    }
    let lo = if i == 0 {
        v[0] - 0.5 * (v[1] - v[0])
    } else {
        0.5 * (v[i - 1] + v[i])
    };
    let hi = if i + 1 == n {
        v[n - 1] + 0.5 * (v[n - 1] - v[n - 2])
    } else {
        0.5 * (v[i] + v[i + 1])
    };
    (lo, hi)
}

/// The SVG of `map`.
pub fn sweep_map(map: &SweepMap) -> Result<String, FigureError> {
    let (nx, ny) = (map.xs.len(), map.ys.len());
    if nx == 0 || ny == 0 || map.cells.len() != nx * ny {
        return Err(FigureError("a map needs one cell per point".into()));
    }
    let mut values: Vec<f64> = map
        .cells
        .iter()
        .filter_map(|c| c.0)
        .filter(|v| v.is_finite())
        .collect();
    values.sort_by(f64::total_cmp);
    // The scale ends at the 95th percentile: one point near a singular gait does not wash out
    // the rest (cells above it take the top colour; the label says so).
    let (lo, hi) = match (
        values.first(),
        values.get((values.len().max(1) - 1) * 95 / 100),
    ) {
        (Some(a), Some(b)) => (*a, *b),
        _ => (0.0, 1.0),
    };
    let clipped = values.last().is_some_and(|m| *m > hi);
    let span = if hi > lo { hi - lo } else { 1.0 };
    let (x0, x1) = (bounds(&map.xs, 0).0, bounds(&map.xs, nx - 1).1);
    let (y0, y1) = (bounds(&map.ys, 0).0, bounds(&map.ys, ny - 1).1);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (920, 800)).into_drawing_area();
        let e = |e: DrawingAreaErrorKind<_>| FigureError(format!("{e:?}"));
        root.fill(&WHITE).map_err(e)?;
        let (plot, bar) = root.split_horizontally(680);
        let mut chart = ChartBuilder::on(&plot)
            .caption(&map.title, ("sans-serif", 17))
            .margin(12)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(&map.x_name)
            .y_desc(&map.y_name)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 15))
            .draw()
            .map_err(e)?;
        let cell = |i: usize, j: usize| map.cells[j * nx + i];
        let rect = |i: usize, j: usize| {
            let (a, b) = bounds(&map.xs, i);
            let (c, d) = bounds(&map.ys, j);
            [(a, c), (b, d)]
        };
        chart
            .draw_series(
                (0..ny)
                    .flat_map(|j| (0..nx).map(move |i| (i, j)))
                    .map(|(i, j)| {
                        let color = match cell(i, j).0 {
                            Some(v) => scale((v - lo) / span),
                            None => RGBColor(200, 200, 200),
                        };
                        Rectangle::new(rect(i, j), color.filled())
                    }),
            )
            .map_err(e)?;
        // The regions' borders: every cell edge between a cell inside and one outside (or
        // the map's edge), the widest first so that all show where they coincide.
        for (which, (_, colour, width)) in REGIONS.iter().enumerate() {
            let flag = |i: usize, j: usize| cell(i, j).1[which];
            let inside = |i: isize, j: isize| -> bool {
                i >= 0
                    && j >= 0
                    && (i as usize) < nx
                    && (j as usize) < ny
                    && flag(i as usize, j as usize)
            };
            let mut edges = Vec::new();
            for j in 0..ny {
                for i in 0..nx {
                    if !flag(i, j) {
                        continue;
                    }
                    let [(a, c), (b, d)] = rect(i, j);
                    let (ii, jj) = (i as isize, j as isize);
                    if !inside(ii - 1, jj) {
                        edges.push(vec![(a, c), (a, d)]);
                    }
                    if !inside(ii + 1, jj) {
                        edges.push(vec![(b, c), (b, d)]);
                    }
                    if !inside(ii, jj - 1) {
                        edges.push(vec![(a, c), (b, c)]);
                    }
                    if !inside(ii, jj + 1) {
                        edges.push(vec![(a, d), (b, d)]);
                    }
                }
            }
            for edge in edges {
                chart
                    .draw_series(LineSeries::new(edge, colour.stroke_width(*width)))
                    .map_err(e)?;
            }
        }
        if let Some((x, y)) = map
            .marker
            .filter(|(x, y)| (x0..=x1).contains(x) && (y0..=y1).contains(y))
        {
            chart
                .draw_series([Cross::new((x, y), 9, RED.stroke_width(3))])
                .map_err(e)?;
        }
        // The colour bar, its labels, the legend.
        let steps = 60;
        let (bw, bh) = (30i32, 420i32);
        for k in 0..steps {
            let u = 1.0 - k as f64 / steps as f64;
            let top = 60 + k * bh / steps;
            bar.draw(&Rectangle::new(
                [(10, top), (10 + bw, top + bh / steps + 1)],
                scale(u).filled(),
            ))
            .map_err(e)?;
        }
        let label = |v: f64| format!("{v:.4}");
        let style = ("sans-serif", 13).into_font();
        let top = if clipped {
            format!(">= {}", label(hi))
        } else {
            label(hi)
        };
        bar.draw(&Text::new(top, (45, 55), style.clone()))
            .map_err(e)?;
        bar.draw(&Text::new(label(lo), (45, 60 + bh - 10), style.clone()))
            .map_err(e)?;
        bar.draw(&Rectangle::new(
            [(10, 500), (40, 515)],
            RGBColor(200, 200, 200).filled(),
        ))
        .map_err(e)?;
        bar.draw(&Text::new("refused", (45, 502), style.clone()))
            .map_err(e)?;
        let mut y = 530;
        let any = |k: usize| map.cells.iter().any(|c| c.1[k]);
        for (k, ((head, _, _), text)) in REGIONS.iter().zip(&map.regions).enumerate() {
            let head = if any(k) {
                head.to_string()
            } else {
                format!("{head} (no point)")
            };
            bar.draw(&Text::new(head, (5, y), style.clone()))
                .map_err(e)?;
            for line in text.split('\n') {
                y += 15;
                bar.draw(&Text::new(line.to_string(), (5, y), style.clone()))
                    .map_err(e)?;
            }
            y += 20;
        }
        bar.draw(&Text::new("red x: configured gait", (5, y), style.clone()))
            .map_err(e)?;
        root.present().map_err(e)?;
    }
    Ok(svg)
}
