//! windaxis-core: the rigid-body heart of the simulator.
//!
//! Conventions (docs/physics.md and the README): SI units, NED Earth frame,
//! FRD body frame, Hamilton unit quaternion body→NED stored scalar-first in the state vector,
//! Euler angles (3-2-1) as outputs only. This crate performs no I/O.

pub mod airdata;
pub mod atmosphere;
pub mod attitude;
pub mod dynamics;
pub mod earth;
pub mod error;
pub mod feedback;
pub mod gravity;
pub mod integrate;
pub mod mass;
pub mod record;
pub mod rng;
pub mod simple_loads;
pub mod state;
pub mod vehicle;
pub mod wind;

pub use nalgebra;

/// Standard gravity, m/s² (CGPM 1901; also US 1976's g0).
pub const STANDARD_GRAVITY_MPS2: f64 = 9.80665;
