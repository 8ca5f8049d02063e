//! The core shock element on prescribed mount motion, as a reference for the FMU cross-checks.
//!
//! `shock-reference IN.csv OUT.csv [--hold] [--c1 V] [--preload F]`
//!
//! IN has a header and columns `time,x_chassis,v_chassis,x_wheel,v_wheel` (samples on any
//! grid). The element starts relaxed on the first sample and is advanced from sample to sample
//! with the motion linear between them (exact first-order hold), or held at each sample with
//! `--hold`. OUT gets `time,f_chassis,f_wheel,z1,z1_dot,damper_force,travel` at every sample.

use std::io::Write;
use suspension::shock::{ChangingStiffnessShock, MountMotion, ShockParams};

fn main() {
    if let Err(e) = run() {
        eprintln!("shock-reference: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (input, output) = match (args.first(), args.get(1)) {
        (Some(i), Some(o)) => (i.clone(), o.clone()),
        _ => {
            return Err(
                "usage: shock-reference IN.csv OUT.csv [--hold] [--c1 V] [--preload F]".into(),
            )
        }
    };
    let flag = |name: &str| -> Result<Option<f64>, String> {
        match args.iter().position(|a| a == name) {
            None => Ok(None),
            Some(i) => args
                .get(i + 1)
                .and_then(|v| v.parse().ok())
                .map(Some)
                .ok_or_else(|| format!("{name} needs a number")),
        }
    };
    let hold = args.iter().any(|a| a == "--hold");
    let c1 = flag("--c1")?.unwrap_or(2239.2128);
    let preload = flag("--preload")?.unwrap_or(0.0);
    let text = std::fs::read_to_string(&input).map_err(|e| format!("{input}: {e}"))?;
    let mut rows = Vec::new();
    for (i, line) in text.lines().enumerate().skip(1) {
        let v: Result<Vec<f64>, _> = line.split(',').map(|c| c.trim().parse::<f64>()).collect();
        let v = v.map_err(|e| format!("{input} line {}: {e}", i + 1))?;
        if v.len() != 5 {
            return Err(format!("{input} line {}: expected 5 columns", i + 1));
        }
        rows.push(v);
    }
    let mounts = |r: &[f64]| MountMotion {
        x_chassis: r[1],
        v_chassis: r[2],
        x_wheel: r[3],
        v_wheel: r[4],
    };
    let params = ShockParams {
        preload,
        ..ShockParams::default()
    };
    let mut shock = ChangingStiffnessShock::new(params, c1).map_err(|e| e.to_string())?;
    let first = rows.first().ok_or("no samples")?;
    shock.set_mounts(mounts(first)).map_err(|e| e.to_string())?;
    shock.settle();
    let mut out = String::from("time,f_chassis,f_wheel,z1,z1_dot,damper_force,travel\n");
    let mut write = |t: f64, s: &ChangingStiffnessShock| {
        let o = s.outputs();
        out.push_str(&format!(
            "{t:?},{:?},{:?},{:?},{:?},{:?},{:?}\n",
            o.f_chassis, o.f_wheel, o.z1, o.z1_dot, o.damper_force, o.travel
        ));
    };
    write(first[0], &shock);
    for w in rows.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        shock.set_mounts(mounts(a)).map_err(|e| e.to_string())?;
        let end = if hold { mounts(a) } else { mounts(b) };
        shock.advance(b[0] - a[0], end).map_err(|e| e.to_string())?;
        write(b[0], &shock);
    }
    let mut f = std::fs::File::create(&output).map_err(|e| format!("{output}: {e}"))?;
    f.write_all(out.as_bytes()).map_err(|e| e.to_string())
}
