//! Road profiles: the vertical road displacement x(t) under the tyre and its velocity ẋ(t).
//!
//! Each profile gives x and ẋ in closed form where it can, and lists its discontinuities so that
//! the solvers can split a step there instead of smearing a jump or a kink over it.

use crate::domain::Quantity;
pub use crate::grid::{GridStep, GridSteps};
use std::f64::consts::PI;

/// A road displacement x(t) \[m\] under the tyre.
///
/// Every method must be a pure function of its arguments: the solvers read a road when and as
/// often as suits them (a run reads up to 64 steps ahead of its state, and past a step that
/// then fails; lanes of a batch on one road share its reads), so a road that counts its calls
/// or draws fresh noise at each call gives results that depend on how it was read.
pub trait Road: Send + Sync {
    /// x(t), right-continuous at a jump.
    fn x(&self, t: f64) -> f64;
    /// x just before `t` (differs from [`Road::x`] only at a jump).
    fn x_left(&self, t: f64) -> f64 {
        self.x(t)
    }
    /// ẋ(t) where x is smooth (0 at an ideal step; the jump itself is handled by the solver);
    /// the right limit at a kink.
    fn x_dot(&self, t: f64) -> f64;
    /// ẋ just before `t` (differs from [`Road::x_dot`] only at a kink).
    fn x_dot_left(&self, t: f64) -> f64 {
        self.x_dot(t)
    }
    /// (x(t), ẋ(t)) together: roads whose two share work (a sum of sinusoids) override it.
    fn x_and_x_dot(&self, t: f64) -> (f64, f64) {
        (self.x(t), self.x_dot(t))
    }
    /// [`Road::x_and_x_dot`] at the ends of `out.len()` grid steps of length `h` from step
    /// `k` (a whole number): slot s gets the value at t = `(k + s as f64 + 1.0) * h`, that
    /// float expression (one rounding of a whole number times h, never k·h + (s + 1)·h). A run
    /// reads its road a block at a time through it, one virtual call a block instead of one a
    /// step, and may read steps it then does not take (a step refused before them). A road
    /// overrides it only for speed: it must write every slot, with exactly those values.
    /// Wrappers that change the time (a delay) keep this default.
    fn x_and_x_dot_on_grid(&self, k: f64, h: f64, out: &mut [(f64, f64)]) {
        for (s, r) in out.iter_mut().enumerate() {
            *r = self.x_and_x_dot((k + s as f64 + 1.0) * h);
        }
    }
    /// Times in the open interval (t0, t1) where x or ẋ is discontinuous.
    fn breakpoints(&self, _t0: f64, _t1: f64) -> Vec<f64> {
        Vec::new()
    }
    /// A short human description, for plots and reports.
    fn describe(&self) -> String;
    /// The shortest time over which a smooth road's shape turns (a bump's duration, a sine's
    /// period, a chirp's at its highest frequency) \[s\]: such a road is read at the samples
    /// only, so steps much longer than this would step over it (a bump between two samples is
    /// no bump at all). `None` (the default) for roads the solver follows exactly between
    /// samples (steps, CSV profiles) or that have no such scale. [`check_resolved`] checks it.
    fn shortest_feature(&self) -> Option<f64> {
        None
    }
}

/// A run takes more than this many steps over a road's shortest feature
/// ([`Road::shortest_feature`]): Nyquist's limit. A sine sampled twice a period or less can
/// read 0 at every sample; a bump shorter than two steps can fall between samples. (Coarser
/// than 4 steps a feature the samples are crude but still see it: rapier's 1/60 s over a 50 ms
/// bump is 3.)
pub const MIN_STEPS_PER_FEATURE: f64 = 2.0;

/// Checks before a run that steps of `dt` resolve `road`: its shortest feature spans more than
/// [`MIN_STEPS_PER_FEATURE`] steps. A coarser run would answer for a different road (a bump
/// that falls between samples gives z = 0), so it is refused, naming the step.
pub fn check_resolved(road: &dyn Road, dt: f64) -> Result<(), crate::ParamError> {
    match road.shortest_feature() {
        Some(feature) if dt * MIN_STEPS_PER_FEATURE >= feature => Err(crate::ParamError::Invalid {
            field: "dt".into(),
            reason: format!(
                "step {} s is too long for the road ({}): its shortest feature lasts {} s, \
                 and a run needs more than {MIN_STEPS_PER_FEATURE} steps over it (Nyquist)",
                crate::domain::short(dt),
                road.describe(),
                crate::domain::short(feature)
            ),
        }),
        _ => Ok(()),
    }
}

/// A step of `amplitude` at `time` (the paper's step input: 0.01 m at t = 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// Height of the step \[m\].
    pub amplitude: f64,
    /// When the tyre meets it \[s\].
    pub time: f64,
}

impl Default for Step {
    fn default() -> Self {
        Self {
            amplitude: 0.01,
            time: 0.0,
        }
    }
}

impl Road for Step {
    fn x(&self, t: f64) -> f64 {
        if t >= self.time {
            self.amplitude
        } else {
            0.0
        }
    }
    fn x_left(&self, t: f64) -> f64 {
        if t > self.time {
            self.amplitude
        } else {
            0.0
        }
    }
    fn x_dot(&self, _t: f64) -> f64 {
        0.0
    }
    fn breakpoints(&self, t0: f64, t1: f64) -> Vec<f64> {
        if self.time > t0 && self.time < t1 {
            vec![self.time]
        } else {
            Vec::new()
        }
    }
    fn describe(&self) -> String {
        format!("step {} m at t = {} s", self.amplitude, self.time)
    }
}

/// x = A·sin(2πft), starting at t = 0 (the paper's sine input: A = 0.01 m, f = 0.5…10 Hz).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sine {
    /// Amplitude \[m\].
    pub amplitude: f64,
    /// Frequency \[Hz\].
    pub frequency: f64,
}

impl Road for Sine {
    fn x(&self, t: f64) -> f64 {
        if t < 0.0 {
            return 0.0;
        }
        self.amplitude * (2.0 * PI * self.frequency * t).sin()
    }
    fn x_dot(&self, t: f64) -> f64 {
        if t < 0.0 {
            return 0.0;
        }
        let w = 2.0 * PI * self.frequency;
        self.amplitude * w * (w * t).cos()
    }
    fn x_dot_left(&self, t: f64) -> f64 {
        if t <= 0.0 {
            0.0
        } else {
            self.x_dot(t)
        }
    }
    fn breakpoints(&self, t0: f64, t1: f64) -> Vec<f64> {
        // ẋ jumps from 0 to A·ω where the sine starts.
        if t0 < 0.0 && t1 > 0.0 {
            vec![0.0]
        } else {
            Vec::new()
        }
    }
    fn describe(&self) -> String {
        format!("sine {} m at {} Hz", self.amplitude, self.frequency)
    }
    fn shortest_feature(&self) -> Option<f64> {
        Some(1.0 / self.frequency)
    }
}

/// A linear frequency sweep x = A·sin(2π(f0·t + (f1 − f0)·t²/(2T))) over 0 ≤ t ≤ T, then flat.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chirp {
    /// Amplitude \[m\].
    pub amplitude: f64,
    /// Start frequency \[Hz\].
    pub f0: f64,
    /// End frequency \[Hz\].
    pub f1: f64,
    /// Sweep duration T \[s\].
    pub duration: f64,
}

impl Chirp {
    fn phase(&self, t: f64) -> f64 {
        2.0 * PI * (self.f0 * t + (self.f1 - self.f0) * t * t / (2.0 * self.duration))
    }
}

impl Road for Chirp {
    fn x(&self, t: f64) -> f64 {
        let t = t.clamp(0.0, self.duration);
        self.amplitude * self.phase(t).sin()
    }
    fn x_dot(&self, t: f64) -> f64 {
        if !(0.0..self.duration).contains(&t) {
            return 0.0;
        }
        let f = self.f0 + (self.f1 - self.f0) * t / self.duration;
        self.amplitude * 2.0 * PI * f * self.phase(t).cos()
    }
    fn x_dot_left(&self, t: f64) -> f64 {
        if t <= 0.0 || t > self.duration {
            0.0
        } else if t == self.duration {
            // End of the sweep, approached from inside: frequency f1.
            self.amplitude * 2.0 * PI * self.f1 * self.phase(t).cos()
        } else {
            self.x_dot(t)
        }
    }
    fn breakpoints(&self, t0: f64, t1: f64) -> Vec<f64> {
        [0.0, self.duration]
            .into_iter()
            .filter(|t| *t > t0 && *t < t1)
            .collect()
    }
    fn describe(&self) -> String {
        format!(
            "chirp {} m, {}→{} Hz over {} s",
            self.amplitude, self.f0, self.f1, self.duration
        )
    }
    fn shortest_feature(&self) -> Option<f64> {
        Some(1.0 / self.f0.max(self.f1))
    }
}

/// A cosine bump x = h·(1 − cos(2πs/L))/2 over 0 ≤ s ≤ L, met at `start` and driven over at
/// `speed` (s = speed·(t − start)): smooth, with no jump in x or ẋ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bump {
    /// Height h \[m\].
    pub height: f64,
    /// Length L along the road \[m\].
    pub length: f64,
    /// Vehicle speed [m/s].
    pub speed: f64,
    /// Time the tyre reaches the bump \[s\].
    pub start: f64,
}

impl Default for Bump {
    fn default() -> Self {
        Self {
            height: 0.05,
            length: 0.5,
            speed: 10.0,
            start: 0.1,
        }
    }
}

impl Bump {
    fn duration(&self) -> f64 {
        self.length / self.speed
    }
}

impl Road for Bump {
    fn x(&self, t: f64) -> f64 {
        let tau = t - self.start;
        if tau <= 0.0 || tau >= self.duration() {
            return 0.0;
        }
        0.5 * self.height * (1.0 - (2.0 * PI * tau / self.duration()).cos())
    }
    fn x_dot(&self, t: f64) -> f64 {
        let tau = t - self.start;
        if tau <= 0.0 || tau >= self.duration() {
            return 0.0;
        }
        let w = 2.0 * PI / self.duration();
        0.5 * self.height * w * (w * tau).sin()
    }
    fn describe(&self) -> String {
        format!(
            "bump {} m high, {} m long at {} m/s",
            self.height, self.length, self.speed
        )
    }
    fn shortest_feature(&self) -> Option<f64> {
        Some(self.duration())
    }
}

/// ISO 8608 road roughness classes A–H.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IsoClass {
    /// Gd(n0) = 16e-6 m³
    A,
    /// 64e-6
    B,
    /// 256e-6
    C,
    /// 1024e-6
    D,
    /// 4096e-6
    E,
    /// 16384e-6
    F,
    /// 65536e-6
    G,
    /// 262144e-6
    H,
}

impl IsoClass {
    /// The class named by one letter A–H (either case).
    pub fn from_letter(s: &str) -> Option<Self> {
        Some(match s.to_ascii_uppercase().as_str() {
            "A" => Self::A,
            "B" => Self::B,
            "C" => Self::C,
            "D" => Self::D,
            "E" => Self::E,
            "F" => Self::F,
            "G" => Self::G,
            "H" => Self::H,
            _ => return None,
        })
    }

    /// Displacement PSD at n0 = 0.1 cycles/m, the class's geometric mean \[m³\].
    pub fn gd_n0(self) -> f64 {
        let k = self as i32; // A = 0 … H = 7
        16e-6 * 4f64.powi(k)
    }
}

/// An ISO 8608 random road, synthesised as a sum of sinusoids (harmonic superposition): x and ẋ
/// are exact at any time, and the variance equals Σ Gd(nᵢ)Δnᵢ, the standard's integral over the
/// band sampled by the components.
#[derive(Debug, Clone, PartialEq)]
pub struct IsoRoad {
    /// Roughness class.
    pub class: IsoClass,
    /// Vehicle speed [m/s].
    pub speed: f64,
    /// Random seed.
    pub seed: u64,
    /// Spatial band [cycles/m] the road contains.
    pub band: (f64, f64),
    amplitudes: Vec<f64>,
    omegas: Vec<f64>,
    phases: Vec<f64>,
}

/// Reference spatial frequency of ISO 8608 [cycles/m].
pub const ISO_N0: f64 = 0.1;

impl IsoRoad {
    /// Default band: ISO 8608's 0.011–2.83 cycles/m.
    pub const DEFAULT_BAND: (f64, f64) = (0.011, 2.83);
    /// Number of sinusoids in the synthesis.
    pub const COMPONENTS: usize = 2000;

    /// Lowest spatial frequency of a band [cycles/m] (a 1,000 km wavelength: below it the
    /// standard's 1/n² spectrum gives amplitudes of metres).
    pub const MIN_BAND: f64 = 1e-6;
    /// Highest spatial frequency of a band [cycles/m] (a millimetre's wavelength).
    pub const MAX_BAND: f64 = 1e3;

    /// A road of `class` driven at `speed` m/s ([`Quantity::Speed`]: 1e-3 … 200 m/s), phases
    /// drawn from `seed`; any other speed is an error naming `speed`.
    pub fn new(class: IsoClass, speed: f64, seed: u64) -> Result<Self, RoadError> {
        Self::with_band(class, speed, seed, Self::DEFAULT_BAND)
    }

    /// As [`IsoRoad::new`] over the spatial band `band` = (lo, hi) [cycles/m],
    /// [`Self::MIN_BAND`] ≤ lo < hi ≤ [`Self::MAX_BAND`]; checked before any work.
    pub fn with_band(
        class: IsoClass,
        speed: f64,
        seed: u64,
        band: (f64, f64),
    ) -> Result<Self, RoadError> {
        let err = |reason: String| RoadError {
            source_name: format!("ISO 8608 class {class:?}"),
            reason,
        };
        Quantity::Speed
            .check("speed", speed)
            .map_err(|e| err(e.to_string()))?;
        let (lo, hi) = band;
        if !(lo >= Self::MIN_BAND && lo < hi && hi <= Self::MAX_BAND) {
            return Err(err(format!(
                "band ({lo}, {hi}) cycles/m: needs {:e} ≤ lo < hi ≤ {:e}",
                Self::MIN_BAND,
                Self::MAX_BAND
            )));
        }
        let n = Self::COMPONENTS;
        let mut rng = SplitMix64(seed);
        let mut amplitudes = Vec::with_capacity(n);
        let mut omegas = Vec::with_capacity(n);
        let mut phases = Vec::with_capacity(n);
        // Log-spaced bands: equal resolution per octave across the two decades.
        let ratio = (hi / lo).ln() / n as f64;
        for i in 0..n {
            let n_a = lo * (ratio * i as f64).exp();
            let n_b = lo * (ratio * (i + 1) as f64).exp();
            let n_c = (n_a * n_b).sqrt();
            // Exact integral of Gd over the band, so the total variance is the standard's.
            let var = class.gd_n0() * ISO_N0 * ISO_N0 * (1.0 / n_a - 1.0 / n_b);
            amplitudes.push((2.0 * var).sqrt());
            omegas.push(2.0 * PI * n_c * speed);
            phases.push(2.0 * PI * rng.next_f64());
        }
        Ok(Self {
            class,
            speed,
            seed,
            band,
            amplitudes,
            omegas,
            phases,
        })
    }

    /// The components (amplitude aᵢ \[m\], angular frequency ωᵢ [rad/s], phase φᵢ \[rad\]):
    /// x(t) = Σ aᵢ·cos(ωᵢt + φᵢ).
    pub fn components(&self) -> impl Iterator<Item = (f64, f64, f64)> + '_ {
        (0..self.amplitudes.len()).map(|i| (self.amplitudes[i], self.omegas[i], self.phases[i]))
    }

    /// ∫ Gd(n) dn over the band \[m²\]: the variance the road must have.
    pub fn expected_variance(&self) -> f64 {
        let (lo, hi) = self.band;
        self.class.gd_n0() * ISO_N0 * ISO_N0 * (1.0 / lo - 1.0 / hi)
    }
}

impl Road for IsoRoad {
    fn x(&self, t: f64) -> f64 {
        self.x_and_x_dot(t).0
    }
    fn x_dot(&self, t: f64) -> f64 {
        self.x_and_x_dot(t).1
    }
    /// Both sums at once, the sin/cos of all 2,000 components vectorised
    /// ([`crate::trig::sinusoid_sum`]): within 2.5e-16 of Σ|aᵢ| (x) and of Σ|aᵢωᵢ| (ẋ) of the
    /// direct sum with the standard library's `sin_cos`, ~7× faster (`tests/iso_road.rs`,
    /// `benches/solver.rs`).
    fn x_and_x_dot(&self, t: f64) -> (f64, f64) {
        crate::trig::sinusoid_sum(&self.amplitudes, &self.omegas, &self.phases, t)
    }
    fn describe(&self) -> String {
        format!("ISO 8608 class {:?} at {} m/s", self.class, self.speed)
    }
}

/// A small, well-known PRNG (SplitMix64) so that a seed gives the same road everywhere.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Largest road CSV file read \[bytes\] (1 GiB).
pub const MAX_CSV_BYTES: u64 = 1 << 30;

/// A road read from samples (time, x), linear between them and held at the ends.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledRoad {
    times: Vec<f64>,
    values: Vec<f64>,
    name: String,
}

/// A road file or sample list the program cannot use.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("road profile {source_name}: {reason}")]
pub struct RoadError {
    /// The file (or `<samples>`).
    pub source_name: String,
    /// What is wrong, with the line where it is known.
    pub reason: String,
}

impl SampledRoad {
    /// A road from samples; times must be finite and strictly increasing, values finite.
    pub fn new(times: Vec<f64>, values: Vec<f64>, name: &str) -> Result<Self, RoadError> {
        let err = |reason: String| RoadError {
            source_name: name.to_string(),
            reason,
        };
        if times.len() != values.len() {
            return Err(err("times and values differ in length".into()));
        }
        if times.len() < 2 {
            return Err(err("needs at least two samples".into()));
        }
        for (i, (t, x)) in times.iter().zip(&values).enumerate() {
            if !t.is_finite() || !x.is_finite() {
                return Err(err(format!("sample {} is not finite", i + 1)));
            }
            if !(Quantity::Time.contains(*t) && Quantity::Displacement.contains(*x)) {
                let ((t_lo, t_hi), (x_lo, x_hi)) =
                    (Quantity::Time.bounds(), Quantity::Displacement.bounds());
                return Err(err(format!(
                    "sample {} (t = {t}, x = {x}) is outside t ∈ [{t_lo:e}, {t_hi:e}] s, x ∈ [{x_lo:e}, {x_hi:e}] m",
                    i + 1
                )));
            }
            if i > 0 && *t <= times[i - 1] {
                return Err(err(format!(
                    "time must increase strictly: sample {} has t = {t} after {}",
                    i + 1,
                    times[i - 1]
                )));
            }
        }
        Ok(Self {
            times,
            values,
            name: name.to_string(),
        })
    }

    /// Reads a CSV with a header row and columns `time` and `x` (other columns are ignored).
    #[cfg(feature = "io")]
    pub fn from_csv(path: &std::path::Path) -> Result<Self, RoadError> {
        let name = path.display().to_string();
        let err = |reason: String| RoadError {
            source_name: name.clone(),
            reason,
        };
        // Bounded before reading: a device (/dev/zero) or a huge file would exhaust memory.
        // Checked before opening too: opening a named pipe blocks until a writer comes.
        let regular = |meta: std::fs::Metadata| {
            if meta.is_file() {
                Ok(meta)
            } else {
                Err(err("not a regular file".into()))
            }
        };
        regular(std::fs::metadata(path).map_err(|e| err(e.to_string()))?)?;
        let file = std::fs::File::open(path).map_err(|e| err(e.to_string()))?;
        let meta = regular(file.metadata().map_err(|e| err(e.to_string()))?)?;
        if meta.len() > MAX_CSV_BYTES {
            return Err(err(format!(
                "{} bytes is more than the {MAX_CSV_BYTES} a road file may have",
                meta.len()
            )));
        }
        let mut reader = csv::Reader::from_reader(std::io::Read::take(file, MAX_CSV_BYTES));
        let headers = reader.headers().map_err(|e| err(e.to_string()))?.clone();
        let col = |want: &str| {
            headers
                .iter()
                .position(|h| h.trim() == want)
                .ok_or_else(|| {
                    let names: Vec<&str> = headers.iter().collect();
                    err(format!(
                        "no `{want}` column (header: `{}`)",
                        names.join(",")
                    ))
                })
        };
        let (ti, xi) = (col("time")?, col("x")?);
        let mut times = Vec::new();
        let mut values = Vec::new();
        for (row, rec) in reader.records().enumerate() {
            let line = row + 2;
            let rec = rec.map_err(|e| err(format!("line {line}: {e}")))?;
            let parse = |i: usize, what: &str| -> Result<f64, RoadError> {
                let cell = rec.get(i).unwrap_or("").trim();
                cell.parse::<f64>()
                    .map_err(|_| err(format!("line {line}: `{what}` = `{cell}` is not a number")))
            };
            if times.len() >= crate::domain::MAX_POINTS {
                return Err(err(format!(
                    "more than {} samples",
                    crate::domain::MAX_POINTS
                )));
            }
            times.push(parse(ti, "time")?);
            values.push(parse(xi, "x")?);
        }
        Self::new(times, values, &name)
    }

    fn segment(&self, t: f64) -> usize {
        // Index i of the segment [tᵢ, tᵢ₊₁) holding t (clamped to the ends).
        match self.times.partition_point(|s| *s <= t) {
            0 => 0,
            k => (k - 1).min(self.times.len() - 2),
        }
    }
}

impl Road for SampledRoad {
    fn x(&self, t: f64) -> f64 {
        let n = self.times.len();
        if t <= self.times[0] {
            return self.values[0];
        }
        if t >= self.times[n - 1] {
            return self.values[n - 1];
        }
        let i = self.segment(t);
        let (t0, t1) = (self.times[i], self.times[i + 1]);
        let (x0, x1) = (self.values[i], self.values[i + 1]);
        x0 + (x1 - x0) * (t - t0) / (t1 - t0)
    }
    fn x_dot(&self, t: f64) -> f64 {
        let n = self.times.len();
        if t < self.times[0] || t >= self.times[n - 1] {
            return 0.0;
        }
        let i = self.segment(t);
        (self.values[i + 1] - self.values[i]) / (self.times[i + 1] - self.times[i])
    }
    fn x_dot_left(&self, t: f64) -> f64 {
        let n = self.times.len();
        if t <= self.times[0] || t > self.times[n - 1] {
            return 0.0;
        }
        // The segment that ends at or contains t.
        let i = self
            .times
            .partition_point(|s| *s < t)
            .saturating_sub(1)
            .min(n - 2);
        (self.values[i + 1] - self.values[i]) / (self.times[i + 1] - self.times[i])
    }
    fn breakpoints(&self, t0: f64, t1: f64) -> Vec<f64> {
        let start = self.times.partition_point(|s| *s <= t0);
        self.times[start..]
            .iter()
            .take_while(|s| **s < t1)
            .copied()
            .collect()
    }
    fn describe(&self) -> String {
        format!("profile {}", self.name)
    }
}

/// A smooth road tabulated on a run's grid: x and ẋ of `road` at t = k·h, k = 0…n, computed
/// once, so that several runs over an expensive road (an ISO 8608 road is 2,000 sinusoids)
/// evaluate it once. At a node it returns the road's own values, bit for bit (a fixed-step run
/// on this grid therefore computes exactly what it computes on `road`); between nodes the cubic
/// Hermite through (x, ẋ) at both ends (error O(h⁴), for the slack tyre's lift-off search);
/// held beyond t = n·h. For smooth roads only: breakpoints are not carried over.
#[derive(Debug, Clone, PartialEq)]
pub struct GridSampled {
    h: f64,
    x: Vec<f64>,
    x_dot: Vec<f64>,
    name: String,
}

impl GridSampled {
    /// The most nodes a table holds: a run of the most steps a run may take
    /// ([`crate::domain::MAX_STEPS`]) tabulated with a node beyond its end (n + 2 nodes, as
    /// the sweep and the control study do), 160 MB.
    pub const MAX_NODES: usize = crate::domain::MAX_STEPS as usize + 2;
    /// Samples `road` at t = k·`h` for k = 0…`nodes` − 1; `None` if `h` is not a step of the
    /// input domain, `nodes` is below 2 or above [`Self::MAX_NODES`], or `road` has a
    /// breakpoint in the span (it is not smooth there).
    pub fn new(road: &dyn Road, h: f64, nodes: usize) -> Option<Self> {
        if !Quantity::Step.contains(h) || !(2..=Self::MAX_NODES).contains(&nodes) {
            return None;
        }
        let end = (nodes - 1) as f64 * h;
        if !road.breakpoints(-h, end + h).is_empty() {
            return None;
        }
        let (x, x_dot) = (0..nodes).map(|k| road.x_and_x_dot(k as f64 * h)).unzip();
        Some(Self {
            h,
            x,
            x_dot,
            name: road.describe(),
        })
    }

    /// The node at or before `t` and the fraction of the step beyond it (0 exactly on a node,
    /// written as k·h).
    fn locate(&self, t: f64) -> (usize, f64) {
        let last = self.x.len() - 1;
        if t <= 0.0 {
            return (0, 0.0);
        }
        let k = (t / self.h).round();
        if k <= last as f64 && k * self.h == t {
            return (k as usize, 0.0);
        }
        let k = ((t / self.h).floor() as usize).min(last);
        if k == last {
            return (last, 0.0);
        }
        (k, ((t - k as f64 * self.h) / self.h).clamp(0.0, 1.0))
    }
}

impl Road for GridSampled {
    fn x(&self, t: f64) -> f64 {
        self.x_and_x_dot(t).0
    }
    fn x_dot(&self, t: f64) -> f64 {
        self.x_and_x_dot(t).1
    }
    fn x_and_x_dot(&self, t: f64) -> (f64, f64) {
        // No time, no road: NaN in, NaN out (a solver's road check then refuses it), not the
        // first node's values.
        if t.is_nan() {
            return (f64::NAN, f64::NAN);
        }
        let (k, s) = self.locate(t);
        if s == 0.0 {
            return (self.x[k], self.x_dot[k]);
        }
        let (x0, x1) = (self.x[k], self.x[k + 1]);
        let (m0, m1) = (self.h * self.x_dot[k], self.h * self.x_dot[k + 1]);
        // Cubic Hermite on [0, 1] and its derivative.
        let (s2, s3) = (s * s, s * s * s);
        let x = (2.0 * s3 - 3.0 * s2 + 1.0) * x0
            + (s3 - 2.0 * s2 + s) * m0
            + (-2.0 * s3 + 3.0 * s2) * x1
            + (s3 - s2) * m1;
        let dx = (6.0 * s2 - 6.0 * s) * x0
            + (3.0 * s2 - 4.0 * s + 1.0) * m0
            + (-6.0 * s2 + 6.0 * s) * x1
            + (3.0 * s2 - 2.0 * s) * m1;
        (x, dx / self.h)
    }
    fn describe(&self) -> String {
        self.name.clone()
    }
}
