//! Aircraft-file runs: builds each model of a scenario (conversion, overrides, actuators), sets
//! up its initial condition (trim or explicit state), and flies it with the run driver
//! ([`crate::driver`]), feeding every logged record to the sinks. Nothing per step is kept.

use std::sync::atomic::{AtomicBool, Ordering};

use windaxis_aero::actuator::{Actuated, Channel};
use windaxis_aero::aircraft::Aircraft;
use windaxis_aero::data::{AeroData, DataError};
use windaxis_aero::model::{Controls, DerivativeModel};
use windaxis_analysis::trim::{TrimError, TrimPoint, trim};
use windaxis_core::atmosphere::UsStandard1976;
use windaxis_core::attitude::{body_to_reference, euler_from_matrix};
use windaxis_core::earth::geodetic::Geodetic;
use windaxis_core::earth::{Earth, EarthModel, FlatEarth, RatesRelativeTo, RoundEarth};
use windaxis_core::feedback::{BlockDiagram, Controlled, FeedbackError};
use windaxis_core::gravity::Gravity;
use windaxis_core::state::{RigidBodyState, StateVector};
use windaxis_core::vehicle::{AircraftDynamics, Environment, ScheduleFn};

use crate::driver::{Flight, RunError, fly_dynamics};
pub use crate::driver::{RunEnd, SinkError, StopReason, log_decimation};
use crate::initial::initial_rigid;
use crate::outputs::VehicleRecord;
use crate::scenario::{Feedback, Initial, Integrator, ModelSet, Override, Scenario};
use crate::step_check::{Pole, StepVerdict, check_step, feedback_state_name, flown_system_poles};
use crate::units::RAD_PER_DEG;

/// A model of the scenario, ready to fly.
#[derive(Debug, Clone)]
pub struct PreparedModel {
    pub choice: ModelSet,
    /// How the model was obtained from the aircraft file, in words.
    pub description: String,
    pub vehicle: Actuated<DerivativeModel>,
    /// The flat Earth the model is trimmed and linearised over ([`local_flat_earth`]), with the
    /// scenario's atmosphere and wind.
    pub environment: Environment<FlatEarth, UsStandard1976>,
    /// The initial rigid-body state over `environment`'s flat Earth (flown placed on the
    /// scenario's Earth by [`place_on`]) and the initial (trim) controls.
    pub initial_state: StateVector<13>,
    pub initial_controls: Controls,
    pub trim: Option<TrimPoint>,
    /// The scenario's feedback blocks (flown around `vehicle`, see [`controlled`]).
    pub feedback: Feedback,
    /// A fixed step that is stable but coarse for the fastest pole ([`crate::step_check`]).
    pub step_warning: Option<String>,
}

/// What a scenario flies: the actuated aircraft with the feedback law in the loop.
pub type FlownVehicle = Controlled<Actuated<DerivativeModel>, BlockDiagram>;

/// Adds a feedback command to a channel: degrees for surfaces, a fraction for the throttle (the
/// units of docs/scenario-format.md's `[[feedback]]`).
fn add_feedback_command(c: &mut Controls, channel: usize, value: f64) {
    let ch = Channel::ALL[channel];
    let scale = if ch == Channel::Throttle {
        1.0
    } else {
        RAD_PER_DEG
    };
    ch.set(c, ch.get(c) + value * scale);
}

/// `vehicle` with `law` in the loop: the law's states follow the actuator positions.
pub fn controlled(
    vehicle: &Actuated<DerivativeModel>,
    law: &BlockDiagram,
) -> Result<FlownVehicle, FeedbackError> {
    let limits = &vehicle.aircraft.control_limits;
    let actuated: Vec<bool> = Channel::ALL
        .iter()
        .map(|c| c.limits(limits).rate_max_per_s.is_some())
        .collect();
    Controlled::new(
        vehicle.clone(),
        law.clone(),
        vehicle.channels.len(),
        add_feedback_command,
        &actuated,
    )
}

/// The extra states of a flown vehicle at rest at `controls`: actuator positions, then the
/// law's states at zero.
pub fn initial_extra_states(v: &FlownVehicle, controls: &Controls) -> Vec<f64> {
    let mut x = v.inner.initial_states(controls);
    x.resize(v.state_end(), 0.0);
    x
}

/// Why a scenario could not be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PrepareError {
    #[error("{model} model: {source}")]
    Data {
        model: &'static str,
        source: DataError,
    },
    #[error("{model} model: no trim: {source}")]
    Trim {
        model: &'static str,
        source: TrimError,
    },
    /// The RK4 step is outside the stability region for a pole at the trim.
    #[error("{model} model: {message}")]
    Step {
        model: &'static str,
        message: String,
    },
}

/// The named poles a fixed step must resolve: the first-order actuators (−1/τ) and, at a trim,
/// the rigid-body modes of the linearised aircraft (a feedback law's are [`flown_poles`]).
fn step_poles(
    vehicle: &Actuated<DerivativeModel>,
    environment: &Environment<FlatEarth, UsStandard1976>,
    trim_point: Option<&TrimPoint>,
) -> Vec<Pole> {
    let mut poles: Vec<Pole> = Vec::new();
    if vehicle.time_constant_s > 0.0 {
        poles.extend(vehicle.channels.iter().map(|c| Pole {
            name: format!("{} actuator", c.channel.name()),
            lambda: nalgebra::Complex::new(-1.0 / vehicle.time_constant_s, 0.0),
        }));
    }
    if let Some(p) = trim_point
        && let Ok(l) = windaxis_analysis::linearize::linearize(&vehicle.aircraft, environment, p)
    {
        poles.extend(
            windaxis_analysis::modes::modes(&l)
                .into_iter()
                .map(|m| Pole {
                    name: format!("{} mode", m.kind.name().replace('_', " ")),
                    lambda: m.eigenvalue,
                }),
        );
    }
    poles
}

/// The aerodynamic data of one model set, from the aircraft file's data
/// ([`ModelSet::data`]), then the overrides. Returns the data and how they were obtained, in
/// words.
pub fn model_data(file: &AeroData, model: ModelSet, overrides: &[Override]) -> (AeroData, String) {
    let (mut data, mut description) = model.data(file);
    for o in overrides {
        data.set_constant(
            o.coefficient,
            o.variable,
            o.value,
            "scenario",
            format!("scenario override {}", o.field),
        );
        description.push_str(&format!("; override {} = {}", o.field, o.value));
    }
    (data, description)
}

/// The flat Earth a scenario's models are trimmed and linearised over: the scenario's own, or,
/// over a round model, the local flat Earth at the start, with the effective gravity there
/// (gravitation less the centripetal acceleration of the Earth-fixed point). The Coriolis
/// acceleration of the flight (2ΩV) and the curvature are not in it (docs/scenario-format.md,
/// `[earth]`).
pub fn local_flat_earth(s: &Scenario) -> FlatEarth {
    match &s.earth {
        Earth::Flat(flat) => *flat,
        Earth::Round(round) => FlatEarth {
            gravity: Gravity::Constant {
                acceleration_mps2: effective_gravity_mps2(s, round),
            },
        },
    }
}

/// The effective gravity at the start of `s` on `round`: gravitation less the centripetal
/// acceleration of the Earth-fixed point, m/s².
fn effective_gravity_mps2(s: &Scenario, round: &RoundEarth) -> f64 {
    let r = round.ellipsoid.ecef_from_geodetic(&s.initial.position());
    let omega = round.earth_rate();
    (round.gravitation(&r) - omega.cross(&omega.cross(&r))).norm()
}

/// Over a round Earth, what an analysis over [`local_flat_earth`] leaves out, in words; `None`
/// over the flat Earth.
pub fn round_earth_note(s: &Scenario) -> Option<String> {
    let Earth::Round(round) = &s.earth else {
        return None;
    };
    let g = effective_gravity_mps2(s, round);
    let start = s.initial.position();
    Some(format!(
        "over the round Earth: trimmed and linearised over the local flat Earth at {:.4}°, {:.4}° with its effective gravity {g:.5} m/s²; the flight's Earth-rate and transport-rate terms (2Ω + V/R = {:.3e} rad/s) and the gravity gradient are left out of this analysis, not out of the run",
        start.latitude_rad.to_degrees(),
        start.longitude_rad.to_degrees(),
        2.0 * round.rotation_rate_rps + s.initial.speed_mps() / round.ellipsoid.equatorial_radius_m,
    ))
}

/// A state over the flat Earth of [`local_flat_earth`] placed on the scenario's Earth: the same
/// velocity relative to the Earth in local NED and attitude relative to local NED, at the
/// scenario's latitude and longitude and the state's altitude; the body rates relative to local
/// NED for a trim (a steady flight stays steady), relative to the frame an explicit state names.
pub fn place_on(s: &Scenario, flat: &StateVector<13>) -> StateVector<13> {
    let Earth::Round(round) = &s.earth else {
        return *flat;
    };
    let rigid = RigidBodyState::from_vector(flat);
    let ned_from_body = body_to_reference(&rigid.attitude);
    let point = Geodetic {
        altitude_m: -rigid.position_m.z,
        ..s.initial.position()
    };
    let rates_relative_to = match &s.initial {
        Initial::Trim { .. } => RatesRelativeTo::Ned,
        Initial::State { state, .. } => state.rates_relative_to,
    };
    round
        .initial_state(
            0.0,
            &point,
            &(ned_from_body * rigid.velocity_mps),
            &euler_from_matrix(&ned_from_body),
            &rigid.angular_rate_rps,
            rates_relative_to,
        )
        .to_vector()
}

/// Builds and initialises every model of the scenario.
pub fn prepare(s: &Scenario) -> Result<Vec<PreparedModel>, PrepareError> {
    let environment = Environment {
        earth: local_flat_earth(s),
        atmosphere: UsStandard1976,
        wind: s.wind.clone(),
    };
    s.vehicle
        .models
        .iter()
        .map(|run| {
            let model = run.model.name();
            let (data, description) =
                model_data(&s.vehicle.aircraft.aero, run.model, &run.overrides);
            let mut spec = s.vehicle.aircraft.clone();
            spec.aero = data;
            let mut aircraft: Aircraft<DerivativeModel> = spec
                .build()
                .map_err(|source| PrepareError::Data { model, source })?;
            aircraft.control_limits = s.vehicle.control_limits;
            let (initial_state, initial_controls, trim_point) = match &s.initial {
                Initial::Trim { target, .. } => {
                    let p = trim(&aircraft, &environment, target)
                        .map_err(|source| PrepareError::Trim { model, source })?;
                    (p.state, p.controls, Some(p))
                }
                Initial::State { state, controls } => {
                    let (rigid, _) = initial_rigid(&Earth::Flat(environment.earth), state);
                    (rigid.to_vector(), *controls, None)
                }
            };
            let vehicle = Actuated::new(aircraft, s.vehicle.actuator_time_constant_s);
            let mut prepared = PreparedModel {
                choice: run.model,
                description,
                vehicle,
                environment: environment.clone(),
                initial_state,
                initial_controls,
                trim: trim_point,
                feedback: s.feedback.clone(),
                step_warning: None,
            };
            if let Integrator::Rk4 { step_s } = &s.simulation.integrator {
                let mut poles = step_poles(&prepared.vehicle, &environment, prepared.trim.as_ref());
                // A feedback law moves the aircraft's poles and adds its own states. A closed
                // loop that cannot be linearised is said, not refused: the run may still fly.
                let mut unchecked = None;
                if !s.feedback.blocks.is_empty() {
                    match flown_poles(s, &prepared) {
                        Ok(closed) => poles.extend(closed),
                        Err(e) => {
                            unchecked = Some(format!(
                                "the step is not checked against the closed loop: {e}"
                            ))
                        }
                    }
                }
                match check_step(*step_s, &poles) {
                    StepVerdict::Fine => prepared.step_warning = unchecked,
                    StepVerdict::Coarse(warning) => prepared.step_warning = Some(warning),
                    StepVerdict::Unstable { message, .. } => {
                        return Err(PrepareError::Step { model, message });
                    }
                }
            }
            Ok(prepared)
        })
        .collect()
}

/// What a run reports to its sinks.
pub trait Sink {
    /// A logged record of run `run` (index into the prepared models).
    fn sample(&mut self, run: usize, record: &VehicleRecord) -> Result<(), SinkError>;
    /// The end of run `run`.
    fn end(&mut self, _run: usize, _time_s: f64, _reason: &StopReason) -> Result<(), SinkError> {
        Ok(())
    }
}

/// Flies model `index` of `models`, feeding every logged record to `sink`.
pub fn fly(
    s: &Scenario,
    models: &[PreparedModel],
    index: usize,
    sink: &mut dyn Sink,
    interrupt: &AtomicBool,
    progress: &mut dyn FnMut(f64),
) -> Result<RunEnd, RunError> {
    let m = &models[index];
    let vehicle = controlled(&m.vehicle, &m.feedback.diagram)?;
    match &s.earth {
        Earth::Flat(_) => {
            let environment = m.environment.clone();
            fly_over(s, m, environment, vehicle, index, sink, interrupt, progress)
        }
        Earth::Round(round) => {
            let environment = Environment {
                earth: round.with_local_origin(&s.initial.position()),
                atmosphere: m.environment.atmosphere,
                wind: m.environment.wind.clone(),
            };
            fly_over(s, m, environment, vehicle, index, sink, interrupt, progress)
        }
    }
}

/// [`fly`] over the Earth of `environment`, instantiated for the vehicle's state count.
#[allow(clippy::too_many_arguments)] // the flight, where it flies, and where its records go
fn fly_over<E: EarthModel>(
    s: &Scenario,
    m: &PreparedModel,
    environment: Environment<E, UsStandard1976>,
    vehicle: FlownVehicle,
    index: usize,
    sink: &mut dyn Sink,
    interrupt: &AtomicBool,
    progress: &mut dyn FnMut(f64),
) -> Result<RunEnd, RunError> {
    by_state_count!(
        13 + vehicle.state_end(),
        fly_n(s, m, environment, vehicle, index, sink, interrupt, progress)
    )
}

/// Calls `f::<N>(args)` with the smallest instantiated state count N ≥ `needed`, the states of
/// a flown vehicle: the rigid body, the actuators and the law's states (exact up to 22; slots
/// beyond them stay zero, which only loosens the adaptive integrator's RMS error norm, by at
/// most √(26/23) ≈ 6 %).
macro_rules! by_state_count {
    ($needed:expr, $f:ident $args:tt) => {
        by_state_count!(@ $needed, $f $args; 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 26, 30, 34)
    };
    (@ $needed:expr, $f:ident $args:tt; $($n:literal),*) => {
        match $needed {
            $(k if k <= $n => $f::<$n> $args,)*
            k => Err(RunError::TooManyStates(k)),
        }
    };
}
use by_state_count;

/// What [`fly`] integrates: the flown vehicle over Earth `E`, inputs from a schedule `F`.
type FlownDynamics<E, F> = AircraftDynamics<E, UsStandard1976, FlownVehicle, ScheduleFn<F>>;

/// The dynamics [`fly`] integrates for `m` with `vehicle` (its law in the loop) in
/// `environment`, and the initial state (`rigid`, then the vehicle's own states).
fn flown_dynamics<const N: usize, E: EarthModel>(
    s: &Scenario,
    m: &PreparedModel,
    environment: Environment<E, UsStandard1976>,
    rigid: &StateVector<13>,
    vehicle: FlownVehicle,
) -> (
    FlownDynamics<E, impl Fn(f64) -> Controls + Send + Sync + use<N, E>>,
    StateVector<N>,
) {
    let base = m.initial_controls;
    let inputs = s.vehicle.inputs.clone();
    let extra = initial_extra_states(&vehicle, &base);
    let mut dynamics = AircraftDynamics::new(
        environment,
        vehicle,
        ScheduleFn {
            function: move |t: f64| inputs.at(&base, t),
            breakpoints_s: s.vehicle.inputs.breakpoints_s(),
        },
    );
    dynamics.euler_every_evaluation = s.stop.needs_euler();
    let mut x0 = StateVector::<N>::zeros();
    x0.fixed_rows_mut::<13>(0).copy_from(rigid);
    for (k, v) in extra.into_iter().enumerate() {
        x0[13 + k] = v;
    }
    (dynamics, x0)
}

/// The poles of the flown system of `m` (aircraft, actuators and feedback law) at its initial
/// state, named after the state that dominates each.
fn flown_poles(s: &Scenario, m: &PreparedModel) -> Result<Vec<Pole>, RunError> {
    let vehicle = controlled(&m.vehicle, &m.feedback.diagram)?;
    by_state_count!(13 + vehicle.state_end(), flown_poles_n(s, m, vehicle))
}

fn flown_poles_n<const N: usize>(
    s: &Scenario,
    m: &PreparedModel,
    vehicle: FlownVehicle,
) -> Result<Vec<Pole>, RunError> {
    let used = 13 + vehicle.state_end();
    let channels: Vec<&'static str> = m
        .vehicle
        .channels
        .iter()
        .map(|c| c.channel.name())
        .collect();
    let (dynamics, x0) =
        flown_dynamics::<N, _>(s, m, m.environment.clone(), &m.initial_state, vehicle);
    flown_system_poles(
        &dynamics,
        &x0,
        used,
        "closed-loop pole",
        |k| match channels.get(k) {
            Some(c) => format!("the {c} actuator"),
            None => feedback_state_name(&m.feedback, k - channels.len()),
        },
    )
    .map_err(RunError::Linearisation)
}

#[allow(clippy::too_many_arguments)] // the flight, where it flies, and where its records go
fn fly_n<const N: usize>(
    s: &Scenario,
    m: &PreparedModel,
    environment: Environment<impl EarthModel, UsStandard1976>,
    vehicle: FlownVehicle,
    index: usize,
    sink: &mut dyn Sink,
    interrupt: &AtomicBool,
    progress: &mut dyn FnMut(f64),
) -> Result<RunEnd, RunError> {
    let rigid = place_on(s, &m.initial_state);
    let (dynamics, x0) = flown_dynamics::<N, _>(s, m, environment, &rigid, vehicle);
    let flight = Flight {
        simulation: &s.simulation,
        log_rate_hz: s.output.log_rate_hz,
        stop: &s.stop,
    };
    let end = fly_dynamics(
        &dynamics,
        &x0,
        &flight,
        interrupt,
        &mut |_t, _x, r| sink.sample(index, r),
        progress,
    )?;
    sink.end(index, end.final_time_s, &end.reason)
        .map_err(|source| RunError::Sink {
            time_s: end.final_time_s,
            source,
        })?;
    Ok(end)
}

/// What a model's thread sends to the merging thread.
enum Message {
    Sample(Box<VehicleRecord>),
    End(f64, StopReason),
}

struct ChannelSink(std::sync::mpsc::SyncSender<Message>);

impl Sink for ChannelSink {
    fn sample(&mut self, _run: usize, record: &VehicleRecord) -> Result<(), SinkError> {
        self.0
            .send(Message::Sample(Box::new(record.clone())))
            .map_err(|_| SinkError::WriterStopped)
    }
    fn end(&mut self, _run: usize, time_s: f64, reason: &StopReason) -> Result<(), SinkError> {
        self.0
            .send(Message::End(time_s, reason.clone()))
            .map_err(|_| SinkError::WriterStopped)
    }
}

/// Flies every model of the scenario at once, one thread each, and feeds the sink their records
/// merged in time order (so every log channel's timestamps are monotonic even where runs share a
/// channel, as `/tf` does). Ctrl-C (`interrupt`) stops every run at its next step.
pub fn fly_all(
    s: &Scenario,
    models: &[PreparedModel],
    sink: &mut dyn Sink,
    interrupt: &AtomicBool,
    progress: &mut dyn FnMut(f64),
) -> Result<Vec<RunEnd>, RunError> {
    let halt = AtomicBool::new(false);
    std::thread::scope(|scope| {
        let mut receivers = Vec::new();
        let mut handles = Vec::new();
        for i in 0..models.len() {
            let (tx, rx) = std::sync::mpsc::sync_channel::<Message>(256);
            let halt = &halt;
            handles.push(
                scope.spawn(move || fly(s, models, i, &mut ChannelSink(tx), halt, &mut |_| {})),
            );
            receivers.push(rx);
        }
        let mut pending: Vec<Option<Message>> = (0..models.len()).map(|_| None).collect();
        let mut open = vec![true; models.len()];
        let mut failure: Option<RunError> = None;
        loop {
            if interrupt.load(Ordering::Relaxed) {
                halt.store(true, Ordering::Relaxed);
            }
            for k in 0..models.len() {
                if pending[k].is_none() && open[k] {
                    match receivers[k].recv() {
                        Ok(m) => pending[k] = Some(m),
                        Err(_) => open[k] = false,
                    }
                }
            }
            let time = |m: &Message| match m {
                Message::Sample(r) => r.time_s,
                Message::End(t, _) => *t,
            };
            let Some(k) = (0..models.len())
                .filter(|&k| pending[k].is_some())
                .min_by(|&a, &b| {
                    time(pending[a].as_ref().unwrap())
                        .total_cmp(&time(pending[b].as_ref().unwrap()))
                })
            else {
                break;
            };
            let (time_s, result) = match pending[k].take().expect("chosen because present") {
                Message::Sample(r) => {
                    progress(r.time_s / s.simulation.duration_s);
                    (r.time_s, sink.sample(k, &r))
                }
                Message::End(t, reason) => (t, sink.end(k, t, &reason)),
            };
            if let Err(source) = result {
                failure.get_or_insert(RunError::Sink { time_s, source });
                halt.store(true, Ordering::Relaxed);
                // Drain so the model threads are never blocked on a full channel.
                for (r, o) in receivers.iter().zip(open.iter_mut()) {
                    while r.recv().is_ok() {}
                    *o = false;
                }
                pending.iter_mut().for_each(|p| *p = None);
            }
        }
        let ends: Result<Vec<RunEnd>, RunError> = handles
            .into_iter()
            .map(|h| h.join().map_err(|_| RunError::ThreadPanicked)?)
            .collect();
        match failure {
            Some(e) => Err(e),
            None => ends,
        }
    })
}
