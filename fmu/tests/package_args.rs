//! `package-fmu` refuses an argument it does not know before any work (a mistyped
//! `--update-model-description` used to package silently with the checked-in descriptions).

use std::process::Command;

fn refuse(args: &[&str], expect: &str) {
    // Run from a scratch directory with CARGO unset: a refusal must come before the binary
    // would build the library or write an archive.
    let scratch = std::env::temp_dir().join(format!("package-args-{}", std::process::id()));
    std::fs::create_dir_all(&scratch).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_package-fmu"))
        .args(args)
        .env_remove("CARGO")
        .current_dir(&scratch)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
    assert_eq!(
        stderr.lines().count(),
        1,
        "{args:?}: one line, got {stderr}"
    );
    assert!(stderr.contains(expect), "{args:?}: {stderr}");
    assert!(out.stdout.is_empty(), "{args:?}: nothing on stdout");
    assert_eq!(
        std::fs::read_dir(&scratch).unwrap().count(),
        0,
        "nothing written"
    );
    std::fs::remove_dir_all(&scratch).unwrap();
}

#[test]
fn unknown_repeated_or_incomplete_arguments_are_refused_in_one_line() {
    refuse(
        &["--update-model-description"],
        "unknown argument `--update-model-description`",
    );
    refuse(&["--bogus-flag"], "unknown argument `--bogus-flag`");
    refuse(&["extra"], "unknown argument `extra`");
    refuse(
        &["--update-model-descriptions", "--update-model-descriptions"],
        "--update-model-descriptions given twice",
    );
    refuse(
        &["--model-descriptions"],
        "--model-descriptions needs a directory",
    );
    refuse(
        &["--model-descriptions", ""],
        "--model-descriptions needs a directory",
    );
    refuse(
        &["--model-descriptions", "a", "--model-descriptions", "b"],
        "--model-descriptions given twice",
    );
}
