//! The changing-stiffness shock re-typed for the plugin's mutation tests: m3's equation
//! m3·z̈1 = k2(z − z1) − c1(ż1 − ẏ) integrated by a finely stepped RK4 with the mount motion
//! linear over the step (what the Shock interface promises), sharing no code with the core's
//! exact element.

use suspension_rapier::{MountMotion, ShockParams};

/// The m3 state and mounts of a shock, re-typed: m3·z̈1 = k2(z − z1) − c1(ż1 − ẏ).
#[derive(Clone, Copy)]
pub struct Reference {
    /// Shock parameters.
    pub p: ShockParams,
    /// Damper [N·s/m].
    pub c1: f64,
    /// m3's displacement [m].
    pub z1: f64,
    /// m3's velocity [m/s].
    pub z1_dot: f64,
    /// Mount motion now.
    pub m: MountMotion,
}

impl Reference {
    /// Advances by `h` with z and ẏ linear from the current mounts to `end` (RK4, `n` substeps).
    pub fn advance(&mut self, h: f64, end: MountMotion, n: usize) {
        let (p, c1, m0) = (self.p, self.c1, self.m);
        let z = |t: f64| m0.x_chassis + (end.x_chassis - m0.x_chassis) * t / h;
        let yd = |t: f64| m0.v_wheel + (end.v_wheel - m0.v_wheel) * t / h;
        let f = |t: f64, s: [f64; 2]| [s[1], (p.k2 * (z(t) - s[0]) - c1 * (s[1] - yd(t))) / p.m3];
        let dt = h / n as f64;
        let mut s = [self.z1, self.z1_dot];
        for i in 0..n {
            let t = i as f64 * dt;
            let k1 = f(t, s);
            let k2 = f(
                t + dt / 2.0,
                [s[0] + dt / 2.0 * k1[0], s[1] + dt / 2.0 * k1[1]],
            );
            let k3 = f(
                t + dt / 2.0,
                [s[0] + dt / 2.0 * k2[0], s[1] + dt / 2.0 * k2[1]],
            );
            let k4 = f(t + dt, [s[0] + dt * k3[0], s[1] + dt * k3[1]]);
            for j in 0..2 {
                s[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
        }
        (self.z1, self.z1_dot) = (s[0], s[1]);
        self.m = end;
    }

    /// (f_chassis, f_wheel) now: −k1(z − y) − k2(z − z1) + preload, k1(z − y) + c1(ż1 − ẏ) − preload.
    pub fn forces(&self) -> [f64; 2] {
        let (p, m) = (self.p, self.m);
        [
            -p.k1 * (m.x_chassis - m.x_wheel) - p.k2 * (m.x_chassis - self.z1) + p.preload,
            p.k1 * (m.x_chassis - m.x_wheel) + self.c1 * (self.z1_dot - m.v_wheel) - p.preload,
        ]
    }

    /// End forces of a step `h` to end velocities `v` (end positions x + h·v, typed here).
    pub fn end_forces(&self, h: f64, v: [f64; 2]) -> [f64; 2] {
        let mut r = *self;
        let end = MountMotion {
            x_chassis: self.m.x_chassis + h * v[0],
            v_chassis: v[0],
            x_wheel: self.m.x_wheel + h * v[1],
            v_wheel: v[1],
        };
        r.advance(h, end, 4000);
        r.forces()
    }
}
