//! The paper's study: the CS model at every Table 2 setting against the passive model, on the
//! 0.01 m step and on 0.01 m sines from 0.5 to 10 Hz, plus the analytic frequency response and
//! an ISO 8608 road. Produces the tables, CSVs, SVG figures (the paper's Figs. 5–10) and a
//! report with our verdict on each of the paper's claims.

use crate::frequency::frequency_response;
use crate::lift_off::{simulate_with_contact, TireContact};
use crate::metrics::{overshoot_percent, peak, ride_metrics, rms, settling_time, RideMetrics};
use crate::models::{ChangingStiffnessModel, PassiveModel, QuarterCarModel};
use crate::orifice::TABLE_2;
use crate::params::ParameterSet;
use crate::plot::{line_plot, Series};
use crate::road::{GridSampled, IsoClass, IsoRoad, Road, Sine, Step};
use crate::simulate::{DamperControl, RunOptions, Trajectory};
use crate::solver::SolverError;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The sine frequencies of the study \[Hz\] (the paper varies 0.5 to 10 Hz).
pub const SINE_FREQUENCIES: [f64; 6] = [0.5, 1.0, 2.0, 5.0, 8.0, 10.0];
/// Amplitude of the paper's step and sine inputs \[m\].
pub const AMPLITUDE: f64 = 0.01;
/// Sine used for the time-history figures 5–7 \[Hz\].
pub const FIGURE_SINE_HZ: f64 = 1.0;

/// One configuration compared in the study.
#[derive(Debug, Clone, Copy)]
pub enum Configuration {
    /// The CS model with `openings` orifices open (its `params.c1` from Table 2).
    ChangingStiffness {
        /// The model (c1 is its `params.c1`).
        model: ChangingStiffnessModel,
        /// Orifice openings.
        openings: u32,
    },
    /// The passive model.
    Passive {
        /// The model.
        model: PassiveModel,
        /// Label of its suspension-spring assumption.
        spring: &'static str,
    },
}

impl Configuration {
    /// A short label, e.g. `cs-2` or `passive-k1`.
    pub fn label(&self) -> String {
        match self {
            Self::ChangingStiffness { openings, .. } => format!("cs-{openings}"),
            Self::Passive { spring, .. } => format!("passive-{spring}"),
        }
    }

    /// A longer description for tables.
    pub fn describe(&self) -> String {
        match self {
            Self::ChangingStiffness { openings, model } => {
                let c1 = model.params.c1;
                format!("CS, {openings} openings (c1 = {c1} N·s/m)")
            }
            Self::Passive { model, spring } => {
                format!("passive, ks = {} N/m ({spring})", model.params.ks)
            }
        }
    }

    /// Whether this is a CS configuration.
    pub fn is_cs(&self) -> bool {
        matches!(self, Self::ChangingStiffness { .. })
    }

    /// Simulates this configuration over `road` with the paper's linear tyre.
    pub fn run(&self, road: &dyn Road, opts: &RunOptions) -> Result<Trajectory, SolverError> {
        self.run_with(road, opts, TireContact::Bonded)
    }

    /// Simulates this configuration over `road` with tyre contact `contact`.
    pub fn run_with(
        &self,
        road: &dyn Road,
        opts: &RunOptions,
        contact: TireContact,
    ) -> Result<Trajectory, SolverError> {
        match self {
            Self::ChangingStiffness { model, .. } => {
                simulate_with_contact(model, road, opts, DamperControl::Fixed, contact)
            }
            Self::Passive { model, .. } => {
                simulate_with_contact(model, road, opts, DamperControl::Fixed, contact)
            }
        }
    }

    /// Analytic |Z/X| at `f` Hz (the errors of [`frequency_response`]).
    pub fn transmissibility(&self, f: f64) -> Result<f64, SolverError> {
        Ok(match self {
            Self::ChangingStiffness { model, .. } => frequency_response(model, f)?.magnitude("z"),
            Self::Passive { model, .. } => frequency_response(model, f)?.magnitude("z"),
        })
    }

    /// Static tyre load \[N\].
    pub fn static_tire_load(&self) -> f64 {
        match self {
            Self::ChangingStiffness { model, .. } => model.static_tire_load(),
            Self::Passive { model, .. } => model.static_tire_load(),
        }
    }
}

/// All configurations: CS at each Table 2 row, passive with ks = k1 (default) and ks = k1 + k2.
pub fn configurations(params: &ParameterSet) -> Vec<Configuration> {
    let mut out: Vec<Configuration> = TABLE_2
        .iter()
        .map(|(n, c1)| {
            let mut p = params.changing_stiffness;
            p.c1 = *c1;
            Configuration::ChangingStiffness {
                model: ChangingStiffnessModel::new(p),
                openings: *n,
            }
        })
        .collect();
    out.push(Configuration::Passive {
        model: PassiveModel::new(params.passive),
        spring: "k1",
    });
    let mut locked = params.passive;
    locked.ks = params.changing_stiffness.k1 + params.changing_stiffness.k2;
    out.push(Configuration::Passive {
        model: PassiveModel::new(locked),
        spring: "k1+k2",
    });
    out
}

/// Step-response figures of one configuration.
#[derive(Debug, Clone, Serialize)]
pub struct StepRow {
    /// Configuration label.
    pub label: String,
    /// Peak overshoot of z over the step [%].
    pub overshoot_percent: f64,
    /// 2 % settling time of z \[s\] (`None`: not settled within the run).
    pub settling_time: Option<f64>,
    /// Peak |ż| [m/s].
    pub peak_z_dot: f64,
    /// Peak |damper force| \[N\].
    pub peak_damper_force: f64,
    /// Peak |z̈| [m/s²].
    pub peak_z_ddot: f64,
}

/// Steady-state sine figures of one configuration at one frequency.
#[derive(Debug, Clone, Serialize)]
pub struct SineRow {
    /// Configuration label.
    pub label: String,
    /// Road frequency \[Hz\].
    pub frequency: f64,
    /// Steady-state amplitude ratio |z|/A from the simulation.
    pub simulated_transmissibility: f64,
    /// Analytic |Z/X|.
    pub analytic_transmissibility: f64,
    /// Steady-state peak |ż| [m/s].
    pub peak_z_dot: f64,
    /// Steady-state peak |damper force| \[N\].
    pub peak_damper_force: f64,
    /// Wk-weighted RMS sprung acceleration over the steady part [m/s²].
    pub wk_rms: f64,
}

/// ISO 8608 road figures of one configuration.
#[derive(Debug, Clone, Serialize)]
pub struct IsoRow {
    /// Configuration label.
    pub label: String,
    /// The ride metrics of the paper's linear (bonded) tyre.
    pub metrics: RideMetrics,
    /// The ride metrics with a tyre that goes slack instead of pulling.
    pub slack: RideMetrics,
}

/// Everything the study computed.
#[derive(Debug, Clone, Serialize)]
pub struct StudyResults {
    /// Descriptions of the configurations, in order.
    pub configurations: Vec<(String, String)>,
    /// Step rows.
    pub step: Vec<StepRow>,
    /// Sine rows.
    pub sine: Vec<SineRow>,
    /// ISO road rows (class C, 20 m/s).
    pub iso: Vec<IsoRow>,
}

fn steady_part(traj: &Trajectory, name: &str, from: f64) -> Vec<f64> {
    traj.time
        .iter()
        .zip(traj.series(name))
        .filter(|(t, _)| **t >= from)
        .map(|(_, v)| v)
        .collect()
}

/// Writes `traj` to `path`, or nothing when `path` is `None` (time series not requested).
fn write_csv(traj: &Trajectory, path: Option<PathBuf>) -> Result<(), Box<dyn std::error::Error>> {
    let Some(path) = path else {
        return Ok(());
    };
    let file = std::fs::File::create(&path)
        .map_err(|e| format!("cannot create {}: {e}", path.display()))?;
    traj.write_csv(std::io::BufWriter::new(file))?;
    Ok(())
}

/// What the study writes beside its tables, figures and report.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StudyOptions {
    /// Also write every run's full time series under `out/csv/` (~400 MB in 63 files; the
    /// tables, figures and report alone are a few MB).
    pub time_series: bool,
}

/// Runs the whole study, writing every run's CSV, the figures and `report.md` under `out`
/// (see [`run_study_with`] to leave the time series out). `log` receives one progress line per
/// run.
pub fn run_study(
    params: &ParameterSet,
    out: &Path,
    log: &mut dyn FnMut(&str),
) -> Result<StudyResults, Box<dyn std::error::Error>> {
    run_study_with(params, out, StudyOptions { time_series: true }, log)
}

/// Runs the whole study with `options`, writing figures and `report.md` (and, if asked, every
/// run's CSV) under `out`.
pub fn run_study_with(
    params: &ParameterSet,
    out: &Path,
    options: StudyOptions,
    log: &mut dyn FnMut(&str),
) -> Result<StudyResults, Box<dyn std::error::Error>> {
    let csv_dir = out.join("csv");
    crate::domain::create_out_folder(out)?;
    if options.time_series {
        std::fs::create_dir_all(&csv_dir)
            .map_err(|e| format!("cannot create {}: {e}", csv_dir.display()))?;
    }
    let csv_path = |name: String| options.time_series.then(|| csv_dir.join(name));
    let configs = configurations(params);
    let total = configs.len() * (2 + SINE_FREQUENCIES.len());
    let mut done = 0;
    let mut progress = |what: &str, log: &mut dyn FnMut(&str)| {
        done += 1;
        log(&format!("[{done:>2}/{total}] {what}"));
    };

    // Step: 10 s is several times the slowest time constant (1/2.57 s for CS at 2 openings).
    let step_opts = RunOptions {
        t_end: 10.0,
        dt: 1e-3,
        ..Default::default()
    };
    let step_road = Step::default();
    let mut step_rows = Vec::new();
    let mut step_trajs = Vec::new();
    for c in &configs {
        let traj = c.run(&step_road, &step_opts)?;
        write_csv(&traj, csv_path(format!("step_{}.csv", c.label())))?;
        let z = traj.series("z");
        step_rows.push(StepRow {
            label: c.label(),
            overshoot_percent: overshoot_percent(&z, AMPLITUDE),
            settling_time: settling_time(&traj.time, &z, AMPLITUDE, 0.02),
            peak_z_dot: peak(&traj.series("z_dot")),
            peak_damper_force: peak(&traj.series("damper_force")),
            peak_z_ddot: peak(&traj.series("z_ddot")),
        });
        progress(&format!("step  {}", c.label()), log);
        step_trajs.push(traj);
    }

    // Sines: 30 s runs, steady state read over the last 10 s (the slowest transient, CS at
    // 10 openings, has decayed by far more than the 1e-4 the tables show).
    let sine_opts = RunOptions {
        t_end: 30.0,
        dt: 1e-3,
        ..Default::default()
    };
    let steady_from = 20.0;
    let mut sine_rows = Vec::new();
    let mut figure_sine = Vec::new();
    for f in SINE_FREQUENCIES {
        let road = Sine {
            amplitude: AMPLITUDE,
            frequency: f,
        };
        for c in &configs {
            let traj = c.run(&road, &sine_opts)?;
            let z = steady_part(&traj, "z", steady_from);
            let acc = traj.series("z_ddot");
            let weighted = crate::weighting::wk_filter(&acc, sine_opts.dt)?;
            let first = (steady_from / sine_opts.dt) as usize;
            sine_rows.push(SineRow {
                label: c.label(),
                frequency: f,
                simulated_transmissibility: peak(&z) / AMPLITUDE,
                analytic_transmissibility: c.transmissibility(f)?,
                peak_z_dot: peak(&steady_part(&traj, "z_dot", steady_from)),
                peak_damper_force: peak(&steady_part(&traj, "damper_force", steady_from)),
                wk_rms: rms(&weighted[first.min(weighted.len())..]),
            });
            write_csv(&traj, csv_path(format!("sine_{f}hz_{}.csv", c.label())))?;
            progress(&format!("sine {f:>4} Hz {}", c.label()), log);
            if f == FIGURE_SINE_HZ {
                figure_sine.push(traj);
            }
        }
    }

    // ISO 8608 class C at 20 m/s, sampled once at the run's step and shared by every model.
    let iso_opts = RunOptions {
        t_end: 20.0,
        dt: 1e-3,
        ..Default::default()
    };
    let iso = IsoRoad::new(IsoClass::C, 20.0, 1)?;
    // Evaluated once for all configurations (2,000 sinusoids a node); on the grid the runs see
    // the smooth road itself, bit for bit, as `simulate --road iso:C@20` does.
    let n = (iso_opts.t_end / iso_opts.dt).round() as usize;
    let iso_road = GridSampled::new(&iso, iso_opts.dt, n + 2)
        .ok_or("the ISO road cannot be tabulated on the study's grid")?;
    let mut iso_rows = Vec::new();
    for c in &configs {
        let traj = c.run(&iso_road, &iso_opts)?;
        write_csv(&traj, csv_path(format!("iso_C_20mps_{}.csv", c.label())))?;
        let slack = c.run_with(&iso_road, &iso_opts, TireContact::Slack)?;
        write_csv(
            &slack,
            csv_path(format!("iso_C_20mps_{}_slack.csv", c.label())),
        )?;
        iso_rows.push(IsoRow {
            label: c.label(),
            metrics: ride_metrics(&traj, c.static_tire_load())?,
            slack: ride_metrics(&slack, c.static_tire_load())?,
        });
        progress(&format!("iso C 20 m/s {}", c.label()), log);
    }

    let results = StudyResults {
        configurations: configs.iter().map(|c| (c.label(), c.describe())).collect(),
        step: step_rows,
        sine: sine_rows,
        iso: iso_rows,
    };
    write_figures(out, &configs, &step_trajs, &figure_sine)?;
    std::fs::write(
        out.join("results.json"),
        serde_json::to_string_pretty(&results)?,
    )?;
    std::fs::write(out.join("report.md"), report(&results, &configs))?;
    Ok(results)
}

/// The like-for-like passive car (ks = k1), drawn so that it stands out.
const BASELINE: &str = "passive-k1";

fn write_figures(
    out: &Path,
    configs: &[Configuration],
    step: &[Trajectory],
    sine: &[Trajectory],
) -> Result<(), Box<dyn std::error::Error>> {
    let figures = [
        ("damper_force", "Damping force [N]", "damping force"),
        ("z", "Sprung displacement z [m]", "sprung mass displacement"),
        ("z_dot", "Sprung velocity ż [m/s]", "sprung mass velocity"),
    ];
    for (input, trajs, first_fig) in [("sine", sine, 5), ("step", step, 8)] {
        for (k, (name, ylabel, what)) in figures.iter().enumerate() {
            // Fig. 8's damping force is over within half a second: show that half second.
            let window = if input == "step" && *name == "damper_force" {
                0.5
            } else {
                5.0
            };
            let data: Vec<(Vec<f64>, Vec<f64>)> = trajs
                .iter()
                .map(|t| {
                    let pts: Vec<(f64, f64)> = t
                        .time
                        .iter()
                        .zip(t.series(name))
                        .filter(|(tt, _)| **tt <= window)
                        .map(|(tt, v)| (*tt, v))
                        .collect();
                    pts.into_iter().unzip()
                })
                .collect();
            let series: Vec<Series> = data
                .iter()
                .zip(configs)
                .map(|((x, y), c)| Series {
                    label: c.label(),
                    x,
                    y,
                    highlight: c.label() == BASELINE,
                })
                .collect();
            let title = match input {
                "sine" => format!(
                    "Fig. {}: {what}, {FIGURE_SINE_HZ} Hz sine {AMPLITUDE} m",
                    first_fig + k
                ),
                _ if window < 5.0 => format!(
                    "Fig. {}: {what}, {AMPLITUDE} m step (first {window} s)",
                    first_fig + k
                ),
                _ => format!("Fig. {}: {what}, {AMPLITUDE} m step", first_fig + k),
            };
            let file = format!("fig{:02}_{name}_{input}.svg", first_fig + k);
            line_plot(&out.join(file), &title, "time [s]", ylabel, &series, false)?;
        }
    }
    // Analytic transmissibility 0.1–30 Hz.
    let freqs: Vec<f64> = (0..=400)
        .map(|i| 0.1 * 300f64.powf(i as f64 / 400.0))
        .collect();
    let gains: Vec<Vec<f64>> = configs
        .iter()
        .map(|c| freqs.iter().map(|f| c.transmissibility(*f)).collect())
        .collect::<Result<_, _>>()?;
    let series: Vec<Series> = gains
        .iter()
        .zip(configs)
        .map(|(g, c)| Series {
            label: c.label(),
            x: &freqs,
            y: g,
            highlight: c.label() == BASELINE,
        })
        .collect();
    line_plot(
        &out.join("frequency_response.svg"),
        "Sprung displacement transmissibility |Z/X| (analytic)",
        "frequency [Hz]",
        "|Z/X|",
        &series,
        true,
    )?;
    Ok(())
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map_or("not settled".into(), |t| format!("{t:.3}"))
}

/// The markdown report: tables and our verdict on each of the paper's claims.
pub fn report(r: &StudyResults, configs: &[Configuration]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Changing-stiffness shock absorber: the paper's study, recomputed\n"
    );
    let _ = writeln!(
        s,
        "Exact (matrix-exponential, first-order-hold) solution at dt = 1 ms. Configurations:\n"
    );
    for (label, desc) in &r.configurations {
        let _ = writeln!(s, "- `{label}`: {desc}");
    }
    let _ = writeln!(s, "\n## Step, {AMPLITUDE} m\n");
    let _ = writeln!(
        s,
        "| configuration | overshoot [%] | 2 % settling [s] | peak ż [m/s] | peak z̈ [m/s²] | peak damper force [N] |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|");
    for row in &r.step {
        let _ = writeln!(
            s,
            "| {} | {:.2} | {} | {:.4} | {:.3} | {:.1} |",
            row.label,
            row.overshoot_percent,
            fmt_opt(row.settling_time),
            row.peak_z_dot,
            row.peak_z_ddot,
            row.peak_damper_force
        );
    }
    let _ = writeln!(
        s,
        "\n## Sine, {AMPLITUDE} m: steady-state |z|/A (simulated / analytic)\n"
    );
    let mut header = "| configuration |".to_string();
    let mut rule = "|---|".to_string();
    for f in SINE_FREQUENCIES {
        let _ = write!(header, " {f} Hz |");
        rule.push_str("---:|");
    }
    let _ = writeln!(s, "{header}\n{rule}");
    sine_table(&mut s, r, configs, |row| {
        format!(
            "{:.4} / {:.4}",
            row.simulated_transmissibility, row.analytic_transmissibility
        )
    });
    let _ = writeln!(s, "\n## Sine: steady-state peak damper force [N]\n");
    let _ = writeln!(s, "{header}\n{rule}");
    sine_table(&mut s, r, configs, |row| {
        format!("{:.1}", row.peak_damper_force)
    });
    let _ = writeln!(s, "\n## ISO 8608 class C road at 20 m/s (20 s)\n");
    let _ = writeln!(
        s,
        "Linear (bonded) tyre as in the paper, and a tyre that goes slack instead of pulling \
         (the wheel flies; `airborne` is the share of time off the road).\n"
    );
    let _ = writeln!(
        s,
        "| configuration | Wk RMS [m/s²] | VDV [m/s^1.75] | travel RMS [mm] | travel peak [mm] | RMS tyre load / static | tyre would pull | slack tyre: Wk RMS [m/s²] | slack: airborne [%] |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---|---:|---:|");
    for row in &r.iso {
        let m = &row.metrics;
        let _ = writeln!(
            s,
            "| {} | {:.3} | {:.3} | {:.1} | {:.1} | {:.3} | {} | {:.3} | {:.1} |",
            row.label,
            m.wk_rms,
            m.vdv,
            m.travel_rms * 1e3,
            m.travel_peak * 1e3,
            m.tire_load_ratio,
            if m.lift_off { "yes" } else { "no" },
            row.slack.wk_rms,
            row.slack.airborne_fraction * 100.0
        );
    }
    s.push_str("\n## The paper's claims against these numbers\n\n");
    s.push_str(&verdicts(r));
    s
}

/// One row per configuration, one cell per sine frequency, filled by `cell`.
fn sine_table(
    s: &mut String,
    r: &StudyResults,
    configs: &[Configuration],
    cell: impl Fn(&SineRow) -> String,
) {
    for c in configs {
        let mut line = format!("| {} |", c.label());
        for f in SINE_FREQUENCIES {
            if let Some(row) = r
                .sine
                .iter()
                .find(|x| x.label == c.label() && x.frequency == f)
            {
                let _ = write!(line, " {} |", cell(row));
            }
        }
        let _ = writeln!(s, "{line}");
    }
}

/// (pairs where a CS setting's `value` is below passive-k1's at the same frequency, pairs).
fn cs_lower_on_sines(r: &StudyResults, value: impl Fn(&SineRow) -> f64) -> (usize, usize) {
    let mut lower = 0;
    let mut total = 0;
    for row in r.sine.iter().filter(|x| x.label.starts_with("cs-")) {
        if let Some(p) = r
            .sine
            .iter()
            .find(|x| x.label == "passive-k1" && x.frequency == row.frequency)
        {
            total += 1;
            if value(row) < value(p) {
                lower += 1;
            }
        }
    }
    (lower, total)
}

/// Plain statements of where the numbers support or contradict the paper's conclusions.
pub fn verdicts(r: &StudyResults) -> String {
    let mut s = String::new();
    let passive = r.step.iter().find(|x| x.label == "passive-k1");
    let cs: Vec<&StepRow> = r
        .step
        .iter()
        .filter(|x| x.label.starts_with("cs-"))
        .collect();
    if let Some(p) = passive {
        let less_overshoot: Vec<&str> = cs
            .iter()
            .filter(|c| c.overshoot_percent < p.overshoot_percent)
            .map(|c| c.label.as_str())
            .collect();
        let faster: Vec<&str> = cs
            .iter()
            .filter(|c| match (c.settling_time, p.settling_time) {
                (Some(a), Some(b)) => a < b,
                (Some(_), None) => true,
                _ => false,
            })
            .map(|c| c.label.as_str())
            .collect();
        let _ =
            writeln!(
            s,
            "1. *\"Less overshoot than the passive system\"* (step): the passive car (ks = k1) \
             overshoots {:.2} %. CS settings with less overshoot: {}. {}",
            p.overshoot_percent,
            if less_overshoot.is_empty() { "none".to_string() } else { less_overshoot.join(", ") },
            if less_overshoot.len() == cs.len() {
                "Supported at every setting."
            } else if less_overshoot.is_empty() {
                "Contradicted at every setting."
            } else {
                "Supported only at some settings: the claim does not hold in general."
            }
        );
        let _ = writeln!(
            s,
            "2. *\"Rapid stabilizing time\"* (step, 2 % band): passive settles at {} s. CS \
             settings that settle sooner: {}. {}",
            fmt_opt(p.settling_time),
            if faster.is_empty() {
                "none".to_string()
            } else {
                faster.join(", ")
            },
            if faster.len() == cs.len() {
                "Supported at every setting."
            } else if faster.is_empty() {
                "Contradicted at every setting."
            } else {
                "Supported only at some settings."
            }
        );
        let lower_force = cs
            .iter()
            .filter(|c| c.peak_damper_force < p.peak_damper_force)
            .count();
        let _ = writeln!(
            s,
            "3. *\"Less damping force than the passive system\"* (step peak): {} of {} CS \
             settings have a lower peak damper force than passive ({:.1} N).",
            lower_force,
            cs.len(),
            p.peak_damper_force
        );
    }
    if let Some(p) = passive {
        let slower = cs.iter().filter(|c| c.peak_z_dot < p.peak_z_dot).count();
        let (sine_lower, sine_total) = cs_lower_on_sines(r, |row| row.peak_z_dot);
        let _ = writeln!(
            s,
            "4. *\"Sprung mass velocity reduced\"*: on the step, {slower} of {} CS settings have a \
             lower peak ż than passive ({:.4} m/s); on the sines, {sine_lower} of {sine_total} \
             (setting, frequency) pairs have the lower steady-state peak ż.",
            cs.len(),
            p.peak_z_dot
        );
    }
    let (lower, total) = cs_lower_on_sines(r, |row| row.simulated_transmissibility);
    let _ = writeln!(
        s,
        "5. *\"Sprung mass displacement reduced considerably\"* (sine, steady state): the CS car \
         has the smaller |z| in {lower} of {total} (setting, frequency) pairs against passive \
         (ks = k1). See the sine table for where it is larger."
    );
    if let Some(cs2) = r.iso.iter().find(|x| x.label == "cs-2") {
        let _ = writeln!(
            s,
            "6. Not in the paper: on an ISO 8608 class C road at 20 m/s the CS car at 2 openings \
             has an RMS dynamic tyre load of {:.2} × the static load{}. The CS wheel's hop mode \
             (28.6 Hz) is damped almost only by the tyre's c2, because the c1–k2 branch locks at \
             that frequency; a linear model that lets the tyre pull is not valid when lift-off \
             occurs. With a tyre that goes slack instead, the wheel is off the road {:.1} % of \
             the time.",
            cs2.metrics.tire_load_ratio,
            if cs2.metrics.lift_off {
                ", and the tyre would have to pull (lift-off)"
            } else {
                ", without lift-off"
            },
            cs2.slack.airborne_fraction * 100.0
        );
    }
    s
}
