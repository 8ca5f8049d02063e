//! Every library entry point that takes a quarter-car model refuses one with a parameter
//! outside its documented domain before any work, with an error naming that parameter: the
//! solver, `simulate`, `simulate_into`, the batch, the slack tyre, the frequency response and
//! the eigenvalues, for both models and for every parameter of each.

use suspension::frequency::{eigenvalues, frequency_response};
use suspension::lift_off::{simulate_with_contact, TireContact};
use suspension::road::{Road, Step};
use suspension::{
    simulate, simulate_batch, simulate_into, BatchCase, ChangingStiffnessModel,
    ChangingStiffnessParams, DamperControl, PassiveModel, PassiveParams, QuarterCarModel,
    QuarterCarSolver, RunOptions, SolverError, SolverKind, Trajectory,
};

/// `model` is refused by every entry point, each error a `Param` naming `field` (or, for the
/// damper, `InvalidDamper`: the damper is checked first, as ever).
fn refused_everywhere<M: QuarterCarModel<N> + Clone, const N: usize>(model: M, field: &str) {
    let road = Step::default();
    let opts = RunOptions {
        t_end: 0.5,
        dt: 1e-3,
        ..RunOptions::default()
    };
    let names = |r: &SolverError| match r {
        SolverError::Param(e) => e.to_string().contains(&format!("`{field}`")),
        SolverError::InvalidDamper(_) => field == "c1" || field == "c4",
        _ => false,
    };
    let mut traj = Trajectory::default();
    traj.time.push(7.0);
    let errors = [
        (
            "solver",
            QuarterCarSolver::new(model.clone(), SolverKind::Exact).err(),
        ),
        (
            "simulate",
            simulate(&model, &road, &opts, DamperControl::Fixed, None).err(),
        ),
        (
            "simulate_into",
            simulate_into(&model, &road, &opts, DamperControl::Fixed, None, &mut traj).err(),
        ),
        (
            "batch",
            simulate_batch(
                &[BatchCase {
                    model: model.clone(),
                    road: &road as &dyn Road,
                }],
                &opts,
            )
            .remove(0)
            .err(),
        ),
        (
            "slack tyre",
            simulate_with_contact(
                &model,
                &road,
                &opts,
                DamperControl::Fixed,
                TireContact::Slack,
            )
            .err(),
        ),
        ("frequency response", frequency_response(&model, 2.0).err()),
        ("eigenvalues", eigenvalues(&model).err()),
    ];
    for (entry, e) in errors {
        let e = e.unwrap_or_else(|| panic!("{entry} accepted {field} = bad"));
        assert!(names(&e), "{entry}, {field}: {e}");
    }
    assert_eq!(
        traj.time,
        [7.0],
        "a refused run left the trajectory as it was"
    );
}

#[test]
fn every_entry_point_refuses_a_bad_parameter_of_either_model() {
    let bad_values = [f64::NAN, f64::INFINITY, -1.0, 1e300];
    let cs = ChangingStiffnessParams::default();
    for v in bad_values {
        let fields: [(&str, ChangingStiffnessParams); 8] = [
            ("m1", ChangingStiffnessParams { m1: v, ..cs }),
            ("m2", ChangingStiffnessParams { m2: v, ..cs }),
            ("m3", ChangingStiffnessParams { m3: v, ..cs }),
            ("k1", ChangingStiffnessParams { k1: v, ..cs }),
            ("k2", ChangingStiffnessParams { k2: v, ..cs }),
            ("k3", ChangingStiffnessParams { k3: v, ..cs }),
            ("c1", ChangingStiffnessParams { c1: v, ..cs }),
            ("c2", ChangingStiffnessParams { c2: v, ..cs }),
        ];
        for (field, p) in fields {
            refused_everywhere(ChangingStiffnessModel::new(p), field);
        }
    }
    let passive = PassiveParams::default();
    for v in bad_values {
        let fields: [(&str, PassiveParams); 6] = [
            ("m1", PassiveParams { m1: v, ..passive }),
            ("m4", PassiveParams { m4: v, ..passive }),
            ("ks", PassiveParams { ks: v, ..passive }),
            ("c4", PassiveParams { c4: v, ..passive }),
            ("k5", PassiveParams { k5: v, ..passive }),
            (
                "c_tire",
                PassiveParams {
                    c_tire: v,
                    ..passive
                },
            ),
        ];
        for (field, p) in fields {
            refused_everywhere(PassiveModel::new(p), field);
        }
    }
    // Zero mass: outside (0 is not a mass); zero rates and damping are inside.
    refused_everywhere(
        ChangingStiffnessModel::new(ChangingStiffnessParams { m3: 0.0, ..cs }),
        "m3",
    );
    let zeros = ChangingStiffnessParams {
        k1: 0.0,
        c1: 0.0,
        c2: 0.0,
        ..cs
    };
    assert!(QuarterCarSolver::new(ChangingStiffnessModel::new(zeros), SolverKind::Exact).is_ok());
}
