//! The 3D replay page, opened in headless Debian Chromium: a screenshot must show the car (the
//! chassis' unlit material colour), and must not when the trajectory is missing.
//!
//! Setup is the page's own script (`replay/setup.sh`: three.js from the npm registry, chromium
//! from Debian when missing). The screenshot is kept as `replay/screenshot.png` for the README
//! (written when missing, or refreshed with `RAPIER_DEMO_SAVE_SCREENSHOT=1`).

use rapier_demo::experiment::Experiment;
use rapier_demo::replay::ReplayServer;
use rapier_demo::scenario::{ScenarioKind, ScenarioSpec};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The chassis colour in replay/main.js (`CHASSIS = 0xd01c1c`, MeshBasicMaterial).
const CHASSIS: [u8; 3] = [0xd0, 0x1c, 0x1c];

fn replay_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("replay")
}

fn screenshot(url: &str, out: &Path) {
    let _ = std::fs::remove_file(out);
    let status = Command::new("timeout")
        .args(["120", "chromium"])
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            // Software WebGL (SwiftShader) in place of the disabled GPU.
            "--enable-unsafe-swiftshader",
            "--window-size=1024,640",
            "--virtual-time-budget=10000",
        ])
        .arg(format!(
            "--user-data-dir={}",
            out.with_extension("profile").display()
        ))
        .arg(format!("--screenshot={}", out.display()))
        .arg(url)
        .output()
        .expect("run chromium");
    assert!(
        out.is_file(),
        "chromium wrote no screenshot (status {:?}): {}",
        status.status,
        String::from_utf8_lossy(&status.stderr)
    );
}

/// Share of pixels within a small distance of `rgb`.
fn colour_share(png_path: &Path, rgb: [u8; 3]) -> f64 {
    let decoder = png::Decoder::new(std::fs::File::open(png_path).expect("open png"));
    let mut reader = decoder.read_info().expect("png header");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("png frame");
    let channels = info.color_type.samples();
    assert!(channels >= 3, "colour screenshot expected");
    let px = &buf[..info.buffer_size()];
    let mut hits = 0usize;
    let n = px.len() / channels;
    for p in px.chunks(channels) {
        let d: i32 = (0..3)
            .map(|i| (p[i] as i32 - rgb[i] as i32).abs())
            .max()
            .unwrap();
        if d <= 12 {
            hits += 1;
        }
    }
    hits as f64 / n as f64
}

#[test]
fn replay_page_draws_the_car_in_headless_chromium() {
    let setup = Command::new("bash")
        .arg(replay_dir().join("setup.sh"))
        .status()
        .expect("run replay/setup.sh");
    assert!(setup.success(), "replay/setup.sh failed");

    let tmp = std::env::temp_dir().join(format!("rapier-demo-replay-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let mut spec = ScenarioSpec::new(ScenarioKind::BumpOne);
    spec.duration = 1.5;
    let mut exp = Experiment::new(spec);
    exp.dt = 1.0 / 60.0;
    exp.raycast = false;
    let outcome = exp.run().expect("run bump-one");
    outcome.write(&tmp, &exp.car).expect("write outputs");

    let server = ReplayServer {
        root: replay_dir(),
        trajectory: Some(tmp.join("trajectory.json")),
    };
    let addr = server.spawn("127.0.0.1:0").expect("start server");

    let shot = tmp.join("screenshot.png");
    screenshot(&format!("http://{addr}/?t=0.45"), &shot);
    let share = colour_share(&shot, CHASSIS);
    assert!(
        share > 0.02,
        "the car's colour covers only {:.3}% of the screenshot",
        100.0 * share
    );

    // Control: without a trajectory the page draws no car.
    let empty = tmp.join("empty.png");
    screenshot(&format!("http://{addr}/?file=missing.json"), &empty);
    let none = colour_share(&empty, CHASSIS);
    assert!(none < 1e-4, "car colour found without a trajectory: {none}");

    // Keep the screenshot for the README when there is none yet, or when asked to refresh it.
    let keep = replay_dir().join("screenshot.png");
    if !keep.is_file() || std::env::var_os("RAPIER_DEMO_SAVE_SCREENSHOT").is_some() {
        std::fs::copy(&shot, &keep).expect("keep the screenshot");
    }
    let _ = std::fs::remove_dir_all(&tmp);
}
