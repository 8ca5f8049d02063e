//! The linear full car against references that share none of its code: the equations of motion
//! re-derived here from the physical description (Lagrange: mass, damping and stiffness matrices
//! assembled spring by spring) and integrated by classic RK4 at a tiny step; four quarter cars
//! for the decoupled default car; the known impulse of a road step; static equilibrium; and the
//! refusal of bad parameters.

use nalgebra::{SMatrix, SVector};
use suspension::full_car::{
    simulate_full_car, Corner, FullCarCorner, FullCarDamper, FullCarModel, FullCarOutputs,
    FullCarParams, FullCarRoads, FullCarSolver, FullCarTrajectory,
};
use suspension::params::GRAVITY;
use suspension::road::{Road, SampledRoad, Step};
use suspension::shock::{ShockParams, Tyre};
use suspension::{
    simulate, ChangingStiffnessModel, DamperControl, ParamError, RunOptions, SolverError,
    SolverKind, OUTPUT_NAMES,
};

// ---------------------------------------------------------------------------------------------
// Cars and roads
// ---------------------------------------------------------------------------------------------

/// A car far from the decoupled default: 60 % of the sprung mass on the front axle, pitch
/// dynamic index 0.8, roll index 1.2 (on the mean track), different front and rear tracks, the
/// centre of mass 3 cm right of the centre line, and four different corners.
fn skewed_car() -> FullCarParams {
    let m = 1000.0;
    let wheelbase = 2.6;
    let a = 0.4 * wheelbase; // front axle carries b/L = 60 %
    let b = wheelbase - a;
    let (tf, tr) = (1.55, 1.45);
    let half = 0.25 * (tf + tr);
    let corner = |m3: f64, k1: f64, k2: f64, c1: f64, m2: f64, k3: f64, c2: f64| FullCarCorner {
        shock: ShockParams {
            m3,
            k1,
            k2,
            preload: 0.0,
        },
        c1,
        wheel_mass: m2,
        tyre: Tyre { k: k3, c: c2 },
    };
    FullCarParams {
        sprung_mass: m,
        pitch_inertia: 0.8 * m * a * b,
        roll_inertia: 1.2 * m * half * half,
        wheelbase,
        front_track: tf,
        rear_track: tr,
        cg_to_front_axle: a,
        cg_lateral_offset: 0.03,
        cg_height: 0.0,
        corners: [
            corner(1.0, 7785.0, 49050.0, 2239.2128, 13.0, 365_600.0, 100.0),
            corner(1.1, 7500.0, 52000.0, 2000.0, 13.5, 350_000.0, 120.0),
            corner(0.8, 6000.0, 40000.0, 1500.0, 12.0, 300_000.0, 150.0),
            corner(0.9, 6200.0, 42000.0, 1800.0, 11.0, 320_000.0, 80.0),
        ],
    }
}

/// A piecewise-linear road as (times, heights).
type Table = (Vec<f64>, Vec<f64>);
/// The left and right tracks.
type Tracks = (Table, Table);

/// The piecewise-linear tracks of the RK4 comparison: kinks between the 1 ms output nodes (the
/// exact solver must split steps there), kinks the rear meets on a node after the delay
/// (−0.15 + 0.2 = 0.05000000000000002: snapped), and different heights at t = 0⁻ under the four
/// wheels (FL 0.01, FR −0.005, RL 0, RR −0.005: a warped static start).
fn rk4_tracks() -> Tracks {
    let left = (
        vec![
            -1.0, -0.15, -0.1, 0.0503, 0.1003, 0.2507, 0.4001, 0.6, 0.8503, 1.1,
        ],
        vec![0.0, 0.0, 0.01, 0.01, 0.03, 0.005, 0.02, -0.01, 0.0, 0.0],
    );
    let right = (
        vec![-1.0, 0.0702, 0.1502, 0.3, 0.5505, 0.9, 1.2],
        vec![-0.005, -0.005, -0.02, 0.01, 0.025, 0.0, 0.01],
    );
    (left, right)
}

/// x(t) and ẋ of a piecewise-linear table held at its ends, on the segment holding `t_seg`
/// (the reference's own interpolation; nothing from the library).
fn table_at(tab: &Table, t: f64, t_seg: f64) -> (f64, f64) {
    let (ts, xs) = tab;
    let n = ts.len();
    if t_seg < ts[0] {
        return (xs[0], 0.0);
    }
    if t_seg >= ts[n - 1] {
        return (xs[n - 1], 0.0);
    }
    let mut i = 0;
    while ts[i + 1] <= t_seg {
        i += 1;
    }
    let slope = (xs[i + 1] - xs[i]) / (ts[i + 1] - ts[i]);
    (xs[i] + slope * (t - ts[i]), slope)
}

// ---------------------------------------------------------------------------------------------
// The independent reference: Lagrange's equations M·p̈ + C·ṗ + K·p = F(t)
// ---------------------------------------------------------------------------------------------

/// Generalized coordinates of the reference, in its own order: heave, pitch, roll, then the four
/// m3 displacements, then the four wheel displacements.
const NP: usize = 11;
const H: usize = 0;
const TH: usize = 1;
const PH: usize = 2;
fn m3_of(i: usize) -> usize {
    3 + i
}
fn wheel_of(i: usize) -> usize {
    7 + i
}

struct Reference {
    /// (x forward, y right) of each corner from the centre of mass.
    arms: [[f64; 2]; 4],
    minv: [f64; NP],
    k: SMatrix<f64, NP, NP>,
    c: SMatrix<f64, NP, NP>,
    p: FullCarParams,
}

impl Reference {
    /// Kinetic energy ½ṗᵀMṗ with M = diag(m, I_pitch, I_roll, m3…, m2…) (heave at the centre of
    /// mass, principal axes); potential ½Σk·δ² and Rayleigh ½Σc·δ̇² over every spring and
    /// damper with δ = gᵀp − (road), so K = Σ k·g·gᵀ, C = Σ c·g·gᵀ.
    fn new(p: &FullCarParams) -> Self {
        let a = p.cg_to_front_axle;
        let b = p.wheelbase - a;
        let e = p.cg_lateral_offset;
        // Pitch nose up, roll right side up: the mount of a corner x ahead of and y right of the
        // centre of mass rises by h + x·θ + y·φ.
        let arms = [
            [a, -0.5 * p.front_track - e],
            [a, 0.5 * p.front_track - e],
            [-b, -0.5 * p.rear_track - e],
            [-b, 0.5 * p.rear_track - e],
        ];
        let mut minv = [0.0; NP];
        minv[H] = 1.0 / p.sprung_mass;
        minv[TH] = 1.0 / p.pitch_inertia;
        minv[PH] = 1.0 / p.roll_inertia;
        let mut k = SMatrix::<f64, NP, NP>::zeros();
        let mut c = SMatrix::<f64, NP, NP>::zeros();
        let add = |m: &mut SMatrix<f64, NP, NP>, gain: f64, g: &SVector<f64, NP>| {
            *m += g * g.transpose() * gain;
        };
        for (i, cp) in p.corners.iter().enumerate() {
            minv[m3_of(i)] = 1.0 / cp.shock.m3;
            minv[wheel_of(i)] = 1.0 / cp.wheel_mass;
            let mut mount = SVector::<f64, NP>::zeros();
            mount[H] = 1.0;
            mount[TH] = arms[i][0];
            mount[PH] = arms[i][1];
            let unit = |j: usize| {
                let mut v = SVector::<f64, NP>::zeros();
                v[j] = 1.0;
                v
            };
            // Main spring k1: mount to wheel.
            add(&mut k, cp.shock.k1, &(mount - unit(wheel_of(i))));
            // Central spring k2: mount to m3.
            add(&mut k, cp.shock.k2, &(mount - unit(m3_of(i))));
            // Damper c1: m3 to wheel.
            add(&mut c, cp.c1, &(unit(m3_of(i)) - unit(wheel_of(i))));
            // Tyre k3, c2: wheel to road (the road part goes to F).
            add(&mut k, cp.tyre.k, &unit(wheel_of(i)));
            add(&mut c, cp.tyre.c, &unit(wheel_of(i)));
        }
        Self {
            arms,
            minv,
            k,
            c,
            p: *p,
        }
    }

    /// F(t): the road's push on each wheel through its tyre, k3·x + c2·ẋ.
    fn force(&self, x: &[f64; 4], xd: &[f64; 4]) -> SVector<f64, NP> {
        let mut f = SVector::<f64, NP>::zeros();
        for i in 0..4 {
            let t = &self.p.corners[i].tyre;
            f[wheel_of(i)] = t.k * x[i] + t.c * xd[i];
        }
        f
    }

    /// p̈ = M⁻¹(F − C·ṗ − K·p).
    fn accel(
        &self,
        pos: &SVector<f64, NP>,
        vel: &SVector<f64, NP>,
        x: &[f64; 4],
        xd: &[f64; 4],
    ) -> SVector<f64, NP> {
        let r = self.force(x, xd) - self.c * vel - self.k * pos;
        SVector::<f64, NP>::from_fn(|j, _| r[j] * self.minv[j])
    }

    /// Rest over road heights x: K·p = F(x, 0).
    fn equilibrium(&self, x: &[f64; 4]) -> SVector<f64, NP> {
        self.k.lu().solve(&self.force(x, &[0.0; 4])).unwrap()
    }
}

/// One sample of the reference in the library's terms.
#[derive(Clone, Copy)]
struct RefSample {
    heave: f64,
    pitch: f64,
    roll: f64,
    /// Per corner: [z, ż, z̈, y, ẏ, z1, ż1, travel, damper, spring1, spring2, tyre], in
    /// OUTPUT_NAMES order.
    corners: [[f64; 12]; 4],
}

fn ref_sample(
    r: &Reference,
    pos: &SVector<f64, NP>,
    vel: &SVector<f64, NP>,
    x: &[f64; 4],
    xd: &[f64; 4],
) -> RefSample {
    let acc = r.accel(pos, vel, x, xd);
    let corners = std::array::from_fn(|i| {
        let [ax, ay] = r.arms[i];
        let cp = &r.p.corners[i];
        let z = pos[H] + ax * pos[TH] + ay * pos[PH];
        let zd = vel[H] + ax * vel[TH] + ay * vel[PH];
        let zdd = acc[H] + ax * acc[TH] + ay * acc[PH];
        let (z1, z1d) = (pos[m3_of(i)], vel[m3_of(i)]);
        let (y, yd) = (pos[wheel_of(i)], vel[wheel_of(i)]);
        [
            z,
            zd,
            zdd,
            y,
            yd,
            z1,
            z1d,
            z - y,
            cp.c1 * (z1d - yd),
            cp.shock.k1 * (z - y),
            cp.shock.k2 * (z - z1),
            cp.tyre.k * (y - x[i]) + cp.tyre.c * (yd - xd[i]),
        ]
    });
    RefSample {
        heave: pos[H],
        pitch: pos[TH],
        roll: pos[PH],
        corners,
    }
}

/// Classic RK4 at step `h` over [0, t_end], sampled every `every` steps. The road under each
/// wheel is linear over every RK4 step (its kinks lie on the RK4 grid): it is read on the
/// segment holding the step's midpoint.
fn reference_run(
    p: &FullCarParams,
    tracks: &Tracks,
    delay: f64,
    t_end: f64,
    h: f64,
    every: usize,
) -> Vec<RefSample> {
    let r = Reference::new(p);
    let tabs = [&tracks.0, &tracks.1, &tracks.0, &tracks.1];
    let lag = [0.0, 0.0, delay, delay];
    let road = |t: f64, t_seg: f64| -> ([f64; 4], [f64; 4]) {
        let mut x = [0.0; 4];
        let mut xd = [0.0; 4];
        for i in 0..4 {
            (x[i], xd[i]) = table_at(tabs[i], t - lag[i], t_seg - lag[i]);
        }
        (x, xd)
    };
    // At rest over the heights at t = 0 (the tables are continuous and flat there).
    let (x0, _) = road(0.0, -1e-9);
    let mut pos = r.equilibrium(&x0);
    let mut vel = SVector::<f64, NP>::zeros();
    let n = (t_end / h).round() as usize;
    let mut out = Vec::with_capacity(n / every + 1);
    let (x, xd) = road(0.0, 0.5 * h);
    out.push(ref_sample(&r, &pos, &vel, &x, &xd));
    for k in 0..n {
        let t = k as f64 * h;
        let mid = t + 0.5 * h;
        let f = |pos: &SVector<f64, NP>, vel: &SVector<f64, NP>, tau: f64| {
            let (x, xd) = road(t + tau, mid);
            (*vel, r.accel(pos, vel, &x, &xd))
        };
        let (k1p, k1v) = f(&pos, &vel, 0.0);
        let (k2p, k2v) = f(&(pos + k1p * (h / 2.0)), &(vel + k1v * (h / 2.0)), h / 2.0);
        let (k3p, k3v) = f(&(pos + k2p * (h / 2.0)), &(vel + k2v * (h / 2.0)), h / 2.0);
        let (k4p, k4v) = f(&(pos + k3p * h), &(vel + k3v * h), h);
        pos += (k1p + k2p * 2.0 + k3p * 2.0 + k4p) * (h / 6.0);
        vel += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (h / 6.0);
        if (k + 1) % every == 0 {
            // The library reports the road's right limit at a sample.
            let t1 = (k + 1) as f64 * h;
            let (x, xd) = road(t1, t1 + 0.5 * h);
            out.push(ref_sample(&r, &pos, &vel, &x, &xd));
        }
    }
    out
}

fn peak(v: impl Iterator<Item = f64>) -> f64 {
    v.fold(0.0, |m, x| m.max(x.abs()))
}

/// A chassis series: name, its value in the library's outputs and in the reference's.
type ChassisSeries = (
    &'static str,
    fn(&FullCarOutputs) -> f64,
    fn(&RefSample) -> f64,
);

/// Worst |a − b| / peak|b| over the run for every compared series, with its name.
fn worst_relative(
    traj: &FullCarTrajectory,
    refs: &[RefSample],
    names: &[&str],
) -> Vec<(String, f64)> {
    assert_eq!(traj.outputs.len(), refs.len());
    let mut res = Vec::new();
    let chassis: [ChassisSeries; 3] = [
        ("heave", |o| o.heave, |r| r.heave),
        ("pitch", |o| o.pitch, |r| r.pitch),
        ("roll", |o| o.roll, |r| r.roll),
    ];
    for (name, lib, rf) in chassis {
        let pk = peak(refs.iter().map(rf));
        let err = peak(traj.outputs.iter().zip(refs).map(|(o, r)| lib(o) - rf(r)));
        res.push((name.to_string(), err / pk));
    }
    for c in Corner::ALL {
        for name in names {
            let k = OUTPUT_NAMES.iter().position(|n| n == name).unwrap();
            let lib = traj.series(c, name);
            let pk = peak(refs.iter().map(|r| r.corners[c.index()][k]));
            let err = peak(
                lib.iter()
                    .zip(refs)
                    .map(|(a, r)| a - r.corners[c.index()][k]),
            );
            res.push((format!("{}_{name}", c.name()), err / pk));
        }
    }
    res
}

#[test]
fn skewed_car_matches_independent_lagrange_rk4() {
    let p = skewed_car();
    let speed = 13.0;
    let delay = p.rear_delay(speed); // 0.2 s
    let tracks = rk4_tracks();
    let left = SampledRoad::new(tracks.0 .0.clone(), tracks.0 .1.clone(), "left").unwrap();
    let right = SampledRoad::new(tracks.1 .0.clone(), tracks.1 .1.clone(), "right").unwrap();
    let (t_end, dt) = (1.5, 1e-3);
    let opts = RunOptions {
        t_end,
        dt,
        solver: SolverKind::Exact,
    };
    let traj = simulate_full_car(&p, &left, &right, speed, &opts, FullCarDamper::Fixed).unwrap();
    // RK4 at 2.5 µs: |λ|·h ≤ ~0.006 for the fastest (m3) mode, far inside RK4's stability
    // region and with truncation error ~ (λh)⁴/120 ≈ 1e-11 per unit of λt; 400 RK4 steps per
    // output sample, kinks (multiples of 0.1 ms, delayed by 0.2 s) on its grid.
    let refs = reference_run(&p, &tracks, delay, t_end, 2.5e-6, 400);
    let names = [
        "z",
        "z_dot",
        "z_ddot",
        "y",
        "y_dot",
        "z1",
        "z1_dot",
        "travel",
        "damper_force",
        "spring1_force",
        "spring2_force",
        "tire_force",
    ];
    let worst = worst_relative(&traj, &refs, &names);
    let (name, max) =
        worst
            .iter()
            .cloned()
            .fold((String::new(), 0.0), |m, w| if w.1 > m.1 { w } else { m });
    eprintln!("worst relative error vs Lagrange RK4: {max:e} ({name})");
    // Measured: 2.5e-12 of peak at worst (pitch; every series ≤ 2.6e-12): rounding, the
    // reference's RK4 truncation at 2.5 µs being below it and the exact solver having none on
    // piecewise-linear roads. Bound 1e-11 of peak (4× measured); a wrong lever arm, sign,
    // inertia or delay shows at 1e-3 or more.
    for (n, e) in &worst {
        assert!(*e < 1e-11, "{n}: {e:e} of peak");
    }
    // The run did see the warped start and every corner move.
    assert!(traj.outputs[0].pitch.abs() > 1e-4 && traj.outputs[0].roll.abs() > 1e-4);
}

// ---------------------------------------------------------------------------------------------
// The decoupled default car is four quarter cars
// ---------------------------------------------------------------------------------------------

/// A road shifted later by `delay` (the rear wheels' view), for the quarter-car reference.
struct Delayed<'a> {
    inner: &'a dyn Road,
    delay: f64,
}

impl Road for Delayed<'_> {
    fn x(&self, t: f64) -> f64 {
        self.inner.x(t - self.delay)
    }
    fn x_left(&self, t: f64) -> f64 {
        self.inner.x_left(t - self.delay)
    }
    fn x_dot(&self, t: f64) -> f64 {
        self.inner.x_dot(t - self.delay)
    }
    fn x_dot_left(&self, t: f64) -> f64 {
        self.inner.x_dot_left(t - self.delay)
    }
    fn breakpoints(&self, t0: f64, t1: f64) -> Vec<f64> {
        self.inner
            .breakpoints(t0 - self.delay, t1 - self.delay)
            .into_iter()
            .map(|b| b + self.delay)
            .collect()
    }
    fn describe(&self) -> String {
        format!("{} delayed {} s", self.inner.describe(), self.delay)
    }
}

/// Two steps and a piecewise-linear profile added: jumps at 0 and at a dyadic time between
/// nodes (so that b + delay − delay = b exactly in the quarter-car reference), kinks between
/// nodes.
struct Mixed {
    steps: [Step; 2],
    profile: SampledRoad,
}

impl Mixed {
    fn new() -> Self {
        Self {
            steps: [
                Step {
                    amplitude: 0.005,
                    time: 0.0,
                },
                Step {
                    amplitude: 0.01,
                    time: 0.125244140625,
                },
            ],
            profile: SampledRoad::new(
                vec![0.0, 0.3003, 0.35, 0.5007, 0.8],
                vec![0.0, 0.0, 0.02, -0.01, 0.0],
                "profile",
            )
            .unwrap(),
        }
    }
}

impl Road for Mixed {
    fn x(&self, t: f64) -> f64 {
        self.steps.iter().map(|s| s.x(t)).sum::<f64>() + self.profile.x(t)
    }
    fn x_left(&self, t: f64) -> f64 {
        self.steps.iter().map(|s| s.x_left(t)).sum::<f64>() + self.profile.x_left(t)
    }
    fn x_dot(&self, t: f64) -> f64 {
        self.profile.x_dot(t)
    }
    fn x_dot_left(&self, t: f64) -> f64 {
        self.profile.x_dot_left(t)
    }
    fn breakpoints(&self, t0: f64, t1: f64) -> Vec<f64> {
        let mut b = self.profile.breakpoints(t0, t1);
        for s in &self.steps {
            b.extend(s.breakpoints(t0, t1));
        }
        b.sort_by(f64::total_cmp);
        b
    }
    fn describe(&self) -> String {
        "steps and profile".into()
    }
}

#[test]
fn decoupled_default_car_is_four_quarter_cars() {
    let p = FullCarParams::default();
    assert!((p.pitch_dynamic_index() - 1.0).abs() < 1e-15);
    assert!((p.roll_dynamic_index() - 1.0).abs() < 1e-15);
    let speed = 10.4; // delay 2.6 / 10.4 = 0.25 s exactly
    let delay = p.rear_delay(speed);
    assert_eq!(delay, 0.25);
    let road = Mixed::new();
    let rear = Delayed {
        inner: &road,
        delay,
    };
    let opts = RunOptions {
        t_end: 2.0,
        dt: 1e-3,
        solver: SolverKind::Exact,
    };
    let qc = ChangingStiffnessModel::default();
    let c1 = qc.params.c1;
    let front = simulate(
        &qc.with_damper(c1),
        &road,
        &opts,
        DamperControl::Fixed,
        None,
    )
    .unwrap();
    let back = simulate(
        &qc.with_damper(c1),
        &rear,
        &opts,
        DamperControl::Fixed,
        None,
    )
    .unwrap();
    let car = simulate_full_car(
        &p.with_c1([c1; 4]),
        &road,
        &road,
        speed,
        &opts,
        FullCarDamper::Fixed,
    )
    .unwrap();
    let mut worst: f64 = 0.0;
    for c in Corner::ALL {
        let q = if c.is_front() { &front } else { &back };
        for name in OUTPUT_NAMES {
            let a = car.series(c, name);
            let b = q.series(name);
            let pk = peak(b.iter().copied());
            let err = peak(a.iter().zip(&b).map(|(x, y)| x - y));
            assert!(pk > 0.0, "{name} never moves");
            worst = worst.max(err / pk);
            // Measured: ≤ 1.6e-12 of peak over all 48 series (rounding: a 30×30 against an
            // 8×8 exponential). Bound 1e-10 of peak, the figure.
            assert!(
                err <= 1e-10 * pk,
                "{}_{name}: {err:e} of peak {pk:e}",
                c.name()
            );
        }
    }
    // Heave and pitch are the mean and the difference over the wheelbase of the two quarter
    // cars' bodies; roll stays zero.
    let zf = front.series("z");
    let zr = back.series("z");
    let heave: Vec<f64> = zf.iter().zip(&zr).map(|(a, b)| 0.5 * (a + b)).collect();
    let pitch: Vec<f64> = zf.iter().zip(&zr).map(|(a, b)| (a - b) / 2.6).collect();
    for (lib, rf, name) in [(car.heave(), heave, "heave"), (car.pitch(), pitch, "pitch")] {
        let pk = peak(rf.iter().copied());
        let err = peak(lib.iter().zip(&rf).map(|(a, b)| a - b));
        worst = worst.max(err / pk);
        assert!(err <= 1e-10 * pk, "{name}: {err:e} of peak {pk:e}");
    }
    // Measured: roll peak 1.1e-12 of the pitch peak (rounding of the left–right sums); 1e-10.
    let roll = peak(car.roll().into_iter()) / peak(car.pitch().into_iter());
    eprintln!("roll peak / pitch peak: {roll:e}");
    assert!(roll <= 1e-10, "{roll:e}");
    eprintln!("worst relative error vs four quarter cars: {worst:e}");
    // Static loads: each corner is the quarter car's (m1 + m2 + m3)·g. Measured: ≤ 5e-16
    // relative (rounding of a 22×22 solve); bound 5e-15.
    let model = FullCarModel::new(p).unwrap();
    for l in model.static_tire_loads() {
        let want = qc.params.static_tire_load();
        eprintln!("default static tyre load {l} vs quarter car {want}");
        assert!((l - want).abs() <= 5e-15 * want, "{l} vs {want}");
    }
}

// ---------------------------------------------------------------------------------------------
// Static equilibrium and the step impulse
// ---------------------------------------------------------------------------------------------

fn opts(t_end: f64) -> RunOptions {
    RunOptions {
        t_end,
        dt: 1e-3,
        solver: SolverKind::Exact,
    }
}

#[test]
fn road_step_gives_the_tyre_damping_impulse_per_wheel() {
    let p = skewed_car();
    let speed = 13.0;
    let delay = p.rear_delay(speed);
    let c1 = FullCarModel::new(p).unwrap().nominal_c1();
    let (dl, dr) = (0.01, 0.02);
    // (a) Steps at t = 0 under the front wheels: ẏ(0⁺) = c2·Δx/m2 there, the rear (still on
    // the flat) and the body untouched. Measured: exact to 1 ulp (s = q + E·x rounds once);
    // bound 1e-14 relative.
    let l = Step {
        amplitude: dl,
        time: 0.0,
    };
    let r = Step {
        amplitude: dr,
        time: 0.0,
    };
    let traj = simulate_full_car(
        &p.with_c1(c1),
        &l,
        &r,
        speed,
        &opts(0.01),
        FullCarDamper::Fixed,
    )
    .unwrap();
    let o = &traj.outputs[0];
    for (i, dx) in [(0, dl), (1, dr), (2, 0.0), (3, 0.0)] {
        let cp = &p.corners[i];
        let want = cp.tyre.c * dx / cp.wheel_mass;
        let got = o.corners[i].y_dot;
        eprintln!("step impulse, corner {i}: ẏ(0⁺) {got:e}, want {want:e}");
        assert!(
            (got - want).abs() <= 1e-14 * want.abs().max(1e-3),
            "corner {i}: ẏ(0⁺) = {got:e}, want {want:e}"
        );
        let c = &o.corners[i];
        for v in [c.z, c.z_dot, c.y, c.z1, c.z1_dot] {
            assert_eq!(v, 0.0);
        }
    }
    // (b) The same steps met a delay before t = 0: the front already rests on them, the rear
    // meets them at t = 0 and gets the impulse.
    let l = Step {
        amplitude: dl,
        time: -delay,
    };
    let r = Step {
        amplitude: dr,
        time: -delay,
    };
    let traj = simulate_full_car(
        &p.with_c1(c1),
        &l,
        &r,
        speed,
        &opts(0.01),
        FullCarDamper::Fixed,
    )
    .unwrap();
    let o = &traj.outputs[0];
    for (i, dx) in [(0, 0.0), (1, 0.0), (2, dl), (3, dr)] {
        let cp = &p.corners[i];
        let want = cp.tyre.c * dx / cp.wheel_mass;
        let got = o.corners[i].y_dot;
        eprintln!("step impulse, corner {i}: ẏ(0⁺) {got:e}, want {want:e}");
        assert!(
            (got - want).abs() <= 1e-14 * want.abs().max(1e-3),
            "corner {i}: ẏ(0⁺) = {got:e}, want {want:e}"
        );
    }
    // The front wheels sit on their steps in equilibrium: tyre spring compressed by the step's
    // share of the static load change, no velocity.
    assert!(o.corners[0].y > 0.0 && o.corners[0].z_dot.abs() < 1e-15);
    // (A rear step between nodes is checked exactly against the quarter car in
    // `decoupled_default_car_is_four_quarter_cars`.)
}

#[test]
fn constant_roads_hold_the_car_in_static_equilibrium() {
    // Heights 0.02 left, −0.01 right for all time. With different front and rear tracks the
    // body cannot follow all four rigidly (warp), so the equilibrium loads the springs.
    let p = skewed_car();
    let model = FullCarModel::new(p).unwrap();
    let l = Step {
        amplitude: 0.02,
        time: -10.0,
    };
    let r = Step {
        amplitude: -0.01,
        time: -10.0,
    };
    let traj = simulate_full_car(&p, &l, &r, 13.0, &opts(1.0), FullCarDamper::Fixed).unwrap();
    let first = traj.outputs[0];
    // Rounding only (each step multiplies the state by Φ): largest drift of any displacement
    // [m] or angle [rad], velocity, acceleration, and force [N] over the 1 s run.
    // Output kinds by OUTPUT_NAMES index: 0 displacement, 1 velocity, 2 acceleration, 3 force.
    let kind = [0, 1, 2, 0, 1, 0, 1, 0, 3, 3, 3, 3];
    let mut drift = [0.0_f64; 4];
    for o in &traj.outputs {
        for (v, v0) in [o.heave, o.pitch, o.roll]
            .iter()
            .zip([first.heave, first.pitch, first.roll])
        {
            drift[0] = drift[0].max((v - v0).abs());
        }
        for (c, c0) in o.corners.iter().zip(&first.corners) {
            for (k, (v, v0)) in c.values().iter().zip(c0.values()).enumerate() {
                drift[kind[k]] = drift[kind[k]].max((v - v0).abs());
            }
        }
    }
    eprintln!("static drift: {drift:?} (m or rad, m/s, m/s², N)");
    // Measured: 1.5e-14 m, 1.9e-13 m/s, 1.1e-12 m/s², 2.6e-10 N (an ulp of the 0.02 m heights
    // times the tyre rate). Bounds 5–10× those.
    for (d, bound) in drift.iter().zip([1e-13, 1e-12, 1e-11, 2e-9]) {
        assert!(*d < bound, "{drift:?}");
    }
    // The road's extra pushes balance: zero net force and moments about the centre of mass
    // (lever arms re-typed here).
    let a = p.cg_to_front_axle;
    let b = p.wheelbase - a;
    let e = p.cg_lateral_offset;
    let arms = [
        [a, -0.5 * p.front_track - e],
        [a, 0.5 * p.front_track - e],
        [-b, -0.5 * p.rear_track - e],
        [-b, 0.5 * p.rear_track - e],
    ];
    let f: Vec<f64> = first.corners.iter().map(|c| c.tire_force).collect();
    let scale = peak(f.iter().copied());
    assert!(scale > 1.0, "the warp loads the tyres: {f:?}");
    let net: f64 = f.iter().sum();
    let pitch: f64 = f.iter().zip(&arms).map(|(f, r)| f * r[0]).sum();
    let roll: f64 = f.iter().zip(&arms).map(|(f, r)| f * r[1]).sum();
    eprintln!(
        "road force balance: {net:e} N, {pitch:e} N·m, {roll:e} N·m (tyres up to {scale:e} N)"
    );
    // Measured: 2.5e-13 N, 5.0e-12 N·m, 2.9e-13 N·m against tyre forces of 3.4 N. Bound
    // 5e-11 N (N·m).
    assert!(
        net.abs() < 5e-11 && pitch.abs() < 5e-11 && roll.abs() < 5e-11,
        "{net} {pitch} {roll}"
    );
    // Static tyre loads balance the weight and its moments (wheels and m3 at the corners).
    let loads = model.static_tire_loads();
    let corner_w: Vec<f64> = p
        .corners
        .iter()
        .map(|c| (c.wheel_mass + c.shock.m3) * GRAVITY)
        .collect();
    let total = p.sprung_mass * GRAVITY + corner_w.iter().sum::<f64>();
    let sum = (loads.iter().sum::<f64>() - total).abs() / total;
    let mp: f64 = (0..4).map(|i| arms[i][0] * (loads[i] - corner_w[i])).sum();
    let mr: f64 = (0..4).map(|i| arms[i][1] * (loads[i] - corner_w[i])).sum();
    // 60 % on the front axle, more on the right (centre of mass offset right).
    let front = loads[0] + loads[1] - corner_w[0] - corner_w[1];
    let share = (front / (p.sprung_mass * GRAVITY) - 0.6).abs();
    eprintln!(
        "static loads {loads:?}: sum {sum:e} rel, moments {:e} {:e} rel, front share {share:e}",
        mp / total,
        mr / total
    );
    // Measured: ≤ 6.2e-16 of the weight (rounding of a 22×22 solve). Bounds 5e-15.
    assert!(sum < 5e-15, "{sum:e}");
    assert!(
        mp.abs() < 5e-15 * total && mr.abs() < 5e-15 * total,
        "{mp} {mr}"
    );
    assert!(share < 5e-15, "{share:e}");
    assert!(loads[1] > loads[0]);
}

#[test]
fn signs_pitch_nose_up_roll_right_side_up() {
    // A bump under the front left only: the nose and the left side rise first.
    let p = FullCarParams::default();
    let l = Step {
        amplitude: 0.01,
        time: 0.0,
    };
    let flat = Step {
        amplitude: 0.0,
        time: 0.0,
    };
    let traj = simulate_full_car(
        &p.with_c1([2000.0; 4]),
        &l,
        &flat,
        10.0,
        &opts(0.1),
        FullCarDamper::Fixed,
    )
    .unwrap();
    let o = &traj.outputs[50];
    assert!(o.heave > 0.0 && o.pitch > 0.0 && o.roll < 0.0);
    assert!(o.corners[0].z > o.corners[1].z && o.corners[0].z > o.corners[2].z);
}

// ---------------------------------------------------------------------------------------------
// Solver API: closure dampers, snapshots, CSV
// ---------------------------------------------------------------------------------------------

#[test]
fn closure_damper_snapshot_and_csv() {
    let p = skewed_car();
    let road = Mixed::new();
    let c1 = FullCarModel::new(p).unwrap().nominal_c1();
    // A constant closure gives the same bits as the constant.
    let a = simulate_full_car(
        &p.with_c1(c1),
        &road,
        &road,
        12.0,
        &opts(0.5),
        FullCarDamper::Fixed,
    )
    .unwrap();
    let b = simulate_full_car(
        &p,
        &road,
        &road,
        12.0,
        &opts(0.5),
        FullCarDamper::Callback(Box::new(move |_, _| c1)),
    )
    .unwrap();
    assert_eq!(a.outputs, b.outputs);
    // A switching (skyhook-like) closure runs and changes the result.
    let sw = simulate_full_car(
        &p,
        &road,
        &road,
        12.0,
        &opts(0.5),
        FullCarDamper::Callback(Box::new(|_, o: &FullCarOutputs| {
            std::array::from_fn(|i| {
                let c = &o.corners[i];
                if c.z_dot * (c.z_dot - c.y_dot) > 0.0 {
                    3000.0
                } else {
                    500.0
                }
            })
        })),
    )
    .unwrap();
    assert_ne!(sw.outputs, a.outputs);
    assert!(sw.dampers.iter().any(|d| d[0] == 500.0));
    // Snapshot and restore resume bit-identically.
    let model = FullCarModel::new(p).unwrap();
    let roads = FullCarRoads::new(&p, &road, &road, 12.0).unwrap();
    let mut s = FullCarSolver::new(FullCarModel::new(model.params().with_c1(c1)).unwrap()).unwrap();
    for k in 0..100 {
        s.advance_grid(&roads, k as f64 * 1e-3, (k + 1) as f64 * 1e-3, 1e-3)
            .unwrap();
    }
    let snap = s.snapshot();
    let mut t = s.clone();
    for k in 100..200 {
        s.advance_grid(&roads, k as f64 * 1e-3, (k + 1) as f64 * 1e-3, 1e-3)
            .unwrap();
    }
    t.advance_grid(&roads, 0.2, 0.3, 0.1).unwrap();
    t.restore(&snap).unwrap();
    for k in 100..200 {
        t.advance_grid(&roads, k as f64 * 1e-3, (k + 1) as f64 * 1e-3, 1e-3)
            .unwrap();
    }
    assert_eq!(s.snapshot(), t.snapshot());
    assert_eq!(s.time(), 200.0 * 1e-3);
    // A refused step changes nothing.
    let before = s.snapshot();
    assert!(s.advance(1e-3, [f64::NAN; 4], [0.0; 4]).is_err());
    assert!(s.advance(-1.0, [0.0; 4], [0.0; 4]).is_err());
    assert_eq!(s.snapshot(), before);
    // CSV: header, one row per sample, 4 + 4·12 columns.
    let mut buf = Vec::new();
    a.write_csv(&mut buf).unwrap();
    let text = String::from_utf8(buf).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 4 + 4 * 12);
    assert_eq!(
        &header[..6],
        &["time", "heave", "pitch", "roll", "fl_z", "fl_z_dot"]
    );
    assert_eq!(*header.last().unwrap(), "rr_tire_force");
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), a.time.len());
    let row: Vec<f64> = rows[300].split(',').map(|v| v.parse().unwrap()).collect();
    assert_eq!(row[1], a.outputs[300].heave);
    assert_eq!(row[4 + 12 * 3 + 11], a.outputs[300].corners[3].tire_force);
}

// ---------------------------------------------------------------------------------------------
// Refused parameters
// ---------------------------------------------------------------------------------------------

fn field_of(e: ParamError) -> String {
    match e {
        ParamError::Invalid { field, .. } => field,
        other => panic!("not a field error: {other}"),
    }
}

#[test]
fn invalid_parameters_are_refused_by_name() {
    let ok = FullCarParams::default();
    assert!(ok.validate().is_ok());
    let cases: Vec<(FullCarParams, &str)> = vec![
        (
            FullCarParams {
                sprung_mass: f64::NAN,
                ..ok
            },
            "sprung_mass",
        ),
        (
            FullCarParams {
                pitch_inertia: -1.0,
                ..ok
            },
            "pitch_inertia",
        ),
        (
            FullCarParams {
                roll_inertia: 0.0,
                ..ok
            },
            "roll_inertia",
        ),
        (
            FullCarParams {
                wheelbase: 0.0,
                ..ok
            },
            "wheelbase",
        ),
        (
            FullCarParams {
                front_track: f64::INFINITY,
                ..ok
            },
            "front_track",
        ),
        (
            FullCarParams {
                rear_track: -1.5,
                ..ok
            },
            "rear_track",
        ),
        (
            FullCarParams {
                cg_to_front_axle: 3.0,
                ..ok
            },
            "cg_to_front_axle",
        ),
        (
            FullCarParams {
                cg_lateral_offset: 0.8,
                ..ok
            },
            "cg_lateral_offset",
        ),
    ];
    let mut cases = cases;
    let corner = |i: usize, f: &dyn Fn(&mut FullCarCorner)| {
        let mut p = ok;
        f(&mut p.corners[i]);
        p
    };
    cases.push((
        corner(2, &|c| c.wheel_mass = f64::NAN),
        "corners[2].wheel_mass",
    ));
    cases.push((corner(1, &|c| c.shock.k1 = -1.0), "corners[1].shock.k1"));
    cases.push((corner(3, &|c| c.shock.m3 = 0.0), "corners[3].shock.m3"));
    cases.push((corner(0, &|c| c.c1 = -5.0), "corners[0].c1"));
    cases.push((corner(0, &|c| c.tyre.k = f64::NAN), "corners[0].tyre.k"));
    cases.push((corner(3, &|c| c.tyre.c = -1.0), "corners[3].tyre.c"));
    let flat = Step {
        amplitude: 0.0,
        time: 0.0,
    };
    for (p, field) in cases {
        assert_eq!(field_of(p.validate().unwrap_err()), field);
        assert_eq!(field_of(FullCarModel::new(p).unwrap_err()), field);
        match simulate_full_car(&p, &flat, &flat, 10.0, &opts(0.1), FullCarDamper::Fixed) {
            Err(SolverError::Param(e)) => assert_eq!(field_of(e), field),
            other => panic!("{field}: {other:?}"),
        }
    }
    // Run settings.
    let run = |speed: f64, o: RunOptions, c1: f64| {
        simulate_full_car(
            &ok.with_c1([c1; 4]),
            &flat,
            &flat,
            speed,
            &o,
            FullCarDamper::Fixed,
        )
        .map(|_| ())
    };
    match run(0.0, opts(0.1), 1000.0) {
        Err(SolverError::Param(e)) => assert_eq!(field_of(e), "speed"),
        other => panic!("{other:?}"),
    }
    match run(f64::NAN, opts(0.1), 1000.0) {
        Err(SolverError::Param(e)) => assert_eq!(field_of(e), "speed"),
        other => panic!("{other:?}"),
    }
    assert!(run(10.0, opts(0.1), -1.0).is_err());
    assert!(run(
        10.0,
        RunOptions {
            dt: 0.0,
            ..opts(0.1)
        },
        1000.0
    )
    .is_err());
    match run(
        10.0,
        RunOptions {
            solver: SolverKind::Rk4,
            ..opts(0.1)
        },
        1000.0,
    ) {
        Err(SolverError::Param(e)) => assert_eq!(field_of(e), "solver"),
        other => panic!("{other:?}"),
    }
    // Parameter files: unknown fields are refused, missing ones take the defaults.
    let t: FullCarParams = toml::from_str(
        "wheelbase = 2.8\n[[corners]]\n[[corners]]\n[[corners]]\n[[corners]]\nwheel_mass = 14.0\n",
    )
    .unwrap();
    assert_eq!(t.wheelbase, 2.8);
    assert_eq!(t.corners[3].wheel_mass, 14.0);
    assert_eq!(t.corners[0], FullCarCorner::default());
    assert!(toml::from_str::<FullCarParams>("wheel_base = 2.8").is_err());
    assert!(toml::from_str::<FullCarParams>("[[corners]]\nmass = 1.0").is_err());
    let json = serde_json::to_string(&ok).unwrap();
    assert_eq!(serde_json::from_str::<FullCarParams>(&json).unwrap(), ok);
}

/// `suspension simulate --model full-car` writes what the library computes, bit for bit, with
/// the per-corner column names, two tracks and the rear delay from `--speed`.
#[test]
fn cli_full_car_matches_the_library() {
    use suspension::road::Bump;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("car.csv");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_suspension"))
        .args([
            "simulate",
            "--model",
            "full-car",
            "--road",
            "bump:0.05:2:10",
            "--road-right",
            "step:0.01",
            "--speed",
            "10",
            "--openings",
            "4",
            "--t-end",
            "1",
            "--out",
            out.to_str().unwrap(),
        ])
        .status()
        .unwrap();
    assert!(status.success());
    let left = Bump {
        height: 0.05,
        length: 2.0,
        speed: 10.0,
        ..Bump::default()
    };
    let right = Step {
        amplitude: 0.01,
        time: 0.0,
    };
    let c1 = suspension::c1_for_openings(4).unwrap();
    let traj = suspension::full_car::simulate_full_car(
        &FullCarParams::default().with_c1([c1; 4]),
        &left,
        &right,
        10.0,
        &opts(1.0),
        FullCarDamper::Fixed,
    )
    .unwrap();
    let mut expected = Vec::new();
    traj.write_csv(&mut expected).unwrap();
    let written = std::fs::read(&out).unwrap();
    assert!(written == expected, "CLI and library differ");
    let text = String::from_utf8(written).unwrap();
    let header = text.lines().next().unwrap();
    assert!(
        header.starts_with("time,heave,pitch,roll,fl_z,"),
        "{header}"
    );
    assert!(header.ends_with(",rr_tire_force"), "{header}");
    assert_eq!(text.lines().count(), 1002);
}

/// The centre-of-mass height's pendulum term against its closed form: the body falls over in
/// roll exactly when W·h exceeds the suspension's static roll stiffness Σ k_c·yᵢ², with
/// W = (m + Σm3)·g and k_c = k1·k3/(k1 + k3) per corner (statically the k2–c1 branch carries
/// nothing; the spring and the tyre are in series). The default car's pitch stiffness is larger
/// (arms 1.3 m against 0.75 m), so roll goes first. Checked by the free response over 600 s
/// (exact steps of 1 s; nalgebra's eigenvalue routine does not return on this 22-state A): at
/// 0.99 of the critical height a rolled car comes back, at 1.01 it tips over (measured: a roll
/// of 1 mrad ends at 1.6e-12 rad and at 2.8 rad; 0.97 and 1.03: 2e-24 and 1e13 — the unstable
/// root is slow near h*, damped by the suspension).
#[test]
fn cg_height_pendulum_tips_the_car_at_the_closed_form_height() {
    use suspension::full_car::state;
    use suspension::ExactDiscretization;
    let p = FullCarParams::default();
    let c = &p.corners[0];
    let k_c = c.shock.k1 * c.tyre.k / (c.shock.k1 + c.tyre.k);
    let half = 0.5 * p.front_track;
    let roll_stiffness = 4.0 * k_c * half * half;
    let weight = (p.sprung_mass + 4.0 * c.shock.m3) * GRAVITY;
    let critical = roll_stiffness / weight;
    // The library's tipping height, which `validate` refuses from, is this closed form (the
    // default car is symmetric: roll decouples from heave and pitch).
    let tip = p.tip_over_height();
    assert!(
        (tip - critical).abs() <= 1e-12 * critical,
        "{tip} vs {critical}"
    );
    let refused = FullCarModel::new(FullCarParams {
        cg_height: 1.01 * critical,
        ..p
    })
    .unwrap_err()
    .to_string();
    assert!(
        refused.contains("cg_height") && refused.contains("falls over"),
        "{refused}"
    );
    assert!(FullCarModel::new(FullCarParams {
        cg_height: 1e2,
        ..p
    })
    .is_err());
    // |roll| after 600 s of free response from a roll of 1 mrad. Above h* the model is
    // refused, so the car at 1.01·h* is the one at 0.99·h* with its pendulum terms grown by
    // W·(0.02·h*)/I (the term is exactly that, checked below).
    let roll_after = |h: f64, extra: f64| {
        let model = FullCarModel::new(FullCarParams { cg_height: h, ..p }).expect("valid");
        let mut lin = model.linear_model(&[c.c1; 4]);
        lin.a[(state::PITCH_DOT, state::PITCH)] += weight * extra / p.pitch_inertia;
        lin.a[(state::ROLL_DOT, state::ROLL)] += weight * extra / p.roll_inertia;
        let d = ExactDiscretization::new(&lin.a, &lin.b, 1.0).expect("discretisation");
        let mut s = suspension::full_car::FullCarState::zeros();
        s[state::ROLL] = 1e-3;
        let u = SVector::<f64, 4>::zeros();
        for _ in 0..600 {
            s = d.step_inputs(&s, &u, &u);
        }
        s[state::ROLL].abs()
    };
    let below = roll_after(0.99 * critical, 0.0);
    let above = roll_after(0.99 * critical, 0.02 * critical);
    assert!(
        below < 1e-6,
        "stable below h* = {critical} m: roll {below} after 600 s"
    );
    assert!(
        above > 1.0,
        "tips over above h* = {critical} m: roll {above} after 600 s"
    );
    // And the term is exactly W·h/I in the two angular rows, nothing else.
    let h = 0.3;
    let a0 = FullCarModel::new(p)
        .expect("valid")
        .linear_model(&[c.c1; 4])
        .a;
    let a1 = FullCarModel::new(FullCarParams { cg_height: h, ..p })
        .expect("valid")
        .linear_model(&[c.c1; 4])
        .a;
    let diff = a1 - a0;
    let pitch = weight * h / p.pitch_inertia;
    let roll = weight * h / p.roll_inertia;
    let nonzero: Vec<_> = (0..diff.nrows())
        .flat_map(|i| (0..diff.ncols()).map(move |j| (i, j)))
        .filter(|&(i, j)| diff[(i, j)] != 0.0)
        .collect();
    assert_eq!(nonzero.len(), 2, "two entries change: {nonzero:?}");
    let got: Vec<f64> = nonzero.iter().map(|&(i, j)| diff[(i, j)]).collect();
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    assert!(
        (close(got[0], pitch) && close(got[1], roll))
            || (close(got[0], roll) && close(got[1], pitch)),
        "{got:?} vs W·h/I = {pitch}, {roll}"
    );
    // The reported angular accelerations carry it too: tilted at rest, pitch_ddot = W·h·θ/I.
    let model = FullCarModel::new(FullCarParams { cg_height: h, ..p }).expect("valid");
    let mut s = suspension::full_car::FullCarState::zeros();
    s[suspension::full_car::state::PITCH] = 1e-3;
    let lin = model.linear_model(&[c.c1; 4]);
    let o = model.outputs(&[c.c1; 4], &s, &[0.0; 4], &[0.0; 4]);
    let want = (lin.a * s)[suspension::full_car::state::PITCH_DOT];
    assert!(
        (o.pitch_ddot - want).abs() <= 1e-12 * want.abs().max(1e-9),
        "pitch_ddot {} vs A·s {want}",
        o.pitch_ddot
    );
}
