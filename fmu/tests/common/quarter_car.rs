//! The quarter-car FMU's variables by name and its 12 outputs, read back and compared with the
//! core's (shared by the tests of its parameters and nonlinear options).

use super::{Fmi2, Fmu, OK};
use suspension::Outputs;
use suspension_fmu::quarter_car::{VARIABLES, VR_X};

/// The value reference of quarter-car variable `name`.
pub fn vr(name: &str) -> u32 {
    VARIABLES
        .iter()
        .position(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}")) as u32
}

/// The 12 outputs in the core's order (the FMU's output names are the core's).
pub use suspension::OUTPUT_NAMES as OUTPUTS;

/// The 12 outputs now.
pub fn outputs(f: &Fmu) -> Vec<f64> {
    let vrs: Vec<u32> = OUTPUTS.iter().map(|n| vr(n)).collect();
    let (s, v) = f.get(&vrs);
    assert_eq!(s, OK, "{:?}", f.errors());
    v
}

/// Largest |FMU − core| / peak |core| over all outputs and samples, and the output.
pub fn worst(fmu: &[Vec<f64>], core: &[Outputs]) -> (f64, &'static str) {
    assert_eq!(fmu.len(), core.len());
    let mut worst = (0.0f64, "");
    for (i, name) in OUTPUTS.iter().enumerate() {
        let peak = core
            .iter()
            .fold(0.0f64, |m, o| m.max(o.values()[i].abs()))
            .max(f64::MIN_POSITIVE);
        for (a, b) in fmu.iter().zip(core) {
            let e = (a[i] - b.values()[i]).abs() / peak;
            if e > worst.0 {
                worst = (e, name);
            }
        }
    }
    worst
}

/// A nonlinear quarter car (stops 1 m away), undamped (c1 = 0, c2 = 0) with m3 = 0.01 kg, after
/// a 5 cm road ramp over 1 ms (the road's derivative still 50 m/s): its fast modes ring, so a
/// long step needs more than the stiff solver's 10⁵ steps and is refused.
pub fn ringing_car(api: &Fmi2) -> Fmu<'_> {
    let f = Fmu::quarter_car(api);
    for (name, v) in [("stops", 1.0), ("c2", 0.0), ("m3", 0.01), ("c1", 0.0)] {
        assert_eq!(f.set(&[vr(name)], &[v]), OK, "{name}: {:?}", f.errors());
    }
    f.init();
    assert_eq!(f.set(&[VR_X], &[0.05]), OK);
    assert_eq!(f.der(&[VR_X], &[50.0]), OK);
    assert_eq!(f.step(0.0, 1e-3), OK, "{:?}", f.errors());
    f
}
