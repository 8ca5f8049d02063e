//! Builds the FMU importer's variadic C logger (see `src/fmu/logger.c`).

fn main() {
    println!("cargo:rerun-if-changed=src/fmu/logger.c");
    cc::Build::new()
        .file("src/fmu/logger.c")
        .warnings(true)
        .compile("suspension_rapier_logger");
}
