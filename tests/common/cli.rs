//! Runs the `suspension` command for the CLI tests (`tests/errors.rs`, `tests/sweep.rs`,
//! `tests/review_outputs.rs`): included by path, so each test crate takes only this.

use std::process::Command;

/// Runs `suspension ARGS`: whether it succeeded, its standard output and its standard error.
pub fn cli(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_suspension"))
        .args(args)
        .output()
        .expect("run the CLI");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}
