//! Writes the FMI 3.0 `.fmu` archives: `modelDescription.xml` (FMI 3.0),
//! `binaries/x86_64-linux/<id>.so` (FMI 3.0's platform tuple) and `documentation/index.html`.

use crate::variables::ModelInfo;
use std::path::{Path, PathBuf};

/// The archive's path of the shared library of `info`.
pub fn binary_entry(info: &ModelInfo) -> String {
    format!("binaries/x86_64-linux/{}.so", info.identifier)
}

/// `documentation/index.html` of the FMI 3.0 archive: the FMI 2.0 archive's page (one text
/// for the equations, variables and Table 2), with the FMI 3.0 names.
pub fn documentation(info: &ModelInfo) -> String {
    crate::package::documentation(info)
        .replace(
            "FMI 2.0 Co-Simulation and Model Exchange, linux64",
            "FMI 3.0 Co-Simulation and Model Exchange, x86_64-linux \
             (an FMI 2.0 archive of the same model is in the parent folder)",
        )
        .replace(
            "fmi2SetRealInputDerivatives (order 1)",
            "input derivatives (FMI 2.0 only)",
        )
        .replace("fmi2ExitInitializationMode", "fmi3ExitInitializationMode")
        .replace("fmi2Error", "fmi3Error")
        .replace(
            "<h2>Variables</h2>\n",
            &format!("<h2>Variables</h2>\n{}", arrays_note(info)),
        )
}

/// The FMI 3.0 page's note on the arrays that stand for the table's scalars.
fn arrays_note(info: &ModelInfo) -> String {
    let arrays = super::arrays(info);
    if arrays.is_empty() {
        return String::new();
    }
    let list: Vec<String> = arrays
        .iter()
        .map(|a| {
            let scalars = a.elements();
            format!(
                "{} (value reference {}, {} values: the rows {}…{} below)",
                a.name,
                a.first,
                a.len,
                info.variables[scalars.start as usize].name,
                info.variables[scalars.end as usize - 1].name
            )
        })
        .collect();
    format!(
        "<p>FMI 3.0 declares arrays in place of scalars of this table: {}. An array is set and \
         read through its value reference with all its values.</p>\n",
        list.join("; ")
    )
}

/// Writes `<out_dir>/<id>.fmu` (FMI 3.0) with the shared library `so`.
pub fn write_fmu(info: &ModelInfo, so: &Path, out_dir: &Path) -> std::io::Result<PathBuf> {
    crate::package::write_archive(
        info,
        out_dir,
        [
            (
                "modelDescription.xml".into(),
                super::description::model_description(info).into_bytes(),
            ),
            (binary_entry(info), std::fs::read(so)?),
            (
                "documentation/index.html".into(),
                documentation(info).into_bytes(),
            ),
        ],
    )
}
