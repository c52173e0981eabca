//! windaxis-analysis: trim (and, later, linearisation and modes) on the full nonlinear model.

pub mod approximations;
pub mod fit;
pub mod linearize;
pub mod modes;
pub mod system_poles;
pub mod trim;
