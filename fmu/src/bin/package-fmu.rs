//! Builds the FMI 2.0 archives `target/fmu/ChangingStiffnessQuarterCar.fmu`,
//! `ChangingStiffnessShock.fmu` and `PassiveQuarterCar.fmu`, and the FMI 3.0 archives in
//! `target/fmu/fmi3/`, from the shared library next to this executable. It refuses to package
//! when `modelDescription/` (FMI 2.0) or `modelDescription/fmi3/` differs from the code's
//! tables, unless given `--update-model-descriptions` (which rewrites them).
//!
//! `cargo run --release -p suspension-fmu --bin package-fmu` (it builds the shared library
//! itself first when run through cargo). `--model-descriptions DIR` checks (or refreshes) the
//! descriptions in DIR instead of the repository's `modelDescription/` (the tests use it on a
//! scratch copy, so that the refusal of a stale copy can be checked without touching the
//! checked-in one).

use std::path::PathBuf;

fn main() {
    if let Err(e) = run() {
        eprintln!("package-fmu: {e}");
        std::process::exit(1);
    }
}

/// The flags: `--update-model-descriptions` and `--model-descriptions DIR`, each at most once.
/// Anything else is refused before any work, so a mistyped flag never packages silently.
fn parse_args(args: impl Iterator<Item = String>) -> Result<(bool, Option<PathBuf>), String> {
    let (mut update, mut md_dir) = (false, None);
    let mut args = args.peekable();
    while let Some(a) = args.next() {
        match a.as_str() {
            "--update-model-descriptions" if !update => update = true,
            "--model-descriptions" if md_dir.is_none() => {
                let dir = args
                    .next()
                    .filter(|d| !d.is_empty())
                    .ok_or("--model-descriptions needs a directory")?;
                md_dir = Some(PathBuf::from(dir));
            }
            "--update-model-descriptions" | "--model-descriptions" => {
                return Err(format!("{a} given twice"))
            }
            _ => {
                return Err(format!(
                    "unknown argument `{a}` (usage: package-fmu [--update-model-descriptions] \
                     [--model-descriptions DIR])"
                ))
            }
        }
    }
    Ok((update, md_dir))
}

fn run() -> Result<(), String> {
    let (update, md_dir) = parse_args(std::env::args().skip(1))?;
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let profile_dir = exe.parent().ok_or("no executable directory")?.to_path_buf();
    // `cargo run --bin package-fmu` builds this binary and the rlib it links, not the cdylib:
    // build the shared library now so that a stale one is never packaged.
    if let Some(cargo) = std::env::var_os("CARGO") {
        let mut cmd = std::process::Command::new(cargo);
        cmd.args(["build", "-p", "suspension-fmu", "--lib"]);
        if profile_dir.file_name().is_some_and(|n| n == "release") {
            cmd.arg("--release");
        }
        let status = cmd
            .status()
            .map_err(|e| format!("cannot run cargo to build the library: {e}"))?;
        if !status.success() {
            return Err("building the shared library failed".into());
        }
    }
    let so = profile_dir.join("libsuspension_fmu.so");
    if !so.exists() {
        return Err(format!(
            "{} not found: build the library first",
            so.display()
        ));
    }
    let target = profile_dir.parent().ok_or("no target directory")?;
    let out = target.join("fmu");
    let md_dir = md_dir
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../modelDescription"));
    // Check (or refresh) the checked-in descriptions before writing any archive: a stale copy
    // must not leave freshly written FMUs behind.
    let fmi2 = suspension_fmu::fmi2_models().into_iter().map(|info| {
        (
            md_dir.join(format!("{}.xml", info.identifier)),
            info.model_description(),
        )
    });
    let fmi3 = suspension_fmu::models().into_iter().map(|info| {
        (
            md_dir.join(format!("fmi3/{}.xml", info.identifier)),
            suspension_fmu::fmi3::description::model_description(info),
        )
    });
    let descriptions = fmi2.chain(fmi3);
    for (md, text) in descriptions {
        if std::fs::read_to_string(&md).ok().as_deref() != Some(text.as_str()) {
            if !update {
                return Err(format!(
                    "{} differs from the code's variable table: run with --update-model-descriptions \
                     after checking the change",
                    md.display()
                ));
            }
            if let Some(dir) = md.parent() {
                std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
            }
            std::fs::write(&md, text).map_err(|e| e.to_string())?;
            println!("updated {}", md.display());
        }
    }
    for info in suspension_fmu::fmi2_models() {
        let p = suspension_fmu::package::write_fmu(info, &so, &out).map_err(|e| e.to_string())?;
        println!("wrote {}", p.display());
    }
    for info in suspension_fmu::models() {
        let p = suspension_fmu::fmi3::package::write_fmu(info, &so, &out.join("fmi3"))
            .map_err(|e| e.to_string())?;
        println!("wrote {}", p.display());
    }
    Ok(())
}
