//! FMI 2.0 Co-Simulation FMUs (work in progress).
