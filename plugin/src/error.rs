//! The one error type of the plugin.

use std::path::PathBuf;

/// Everything that can go wrong in the plugin: a bad argument, the core refusing a value, or an
/// FMU that cannot be imported or returned an error.
#[derive(Debug, thiserror::Error)]
pub enum PluginError {
    /// The core's shock element refused a value (a bad step, damper or mount motion).
    #[error("shock element: {0}")]
    Core(#[from] suspension::SolverError),
    /// A parameter of an element is out of range.
    #[error("invalid parameter `{field}`: {reason}")]
    InvalidParameter {
        /// Which parameter.
        field: &'static str,
        /// Why it is refused.
        reason: String,
    },
    /// A corner's damper controller refused its readings or asked for a c1 outside the damping
    /// domain (the vehicle's update is then refused whole).
    #[error("corner {corner}'s damper controller at t = {time} s: {reason}")]
    Controller {
        /// The corner's index.
        corner: usize,
        /// The vehicle's time \[s\].
        time: f64,
        /// What was refused (the reading or the value).
        reason: String,
    },
    /// A rigid body or joint handle does not name an object of the expected kind.
    #[error("invalid handle: {0}")]
    InvalidHandle(String),
    /// The integration parameters are not ones the plugin supports.
    #[error("unsupported integration parameters: {0}")]
    UnsupportedIntegration(String),
    /// The FMU could not be imported or failed while running.
    #[error(transparent)]
    Fmu(#[from] FmuError),
}

impl From<suspension::params::ParamError> for PluginError {
    /// A parameter the core refused (e.g. a semi-active law's setting), as the core's error.
    fn from(e: suspension::params::ParamError) -> Self {
        Self::Core(e.into())
    }
}

/// Why an FMU was refused or failed.
#[derive(Debug, thiserror::Error)]
pub enum FmuError {
    /// Reading the archive or writing its extraction failed.
    #[error("I/O error on {path}: {source}")]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file is not a readable zip archive.
    #[error("not a zip archive: {0}")]
    NotAZip(String),
    /// An entry's name is absolute or climbs out of the extraction folder (zip slip).
    #[error("unsafe entry path in archive: {0:?}")]
    UnsafePath(String),
    /// An entry is a symbolic link.
    #[error("archive entry is a symbolic link: {0:?}")]
    Symlink(String),
    /// The archive would expand past the size limit.
    #[error("archive expands past the size limit of {limit} bytes (entry {entry:?})")]
    TooLarge {
        /// The limit \[bytes\].
        limit: u64,
        /// The entry at which it was exceeded.
        entry: String,
    },
    /// The archive has too many entries.
    #[error("archive has more than {0} entries")]
    TooManyEntries(usize),
    /// `modelDescription.xml` is missing.
    #[error("modelDescription.xml missing from the archive")]
    MissingModelDescription,
    /// `modelDescription.xml` cannot be parsed.
    #[error("modelDescription.xml is invalid: {0}")]
    InvalidModelDescription(String),
    /// The FMU does not support Co-Simulation.
    #[error("the FMU has no CoSimulation element")]
    NotCoSimulation,
    /// The FMU lacks a capability the importer needs.
    #[error("the FMU lacks the capability `{0}`")]
    MissingCapability(&'static str),
    /// The shared library for this platform is not in the archive.
    #[error("binary missing from the archive: {0}")]
    MissingBinary(String),
    /// The CoSimulation element's `modelIdentifier` is not a plain C identifier (it names the
    /// binary `binaries/linux64/<modelIdentifier>.so`, so a path in it could leave the archive).
    #[error("modelIdentifier {0:?} is not a C identifier")]
    InvalidModelIdentifier(String),
    /// The binary's canonical path is not inside the archive's temporary folder.
    #[error("the binary {0} is outside the archive's folder")]
    BinaryOutsideArchive(PathBuf),
    /// The shared library cannot be loaded.
    #[error("cannot load {path}: {reason}")]
    LoadFailed {
        /// The library.
        path: PathBuf,
        /// What the loader said.
        reason: String,
    },
    /// A required fmi2 function is not exported.
    #[error("the binary does not export `{0}`")]
    MissingSymbol(String),
    /// A variable of the Shock interface is missing or has the wrong causality.
    #[error("variable `{name}`: {reason}")]
    Variable {
        /// The variable name.
        name: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The GUID in the description does not match the one expected.
    #[error("GUID mismatch: expected {expected}, the FMU has {found}")]
    GuidMismatch {
        /// The GUID the caller expected.
        expected: String,
        /// The GUID in the description.
        found: String,
    },
    /// `fmi2Instantiate` returned NULL.
    #[error("fmi2Instantiate failed: {0}")]
    InstantiateFailed(String),
    /// An fmi2 call returned fmi2Error or worse.
    #[error("{function} returned {status}: {message}")]
    CallFailed {
        /// The fmi2 function.
        function: &'static str,
        /// The status name (fmi2Error, fmi2Fatal, ...).
        status: &'static str,
        /// What the FMU logged (empty if nothing).
        message: String,
    },
    /// An earlier call returned fmi2Error or fmi2Fatal: FMI 2.0 then allows only restoring a
    /// state (after fmi2Error), fmi2Reset (after fmi2Error) or freeing the instance.
    #[error("the FMU instance is unusable after an earlier fmi2Error or fmi2Fatal (restore a saved state or reset it)")]
    Terminated,
}
