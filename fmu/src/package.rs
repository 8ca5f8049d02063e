//! Writes the `.fmu` archives: `modelDescription.xml`, `binaries/linux64/<id>.so` and
//! `documentation/index.html`.

use crate::variables::{Causality, ModelInfo};
use std::io::Write;
use std::path::Path;

/// `documentation/index.html` for `info`: equations, variables, Table 2, use.
pub fn documentation(info: &ModelInfo) -> String {
    let mut rows = String::new();
    for (vr, v) in info.variables.iter().enumerate() {
        let start = v.start.map(|s| format!("{s}")).unwrap_or_default();
        let range = v
            .bounds()
            .map(|(lo, hi)| {
                format!(
                    "[{}, {}]",
                    crate::variables::fmt_number(lo),
                    crate::variables::fmt_number(hi)
                )
            })
            .unwrap_or_default();
        let deps = if v.causality == Causality::Output {
            if v.depends_on.is_empty() {
                "none (state only)".to_string()
            } else {
                v.depends_on.join(", ")
            }
        } else {
            String::new()
        };
        rows.push_str(&format!(
            "<tr><td>{vr}</td><td><code>{}</code></td><td>{}</td><td>{}</td><td>{start}</td><td>{range}</td><td>{deps}</td><td>{}</td></tr>\n",
            v.name, v.causality.as_str(), v.unit, v.description
        ));
    }
    let mut table2 = String::new();
    for (n, c1) in suspension::orifice::TABLE_2 {
        table2.push_str(&format!("<tr><td>{n}</td><td>{c1}</td></tr>\n"));
    }
    let equations = if info.identifier == crate::quarter_car::INFO.identifier {
        "m1·z̈  = −k1(z − y) − k2(z − z1)\n\
         m3·z̈1 = −c1(ż1 − ẏ) + k2(z − z1)\n\
         m2·ÿ  =  k1(z − y) − k3(y − x) − c2(ẏ − ẋ) + c1(ż1 − ẏ)\n\n\
         All displacements are deviations from static equilibrium. The FMU starts at rest in\n\
         static equilibrium over the value x has when initialisation ends. A change of x between\n\
         communication points is a road jump: through c2 it changes ẏ at once by c2·Δx/m2.\n\
         With fmi2SetRealInputDerivatives (order 1) the road is x + ẋ·τ over the step, solved\n\
         exactly (matrix exponential, first-order hold); without it x is held over the step.\n\n\
         Model Exchange: the continuous states are z, z_dot, z1, z1_dot, y and\n\
         y_dot_shifted = ẏ − (c2/m2)·x (the solver's shifted state: continuous across a road\n\
         jump, so the jump is the exact c2 impulse and no road velocity is needed); their\n\
         derivatives der(…) come from the core's linear model. Directional derivatives are\n\
         exact (outputs and derivatives with respect to inputs and states)."
    } else if info.identifier == crate::passive::INFO.identifier {
        "m1·z̈ = −ks(z − y) − c4(ż − ẏ)\n\
         m4·ÿ =  ks(z − y) + c4(ż − ẏ) − k5(y − x) − c_tire(ẏ − ẋ)\n\n\
         The paper's passive comparison car (Fig. 3). ks is not given by the paper: the default\n\
         is k1 = 5190 N/m (like for like: only k1 carries static load in the CS car); k1 + k2 =\n\
         54240 N/m is the CS car's locked stiffness. All displacements are deviations from\n\
         static equilibrium; the FMU starts at rest over the value x has when initialisation\n\
         ends, and the road is held over a step or, with input derivatives, linear (exact).\n\n\
         Model Exchange: the continuous states are z, z_dot, y and y_dot_shifted = ẏ −\n\
         (c_tire/m4)·x; der(…) come from the core's linear model. Directional derivatives are\n\
         exact."
    } else if info.identifier == crate::controller::INFO.identifier {
        "v  = z1_dot − y_dot          (the damper's own velocity; passive car: connect z_dot to z1_dot)\n\
         c* = law(z_dot, y_dot, v, z_ddot), clamped to [c1_min, c1_max]\n\
         c1 = c1_last + clamp(c* − c1_last, ±rate_limit·h)   (rate_limit 0: c1 = c*)\n\n\
         The core's SemiActive controller (suspension::control). law: 0 skyhook-on-off (c1_max\n\
         when z_dot·v > 0), 1 skyhook (c_sky·z_dot/v when z_dot·v > 0), 2 groundhook\n\
         (−c_gnd·y_dot/v when −y_dot·v > 0), 3 hybrid (gain·(α·sky + (1 − α)·gnd)/v), 4 add\n\
         (c1_max when z_ddot·v > 0); c1_min otherwise. Sampled: fmi2DoStep(t, h) computes c1\n\
         from the inputs at t and holds it until the next step (before the first step, c1 is\n\
         the demand at the initial inputs). c1 does not depend on the inputs at the same\n\
         communication point: a master that exchanges values after each step feeds the car\n\
         over step k the c1 of its outputs at the start of step k − 1 (one-step delay).\n\
         FMI 2.0 Co-Simulation only: no Model Exchange (nothing continuous to integrate), no\n\
         input interpolation, no directional derivatives."
    } else {
        "m3·z̈1     = −c1(ż1 − v_wheel) + k2(x_chassis − z1)\n\
         f_chassis = −k1(x_chassis − x_wheel) − k2(x_chassis − z1) + preload\n\
         f_wheel   =  k1(x_chassis − x_wheel) + c1(ż1 − v_wheel) − preload\n\n\
         f_chassis + f_wheel = −m3·z̈1. The preload is the main spring's force at the design\n\
         position (compression positive): the static load it carries under gravity. The FMU\n\
         starts with m3 where the k2 branch is relaxed (z1 = x_chassis, ż1 = v_chassis). The\n\
         mount motion is linear over a step with input derivatives (exact), held without.\n\n\
         Model Exchange: the continuous states are z1, z1_dot; der(z1), der(z1_dot) come from\n\
         the core element's linear dynamics. Directional derivatives are exact."
    };
    format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{id}</title></head><body>\n\
         <h1>{id}</h1>\n<p>{desc}. FMI 2.0 {interfaces}, linux64.</p>\n\
         <h2>Equations</h2>\n<pre>{equations}</pre>\n\
         <h2>Variables</h2>\n<table border=\"1\"><tr><th>vr</th><th>name</th><th>causality</th>\
         <th>unit</th><th>start</th><th>[min, max]</th><th>direct dependencies</th><th>description</th></tr>\n{rows}</table>\n\
         <h2>Table 2: damper coefficient per number of orifice openings</h2>\n\
         <table border=\"1\"><tr><th>openings</th><th>c1 [N·s/m]</th></tr>\n{table2}</table>\n\
         <h2>Use</h2>\n<p>Parameters are fixed: set them before fmi2ExitInitializationMode. Inputs\n\
         may be set at every communication point. Every parameter and input must lie in its\n\
         [min, max] (the core's input domain; c1 = 0 is valid), a communication step in\n\
         [1e-7, 10] s, and an input moved by its derivative must stay in range. The damper is\n\
         constant over a step (with a c1 derivative, its mid-step value is used). Any refused call\n\
         (wrong state, unknown value reference, NaN/Inf or out of range, bad step, wrong\n\
         communication point,\n\
         foreign or truncated state) returns fmi2Error with the reason logged under\n\
         logStatusError and leaves the instance unchanged.</p>\n\
         <pre>import fmpy\nfmpy.simulate_fmu('{id}.fmu', stop_time=1.0, output_interval=1e-3)</pre>\n\
         </body></html>\n",
        id = info.identifier,
        desc = info.description,
        interfaces = if info.co_simulation_only {
            "Co-Simulation"
        } else {
            "Co-Simulation and Model Exchange"
        },
    )
}

/// Writes `<out_dir>/<id>.fmu` with the shared library `so`.
pub fn write_fmu(
    info: &ModelInfo,
    so: &Path,
    out_dir: &Path,
) -> std::io::Result<std::path::PathBuf> {
    write_archive(
        info,
        out_dir,
        [
            (
                "modelDescription.xml".into(),
                info.model_description().into_bytes(),
            ),
            (
                format!("binaries/linux64/{}.so", info.identifier),
                std::fs::read(so)?,
            ),
            (
                "documentation/index.html".into(),
                documentation(info).into_bytes(),
            ),
        ],
    )
}

/// Writes `<out_dir>/<id>.fmu`, a deflated zip of `entries` (archive path, bytes): the one
/// archive writer of both FMI versions.
pub(crate) fn write_archive(
    info: &ModelInfo,
    out_dir: &Path,
    entries: [(String, Vec<u8>); 3],
) -> std::io::Result<std::path::PathBuf> {
    std::fs::create_dir_all(out_dir)?;
    let path = out_dir.join(format!("{}.fmu", info.identifier));
    let file = std::fs::File::create(&path)?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    for (name, data) in entries {
        zip.start_file(name, opts).map_err(std::io::Error::other)?;
        zip.write_all(&data)?;
    }
    zip.finish().map_err(std::io::Error::other)?;
    Ok(path)
}
