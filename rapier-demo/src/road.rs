//! The two-track road: a left and a right profile, met by the front wheels at the profiles'
//! own times and by the rear wheels one wheelbase later.
//!
//! Each track is a core [`Road`] in time for the front axle, x(t). At speed V the road height at
//! a distance s travelled past the front axle's start is x(s/V), and the rear wheel under the same
//! track sees x(t − L/V). [`Delayed`] and [`FadeIn`] are small adapters on the core's trait.

use crate::car::{CarParams, Corner};
use std::sync::Arc;
use suspension::road::Road;

/// A flat road, x = 0.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Flat;

impl Road for Flat {
    fn x(&self, _t: f64) -> f64 {
        0.0
    }
    fn x_dot(&self, _t: f64) -> f64 {
        0.0
    }
    fn describe(&self) -> String {
        "flat".into()
    }
}

/// A road met `delay` seconds later: x(t − delay).
#[derive(Clone)]
pub struct Delayed {
    /// The road as the front axle meets it.
    pub inner: Arc<dyn Road>,
    /// Delay \[s\] (L/V for a rear wheel, 0 for a front one).
    pub delay: f64,
}

impl Road for Delayed {
    fn x(&self, t: f64) -> f64 {
        self.inner.x(t - self.delay)
    }
    fn x_left(&self, t: f64) -> f64 {
        self.inner.x_left(t - self.delay)
    }
    fn x_dot(&self, t: f64) -> f64 {
        self.inner.x_dot(t - self.delay)
    }
    fn breakpoints(&self, t0: f64, t1: f64) -> Vec<f64> {
        self.inner
            .breakpoints(t0 - self.delay, t1 - self.delay)
            .into_iter()
            .map(|t| t + self.delay)
            .collect()
    }
    fn describe(&self) -> String {
        if self.delay == 0.0 {
            self.inner.describe()
        } else {
            format!("{} ({:.3} s later)", self.inner.describe(), self.delay)
        }
    }
}

/// A road faded in smoothly: x(t)·w(t) with w = 0 before `start`, a half-cosine up to 1 over
/// `duration`, then 1. Lets a random road start from a car at rest on flat ground.
#[derive(Clone)]
pub struct FadeIn {
    /// The road faded in.
    pub inner: Arc<dyn Road>,
    /// When the fade starts \[s\].
    pub start: f64,
    /// How long it takes \[s\].
    pub duration: f64,
}

impl FadeIn {
    fn weight(&self, t: f64) -> (f64, f64) {
        let u = (t - self.start) / self.duration;
        if u <= 0.0 {
            (0.0, 0.0)
        } else if u >= 1.0 {
            (1.0, 0.0)
        } else {
            let w = 0.5 * (1.0 - (std::f64::consts::PI * u).cos());
            let dw = 0.5 * std::f64::consts::PI * (std::f64::consts::PI * u).sin() / self.duration;
            (w, dw)
        }
    }
}

impl Road for FadeIn {
    fn x(&self, t: f64) -> f64 {
        self.weight(t).0 * self.inner.x(t)
    }
    fn x_left(&self, t: f64) -> f64 {
        self.weight(t).0 * self.inner.x_left(t)
    }
    fn x_dot(&self, t: f64) -> f64 {
        let (w, dw) = self.weight(t);
        w * self.inner.x_dot(t) + dw * self.inner.x(t)
    }
    fn breakpoints(&self, t0: f64, t1: f64) -> Vec<f64> {
        let mut b = self.inner.breakpoints(t0, t1);
        b.retain(|t| *t > self.start);
        b.sort_by(f64::total_cmp);
        b
    }
    fn describe(&self) -> String {
        format!(
            "{} (faded in over {} s)",
            self.inner.describe(),
            self.duration
        )
    }
}

/// Any road tabulated once on a uniform time grid and interpolated linearly: a 2000-sinusoid
/// ISO road costs one table look-up per call instead of 2000 cosines. Outside the table the
/// end values hold. The grid must resolve the road (the ISO band tops out at 2.83 cycles/m,
/// 57 Hz at 20 m/s: a 0.25 ms grid misses under 0.1 % of an amplitude there).
#[derive(Clone)]
pub struct Tabulated {
    t0: f64,
    dt: f64,
    values: Vec<f64>,
    name: String,
}

impl Tabulated {
    /// Tabulates `road` over `[t0, t1]` every `dt` seconds.
    pub fn new(road: &dyn Road, t0: f64, t1: f64, dt: f64) -> Self {
        let n = ((t1 - t0) / dt).ceil() as usize + 1;
        Self {
            t0,
            dt,
            values: (0..n).map(|i| road.x(t0 + i as f64 * dt)).collect(),
            name: format!("{} (tabulated every {} ms)", road.describe(), 1e3 * dt),
        }
    }

    fn locate(&self, t: f64) -> Option<(usize, f64)> {
        let u = (t - self.t0) / self.dt;
        if !(u >= 0.0 && u < (self.values.len() - 1) as f64) {
            return None;
        }
        let i = u.floor() as usize;
        Some((i, u - i as f64))
    }
}

impl Road for Tabulated {
    fn x(&self, t: f64) -> f64 {
        match self.locate(t) {
            Some((i, f)) => self.values[i] + f * (self.values[i + 1] - self.values[i]),
            None if t < self.t0 => self.values[0],
            None => *self.values.last().expect("at least two samples"),
        }
    }
    fn x_dot(&self, t: f64) -> f64 {
        self.locate(t).map_or(0.0, |(i, _)| {
            (self.values[i + 1] - self.values[i]) / self.dt
        })
    }
    fn describe(&self) -> String {
        self.name.clone()
    }
}

/// A road raised by a constant height: the car starts over `offset`, not over 0.
#[derive(Clone)]
pub struct Raised<R> {
    /// The profile.
    pub road: R,
    /// Height added to it \[m\].
    pub offset: f64,
}

impl<R: Road> Road for Raised<R> {
    fn x(&self, t: f64) -> f64 {
        self.offset + self.road.x(t)
    }
    fn x_left(&self, t: f64) -> f64 {
        self.offset + self.road.x_left(t)
    }
    fn x_dot(&self, t: f64) -> f64 {
        self.road.x_dot(t)
    }
    fn x_dot_left(&self, t: f64) -> f64 {
        self.road.x_dot_left(t)
    }
    fn breakpoints(&self, t0: f64, t1: f64) -> Vec<f64> {
        self.road.breakpoints(t0, t1)
    }
    fn describe(&self) -> String {
        format!("{} raised {} m", self.road.describe(), self.offset)
    }
}

/// A road with a left and a right track, driven at a constant speed.
#[derive(Clone)]
pub struct TwoTrackRoad {
    /// Left track as the front-left wheel meets it, in time.
    pub left: Arc<dyn Road>,
    /// Right track as the front-right wheel meets it, in time.
    pub right: Arc<dyn Road>,
    /// Vehicle speed V \[m/s\].
    pub speed: f64,
}

impl TwoTrackRoad {
    /// The full-car validation road (`tests/validation.rs`, `tests/pgs_iterations.rs`): two
    /// different tracks that start raised, left a 5 mm × 0.5 m bump at 0.2 s on a road 1 cm
    /// up, right a 4 mm × 1 m bump at 0.3 s on a road 5 mm up, at 10 m/s.
    pub fn validation() -> Self {
        use suspension::road::Bump;
        let speed = 10.0;
        let bump = |height, length, start, offset| Raised {
            road: Bump {
                height,
                length,
                speed,
                start,
            },
            offset,
        };
        Self {
            left: Arc::new(bump(0.005, 0.5, 0.2, 0.01)),
            right: Arc::new(bump(0.004, 1.0, 0.3, 0.005)),
            speed,
        }
    }

    /// The same profile under both tracks.
    pub fn both(profile: Arc<dyn Road>, speed: f64) -> Self {
        Self {
            left: profile.clone(),
            right: profile,
            speed,
        }
    }

    /// The road with the left and right tracks swapped.
    pub fn mirrored(&self) -> Self {
        Self {
            left: self.right.clone(),
            right: self.left.clone(),
            speed: self.speed,
        }
    }

    /// The track under a wheel on the left (`true`) or right side, in time for the front axle.
    pub fn track(&self, left: bool) -> &Arc<dyn Road> {
        if left {
            &self.left
        } else {
            &self.right
        }
    }

    /// The road under `corner`'s wheel, in time: the rear wheels meet it L/V later.
    pub fn under(&self, car: &CarParams, corner: Corner) -> Delayed {
        let delay = if corner.is_front() {
            0.0
        } else {
            car.wheelbase / self.speed
        };
        Delayed {
            inner: self.track(corner.is_left()).clone(),
            delay,
        }
    }

    /// Road height on a track at `distance` \[m\] past the front axle's start position.
    pub fn height(&self, left: bool, distance: f64) -> f64 {
        self.track(left).x(distance / self.speed)
    }

    /// Road height and its slope d/ds on a track at `distance` \[m\] past the front axle's
    /// start position (negative behind it).
    pub fn height_at(&self, left: bool, distance: f64) -> (f64, f64) {
        let t = distance / self.speed;
        let road = self.track(left);
        (road.x(t), road.x_dot(t) / self.speed)
    }

    /// A short description of both tracks.
    pub fn describe(&self) -> String {
        format!(
            "left: {}; right: {}; at {} m/s",
            self.left.describe(),
            self.right.describe(),
            self.speed
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use suspension::road::{Bump, Step};

    #[test]
    fn rear_wheel_meets_the_front_road_one_wheelbase_later() {
        let car = CarParams::decoupled();
        let bump = Bump {
            height: 0.05,
            length: 0.5,
            speed: 10.0,
            start: 0.2,
        };
        let road = TwoTrackRoad::both(Arc::new(bump), 10.0);
        let front = road.under(&car, Corner::FrontLeft);
        let rear = road.under(&car, Corner::RearLeft);
        let lag = car.wheelbase / 10.0;
        for k in 0..200 {
            let t = k as f64 * 0.005;
            assert!((rear.x(t + lag) - front.x(t)).abs() < 1e-12);
            assert!((rear.x_dot(t + lag) - front.x_dot(t)).abs() < 1e-9);
        }
        assert!(front.x(0.225) > 0.04);
        assert_eq!(rear.x(0.225), 0.0);
    }

    #[test]
    fn height_in_space_matches_the_road_in_time() {
        let road = TwoTrackRoad {
            left: Arc::new(Step {
                amplitude: 0.01,
                time: 0.1,
            }),
            right: Arc::new(Flat),
            speed: 20.0,
        };
        assert_eq!(road.height_at(true, 1.99).0, 0.0);
        assert_eq!(road.height_at(true, 2.01).0, 0.01);
        assert_eq!(road.height_at(false, 2.01).0, 0.0);
        assert_eq!(road.mirrored().height_at(false, 2.01).0, 0.01);
    }

    #[test]
    fn tabulated_road_interpolates_the_original() {
        let sine = suspension::road::Sine {
            amplitude: 0.01,
            frequency: 5.0,
        };
        let tab = Tabulated::new(&sine, -1.0, 2.0, 2.5e-4);
        let mut worst = 0f64;
        for k in 0..2000 {
            let t = -0.5 + k as f64 * 1.2345e-3;
            worst = worst.max((tab.x(t) - sine.x(t)).abs());
        }
        // Linear interpolation error ≤ A·(ω·dt)²/8.
        let bound = 0.01 * (2.0 * std::f64::consts::PI * 5.0 * 2.5e-4).powi(2) / 8.0;
        assert!(worst <= bound * 1.01, "{worst} > {bound}");
        assert_eq!(tab.x(5.0), tab.x(2.0));
    }

    #[test]
    fn fade_in_is_zero_before_and_whole_after() {
        let sine = suspension::road::Sine {
            amplitude: 0.01,
            frequency: 2.0,
        };
        let f = FadeIn {
            inner: Arc::new(sine),
            start: 0.0,
            duration: 1.0,
        };
        assert_eq!(f.x(-0.5), 0.0);
        assert_eq!(f.x(1.3), sine.x(1.3));
        // x_dot is the derivative of x.
        let (t, h) = (0.37, 1e-6);
        let fd = (f.x(t + h) - f.x(t - h)) / (2.0 * h);
        assert!((fd - f.x_dot(t)).abs() < 1e-6);
    }
}
