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
