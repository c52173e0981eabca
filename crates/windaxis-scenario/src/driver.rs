//! The one run driver: any flown [`Dynamics`] — an aircraft file's model with its actuators and
//! feedback law, or a DAVE-ML vehicle — integrated from t = 0 with the scenario's integrator,
//! logged at its rate and ended by its stop rules, by Ctrl-C or by a sink that fails. Nothing
//! per step is kept.

use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};

use windaxis_core::dynamics::Dynamics;
use windaxis_core::feedback::FeedbackError;
use windaxis_core::integrate::adaptive::run_adaptive;
use windaxis_core::integrate::fixed::GridError;
use windaxis_core::integrate::{FixedStep, run_fixed_step};
use windaxis_core::record::Record;
use windaxis_core::state::StateVector;

use crate::outputs::{Output, Signals};
use crate::scenario::{Integrator, Simulation, Stop};

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum StopReason {
    Completed,
    /// A stop condition of the scenario (ground contact, a signal limit), with a description.
    Event(String),
    /// Ctrl-C.
    Interrupted,
    /// The model failed (diverged out of its range, non-finite state…).
    Failed(String),
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StopReason::Completed => write!(f, "completed"),
            StopReason::Event(e) => write!(f, "stopped: {e}"),
            StopReason::Interrupted => write!(f, "interrupted"),
            StopReason::Failed(e) => write!(f, "failed: {e}"),
        }
    }
}

/// The end of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunEnd {
    pub final_time_s: f64,
    pub reason: StopReason,
    pub logged_samples: u64,
}

/// Why a sink did not take a record (the run ends there: [`RunError::Sink`]).
#[derive(Debug, thiserror::Error)]
pub enum SinkError {
    /// The MCAP log.
    #[error(transparent)]
    Log(#[from] windaxis_log::LogError),
    /// A file the sink writes itself (the CSV table).
    #[error(transparent)]
    File(#[from] crate::file_write::WriteError),
    /// The thread that writes the merged records of several runs stopped.
    #[error("the log writer stopped")]
    WriterStopped,
}

/// Why a run could not be flown to an end it reports.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The fixed-step grid, or an input breakpoint off it.
    #[error(transparent)]
    Grid(#[from] GridError),
    /// A sink (a log file, the CSV, a campaign's metrics) did not take a sample.
    #[error("{source}")]
    Sink { time_s: f64, source: SinkError },
    /// More states than the driver is instantiated for.
    #[error("{0} states: at most 34 are supported")]
    TooManyStates(usize),
    /// The feedback law could not be put in the loop.
    #[error(transparent)]
    Feedback(#[from] FeedbackError),
    /// The flown system could not be linearised (for the step check).
    #[error("the step check: {0}")]
    Linearisation(windaxis_analysis::system_poles::PolesError),
    /// A model's thread panicked (a bug: the run layer does not panic on user data).
    #[error("a model thread panicked")]
    ThreadPanicked,
}

/// Log decimation of a fixed-step run: every k-th step, k = round(1 / (rate · h)) ≥ 1, and
/// whether the rate had to be rounded.
pub fn log_decimation(step_s: f64, log_rate_hz: f64) -> (u64, bool) {
    let exact = 1.0 / (log_rate_hz * step_s);
    let k = exact.round().max(1.0);
    (k as u64, (k - exact).abs() > 1e-9 * exact)
}

impl Stop {
    /// The stop event record `r` reaches, described, if any. Ground contact is the altitude
    /// at or below 0 while descending (a vehicle launched from the ground, as NESC's
    /// cannonballs are, does not stop at its start). A signal the vehicle does not have never
    /// stops it (the scenario parsers refuse limits on such signals).
    pub fn reached<D>(&self, r: &Record<D>) -> Option<String>
    where
        Record<D>: Signals,
    {
        let time_s = r.time_s;
        let nav = &r.navigation;
        if self.ground_contact && nav.altitude_m <= 0.0 && nav.velocity_ned_mps.z > 0.0 {
            return Some(format!("ground contact at t = {time_s:.3} s"));
        }
        for l in &self.limits {
            let v = r.signal(l.signal).unwrap_or(f64::NAN);
            if l.min.is_some_and(|m| v < m) || l.max.is_some_and(|m| v > m) {
                return Some(format!(
                    "{} = {v:.4} left [{}, {}] at t = {time_s:.3} s",
                    l.name,
                    l.min.map_or("-∞".into(), |m| m.to_string()),
                    l.max.map_or("∞".into(), |m| m.to_string()),
                ));
            }
        }
        None
    }

    /// Whether a limit reads the Euler angles, which records hold at logged samples only unless
    /// asked for at every evaluation.
    pub fn needs_euler(&self) -> bool {
        self.limits
            .iter()
            .any(|l| matches!(l.signal, Output::Roll | Output::Pitch | Output::Yaw))
    }
}

/// What a run flies over: its span and integrator, its log rate and its stop rules.
pub struct Flight<'a> {
    pub simulation: &'a Simulation,
    pub log_rate_hz: f64,
    pub stop: &'a Stop,
}

/// What receives each logged (t, state, record); an error ends the run ([`RunError::Sink`]).
pub type SampleFn<'a, const N: usize, Detail> =
    dyn FnMut(f64, &StateVector<N>, &Record<Detail>) -> Result<(), SinkError> + 'a;

/// Flies `dynamics` from `x0` over `flight`, calling `sample` with every logged (t, state,
/// record) and with the record that triggers a stop event, and `progress` with the fraction of
/// the span flown at each of them.
pub fn fly_dynamics<const N: usize, D, Detail>(
    dynamics: &D,
    x0: &StateVector<N>,
    flight: &Flight<'_>,
    interrupt: &AtomicBool,
    sample: &mut SampleFn<'_, N, Detail>,
    progress: &mut dyn FnMut(f64),
) -> Result<RunEnd, RunError>
where
    D: Dynamics<N, Record = Record<Detail>>,
    Record<Detail>: Signals,
{
    let duration = flight.simulation.duration_s;
    let mut sink_error: Option<(f64, SinkError)> = None;
    let mut logged = 0u64;
    let mut observe = |_i: u64, t: f64, x: &StateVector<N>, r: &Record<Detail>, sampled: bool| {
        if interrupt.load(Ordering::Relaxed) {
            return ControlFlow::Break(StopReason::Interrupted);
        }
        let stop = flight.stop.reached(r);
        if sampled || stop.is_some() {
            if let Err(e) = sample(t, x, r) {
                sink_error = Some((t, e));
                return ControlFlow::Break(StopReason::Failed("a sink failed".into()));
            }
            logged += 1;
            progress(t / duration);
        }
        match stop {
            Some(e) => ControlFlow::Break(StopReason::Event(e)),
            None => ControlFlow::Continue(()),
        }
    };
    let result = match &flight.simulation.integrator {
        Integrator::Rk4 { step_s } => {
            let grid = FixedStep::new(0.0, *step_s, duration)?;
            grid.check_breakpoints(dynamics.breakpoints_s())?;
            let (every, _) = log_decimation(*step_s, flight.log_rate_hz);
            run_fixed_step(dynamics, &grid, x0, every, &mut observe)
        }
        Integrator::Adaptive(settings) => run_adaptive(
            dynamics,
            0.0,
            duration,
            x0,
            settings,
            1.0 / flight.log_rate_hz,
            &mut observe,
        ),
    };
    if let Some((time_s, source)) = sink_error {
        return Err(RunError::Sink { time_s, source });
    }
    let (final_time_s, reason) = match result {
        Ok(outcome) => (
            outcome.final_time_s,
            outcome.stopped_by.unwrap_or(StopReason::Completed),
        ),
        Err(failure) => (
            failure.time_s,
            StopReason::Failed(failure.error.to_string()),
        ),
    };
    Ok(RunEnd {
        final_time_s,
        reason,
        logged_samples: logged,
    })
}
