//! FMU backend (in progress).
#![allow(missing_docs)]
pub struct FmuShock;
pub struct FmuShockOptions;
