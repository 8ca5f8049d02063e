//! Tests written to kill the mutants that cargo-mutants left alive in `fmu/src` (see
//! `docs/mutants-fmu.md`). Each one checks a rule against an independent reference: the FMI 2.0
//! standard, the core crate's public API (`suspension`), the documented behaviour of the binaries,
//! or a closed form.

mod common;

use common::state::forge;
use common::{Fmi2, Fmu, ERR, OK};
use std::ffi::c_void;
use std::path::{Path, PathBuf};
use std::process::Command;
use suspension::shock::{ChangingStiffnessShock, MountMotion, ShockParams};
use suspension_fmu::{quarter_car, shock};

/// A fresh scratch directory for one test (removed first if a previous run left it).
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fmu-mutants-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

// ---------------------------------------------------------------------------------------------
// `package-fmu`
// ---------------------------------------------------------------------------------------------

/// `package-fmu` copied into `<root>/<profile>/` next to a copy of the shared library, so that
/// it writes `<root>/fmu/` and nothing in the real target directory.
fn package_fmu_in(root: &Path, profile: &str, with_library: bool) -> PathBuf {
    let dir = root.join(profile);
    std::fs::create_dir_all(&dir).unwrap();
    let exe = dir.join("package-fmu");
    std::fs::copy(env!("CARGO_BIN_EXE_package-fmu"), &exe).unwrap();
    if with_library {
        std::fs::copy(common::library_path(), dir.join("libsuspension_fmu.so")).unwrap();
    }
    exe
}

/// A stand-in for cargo that records its arguments in `<root>/cargo-args` and exits with `code`.
fn fake_cargo(root: &Path, code: i32) -> PathBuf {
    let p = root.join("fake-cargo");
    std::fs::write(
        &p,
        format!(
            "#!/bin/sh\necho \"$@\" > '{}'\nexit {code}\n",
            root.join("cargo-args").display()
        ),
    )
    .unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o755)).unwrap();
    p
}

/// The current model descriptions written into `<root>/md/`.
fn fresh_descriptions(root: &Path) -> PathBuf {
    let md = root.join("md");
    std::fs::create_dir_all(&md).unwrap();
    for info in suspension_fmu::fmi2_models() {
        std::fs::write(
            md.join(format!("{}.xml", info.identifier)),
            info.model_description(),
        )
        .unwrap();
    }
    for info in suspension_fmu::models() {
        std::fs::create_dir_all(md.join("fmi3")).unwrap();
        std::fs::write(
            md.join(format!("fmi3/{}.xml", info.identifier)),
            suspension_fmu::fmi3::description::model_description(info),
        )
        .unwrap();
    }
    md
}

struct Run {
    ok: bool,
    stdout: String,
    stderr: String,
}

fn run(mut cmd: Command) -> Run {
    let out = cmd.output().expect("runs");
    Run {
        ok: out.status.success(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// The entry `name` of the archive at `path`.
fn zip_entry(path: &Path, name: &str) -> Vec<u8> {
    use std::io::Read;
    let mut zip = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    let mut v = Vec::new();
    zip.by_name(name).unwrap().read_to_end(&mut v).unwrap();
    v
}

#[test]
fn package_fmu_builds_the_library_in_its_profile_checks_descriptions_and_writes_both_fmus() {
    let root = scratch("package-ok");
    let md = fresh_descriptions(&root);
    for (profile, release) in [("release", true), ("debug", false)] {
        let exe = package_fmu_in(&root, profile, true);
        let mut cmd = Command::new(&exe);
        cmd.arg("--model-descriptions")
            .arg(&md)
            .env("CARGO", fake_cargo(&root, 0));
        let r = run(cmd);
        assert!(r.ok, "{profile}: {}", r.stderr);
        // Run through cargo it builds the cdylib first, in the profile it was built in.
        let args = std::fs::read_to_string(root.join("cargo-args")).unwrap();
        let want = if release {
            "build -p suspension-fmu --lib --release"
        } else {
            "build -p suspension-fmu --lib"
        };
        assert_eq!(args.trim(), want, "{profile}");
        // Matching descriptions are left alone; both archives are written from the library.
        assert!(!r.stdout.contains("updated"), "{}", r.stdout);
        let so = std::fs::read(common::library_path()).unwrap();
        for info in suspension_fmu::fmi2_models() {
            let fmu = root.join("fmu").join(format!("{}.fmu", info.identifier));
            assert!(r.stdout.contains(&format!("wrote {}", fmu.display())));
            assert_eq!(
                zip_entry(&fmu, "modelDescription.xml"),
                info.model_description().into_bytes()
            );
            assert_eq!(
                zip_entry(&fmu, &format!("binaries/linux64/{}.so", info.identifier)),
                so
            );
            // And the FMI 3.0 archive, with FMI 3.0's platform folder.
            let fmu3 = root
                .join("fmu/fmi3")
                .join(format!("{}.fmu", info.identifier));
            if info.co_simulation_only {
                // The controller is FMI 2.0 Co-Simulation only: no FMI 3.0 archive.
                assert!(!fmu3.exists(), "{}", fmu3.display());
                continue;
            }
            assert!(r.stdout.contains(&format!("wrote {}", fmu3.display())));
            assert_eq!(
                zip_entry(&fmu3, "modelDescription.xml"),
                suspension_fmu::fmi3::description::model_description(info).into_bytes()
            );
            assert_eq!(
                zip_entry(
                    &fmu3,
                    &format!("binaries/x86_64-linux/{}.so", info.identifier)
                ),
                so
            );
        }
        std::fs::remove_dir_all(root.join("fmu")).unwrap();
    }
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn package_fmu_fails_without_a_library_or_when_cargo_fails() {
    let root = scratch("package-fail");
    let md = fresh_descriptions(&root);
    // The library build fails: nothing is packaged.
    let exe = package_fmu_in(&root, "release", true);
    let mut cmd = Command::new(&exe);
    cmd.arg("--model-descriptions")
        .arg(&md)
        .env("CARGO", fake_cargo(&root, 1));
    let r = run(cmd);
    assert!(!r.ok);
    assert!(
        r.stderr.contains("building the shared library failed"),
        "{}",
        r.stderr
    );
    assert!(!root.join("fmu").exists());
    // Not run through cargo and no library next to it.
    let exe = package_fmu_in(&root, "bare", false);
    let mut cmd = Command::new(&exe);
    cmd.arg("--model-descriptions").arg(&md).env_remove("CARGO");
    let r = run(cmd);
    assert!(!r.ok);
    assert!(r.stderr.contains("not found"), "{}", r.stderr);
    assert!(!root.join("fmu").exists());
    // `--model-descriptions` without a directory.
    let mut cmd = Command::new(root.join("release").join("package-fmu"));
    cmd.arg("--model-descriptions").env_remove("CARGO");
    let r = run(cmd);
    assert!(!r.ok);
    assert!(r.stderr.contains("needs a directory"), "{}", r.stderr);
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn package_fmu_refuses_a_stale_description_unless_told_to_update_it() {
    let root = scratch("package-stale");
    let md = fresh_descriptions(&root);
    let exe = package_fmu_in(&root, "release", true);
    let stale_path = md.join(format!("{}.xml", shock::INFO.identifier));
    let stale = "<fmiModelDescription/>\n";
    std::fs::write(&stale_path, stale).unwrap();
    // Refused, the stale copy untouched and no archive written.
    let mut cmd = Command::new(&exe);
    cmd.arg("--model-descriptions").arg(&md).env_remove("CARGO");
    let r = run(cmd);
    assert!(!r.ok);
    assert!(r.stderr.contains("differs"), "{}", r.stderr);
    assert_eq!(std::fs::read_to_string(&stale_path).unwrap(), stale);
    assert!(!root.join("fmu").exists());
    // With --update-model-descriptions: rewritten, said so, and packaged.
    let mut cmd = Command::new(&exe);
    cmd.arg("--update-model-descriptions")
        .arg("--model-descriptions")
        .arg(&md)
        .env_remove("CARGO");
    let r = run(cmd);
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(
        std::fs::read_to_string(&stale_path).unwrap(),
        shock::INFO.model_description()
    );
    assert_eq!(r.stdout.matches("updated").count(), 1, "{}", r.stdout);
    assert!(root
        .join("fmu")
        .join(format!("{}.fmu", shock::INFO.identifier))
        .exists());
    std::fs::remove_dir_all(&root).unwrap();
}

// ---------------------------------------------------------------------------------------------
// `shock-reference`
// ---------------------------------------------------------------------------------------------

/// Mount samples (time, x_chassis, v_chassis, x_wheel, v_wheel) on an uneven grid.
const SAMPLES: [[f64; 5]; 5] = [
    [0.0, 0.0, 0.0, 0.0, 0.0],
    [0.002, 0.001, 0.5, -0.002, -1.0],
    [0.0025, 0.0013, 0.7, -0.0021, -0.2],
    [0.006, -0.004, -1.2, 0.003, 0.9],
    [0.013, 0.002, 0.3, 0.0, 0.0],
];

/// What `shock-reference` is documented to do, through the core's element: start relaxed on
/// the first sample, then from sample to sample with the motion linear between them (or held).
fn core_reference(c1: f64, preload: f64, hold: bool) -> Vec<[f64; 7]> {
    let m = |r: &[f64; 5]| MountMotion {
        x_chassis: r[1],
        v_chassis: r[2],
        x_wheel: r[3],
        v_wheel: r[4],
    };
    let params = ShockParams {
        preload,
        ..ShockParams::default()
    };
    let mut s = ChangingStiffnessShock::new(params, c1).unwrap();
    s.set_mounts(m(&SAMPLES[0])).unwrap();
    s.settle();
    let row = |t: f64, s: &ChangingStiffnessShock| {
        let o = s.outputs();
        [
            t,
            o.f_chassis,
            o.f_wheel,
            o.z1,
            o.z1_dot,
            o.damper_force,
            o.travel,
        ]
    };
    let mut rows = vec![row(SAMPLES[0][0], &s)];
    for w in SAMPLES.windows(2) {
        s.set_mounts(m(&w[0])).unwrap();
        let end = if hold { m(&w[0]) } else { m(&w[1]) };
        s.advance(w[1][0] - w[0][0], end).unwrap();
        rows.push(row(w[1][0], &s));
    }
    rows
}

fn shock_reference(dir: &Path, args: &[&str]) -> (Run, Vec<Vec<f64>>) {
    let input = dir.join("in.csv");
    let output = dir.join("out.csv");
    let mut csv = String::from("time,x_chassis,v_chassis,x_wheel,v_wheel\n");
    for r in SAMPLES {
        let cells: Vec<String> = r.iter().map(|v| format!("{v:?}")).collect();
        csv.push_str(&cells.join(","));
        csv.push('\n');
    }
    std::fs::write(&input, csv).unwrap();
    let _ = std::fs::remove_file(&output);
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_shock-reference"));
    cmd.arg(&input).arg(&output).args(args);
    let r = run(cmd);
    let rows = std::fs::read_to_string(&output)
        .map(|t| {
            assert!(t.starts_with("time,f_chassis,f_wheel,z1,z1_dot,damper_force,travel\n"));
            t.lines()
                .skip(1)
                .map(|l| l.split(',').map(|c| c.parse::<f64>().unwrap()).collect())
                .collect()
        })
        .unwrap_or_default();
    (r, rows)
}

#[test]
fn shock_reference_is_the_core_element_on_the_samples() {
    let dir = scratch("shock-reference");
    for (args, c1, preload, hold) in [
        (vec![], 2239.2128, 0.0, false),
        (vec!["--hold"], 2239.2128, 0.0, true),
        (
            vec!["--c1", "830.5", "--preload", "1962", "--hold"],
            830.5,
            1962.0,
            true,
        ),
        (
            vec!["--preload", "-250", "--c1", "4000"],
            4000.0,
            -250.0,
            false,
        ),
    ] {
        let (r, rows) = shock_reference(&dir, &args);
        assert!(r.ok, "{args:?}: {}", r.stderr);
        let want = core_reference(c1, preload, hold);
        assert_eq!(rows.len(), want.len(), "{args:?}");
        // Tolerance 0: the same core code on the same numbers, printed with `{:?}` (shortest
        // round-trip), so the binary's numbers are the element's bit for bit (measured: 0).
        for (got, want) in rows.iter().zip(&want) {
            assert_eq!(got.as_slice(), want.as_slice(), "{args:?}");
        }
        // The settings compared really change the result.
        if c1 != 2239.2128 {
            assert_ne!(want, core_reference(2239.2128, 0.0, hold));
        }
    }
    assert_ne!(
        core_reference(2239.2128, 0.0, true),
        core_reference(2239.2128, 0.0, false)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn shock_reference_refuses_bad_arguments_and_files() {
    let dir = scratch("shock-reference-bad");
    // No arguments: usage, and a failing exit status.
    let r = run(Command::new(env!("CARGO_BIN_EXE_shock-reference")));
    assert!(!r.ok);
    assert!(r.stderr.contains("usage"), "{}", r.stderr);
    // A flag without its number.
    let (r, rows) = shock_reference(&dir, &["--c1"]);
    assert!(!r.ok && rows.is_empty());
    assert!(r.stderr.contains("--c1 needs a number"), "{}", r.stderr);
    let (r, _) = shock_reference(&dir, &["--preload", "x"]);
    assert!(
        r.stderr.contains("--preload needs a number"),
        "{}",
        r.stderr
    );
    // A row with four columns.
    let input = dir.join("short.csv");
    std::fs::write(
        &input,
        "time,x_chassis,v_chassis,x_wheel,v_wheel\n0,0,0,0\n",
    )
    .unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_shock-reference"));
    cmd.arg(&input).arg(dir.join("o.csv"));
    let r = run(cmd);
    assert!(!r.ok);
    assert!(
        r.stderr.contains("line 2: expected 5 columns"),
        "{}",
        r.stderr
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

// ---------------------------------------------------------------------------------------------
// Handles and the model identity of states
// ---------------------------------------------------------------------------------------------

#[test]
fn component_handles_carry_their_tag_and_a_handle_without_it_is_refused() {
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    f.init();
    let c = f.c as usize as u64;
    // exports.rs: the high 16 bits of every component handle are "SU".
    assert_eq!(c >> 48, 0x5355, "{c:#x}");
    // The same index and generation without the tag is not a handle the FMU gave.
    let untagged = (c & ((1 << 48) - 1)) as usize as *mut c_void;
    let mut v = [0.0];
    let s = unsafe { (api.fmi2GetReal)(untagged, [2u32].as_ptr(), 1, v.as_mut_ptr()) };
    assert_eq!(s, ERR);
    assert_eq!(f.get(&[2]).0, OK);
}

#[test]
fn each_model_restores_its_own_states_and_refuses_the_other_models() {
    let api = Fmi2::load();
    let (qc, sh) = (Fmu::quarter_car(&api), Fmu::shock(&api));
    for f in [&qc, &sh] {
        f.init();
        assert_eq!(f.step(0.0, 0.001), OK);
    }
    let (qc_state, sh_state) = (qc.serialize(), sh.serialize());
    // fmi2DeSerializeFMUstate + fmi2SetFMUstate of its own state: restored bit for bit.
    for (f, own) in [(&qc, &qc_state), (&sh, &sh_state)] {
        assert_eq!(f.step(0.001, 0.001), OK);
        assert_eq!(f.restore(own), OK, "{:?}", f.errors());
        assert_eq!(&f.serialize(), own);
    }
    // The other model's state: refused as such (the model hash in the header), not later.
    for (f, foreign, id) in [
        (&qc, &sh_state, quarter_car::INFO.identifier),
        (&sh, &qc_state, shock::INFO.identifier),
    ] {
        f.errors();
        assert_eq!(f.restore(foreign), ERR);
        f.assert_error(&format!("serialized state is of another model, not {id}"));
    }
}

#[test]
fn more_instances_than_one_chunk_of_slots_live_side_by_side() {
    // In a fresh process, so that the instance table starts empty (the other tests of this
    // binary instantiate and free on other threads).
    let out = Command::new(std::env::current_exe().unwrap())
        .args([
            "--ignored",
            "--exact",
            "instance_table_from_empty",
            "--test-threads=1",
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && text.contains("1 passed"),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
#[ignore = "run in a fresh process by more_instances_than_one_chunk_of_slots_live_side_by_side"]
fn instance_table_from_empty() {
    // The instance table grows by chunks of 64 slots: 150 live instances span three chunks.
    let api = Fmi2::load();
    let fmus: Vec<Fmu> = (0..150).map(|_| Fmu::quarter_car(&api)).collect();
    let mut handles: Vec<usize> = fmus.iter().map(|f| f.c as usize).collect();
    handles.sort_unstable();
    handles.dedup();
    assert_eq!(handles.len(), fmus.len(), "every handle is distinct");
    // Each one holds its own value (c1 = 1000 + i, inside the Damping domain [0, 1e6]).
    for (i, f) in fmus.iter().enumerate() {
        assert_eq!(f.setup(0.0, None), OK);
        assert_eq!(f.enter(), OK);
        assert_eq!(f.set(&[quarter_car::VR_C1], &[1000.0 + i as f64]), OK);
    }
    for (i, f) in fmus.iter().enumerate() {
        assert_eq!(f.get(&[quarter_car::VR_C1]), (OK, vec![1000.0 + i as f64]));
    }
    // Freed, every handle is refused; new instances reuse the slots with new handles.
    let old: Vec<*mut c_void> = fmus.iter().map(|f| f.c).collect();
    drop(fmus);
    for &c in &old {
        let mut v = [0.0];
        let s = unsafe { (api.fmi2GetReal)(c, [1u32].as_ptr(), 1, v.as_mut_ptr()) };
        assert_eq!(s, ERR);
    }
    let again: Vec<Fmu> = (0..150).map(|_| Fmu::shock(&api)).collect();
    for f in &again {
        assert!(!old.contains(&f.c));
        f.init();
    }
}

#[test]
fn state_handles_carry_their_tag_and_a_handle_without_it_is_refused() {
    let api = Fmi2::load();
    let f = Fmu::shock(&api);
    f.init();
    let mut st: *mut c_void = std::ptr::null_mut();
    assert_eq!(unsafe { (api.fmi2GetFMUstate)(f.c, &mut st) }, OK);
    let k = st as usize as u64;
    // exports.rs: the high 16 bits of every FMU-state handle are "ST".
    assert_eq!(k >> 48, 0x5354, "{k:#x}");
    let untagged = (k & ((1 << 48) - 1)) as usize as *mut c_void;
    f.errors();
    assert_eq!(unsafe { (api.fmi2SetFMUstate)(f.c, untagged) }, ERR);
    f.assert_error("not a live state");
    let mut n = 0usize;
    assert_eq!(
        unsafe { (api.fmi2SerializedFMUstateSize)(f.c, untagged, &mut n) },
        ERR
    );
    assert_eq!(unsafe { (api.fmi2SetFMUstate)(f.c, st) }, OK);
    assert_eq!(unsafe { (api.fmi2FreeFMUstate)(f.c, &mut st) }, OK);
}

#[test]
fn an_array_of_exactly_max_array_elements_is_plausible() {
    // exports.rs: lengths above MAX_ARRAY = 2^24 are refused as implausible; 2^24 itself is
    // accepted (the Integer functions then refuse the first value reference as unknown, without
    // reading the value array).
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    f.init();
    let n = suspension_fmu::exports::MAX_ARRAY;
    assert_eq!(n, 1 << 24);
    let vrs = vec![0u32; n];
    let mut value = [0i32; 1];
    for (len, needle) in [
        (n, "unknown value reference 0"),
        (n + 1, "array length 16777217 is not plausible"),
    ] {
        f.errors();
        let s = unsafe { (api.fmi2GetInteger)(f.c, vrs.as_ptr(), len, value.as_mut_ptr()) };
        assert_eq!(s, ERR);
        f.assert_error(needle);
    }
}

// ---------------------------------------------------------------------------------------------
// The instance: its accessors, the communication-point tolerance, unsupported functions
// ---------------------------------------------------------------------------------------------

#[test]
fn instance_accessors_report_name_model_mode_and_time() {
    use suspension_fmu::instance::{Instance, Mode};
    let model = suspension_fmu::model::model_for_guid(&suspension_fmu::guids().1).unwrap();
    let mut inst = Instance::new(
        "strut front left",
        suspension_fmu::instance::Interface::CoSimulation,
        model,
        None,
        std::ptr::null_mut(),
        false,
    );
    assert_eq!(inst.name(), "strut front left");
    assert_eq!(inst.info().identifier, shock::INFO.identifier);
    assert_eq!(inst.mode(), Mode::Instantiated);
    inst.setup_experiment(0.25, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    assert_eq!(inst.mode(), Mode::StepComplete);
    let h = 0.001;
    let mut t = 0.25;
    for _ in 0..3 {
        inst.do_step(t, h).unwrap();
        t += h;
        // The time after each step is the communication point plus the step, as given.
        assert_eq!(inst.time(), t);
        assert_eq!(inst.last_successful_time(), t);
    }
}

#[test]
fn the_communication_point_tolerance_is_relative_above_one_second() {
    // instance.rs: |currentCommunicationPoint − time| ≤ 1e-9·max(1, |time|).
    use suspension_fmu::instance::time_tolerance;
    assert_eq!(time_tolerance(0.0), 1e-9);
    assert_eq!(time_tolerance(-0.5), 1e-9);
    assert_eq!(time_tolerance(1e6), 1e-3);
    assert_eq!(time_tolerance(-2e6), 2e-3);
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    let t0 = 1e6;
    assert_eq!(f.setup(t0, None), OK);
    assert_eq!(f.enter(), OK);
    assert_eq!(f.exit(), OK);
    // 0.4 ms off at t = 1e6 s is within the 1 ms tolerance; the step then ends on t + h.
    assert_eq!(f.step(t0 + 4e-4, 0.01), OK, "{:?}", f.errors());
    let mut now = 0.0;
    let s = unsafe { (api.fmi2GetRealStatus)(f.c, 2, &mut now) };
    assert_eq!((s, now), (OK, t0 + 4e-4 + 0.01));
    // 2 ms off is refused.
    assert_eq!(f.step(now + 2e-3, 0.01), ERR);
    f.assert_error("does not match the FMU's time");
}

#[test]
fn unsupported_functions_are_refused_as_such_in_legal_states() {
    // FMI 2.0 allows fmi2GetRealOutputDerivatives in stepComplete, stepFailed and terminated:
    // there it is refused because the capability flag says it is not provided, not as an
    // illegal call sequence. fmi2GetDirectionalDerivative (provided) answers wherever
    // fmi2GetReal is allowed.
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    let (vr, order) = ([2u32], [1i32]);
    let out_ders = |f: &Fmu| unsafe {
        let mut v = [0.0];
        (api.fmi2GetRealOutputDerivatives)(f.c, vr.as_ptr(), 1, order.as_ptr(), v.as_mut_ptr())
    };
    let dir_der = |f: &Fmu| unsafe {
        let mut dv = [0.0];
        (api.fmi2GetDirectionalDerivative)(
            f.c,
            vr.as_ptr(),
            1,
            [0u32].as_ptr(),
            1,
            [1.0].as_ptr(),
            dv.as_mut_ptr(),
        )
    };
    // Instantiated: both out of sequence.
    assert_eq!(out_ders(&f), ERR);
    f.assert_error("fmi2GetRealOutputDerivatives: Illegal call sequence");
    assert_eq!(dir_der(&f), ERR);
    f.assert_error("fmi2GetDirectionalDerivative: Illegal call sequence");
    // Initialization mode: directional derivatives are in sequence (∂z/∂x = 0: z is a state),
    // output derivatives not.
    assert_eq!(f.setup(0.0, None), OK);
    assert_eq!(f.enter(), OK);
    assert_eq!(dir_der(&f), OK);
    assert_eq!(out_ders(&f), ERR);
    f.assert_error("Illegal call sequence");
    // Step complete and terminated: both in sequence, both not provided.
    assert_eq!(f.exit(), OK);
    for terminate in [false, true] {
        if terminate {
            assert_eq!(unsafe { (api.fmi2Terminate)(f.c) }, OK);
        }
        assert_eq!(out_ders(&f), ERR);
        f.assert_error("not provided (maxOutputDerivativeOrder = 0)");
        assert_eq!(dir_der(&f), OK);
    }
}

#[test]
fn logs_answers_whether_a_category_is_on() {
    use suspension_fmu::instance::{Instance, LogCategory};
    let model = suspension_fmu::model::model_for_guid(&suspension_fmu::guids().0).unwrap();
    // loggingOn = false: the status categories are on anyway, events and logAll off.
    let mut inst = Instance::new(
        "qc",
        suspension_fmu::instance::Interface::CoSimulation,
        model,
        None,
        std::ptr::null_mut(),
        false,
    );
    assert!(inst.logs(LogCategory::Error) && inst.logs(LogCategory::Warning));
    assert!(!inst.logs(LogCategory::Events) && !inst.logs(LogCategory::All));
    // One category on: that one only.
    inst.set_debug_logging(true, &["logEvents".into()]).unwrap();
    assert!(inst.logs(LogCategory::Events) && !inst.logs(LogCategory::All));
    // Everything off, then logAll on: every category is logged.
    inst.set_debug_logging(false, &[]).unwrap();
    assert!(!inst.logs(LogCategory::Error) && !inst.logs(LogCategory::Events));
    inst.set_debug_logging(true, &["logAll".into()]).unwrap();
    assert!(inst.logs(LogCategory::Error) && inst.logs(LogCategory::Events));
}

#[test]
fn a_stop_time_equal_to_the_start_time_is_valid() {
    // FMI 2.0 requires stopTime ≥ startTime when defined: equal is allowed, before is not.
    let api = Fmi2::load();
    let f = Fmu::shock(&api);
    assert_eq!(f.setup(1.5, Some(1.5)), OK, "{:?}", f.errors());
    assert_eq!(f.enter(), OK);
    assert_eq!(f.exit(), OK);
    // The instance restores the state it gives (stop = start).
    let state = f.serialize();
    assert_eq!(f.restore(&state), OK, "{:?}", f.errors());
    assert_eq!(f.serialize(), state);
    // No step fits before the stop time.
    assert_eq!(f.step(1.5, 0.001), ERR);
    f.assert_error("would pass stopTime");
    let g = Fmu::shock(&api);
    assert_eq!(g.setup(1.5, Some(1.4999)), ERR);
    g.assert_error("is before startTime");
}

#[test]
fn a_road_derivative_given_before_initialisation_reaches_the_tyre_force() {
    // ẋ set while instantiated is the road's derivative from the first communication point on:
    // at rest (y = x, ẏ = 0) tire_force = k3(y − x) + c2(ẏ − ẋ) = −c2·ẋ.
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    let xdot = 0.5;
    assert_eq!(f.der(&[quarter_car::VR_X], &[xdot]), OK);
    f.init();
    let vr = |n: &str| quarter_car::INFO.vr(n).unwrap();
    let (s, v) = f.get(&[vr("c2"), vr("tire_force"), vr("y_dot")]);
    assert_eq!(s, OK);
    assert_eq!(v[2], 0.0);
    // Tolerance: one rounding of c2·ẋ (measured: exact).
    assert!((v[1] + v[0] * xdot).abs() <= 1e-12 * v[0] * xdot, "{v:?}");
    assert!(v[1] != 0.0);
}

#[test]
fn setting_an_output_is_refused_as_an_output() {
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    f.init();
    let before = f.serialize();
    let z = quarter_car::INFO.vr("z").unwrap();
    assert_eq!(f.set(&[z], &[0.1]), ERR);
    f.assert_error("`z` is an output and cannot be set");
    assert_eq!(f.serialize(), before);
}

#[test]
fn the_time_tolerances_are_inclusive() {
    use suspension_fmu::instance::time_tolerance;
    let api = Fmi2::load();
    // A communication point exactly the tolerance away from the FMU's time is accepted.
    let f = Fmu::quarter_car(&api);
    f.init();
    assert_eq!(f.step(time_tolerance(0.0), 0.001), OK, "{:?}", f.errors());
    // A step that ends exactly the tolerance past stopTime is accepted: the end time t + h
    // equals stop + 1e-9·max(1, |stop|) bit for bit (t = 0).
    let stop = 1.0;
    let g = Fmu::shock(&api);
    assert_eq!(g.setup(0.0, Some(stop)), OK);
    assert_eq!(g.enter(), OK);
    assert_eq!(g.exit(), OK);
    let h = stop + time_tolerance(stop);
    assert_eq!(g.step(0.0, h), OK, "{:?}", g.errors());
    // The instance restores the state it gives there (time = stop + tolerance exactly).
    let at_stop = g.serialize();
    assert_eq!(g.restore(&at_stop), OK, "{:?}", g.errors());
    assert_eq!(g.serialize(), at_stop);
    // One ulp more is refused.
    let g = Fmu::shock(&api);
    assert_eq!(g.setup(0.0, Some(stop)), OK);
    assert_eq!(g.enter(), OK);
    assert_eq!(g.exit(), OK);
    assert_eq!(g.step(0.0, f64::from_bits(h.to_bits() + 1)), ERR);
    g.assert_error("would pass stopTime");
}

#[test]
fn short_states_are_refused_as_truncated_and_an_empty_one_as_inconsistent() {
    use suspension_fmu::variables::fnv1a_128;
    let api = Fmi2::load();
    let f = Fmu::shock(&api);
    f.init();
    let good = f.serialize();
    // Header (magic 8, model hash 16, version 4, count 4) and checksum 16: 48 bytes at least.
    for n in [0, 7, 20, 30, 40, 47] {
        f.errors();
        assert_eq!(f.restore(&good[..n]), ERR, "{n} bytes");
        f.assert_error(&format!("serialized state of {n} bytes is truncated"));
    }
    // 48 bytes: a well-formed header with no numbers and a right checksum; it is long enough
    // to read, and refused because it holds no state.
    let mut empty = good[..24].to_vec();
    empty.extend(1u32.to_le_bytes());
    empty.extend(0u32.to_le_bytes());
    let sum = fnv1a_128(&empty);
    empty.extend(sum.to_le_bytes());
    assert_eq!(empty.len(), 48);
    f.errors();
    assert_eq!(f.restore(&empty), ERR);
    f.assert_error("serialized state is inconsistent");
    assert_eq!(f.serialize(), good);
}

#[test]
fn forged_states_with_a_bad_stop_time_or_too_few_numbers_are_refused() {
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    assert_eq!(f.setup(0.0, Some(1.0)), OK);
    assert_eq!(f.enter(), OK);
    assert_eq!(f.exit(), OK);
    let good = f.serialize();
    // The forging itself is sound: unchanged numbers restore.
    assert_eq!(forge(&good, |_| {}), good);
    assert_eq!(f.restore(&forge(&good, |_| {})), OK);
    // nums: [mode, time, start, stop, n, values.., derivatives.., model count, model..]
    type Change = Box<dyn Fn(&mut Vec<f64>)>;
    let cases: [(&str, Change); 5] = [
        // A stop time outside the Time domain [-1e9, 1e9] s, after start and time.
        ("stop outside the domain", Box::new(|v| v[3] = 2e9)),
        // A stop time before the start time, but not before the time.
        (
            "stop before start",
            Box::new(|v| {
                v[1] = 0.0;
                v[2] = 1.0;
                v[3] = 0.5;
            }),
        ),
        // A stop time more than the tolerance before the time.
        (
            "stop before time",
            Box::new(|v| {
                v[1] = 0.7;
                v[3] = 0.5;
            }),
        ),
        // Fewer numbers than the values and derivatives need (the count still says n = 21):
        // 6 + 2·21 = 48 at least; 10 is fewer than 6 + 21, 30 more than 6 + 2 + 21.
        ("10 numbers", Box::new(|v| v.truncate(10))),
        ("30 numbers", Box::new(|v| v.truncate(30))),
    ];
    for (what, change) in cases {
        let forged = forge(&good, change);
        f.errors();
        assert_eq!(f.restore(&forged), ERR, "{what}");
        let e = f.errors();
        assert!(
            e.iter()
                .any(|m| m.contains("serialized state is inconsistent"))
                && !e.iter().any(|m| m.contains("internal error")),
            "{what}: {e:?}"
        );
        assert_eq!(f.serialize(), good, "{what}");
    }
}

// ---------------------------------------------------------------------------------------------
// The archive's documentation
// ---------------------------------------------------------------------------------------------

#[test]
fn documentation_has_each_models_equations_and_the_dependencies_of_outputs_only() {
    use suspension_fmu::package::documentation;
    let qc = documentation(&quarter_car::INFO);
    let sh = documentation(&shock::INFO);
    // Each model's own equations (README, "Semantics"), not the other's.
    assert!(qc.contains("m1·z̈  = −k1(z − y) − k2(z − z1)"));
    assert!(!qc.contains("f_chassis ="));
    assert!(sh.contains("f_chassis = −k1(x_chassis − x_wheel) − k2(x_chassis − z1) + preload"));
    assert!(!sh.contains("m1·z̈"));
    // The rows: vr, name, causality, unit, start, [min, max], direct dependencies (outputs
    // only: the inputs named in the model structure, or "none (state only)"), description.
    for row in [
        "<tr><td>0</td><td><code>x</code></td><td>input</td><td>m</td><td>0</td><td>[-1e4, 1e4]</td><td></td>",
        "<tr><td>2</td><td><code>z</code></td><td>output</td><td>m</td><td></td><td></td><td>none (state only)</td>",
        "<tr><td>10</td><td><code>damper_force</code></td><td>output</td><td>N</td><td></td><td></td><td>x, c1</td>",
        "<tr><td>14</td><td><code>m1</code></td><td>parameter</td><td>kg</td><td>200</td><td>[0.001, 1e5]</td><td></td>",
    ] {
        assert!(qc.contains(row), "missing {row}");
    }
    for row in [
        "<tr><td>5</td><td><code>f_chassis</code></td><td>output</td><td>N</td><td></td><td></td><td>",
        "<tr><td>1</td><td><code>x_chassis</code></td><td>input</td><td>m</td><td>0</td><td>[-1e4, 1e4]</td><td></td>",
    ] {
        assert!(sh.contains(row), "missing {row}");
    }
}

// ---------------------------------------------------------------------------------------------
// The models behind the FMUs, through the `Model` trait
// ---------------------------------------------------------------------------------------------

/// Every variable's start value (0 for outputs), as the instance hands them to a model.
fn start_values(info: &suspension_fmu::variables::ModelInfo) -> Vec<f64> {
    info.variables
        .iter()
        .map(|v| v.start.unwrap_or(0.0))
        .collect()
}

#[test]
fn a_models_output_is_a_number_for_its_computed_variables_only() {
    use suspension_fmu::model::{DynModel, Glued};
    let models: [Box<dyn DynModel>; 2] = [
        Box::<Glued<quarter_car::QuarterCarFmu>>::default(),
        Box::<Glued<shock::ShockFmu>>::default(),
    ];
    for mut m in models {
        let info = m.info();
        let n = info.variables.len() as u32;
        // Unconfigured: nothing to answer.
        assert!(
            (0..n + 2).all(|vr| m.output(vr).is_nan()),
            "{}",
            info.identifier
        );
        m.configure(&start_values(info)).unwrap();
        for vr in 0..n + 2 {
            let is_output = info.variable(vr).is_some_and(|v| v.causality.is_computed());
            assert_eq!(
                m.output(vr).is_finite(),
                is_output,
                "{} vr {vr}",
                info.identifier
            );
        }
    }
}

#[test]
fn a_state_restored_into_an_instance_with_other_parameters_runs_with_the_states_parameters() {
    // FMI 2.0: a state may be restored into another instance of the same model; it brings its
    // fixed parameters, and the restored instance must then run exactly as the one that gave it.
    let api = Fmi2::load();
    for (guid, param, value, input) in [
        (&suspension_fmu::guids().0, "m1", 260.0, "x"),
        (&suspension_fmu::guids().1, "k2", 5.0e4, "x_chassis"),
    ] {
        let (a, b) = (Fmu::new(&api, guid, "a"), Fmu::new(&api, guid, "b"));
        let info = suspension_fmu::models()
            .into_iter()
            .find(|m| &m.guid() == guid)
            .unwrap();
        let (p, x) = (info.vr(param).unwrap(), info.vr(input).unwrap());
        assert_eq!(a.set(&[p], &[value]), OK);
        for f in [&a, &b] {
            f.init();
            assert_eq!(f.set(&[x], &[0.01]), OK);
            assert_eq!(f.step(0.0, 0.002), OK);
        }
        let state = a.serialize();
        assert_eq!(b.restore(&state), OK, "{:?}", b.errors());
        assert_eq!(b.get(&[p]), (OK, vec![value]));
        // Then both run on the same input, bit for bit.
        for k in 1..20 {
            let t = 0.002 * k as f64;
            for f in [&a, &b] {
                assert_eq!(f.set(&[x], &[0.01 + 0.001 * k as f64]), OK);
                assert_eq!(f.step(t, 0.002), OK);
            }
            assert_eq!(a.all(), b.all(), "{} step {k}", info.identifier);
        }
    }
}

#[test]
fn a_shock_parameter_set_during_initialisation_is_the_one_the_element_runs_with() {
    // k2 changed in initialization mode (after the element was first built on entering it):
    // the run is the core element's with that k2, bit for bit (the same code on the same
    // numbers; measured difference 0).
    let api = Fmi2::load();
    let f = Fmu::shock(&api);
    let vr = |n: &str| shock::INFO.vr(n).unwrap();
    let k2 = 5.0e4;
    assert_eq!(f.setup(0.0, None), OK);
    assert_eq!(f.enter(), OK);
    assert_eq!(f.set(&[vr("k2")], &[k2]), OK);
    assert_eq!(f.exit(), OK);
    let params = ShockParams {
        k2,
        ..suspension::shock::TABLE_1_SHOCK
    };
    assert_ne!(k2, suspension::shock::TABLE_1_SHOCK.k2);
    let c1 = shock::VARIABLES[shock::VR_C1 as usize].start.unwrap();
    let mut core = ChangingStiffnessShock::new(params, c1).unwrap();
    core.set_mounts(MountMotion::default()).unwrap();
    core.settle();
    let h = 0.001;
    for k in 0..30 {
        let m = MountMotion {
            x_chassis: 0.002 * (k as f64 * 0.3).sin(),
            v_chassis: 0.0,
            x_wheel: 0.0,
            v_wheel: 0.1,
        };
        assert_eq!(
            f.set(
                &[
                    vr("x_chassis"),
                    vr("v_chassis"),
                    vr("x_wheel"),
                    vr("v_wheel")
                ],
                &[m.x_chassis, m.v_chassis, m.x_wheel, m.v_wheel]
            ),
            OK
        );
        assert_eq!(f.step(h * k as f64, h), OK);
        core.set_mounts(m).unwrap();
        core.advance(h, m).unwrap();
        let o = core.outputs();
        let (s, got) = f.get(&[
            vr("f_chassis"),
            vr("f_wheel"),
            vr("z1"),
            vr("z1_dot"),
            vr("damper_force"),
            vr("travel"),
        ]);
        assert_eq!(s, OK);
        assert_eq!(
            got,
            [
                o.f_chassis,
                o.f_wheel,
                o.z1,
                o.z1_dot,
                o.damper_force,
                o.travel
            ],
            "step {k}"
        );
    }
}

#[test]
fn a_refused_model_step_leaves_the_model_and_its_inputs_unchanged() {
    // Through the `Model` trait: a step the core refuses (h ≤ 0, NaN) is an error and changes
    // nothing, neither the model's state nor the input values handed in.
    use suspension_fmu::model::{DynModel, Glued};
    let models: [Box<dyn DynModel>; 2] = [
        Box::<Glued<quarter_car::QuarterCarFmu>>::default(),
        Box::<Glued<shock::ShockFmu>>::default(),
    ];
    for mut m in models {
        let info = m.info();
        let mut values = start_values(info);
        m.configure(&values).unwrap();
        // Every input moving (a derivative on each), so that a step would change them all.
        let inputs = info.with_causality(suspension_fmu::variables::Causality::Input);
        let mut ders = vec![0.0; values.len()];
        for &i in &inputs {
            ders[i as usize] = 0.25;
        }
        let (state, before) = (m.save(), values.clone());
        for h in [0.0, -0.001, f64::NAN] {
            assert!(m.do_step(h, &mut values, &ders).is_err(), "{h}");
            assert_eq!(m.save(), state, "{} h = {h}", info.identifier);
            assert_eq!(values, before, "{} h = {h}", info.identifier);
        }
        // And a good step moves every input by its derivative.
        m.do_step(0.002, &mut values, &ders).unwrap();
        for &i in &inputs {
            assert_eq!(values[i as usize], before[i as usize] + 0.25 * 0.002);
        }
    }
}

#[test]
fn a_state_whose_model_data_disagrees_with_any_input_is_refused() {
    // Each input's value is in the instance's values and in the model data: a state in which
    // they differ for any one input (the others agreeing) is refused.
    let api = Fmi2::load();
    for (guid, info) in [
        (&suspension_fmu::guids().0, &quarter_car::INFO),
        (&suspension_fmu::guids().1, &shock::INFO),
    ] {
        let f = Fmu::new(&api, guid, "f");
        f.init();
        assert_eq!(f.step(0.0, 0.001), OK);
        let good = f.serialize();
        let n = info.variables.len();
        for vr in info.with_causality(suspension_fmu::variables::Causality::Input) {
            // nums[5 + vr] is the value of `vr`; moved by 1e-3 (inside every input's domain).
            let forged = forge(&good, |v| v[5 + vr as usize] += 1e-3);
            assert_eq!(forged.len(), good.len());
            f.errors();
            assert_eq!(f.restore(&forged), ERR, "{} vr {vr}", info.identifier);
            f.assert_error("disagrees with the inputs");
            assert_eq!(f.serialize(), good);
        }
        assert!(n > 5);
    }
}

#[test]
fn numbers_in_errors_are_written_exactly_and_short() {
    use suspension_fmu::variables::fmt_number;
    // variables.rs: plain decimal in [1e-3, 1e4) and for 0 and non-finite values, exponent
    // form otherwise; always the shortest round-trip digits.
    for (v, s) in [
        (0.0, "0"),
        (-0.0, "-0"),
        (0.001, "0.001"),
        (9999.5, "9999.5"),
        (-2.5, "-2.5"),
        (1e4, "1e4"),
        (-1e4, "-1e4"),
        (1e6, "1e6"),
        (0.00099, "9.9e-4"),
        (1e-7, "1e-7"),
        (f64::INFINITY, "inf"),
        (f64::NEG_INFINITY, "-inf"),
        (f64::NAN, "NaN"),
    ] {
        assert_eq!(fmt_number(v), s, "{v:?}");
    }
}

#[test]
fn guid_of_is_the_guid_of_any_model_description() {
    use suspension_fmu::variables::ModelInfo;
    // The two models' GUIDs are cached; any other description gets its own GUID.
    assert_eq!(
        suspension_fmu::guid_of(&quarter_car::INFO),
        quarter_car::INFO.guid()
    );
    assert_eq!(suspension_fmu::guid_of(&shock::INFO), shock::INFO.guid());
    let other = ModelInfo {
        identifier: "AnotherModel",
        ..shock::INFO
    };
    assert_eq!(suspension_fmu::guid_of(&other), other.guid());
    assert_ne!(other.guid(), shock::INFO.guid());
}

#[test]
fn the_glue_refuses_a_configuration_whose_state_is_not_finite_and_keeps_the_last_one() {
    // The nearly singular car of the domain found by the fuzzer (c1 = 0, k1 = 5.7e-303,
    // m3 = 1e5; see `c_abi.rs`): settled over a road at x = 0.0105 its state is not finite
    // (the static solve divides by k1). The glue refuses that configuration with its message
    // and keeps the model as it was (the last good configuration, byte for byte); `model()`
    // is the model inside, configured.
    use suspension_fmu::model::{DynModel, Glued, Model};
    let info = &quarter_car::INFO;
    let mut g = Glued::<quarter_car::QuarterCarFmu>::default();
    let mut values = start_values(info);
    for (k, v) in [
        ("c1", 0.0),
        ("m1", 200.0),
        ("m2", 12.0),
        ("m3", 1e5),
        ("k1", 5.676748857909107e-303),
        ("k2", 60788.63295089847),
        ("k3", 365600.0),
        ("c2", 100.0),
    ] {
        values[info.vr(k).unwrap() as usize] = v;
    }
    g.configure(&values).unwrap();
    let good = g.save();
    assert!(!good.is_empty() && good.iter().all(|v| v.is_finite()));
    let z = info.vr("z").unwrap();
    assert_eq!(g.model().output(z).to_bits(), g.output(z).to_bits());
    assert!(g.model().output(z).is_finite());
    values[quarter_car::VR_X as usize] = 0.0105180149804379;
    let err = g.configure(&values).unwrap_err();
    assert!(err.contains("would not be finite"), "{err}");
    assert_eq!(g.save(), good);
}

#[test]
fn a_directional_derivative_that_overflows_is_refused() {
    // Seeds of 1e308 on every state and input overflow J·dv (entries up to k3/m2 ≈ 3e4 1/s²):
    // the glue refuses the result instead of handing back ±inf; seeds of 1 give finite
    // numbers, among them the tyre's k3/m2 on the wheel's acceleration (Table 1: 365600/13).
    use suspension_fmu::model::{DynModel, Glued};
    use suspension_fmu::variables::Causality;
    let info = &quarter_car::INFO;
    let mut g = Glued::<quarter_car::QuarterCarFmu>::default();
    g.configure(&start_values(info)).unwrap();
    let unknown: Vec<u32> = (0..info.variables.len() as u32)
        .filter(|&vr| info.variables[vr as usize].causality.is_computed())
        .collect();
    let mut known = info.state_vrs();
    known.extend(info.with_causality(Causality::Input));
    let mut out = vec![0.0; unknown.len()];
    let err = g
        .directional_derivative(&unknown, &known, &vec![1e308; known.len()], &mut out)
        .unwrap_err();
    assert!(err.contains("not finite"), "{err}");
    g.directional_derivative(&unknown, &known, &vec![1.0; known.len()], &mut out)
        .unwrap();
    assert!(out.iter().all(|v| v.is_finite()));
    assert!(out.iter().any(|v| v.abs() > 1e4), "{out:?}");
}
