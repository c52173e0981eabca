//! The controller seam: a [`Controller`] reads signals, the pilot's held inputs and its own
//! states and returns commands per control channel, values to log and its state derivatives;
//! [`Controlled`] wraps a load model so that every evaluation adds those commands to the
//! pilot's. Scenario block diagrams ([`crate::feedback::BlockDiagram`]) and DAVE-ML control laws
//! (windaxis-daveml) are both controllers on this seam.
//!
//! Timing within one evaluation (see [`crate::vehicle`]): the law is evaluated provisionally
//! before the α̇/β̇ solve (the loads need the commands of channels without actuators), then,
//! if it reads a derivative-dependent signal, again at the solved condition
//! ([`LoadModel::finish_detail`]): that evaluation is logged and feeds the actuator commands and
//! the law's own state derivatives. A channel whose command
//! depends on a derivative-dependent signal without a state in between (a lag, integrator or
//! rate limit of the law, or the channel's actuator) would close an algebraic loop with the
//! α̇/β̇ solve; [`Controlled::new`] refuses it, so the provisional commands of the channels the
//! loads read are exact.

use std::ops::{Deref, DerefMut};

use nalgebra::Vector3;

use crate::STANDARD_GRAVITY_MPS2;
use crate::error::ModelError;
use crate::feedback::signal::SignalSource;
use crate::mass::MassProperties;
use crate::vehicle::{FlightCondition, LinearizedLoads, LoadModel, Loads, RateDotDependence};

/// Most control channels a law can drive (channel indices 0…7).
pub const MAX_CHANNELS: usize = 8;
/// Most logged values (blocks) of a law.
pub const MAX_BLOCKS: usize = 32;
/// Most states of a law.
pub const MAX_STATES: usize = 16;

/// What a law produced at one evaluation. Fixed-size: it lives in the record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerOutput {
    /// Command per channel index, added to the pilot's.
    pub channels: [f64; MAX_CHANNELS],
    /// Logged values (a block diagram's block outputs, in block order).
    pub values: [f64; MAX_BLOCKS],
    pub state_derivatives: [f64; MAX_STATES],
}

impl Default for ControllerOutput {
    fn default() -> Self {
        ControllerOutput {
            channels: [0.0; MAX_CHANNELS],
            values: [0.0; MAX_BLOCKS],
            state_derivatives: [0.0; MAX_STATES],
        }
    }
}

/// A control law in the loop of a load model whose held inputs are `C`.
pub trait Controller<C>: Send + Sync {
    /// Working memory of one evaluation, kept in the record (a DAVE-ML law's workspaces; `()`
    /// for a block diagram), so that evaluating needs no allocation and no interior mutability.
    type Scratch: Clone + Default + Send;
    /// Number of states (≤ [`MAX_STATES`]).
    fn state_count(&self) -> usize;
    /// The channel indices the law drives, each once.
    fn channels(&self) -> &[usize];
    /// Whether the command of `channel` depends on a signal that depends on the current
    /// derivatives ([`crate::feedback::Signal::depends_on_derivatives`]) with no state of the
    /// law in between.
    fn direct_derivative_dependence(&self, channel: usize) -> bool;
    /// Whether any signal read needs α or β themselves.
    fn reads_air_angles(&self) -> bool {
        true
    }
    /// Whether any signal read depends on the current derivatives. A law that reads none is
    /// evaluated once per evaluation (its provisional output is already final).
    fn reads_derivative_signals(&self) -> bool {
        true
    }
    /// Evaluates the law at `source` with the pilot's held inputs `pilot` and states `states`.
    /// Must not allocate once `scratch` has been used.
    fn evaluate(
        &self,
        source: &SignalSource<'_>,
        pilot: &C,
        states: &[f64],
        scratch: &mut Self::Scratch,
        out: &mut ControllerOutput,
    ) -> Result<(), ModelError>;
}

/// Why a law cannot be wrapped around a load model.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FeedbackError {
    #[error(
        "channel {channel} is fed a derivative-dependent signal (α̇, β̇, ω_w, r − r_w, load factor) with no lag in between, and the channel has no actuator: an algebraic loop with the α̇/β̇ solve; put a lag (or integrator, rate limit) in the path, or give the channel a rate limit (an actuator)"
    )]
    UnbrokenDerivativeLoop { channel: usize },
    #[error("channel {channel} is outside the model's {count} channels")]
    UnknownChannel { channel: usize, count: usize },
    #[error("{0} states: at most {MAX_STATES} are supported")]
    TooManyStates(usize),
}

/// The wrapper's record detail: the inner model's, the law's output at the solved condition
/// and the law's scratch. Dereferences to the inner detail, so readers of the inner model's
/// detail are unchanged.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControlledDetail<D, S = ()> {
    pub inner: D,
    pub controller: ControllerOutput,
    pub scratch: S,
}

impl<D, S> Deref for ControlledDetail<D, S> {
    type Target = D;
    fn deref(&self) -> &D {
        &self.inner
    }
}

impl<D, S> DerefMut for ControlledDetail<D, S> {
    fn deref_mut(&mut self) -> &mut D {
        &mut self.inner
    }
}

/// Adds `value` to channel `channel` of the controls.
pub type ChannelAdder<C> = fn(&mut C, usize, f64);

/// A load model `L` with law `K` in the loop. The law's states occupy the extra-state slots
/// `first_state …` (after the inner model's own, e.g. actuator positions).
#[derive(Debug, Clone)]
pub struct Controlled<L: LoadModel, K> {
    pub inner: L,
    pub controller: K,
    pub first_state: usize,
    add: ChannelAdder<L::Controls>,
}

impl<L: LoadModel, K: Controller<L::Controls>> Controlled<L, K> {
    /// Wraps `inner`. `actuated[c]` says whether channel `c` of the inner model goes through
    /// an actuator (its position is a state, so a command there never reaches the loads in
    /// the same evaluation); its length is the number of channels.
    pub fn new(
        inner: L,
        controller: K,
        first_state: usize,
        add: ChannelAdder<L::Controls>,
        actuated: &[bool],
    ) -> Result<Self, FeedbackError> {
        if controller.state_count() > MAX_STATES {
            return Err(FeedbackError::TooManyStates(controller.state_count()));
        }
        for &channel in controller.channels() {
            let Some(&lagged) = actuated.get(channel) else {
                return Err(FeedbackError::UnknownChannel {
                    channel,
                    count: actuated.len(),
                });
            };
            if !lagged && controller.direct_derivative_dependence(channel) {
                return Err(FeedbackError::UnbrokenDerivativeLoop { channel });
            }
        }
        Ok(Controlled {
            inner,
            controller,
            first_state,
            add,
        })
    }

    /// The extra-state count of the wrapped model: the inner model's `inner_states` plus the
    /// law's.
    pub fn state_end(&self) -> usize {
        self.first_state + self.controller.state_count()
    }

    #[inline]
    fn commanded(&self, pilot: &L::Controls, out: &ControllerOutput) -> L::Controls {
        let mut c = *pilot;
        for &channel in self.controller.channels() {
            (self.add)(&mut c, channel, out.channels[channel]);
        }
        c
    }

    #[inline]
    fn states<'s>(&self, flight: &FlightCondition<'s>) -> &'s [f64] {
        &flight.extra_states[self.first_state..self.state_end()]
    }

    /// The law at `flight` with specific force `load_factor_body` (over g), into `detail`.
    #[inline]
    fn evaluate_law(
        &self,
        flight: &FlightCondition<'_>,
        load_factor_body: Vector3<f64>,
        pilot: &L::Controls,
        detail: &mut ControlledDetail<L::Detail, K::Scratch>,
    ) -> Result<(), ModelError> {
        let source = SignalSource {
            flight,
            load_factor_body,
        };
        self.controller.evaluate(
            &source,
            pilot,
            self.states(flight),
            &mut detail.scratch,
            &mut detail.controller,
        )
    }
}

impl<L: LoadModel, K: Controller<L::Controls>> LoadModel for Controlled<L, K> {
    type Controls = L::Controls;
    type Detail = ControlledDetail<L::Detail, K::Scratch>;

    fn mass(&self) -> &MassProperties {
        self.inner.mass()
    }

    fn rate_dot_dependence(&self) -> RateDotDependence {
        self.inner.rate_dot_dependence()
    }

    fn uses_air_angles(&self) -> bool {
        self.inner.uses_air_angles() || self.controller.reads_air_angles()
    }

    #[inline]
    fn loads(
        &self,
        flight: &FlightCondition<'_>,
        pilot: &L::Controls,
        detail: &mut Self::Detail,
    ) -> Result<LinearizedLoads, ModelError> {
        // Provisional: the loads are not known yet (exact for every channel the loads read,
        // see the module notes).
        self.evaluate_law(flight, Vector3::zeros(), pilot, detail)?;
        let commands = self.commanded(pilot, &detail.controller);
        self.inner.loads(flight, &commands, &mut detail.inner)
    }

    fn shift_detail(&self, detail: &mut Self::Detail, d_alpha_dot: f64, d_beta_dot: f64) {
        self.inner
            .shift_detail(&mut detail.inner, d_alpha_dot, d_beta_dot);
    }

    #[inline]
    fn finish_detail(
        &self,
        flight: &FlightCondition<'_>,
        loads: &Loads,
        pilot: &L::Controls,
        detail: &mut Self::Detail,
    ) -> Result<(), ModelError> {
        if self.controller.reads_derivative_signals() {
            let load_factor =
                loads.force_body_n / (self.inner.mass().mass_kg() * STANDARD_GRAVITY_MPS2);
            self.evaluate_law(flight, load_factor, pilot, detail)?;
        }
        let commands = self.commanded(pilot, &detail.controller);
        self.inner
            .finish_detail(flight, loads, &commands, &mut detail.inner)
    }

    #[inline]
    fn extra_state_derivatives(
        &self,
        flight: &FlightCondition<'_>,
        pilot: &L::Controls,
        detail: &Self::Detail,
        out: &mut [f64],
    ) {
        let commands = self.commanded(pilot, &detail.controller);
        self.inner
            .extra_state_derivatives(flight, &commands, &detail.inner, out);
        let n = self.controller.state_count();
        out[self.first_state..self.first_state + n]
            .copy_from_slice(&detail.controller.state_derivatives[..n]);
    }
}
