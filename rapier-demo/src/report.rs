//! Reports of a run: the metrics JSON, one CSV per corner and one SVG plot per corner against
//! the standalone quarter car (plotters' SVG backend: text without system fonts).

use crate::car::{CarParams, Corner};
use crate::record::CarRecord;
use crate::reference::z_error_percent_of_peak;
use crate::DemoError;
use plotters::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;
use suspension::metrics::{peak, ride_metrics, rms, RideMetrics};
use suspension::weighting::wk_filter;
use suspension::Trajectory;

/// Ride figures of one corner.
#[derive(Debug, Clone, Serialize)]
pub struct CornerMetrics {
    /// The core's ride metrics of the corner (Wk RMS, VDV, travel, tyre load, lift-off from
    /// the samples where the tyre was slack).
    pub ride: RideMetrics,
    /// Static tyre load used for the ratios \[N\].
    pub static_load: f64,
    /// Whether the tyre lost contact (the tyre's own contact flag, not its force) at any
    /// sample.
    pub wheel_left_road: bool,
    /// Time spent off the road \[s\].
    pub time_off_road: f64,
    /// Smallest and largest tyre normal force \[N\].
    pub tyre_normal_range: [f64; 2],
    /// Sprung displacement RMS error against the standalone quarter car, % of its peak.
    pub z_error_vs_quarter_car_percent: Option<f64>,
}

/// Chassis figures.
#[derive(Debug, Clone, Serialize)]
pub struct ChassisMetrics {
    /// RMS and peak pitch \[deg\].
    pub pitch_rms_deg: f64,
    /// Peak |pitch| \[deg\].
    pub pitch_peak_deg: f64,
    /// RMS roll \[deg\].
    pub roll_rms_deg: f64,
    /// Peak |roll| \[deg\].
    pub roll_peak_deg: f64,
    /// Wk-weighted RMS vertical acceleration at the centre of mass (mean of the four mounts,
    /// exact for a rigid body with the mounts symmetric about it) [m/s²].
    pub wk_rms_cg: f64,
}

/// Figures of one car over one run.
#[derive(Debug, Clone, Serialize)]
pub struct CarMetrics {
    /// Per corner, keyed fl, fr, rl, rr.
    pub corners: BTreeMap<String, CornerMetrics>,
    /// Chassis pitch, roll and comfort.
    pub chassis: ChassisMetrics,
    /// Rigid-body steps taken.
    pub steps: usize,
    /// Wall-clock time per step [µs].
    pub step_cost_us: f64,
    /// Simulated seconds per wall-clock second.
    pub real_time_factor: f64,
}

/// Computes the metrics of `rec`; `static_load(corner)` gives each tyre's static load, and
/// `reference`, if given, the quarter cars the corners are compared with.
pub fn car_metrics(
    rec: &CarRecord,
    static_load: impl Fn(Corner) -> f64,
    reference: Option<&[Trajectory; 4]>,
) -> Result<CarMetrics, DemoError> {
    let dt = if rec.time.len() > 1 {
        rec.time[1] - rec.time[0]
    } else {
        1.0
    };
    let mut corners = BTreeMap::new();
    for c in Corner::ALL {
        let tr = rec.corner(c);
        let load = static_load(c);
        let normal = &rec.tyre_normal[c.index()];
        let off = tr.airborne.iter().filter(|a| **a).count();
        let min = normal.iter().copied().fold(f64::INFINITY, f64::min);
        let max = normal.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        corners.insert(
            c.name().to_string(),
            CornerMetrics {
                ride: ride_metrics(tr, load)?,
                static_load: load,
                wheel_left_road: off > 0,
                time_off_road: off as f64 * dt,
                tyre_normal_range: [min, max],
                z_error_vs_quarter_car_percent: reference
                    .and_then(|r| z_error_percent_of_peak(tr, &r[c.index()])),
            },
        );
    }
    let deg = |v: &[f64]| v.iter().map(|x| x.to_degrees()).collect::<Vec<_>>();
    let n = rec.time.len();
    let acc_cg: Vec<f64> = (0..n)
        .map(|i| {
            Corner::ALL
                .iter()
                .map(|c| rec.corner(*c).outputs[i].z_ddot)
                .sum::<f64>()
                / 4.0
        })
        .collect();
    let chassis = ChassisMetrics {
        pitch_rms_deg: rms(&deg(&rec.pitch)),
        pitch_peak_deg: peak(&deg(&rec.pitch)),
        roll_rms_deg: rms(&deg(&rec.roll)),
        roll_peak_deg: peak(&deg(&rec.roll)),
        wk_rms_cg: rms(&wk_filter(&acc_cg, dt)?),
    };
    Ok(CarMetrics {
        corners,
        chassis,
        steps: rec.steps,
        step_cost_us: 1e6 * rec.wall_seconds / rec.steps.max(1) as f64,
        real_time_factor: rec.real_time_factor(),
    })
}

/// The car's numbers as written into the metrics file.
#[derive(Debug, Clone, Serialize)]
pub struct CarSummary {
    /// Chassis mass \[kg\].
    pub sprung_mass: f64,
    /// Principal inertia (roll, yaw, pitch) [kg·m²].
    pub inertia_roll_yaw_pitch: [f64; 3],
    /// Wheelbase \[m\].
    pub wheelbase: f64,
    /// Track \[m\].
    pub track: f64,
    /// Sprung mass per corner (fl, fr, rl, rr) \[kg\].
    pub corner_sprung_mass: [f64; 4],
    /// Unsprung mass per corner \[kg\].
    pub unsprung_mass: f64,
    /// Dynamic index in pitch and roll.
    pub dynamic_index_pitch_roll: [f64; 2],
}

impl From<&CarParams> for CarSummary {
    fn from(c: &CarParams) -> Self {
        Self {
            sprung_mass: c.sprung_mass,
            inertia_roll_yaw_pitch: c.principal_inertia(),
            wheelbase: c.wheelbase,
            track: c.track,
            corner_sprung_mass: Corner::ALL.map(|k| c.corner_sprung_mass(k)),
            unsprung_mass: c.corner.m2,
            dynamic_index_pitch_roll: [c.pitch_index, c.roll_index],
        }
    }
}

/// Writes one CSV per corner (`<prefix>_<corner>.csv`, the core's columns plus `road` and
/// `tyre_normal`).
pub fn write_corner_csvs(rec: &CarRecord, dir: &Path, prefix: &str) -> Result<(), DemoError> {
    use std::io::Write;
    for c in Corner::ALL {
        let path = dir.join(format!("{prefix}_{}.csv", c.name()));
        let mut f = std::io::BufWriter::new(std::fs::File::create(&path)?);
        write!(f, "time")?;
        for n in suspension::OUTPUT_NAMES {
            write!(f, ",{n}")?;
        }
        writeln!(f, ",road,tyre_normal")?;
        let tr = rec.corner(c);
        for i in 0..tr.time.len() {
            write!(f, "{:.9}", tr.time[i])?;
            for v in tr.outputs[i].values() {
                // A quantity the car does not have (the ray-cast car's m3, wheel velocity and
                // shock forces: NaN in memory) is an empty cell, never a non-finite number.
                if v.is_nan() {
                    write!(f, ",")?;
                } else {
                    write!(f, ",{v:e}")?;
                }
            }
            writeln!(f, ",{:e},{:e}", tr.road[i], rec.tyre_normal[c.index()][i])?;
        }
    }
    Ok(())
}

/// Writes a quarter-car reference run as `path` with the car CSVs' columns: `time`, the core's
/// 12 outputs, `road` and `tyre_normal`, the tyre's normal force static load − tire_force \[N\]
/// (0 while the slack tyre is off the road, where the core reports tire_force = static load).
pub fn write_quarter_csv(
    tr: &suspension::Trajectory,
    static_load: f64,
    path: &Path,
) -> Result<(), DemoError> {
    use std::io::Write;
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    write!(f, "time")?;
    for n in suspension::OUTPUT_NAMES {
        write!(f, ",{n}")?;
    }
    writeln!(f, ",road,tyre_normal")?;
    for ((t, o), x) in tr.time.iter().zip(&tr.outputs).zip(&tr.road) {
        write!(f, "{t:.9}")?;
        for v in o.values() {
            write!(f, ",{v:e}")?;
        }
        writeln!(f, ",{x:e},{:e}", static_load - o.tire_force)?;
    }
    f.flush()?;
    Ok(())
}

/// One curve of a plot.
pub struct Curve<'a> {
    /// Legend.
    pub label: &'a str,
    /// Times \[s\].
    pub t: &'a [f64],
    /// Values.
    pub v: Vec<f64>,
    /// Colour.
    pub color: RGBColor,
}

fn panel(
    area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
    title: &str,
    y_label: &str,
    curves: &[Curve],
) -> Result<(), Box<dyn std::error::Error>> {
    let mut t = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = (f64::INFINITY, f64::NEG_INFINITY);
    for c in curves {
        for (a, b) in c.t.iter().zip(&c.v) {
            if a.is_finite() && b.is_finite() {
                t = (t.0.min(*a), t.1.max(*a));
                y = (y.0.min(*b), y.1.max(*b));
            }
        }
    }
    if t.1.partial_cmp(&t.0) != Some(std::cmp::Ordering::Greater) {
        t = (0.0, 1.0);
    }
    if y.1.partial_cmp(&y.0) != Some(std::cmp::Ordering::Greater) {
        y = (y.0.min(0.0) - 1.0, y.1.max(0.0) + 1.0);
    }
    let pad = 0.06 * (y.1 - y.0);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(70)
        .build_cartesian_2d(t.0..t.1, (y.0 - pad)..(y.1 + pad))?;
    chart
        .configure_mesh()
        .x_desc("time [s]")
        .y_desc(y_label)
        .label_style(("sans-serif", 13))
        .draw()?;
    for c in curves {
        let pts: Vec<(f64, f64)> =
            c.t.iter()
                .zip(&c.v)
                .filter(|(a, b)| a.is_finite() && b.is_finite())
                .map(|(a, b)| (*a, *b))
                .collect();
        let color = c.color;
        chart
            .draw_series(LineSeries::new(pts, color.stroke_width(2)))?
            .label(c.label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()?;
    Ok(())
}

/// Plots one corner: sprung displacement and tyre normal force of the car, the standalone
/// quarter car and (if given) the ray-cast car.
pub fn plot_corner(
    path: &Path,
    corner: Corner,
    title: &str,
    ours: &CarRecord,
    quarter: &Trajectory,
    raycast: Option<&CarRecord>,
    quarter_static_load: f64,
) -> Result<(), DemoError> {
    let io = |e: Box<dyn std::error::Error>| DemoError::Io(std::io::Error::other(e.to_string()));
    let root = SVGBackend::new(path, (960, 720)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| io(Box::new(e)))?;
    let (top, bottom) = root.split_vertically(360);
    let rec = ours;
    let k = corner.index();
    let mm = |v: Vec<f64>| v.into_iter().map(|x| 1e3 * x).collect::<Vec<_>>();
    let blue = RGBColor(31, 119, 180);
    let orange = RGBColor(255, 127, 14);
    let green = RGBColor(44, 160, 44);
    let grey = RGBColor(127, 127, 127);
    let mut z = vec![
        Curve {
            label: "quarter car (core, exact)",
            t: &quarter.time,
            v: mm(quarter.series("z")),
            color: orange,
        },
        Curve {
            label: "rapier car, this corner",
            t: &rec.time,
            v: mm(rec.corner(corner).series("z")),
            color: blue,
        },
    ];
    let road_mm = mm(rec.corner(corner).road.clone());
    z.push(Curve {
        label: "road under the wheel",
        t: &rec.time,
        v: road_mm,
        color: grey,
    });
    let quarter_normal: Vec<f64> = quarter
        .series("tire_force")
        .iter()
        .map(|f| quarter_static_load - f)
        .collect();
    let mut n = vec![
        Curve {
            label: "quarter car (linear tyre, may pull)",
            t: &quarter.time,
            v: quarter_normal,
            color: orange,
        },
        Curve {
            label: "rapier car",
            t: &rec.time,
            v: rec.tyre_normal[k].clone(),
            color: blue,
        },
    ];
    if let Some(r) = raycast {
        z.push(Curve {
            label: "ray-cast car (rapier controller)",
            t: &r.time,
            v: mm(r.corner(corner).series("z")),
            color: green,
        });
        n.push(Curve {
            label: "ray-cast car",
            t: &r.time,
            v: r.tyre_normal[k].clone(),
            color: green,
        });
    }
    panel(
        &top,
        &format!("{title}: {} sprung displacement", corner.name()),
        "z [mm]",
        &z,
    )
    .map_err(io)?;
    panel(
        &bottom,
        &format!("{} tyre normal force", corner.name()),
        "N [N]",
        &n,
    )
    .map_err(io)?;
    root.present().map_err(|e| io(Box::new(e)))?;
    Ok(())
}
