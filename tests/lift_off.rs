//! The slack tyre: it never pulls, the wheel flies when it would, and nothing changes when it
//! would not.

use suspension::lift_off::{simulate_with_contact, TireContact};
use suspension::road::{Bump, Sine};
use suspension::{
    simulate, ChangingStiffnessModel, DamperControl, QuarterCarModel, RunOptions, SolverKind,
};

fn opts() -> RunOptions {
    RunOptions {
        t_end: 1.5,
        dt: 1e-3,
        solver: SolverKind::Exact,
    }
}

#[test]
fn without_lift_off_slack_and_bonded_runs_agree() {
    let model = ChangingStiffnessModel::default();
    let road = Sine {
        amplitude: 0.01,
        frequency: 2.0,
    };
    let c = DamperControl::Fixed;
    let bonded = simulate(&model, &road, &opts(), c, None).unwrap();
    let slack = simulate_with_contact(
        &model,
        &road,
        &opts(),
        DamperControl::Fixed,
        TireContact::Slack,
    )
    .unwrap();
    assert!(slack.airborne.iter().all(|a| !a));
    let diff = bonded
        .series("z")
        .iter()
        .zip(slack.series("z"))
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    // Same physics; only the rounding of the two code paths differs.
    assert!(diff < 1e-13, "{diff:e}");
}

#[test]
fn a_sharp_bump_lifts_the_wheel_and_the_tyre_never_pulls() {
    let model = ChangingStiffnessModel::default();
    let w = model.static_tire_load();
    // 6 cm over 0.3 m at 15 m/s: a 20 ms bump, far above the wheel-hop frequency.
    let road = Bump {
        height: 0.06,
        length: 0.3,
        speed: 15.0,
        start: 0.1,
    };
    let bonded = simulate(&model, &road, &opts(), DamperControl::Fixed, None).unwrap();
    let pulls = bonded.series("tire_force").iter().any(|f| *f > w);
    assert!(pulls, "the linear tyre should have to pull on this bump");
    let slack = simulate_with_contact(
        &model,
        &road,
        &opts(),
        DamperControl::Fixed,
        TireContact::Slack,
    )
    .unwrap();
    let flying = slack.airborne.iter().filter(|a| **a).count();
    assert!(
        flying > 5,
        "the wheel should fly for a while, flew {flying} samples"
    );
    for f in slack.series("tire_force") {
        assert!(f <= w * (1.0 + 1e-9), "tyre pulls: {f} > {w}");
    }
    // It lands again and the car settles back on the road.
    assert!(!slack.airborne.last().unwrap());
    let z_end = slack.series("z").last().copied().unwrap();
    assert!(z_end.abs() < 2e-3, "z at the end {z_end}");
    // While flying, only the suspension acts on the wheel and gravity's share −W: check the
    // wheel's acceleration from velocities against that.
    let y_dot = slack.series("y_dot");
    let k = slack.airborne.iter().position(|a| *a).unwrap() + 2;
    if slack.airborne[k + 1] && slack.airborne[k - 1] {
        let o = slack.outputs[k];
        let p = model.params;
        let force = p.k1 * o.travel + o.damper_force - w;
        let acc = (y_dot[k + 1] - y_dot[k - 1]) / 2e-3;
        assert!(
            (acc - force / p.m2).abs() < 0.05 * (force / p.m2).abs(),
            "{acc} vs {}",
            force / p.m2
        );
    }
}

/// The slack tyre is a spring and a damper that can push but not pull: at a lift-off its force
/// has just reached zero while the tyre may still be compressed (the damper was pulling), and
/// the wheel must not re-land there at once. It did (the air margin was the spring's alone)
/// and chattered between the modes up to the step's switch guard, leaving the rest of the step
/// bonded: on this road at 0.25 ms the tyre pulled with up to 2262 N against its 2089 N static
/// load (2411 N at 25 µs) and the 174 lift-offs and landings of the 1 ms run became 198 (344 at
/// 0.1 ms). The wheel's flight must not depend on the step: measured after the fix, 174, 172,
/// 172 switches and 21.26, 21.24, 21.22 % airborne at 1, 0.25, 0.1 ms; never a pull.
#[test]
fn lift_offs_do_not_chatter_and_the_tyre_never_pulls_at_any_step() {
    use suspension::road::{IsoClass, IsoRoad};
    let mut model = ChangingStiffnessModel::default();
    model.params.c1 = 330.0; // 10 openings: the softest setting, the wheel flies 21 % of 5 s
    let w = model.static_tire_load();
    let road = IsoRoad::new(IsoClass::C, 20.0, 1).unwrap();
    let mut counts = Vec::new();
    for dt in [1e-3, 2.5e-4, 1e-4] {
        let o = RunOptions {
            t_end: 5.0,
            dt,
            solver: SolverKind::Exact,
        };
        let run =
            simulate_with_contact(&model, &road, &o, DamperControl::Fixed, TireContact::Slack)
                .unwrap();
        let max = run
            .series("tire_force")
            .into_iter()
            .fold(f64::MIN, f64::max);
        // In contact tire_force ≤ the static load; in the air it reads the static load.
        assert!(
            max <= w * (1.0 + 1e-9),
            "dt {dt}: the tyre pulls, {max} > {w}"
        );
        let switches = run.airborne.windows(2).filter(|p| p[0] != p[1]).count();
        let share = run.airborne.iter().filter(|a| **a).count() as f64 / run.airborne.len() as f64;
        counts.push((dt, switches, share));
    }
    let (_, n_ref, share_ref) = counts[0];
    for &(dt, n, share) in &counts[1..] {
        // Switches within 4 of the 1 ms run's (measured 2 fewer: two brief flights merge or
        // vanish as the step shrinks); airborne share within 0.1 % of the time (measured 0.04 %).
        assert!(
            n.abs_diff(n_ref) <= 4,
            "dt {dt}: {n} switches vs {n_ref} at 1 ms"
        );
        assert!(
            (share - share_ref).abs() < 1e-3,
            "dt {dt}: airborne {share} vs {share_ref} at 1 ms"
        );
    }
}
