//! `ParameterFile`'s accessors and JSON reader (`src/params.rs`) against values typed here, for
//! the mutants `cargo mutants --file src/params.rs --re ParameterFile` leaves with the parameter
//! tests of `tests/nonlinear.rs` (docs/mutants-core.md).

use suspension::ParameterFile;

/// A passive car and a full car given in a file are the ones read back, from TOML and JSON
/// alike (exact: the numbers as written; each differs from its default).
#[test]
fn the_passive_and_full_car_sections_are_read_back_from_toml_and_json() {
    let toml = "[passive]\nm1 = 250.0\n\n[full_car]\nsprung_mass = 1300.0\nwheelbase = 2.75\n";
    let json =
        r#"{"passive": {"m1": 250.0}, "full_car": {"sprung_mass": 1300.0, "wheelbase": 2.75}}"#;
    for f in [
        ParameterFile::from_toml_str(toml).unwrap(),
        ParameterFile::from_json_str(json).unwrap(),
    ] {
        assert_eq!(f.passive().m1, 250.0);
        assert_eq!(f.full_car().sprung_mass, 1300.0);
        assert_eq!(f.full_car().wheelbase, 2.75);
    }
    let d = ParameterFile::default();
    assert_ne!(d.passive().m1, 250.0);
    assert_ne!(d.full_car().sprung_mass, 1300.0);
    // The JSON reader takes c1 as the TOML one does.
    let f = ParameterFile::from_json_str(r#"{"changing_stiffness": {"c1": 1500.0}}"#).unwrap();
    assert_eq!(f.changing_stiffness().c1, 1500.0);
}

/// `from_file` reads `.toml` and `.json` by extension, and refuses before reading anything but a
/// regular file of at most 16 MiB (sparse files of exactly 16 MiB and one byte more: the first
/// passes the bound and fails to parse, the second is refused by it; a directory is refused).
#[test]
fn from_file_reads_by_extension_within_its_bound() {
    let dir = tempfile::tempdir().unwrap();
    let toml = dir.path().join("p.toml");
    std::fs::write(&toml, "[passive]\nm1 = 250.0\n").unwrap();
    assert_eq!(ParameterFile::from_file(&toml).unwrap().passive().m1, 250.0);
    let json = dir.path().join("p.json");
    std::fs::write(&json, r#"{"passive": {"m1": 260.0}}"#).unwrap();
    assert_eq!(ParameterFile::from_file(&json).unwrap().passive().m1, 260.0);
    let bound = "not a regular file of at most 16 MiB";
    for (len, refused) in [(16u64 << 20, false), ((16 << 20) + 1, true)] {
        let big = dir.path().join(format!("big{len}.toml"));
        std::fs::File::create(&big).unwrap().set_len(len).unwrap();
        let e = ParameterFile::from_file(&big).unwrap_err().to_string();
        assert_eq!(e.contains(bound), refused, "{len} bytes: {e}");
    }
    let e = ParameterFile::from_file(dir.path())
        .unwrap_err()
        .to_string();
    assert!(e.contains(bound), "{e}");
}
