//! Nonlinear quarter car (work in progress; see issue 8).
