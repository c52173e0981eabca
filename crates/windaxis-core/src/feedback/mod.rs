//! Controllers in the loop: a law reads named derived signals of each evaluation and drives
//! control channels; its states are extra states integrated with the rigid body.
//!
//! - [`signal`]: the signals a law may read, and which of them depend on the current state
//!   derivatives (α̇, β̇, the loads);
//! - [`controlled`]: the [`Controller`] seam and the [`Controlled`] load-model wrapper that adds a
//!   law's outputs to the pilot's commands (below it, the aircraft's actuators and limits act);
//! - [`diagram`]: the scenario block diagram (gain, lag, washout, integrator, sum, saturation,
//!   rate limit) compiled once into a flat, allocation-free program.
//!
//! The same seam carries static laws (DAVE-ML control laws: a function of named inputs, no
//! states) and the block diagrams of scenario files.

pub mod controlled;
pub mod diagram;
pub mod signal;

pub use controlled::{
    Controlled, ControlledDetail, Controller, ControllerOutput, FeedbackError, MAX_BLOCKS,
    MAX_CHANNELS, MAX_STATES,
};
pub use diagram::{Block, BlockDiagram, BlockKind, DiagramError, Input};
pub use signal::{Signal, SignalSource};
