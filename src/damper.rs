//! Damper laws and travel stops (work in progress; see issue 8).
