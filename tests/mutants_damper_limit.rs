//! The damper table's size limit (`src/damper.rs`, `DamperLaw::validate_as`): a separate target
//! because it builds tables of 10⁷ points (about 250 MB, 1 s), run only on the mutants that
//! the quick `mutants_damper` target leaves (docs/mutants-core.md).

use suspension::damper::DamperLaw;
use suspension::domain::MAX_POINTS;
use suspension::ParamError;

fn invalid(r: Result<(), ParamError>) -> (String, String) {
    match r.unwrap_err() {
        ParamError::Invalid { field, reason } => (field, reason),
        other => panic!("not Invalid: {other:?}"),
    }
}

fn table(velocity: Vec<f64>, force: Vec<f64>) -> DamperLaw {
    DamperLaw::Table(suspension::damper::DamperTable { velocity, force })
}

fn pair(field: &str, reason: &str) -> (String, String) {
    (field.to_string(), reason.to_string())
}

#[test]
fn table_size_limit_is_max_points() {
    assert_eq!(MAX_POINTS, 10_000_000);
    // Exactly MAX_POINTS points (velocities −10⁴ … 10⁴ − 2e-3, zero force): accepted.
    let v: Vec<f64> = (0..MAX_POINTS).map(|i| -1e4 + 2e-3 * i as f64).collect();
    assert_eq!(table(v, vec![0.0; MAX_POINTS]).validate(), Ok(()));
    // One more: refused on the count, before the forces (too few here) are looked at.
    assert_eq!(
        invalid(table(vec![0.0; MAX_POINTS + 1], vec![0.0; 2]).validate()),
        pair(
            "changing_stiffness.damper.velocity",
            "has 10000001 points, more than 10000000"
        )
    );
}
