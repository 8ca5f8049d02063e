//! SVG line plots of time series and frequency responses (plotters, SVG backend: no system
//! fonts needed, so it works headless).

use plotters::prelude::*;
use std::path::Path;

/// One curve: legend label, x values, y values.
pub struct Series<'a> {
    /// Legend text.
    pub label: String,
    /// Abscissae.
    pub x: &'a [f64],
    /// Ordinates.
    pub y: &'a [f64],
    /// Drawn thick and black so that it stands out (the like-for-like baseline).
    pub highlight: bool,
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
    RGBColor(127, 127, 127),
];

fn bounds(series: &[Series], log_x: bool) -> ((f64, f64), (f64, f64)) {
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for (a, b) in s.x.iter().zip(s.y) {
            if !a.is_finite() || !b.is_finite() || (log_x && *a <= 0.0) {
                continue;
            }
            x = (x.0.min(*a), x.1.max(*a));
            y = (y.0.min(*b), y.1.max(*b));
        }
    }
    if y.1.partial_cmp(&y.0) != Some(std::cmp::Ordering::Greater) {
        y = (y.0 - 1.0, y.0 + 1.0);
    }
    let pad = 0.05 * (y.1 - y.0);
    (x, (y.0 - pad, y.1 + pad))
}

/// A tick label without the rounding noise of the tick's position (0.15, not 0.15000000000000002).
fn tick(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

/// Tick positions of a log axis from 0.1 to 1000 Hz at 1, 2, 5 per decade.
const LOG_TICKS: [f64; 13] = [
    0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0,
];

/// Draws `series` into an SVG at `path`; `log_x` puts the abscissa on a log scale (ticks
/// labelled at 1, 2, 5 per decade). The legend sits in a column right of the chart, so it never
/// covers a curve.
pub fn line_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    log_x: bool,
) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::new(path, (1000, 540)).into_drawing_area();
    root.fill(&WHITE)?;
    let (chart_area, legend_area) = root.split_horizontally(840);
    let ((x0, x1), (y0, y1)) = bounds(series, log_x);
    let mut builder = ChartBuilder::on(&chart_area);
    builder
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(72);
    let style = |i: usize, s: &Series| {
        if s.highlight {
            BLACK.stroke_width(4)
        } else {
            PALETTE[i % PALETTE.len()].stroke_width(2)
        }
    };
    macro_rules! draw {
        ($chart:expr, $fmt:expr) => {{
            let mut chart = $chart;
            chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(y_label)
                .x_label_formatter($fmt)
                .label_style(("sans-serif", 14))
                .draw()?;
            // The highlighted curve last, on top.
            let mut order: Vec<usize> = (0..series.len()).collect();
            order.sort_by_key(|i| series[*i].highlight);
            for i in order {
                let s = &series[i];
                let pts =
                    s.x.iter()
                        .zip(s.y)
                        .filter(|(a, b)| a.is_finite() && b.is_finite() && (!log_x || **a > 0.0))
                        .map(|(a, b)| (*a, *b));
                chart.draw_series(LineSeries::new(pts, style(i, s)))?;
            }
        }};
    }
    if log_x {
        let ticks: Vec<f64> = LOG_TICKS
            .iter()
            .copied()
            .filter(|t| *t >= x0 * (1.0 - 1e-9) && *t <= x1 * (1.0 + 1e-9))
            .collect();
        draw!(
            builder.build_cartesian_2d((x0..x1).log_scale().with_key_points(ticks), y0..y1)?,
            &|v: &f64| format!("{v}")
        );
    } else {
        draw!(
            builder.build_cartesian_2d(x0..x1, y0..y1)?,
            &|v: &f64| tick(*v)
        );
    }
    // Legend column.
    let font = ("sans-serif", 14).into_font();
    for (i, s) in series.iter().enumerate() {
        let y = 60 + 24 * i as i32;
        legend_area.draw(&PathElement::new(vec![(6, y), (34, y)], style(i, s)))?;
        legend_area.draw(&Text::new(s.label.clone(), (40, y - 8), font.clone()))?;
    }
    root.present()?;
    Ok(())
}

/// One marker of a scatter panel.
pub struct ScatterPoint {
    /// Abscissa.
    pub x: f64,
    /// Ordinate.
    pub y: f64,
    /// Half-length of the horizontal error bar (0: none).
    pub x_spread: f64,
    /// Half-length of the vertical error bar (0: none).
    pub y_spread: f64,
    /// Marker size in [0, 1] (drawn with an area from small to large).
    pub size: f64,
    /// Index into the plot's groups (colour, shape and legend entry).
    pub group: usize,
}

/// One panel of [`scatter_panels`]: its title, its points and the indices of the points on its
/// front (joined by a line in increasing x).
pub struct ScatterPanel {
    /// Panel title.
    pub title: String,
    /// Markers.
    pub points: Vec<ScatterPoint>,
    /// Indices into `points` joined by a dashed grey line (e.g. the Pareto front).
    pub front: Vec<usize>,
}

/// A legend entry of [`scatter_panels`]: label and marker shape (0 circle, 1 square,
/// 2 triangle; others cycle).
pub struct ScatterGroup {
    /// Legend text.
    pub label: String,
    /// Marker shape.
    pub shape: usize,
}

/// Distinct colours for up to 16 groups (then they repeat).
const GROUP_COLOURS: [RGBColor; 16] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(0, 0, 0),
    RGBColor(127, 127, 127),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
    RGBColor(188, 189, 34),
    RGBColor(0, 0, 128),
    RGBColor(128, 0, 0),
    RGBColor(0, 128, 128),
    RGBColor(255, 215, 0),
    RGBColor(85, 107, 47),
];

/// A marker of `shape` centred on `c` with radius `r` pixels.
fn marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    c: (i32, i32),
    r: i32,
    shape: usize,
    colour: RGBColor,
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let fill = colour.mix(0.55).filled();
    let edge = colour.stroke_width(1);
    match shape % 3 {
        0 => {
            area.draw(&Circle::new(c, r, fill))?;
            area.draw(&Circle::new(c, r, edge))?;
        }
        1 => {
            let rect = [(c.0 - r, c.1 - r), (c.0 + r, c.1 + r)];
            area.draw(&Rectangle::new(rect, fill))?;
            area.draw(&Rectangle::new(rect, edge))?;
        }
        _ => {
            let h = (r as f64 * 1.2) as i32;
            let tri = vec![(c.0, c.1 - h), (c.0 - h, c.1 + h), (c.0 + h, c.1 + h)];
            area.draw(&Polygon::new(tri.clone(), fill))?;
            let mut outline = tri.clone();
            outline.push(tri[0]);
            area.draw(&PathElement::new(outline, edge))?;
        }
    }
    Ok(())
}

/// Draws scatter `panels` side by side in a grid (two columns from two panels on) into an SVG
/// at `path`, one colour and shape per group, marker area growing with
/// [`ScatterPoint::size`], ±spread error bars, each panel's front joined by a dashed line;
/// the legend (every group, then `size_note`) sits in a column right of the panels.
#[allow(clippy::too_many_arguments)]
pub fn scatter_panels(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    panels: &[ScatterPanel],
    groups: &[ScatterGroup],
    size_note: &str,
) -> Result<(), Box<dyn std::error::Error>> {
    let cols = if panels.len() > 1 { 2 } else { 1 };
    let rows = panels.len().div_ceil(cols).max(1);
    let (w, h) = (560 * cols as u32 + 260, 440 * rows as u32 + 50);
    let root = SVGBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE)?;
    let (head, body) = root.split_vertically(50);
    head.draw(&Text::new(
        title.to_string(),
        (12, 14),
        ("sans-serif", 22).into_font(),
    ))?;
    let (plots, legend) = body.split_horizontally(560 * cols as u32);
    let cells = plots.split_evenly((rows, cols));
    let radius = |size: f64| (4.0 + 8.0 * size.clamp(0.0, 1.0).sqrt()) as i32;
    for (panel, area) in panels.iter().zip(cells.iter()) {
        let finite: Vec<&ScatterPoint> = panel
            .points
            .iter()
            .filter(|p| p.x.is_finite() && p.y.is_finite())
            .collect();
        let span = |lo: f64, hi: f64| {
            let pad = if hi > lo {
                0.08 * (hi - lo)
            } else {
                0.1 * lo.abs().max(1e-9)
            };
            (lo - pad, hi + pad)
        };
        let (x0, x1) = span(
            finite
                .iter()
                .map(|p| p.x - p.x_spread)
                .fold(f64::INFINITY, f64::min),
            finite
                .iter()
                .map(|p| p.x + p.x_spread)
                .fold(f64::NEG_INFINITY, f64::max),
        );
        let (y0, y1) = span(
            finite
                .iter()
                .map(|p| p.y - p.y_spread)
                .fold(f64::INFINITY, f64::min),
            finite
                .iter()
                .map(|p| p.y + p.y_spread)
                .fold(f64::NEG_INFINITY, f64::max),
        );
        if finite.is_empty() {
            continue;
        }
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(64)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v))
            .light_line_style(RGBColor(238, 238, 238))
            .label_style(("sans-serif", 13))
            .draw()?;
        let mut front: Vec<&ScatterPoint> = panel
            .front
            .iter()
            .filter_map(|i| panel.points.get(*i))
            .collect();
        front.sort_by(|a, b| a.x.total_cmp(&b.x));
        let grey = RGBColor(90, 90, 90);
        for pair in front.windows(2) {
            // Dashed: short segments along the line.
            let (a, b) = (pair[0], pair[1]);
            for k in (0..20).step_by(2) {
                let f0 = k as f64 / 20.0;
                let f1 = (k + 1) as f64 / 20.0;
                let at = |f: f64| (a.x + (b.x - a.x) * f, a.y + (b.y - a.y) * f);
                chart.draw_series(LineSeries::new([at(f0), at(f1)], grey.stroke_width(2)))?;
            }
        }
        for p in &finite {
            let colour = GROUP_COLOURS[p.group % GROUP_COLOURS.len()];
            let bar = colour.mix(0.8).stroke_width(1);
            if p.x_spread > 0.0 {
                chart.draw_series(LineSeries::new(
                    [(p.x - p.x_spread, p.y), (p.x + p.x_spread, p.y)],
                    bar,
                ))?;
            }
            if p.y_spread > 0.0 {
                chart.draw_series(LineSeries::new(
                    [(p.x, p.y - p.y_spread), (p.x, p.y + p.y_spread)],
                    bar,
                ))?;
            }
        }
        let plot_area = chart.plotting_area();
        for p in &finite {
            let g = p.group;
            let colour = GROUP_COLOURS[g % GROUP_COLOURS.len()];
            // In the backend's pixels, which are the root area's own coordinates.
            let c = plot_area.map_coordinate(&(p.x, p.y));
            let shape = groups.get(g).map_or(0, |s| s.shape);
            marker(&root, c, radius(p.size), shape, colour)?;
        }
    }
    let font = ("sans-serif", 14).into_font();
    for (i, g) in groups.iter().enumerate() {
        let y = 30 + 26 * i as i32;
        let colour = GROUP_COLOURS[i % GROUP_COLOURS.len()];
        marker(&legend, (18, y), 7, g.shape, colour)?;
        legend.draw(&Text::new(g.label.clone(), (34, y - 8), font.clone()))?;
    }
    let y = 30 + 26 * groups.len() as i32 + 10;
    for (k, line) in size_note.split("; ").enumerate() {
        legend.draw(&Text::new(
            line.to_string(),
            (6, y + 20 * k as i32),
            ("sans-serif", 12).into_font(),
        ))?;
    }
    root.present()?;
    Ok(())
}
