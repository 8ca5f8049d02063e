//! rapier joint-force plugin (work in progress).
