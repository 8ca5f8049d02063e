//! Linear full-car ride model (work in progress; see issue 8).
