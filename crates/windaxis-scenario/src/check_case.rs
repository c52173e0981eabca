//! Flying a DAVE-ML vehicle scenario (the NESC check cases): the vehicle from its files, the
//! chosen Earth model, a geodetic initial state, RK4 or Dormand–Prince, and every logged sample
//! turned into a row of the NESC table (column names and US customary units of
//! NASA/TM-2015-218675) and a [`StateSample`] for the MCAP.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use nalgebra::Complex;
use windaxis_analysis::system_poles::PolesError;
use windaxis_analysis::trim::Turn;
use windaxis_core::atmosphere::UsStandard1976;
use windaxis_core::dynamics::Dynamics;
use windaxis_core::earth::Earth;
use windaxis_core::error::ModelError;
use windaxis_core::feedback::Controlled;
use windaxis_core::record::Evaluation;
use windaxis_core::state::{RigidBodyState, StateVector};
use windaxis_core::vehicle::{AircraftDynamics, ControlSchedule, Environment};
use windaxis_daveml::vehicle::{
    DavemlVehicle, DrivenInputs, EXTRA_STATES, SEA_LEVEL_DENSITY_KG_M3, VariableRef, VehicleError,
    VehicleSpec,
};
use windaxis_daveml::{DavemlError, Model};
use windaxis_log::StateSample;

pub use crate::case_dynamics::{
    CASE_STATES, CaseDynamics, CaseRecord, CaseVehicle, DrivenSchedule,
};
use crate::daveml_scenario::{DavemlScenario, VariableRole};
use crate::daveml_trim::{TrimError, TrimResult, trim_case, trim_state};
use crate::driver::{Flight, RunError, SinkError, StopReason, fly_dynamics};
use crate::error::FileError;
use crate::feedback_file::FEEDBACK_SIGNAL_PREFIX;
use crate::initial::{Initial, LocalOrigin, StartState, initial_rigid};
use crate::nesc::Table;
use crate::scenario::{InputTarget, Integrator};
use crate::signals::Signal;
use crate::sinks::motion_sample;
use crate::step_check::{Pole, StepVerdict, check_step, dominated_poles, feedback_state_name};
use crate::units::{FOOT_M, KNOT_MPS, SLUG_KG};

const POUND_FORCE_N: f64 = SLUG_KG * FOOT_M;
const NMI_M: f64 = 1852.0;

/// A feedback block's output, in the variable's own units, added to its driven slot.
fn add_feedback(inputs: &mut DrivenInputs, slot: usize, value: f64) {
    inputs.signals[slot] += value;
}

/// A scenario made ready to fly.
#[derive(Debug, Clone)]
pub struct PreparedCase {
    pub dynamics: CaseDynamics,
    pub initial_state: StateVector<CASE_STATES>,
    /// The trim, when the scenario asked for one.
    pub trim: Option<TrimResult>,
    /// `[vehicle] log`: each variable's CSV column (`<name>_<units>`) and where it is.
    pub logged: Vec<(String, VariableRef)>,
    /// Round Earth: the initial point, for the local position shown in viewers.
    origin: Option<LocalOrigin>,
    /// A fixed step that is stable but coarse for the fastest pole ([`crate::step_check`]).
    pub step_warning: Option<String>,
}

/// The course of the line `lateralDeviationError` is measured from: the initial ground track
/// (the heading when at rest).
fn initial_course_rad(init: &StartState) -> f64 {
    let ned = init.velocity_ned_mps();
    if ned.x.hypot(ned.y) > 1e-9 {
        ned.y.atan2(ned.x)
    } else {
        init.euler.yaw_rad
    }
}

/// The driven slots of a scenario: the feedback blocks' variables first (block channel c is
/// slot c), then the other variables its signals drive; and each slot's signal.
fn driven_slots(s: &DavemlScenario) -> (Vec<String>, Vec<Signal>) {
    let variable_inputs = || {
        s.vehicle.inputs.iter().filter_map(|d| match &d.target {
            InputTarget::Variable(v) => Some((v, &d.signal)),
            InputTarget::Channel(_) => None,
        })
    };
    let mut driven = s.vehicle.feedback_variables.clone();
    for (v, _) in variable_inputs() {
        if !driven.contains(v) {
            driven.push(v.clone());
        }
    }
    let signals = driven
        .iter()
        .map(|v| {
            variable_inputs()
                .find(|(d, _)| *d == v)
                .map_or_else(Signal::default, |(_, signal)| signal.clone())
        })
        .collect();
    (driven, signals)
}

/// A wiring error, at the key that names the variable when there is one.
fn vehicle_error(s: &DavemlScenario, e: &VehicleError) -> CaseError {
    let named = match e {
        VehicleError::UnknownConstant(n) | VehicleError::ComputedConstant { variable: n, .. } => {
            Some((VariableRole::Set, n))
        }
        VehicleError::UnknownDriven(n) | VehicleError::ComputedDriven { variable: n, .. } => {
            Some((VariableRole::Input, n))
        }
        VehicleError::UnknownFeedStart(n) | VehicleError::UnfedFeedStart(n) => {
            Some((VariableRole::FeedStart, n))
        }
        _ => None,
    };
    // A driven variable may be named by a feedback block rather than an input.
    named
        .and_then(|(role, n)| {
            s.vehicle.sites.error(role, n, e.to_string()).or_else(|| {
                s.vehicle
                    .sites
                    .error(VariableRole::Feedback, n, e.to_string())
            })
        })
        .map_or_else(|| unplaced(s, "vehicle", e), CaseError::At)
}

/// Why a DAVE-ML scenario's vehicle could not be prepared.
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    /// A DAVE-ML file (boxed: the error is large, the path is not hot).
    #[error(transparent)]
    Daveml(Box<DavemlError>),
    /// Placed at its key in the scenario file.
    #[error(transparent)]
    At(#[from] FileError),
    /// Of the scenario as a whole: what was being built, and why not.
    #[error("{}: {what}: {reason}", path.display())]
    Scenario {
        path: PathBuf,
        what: &'static str,
        reason: String,
    },
    /// A logged variable the files do not have, in a scenario without its site.
    #[error("`{0}` names no variable of the vehicle's files")]
    UnknownLogged(String),
    /// The initial state could not be evaluated.
    #[error(transparent)]
    Evaluation(#[from] ModelError),
    /// The flown system could not be linearised at its start.
    #[error("the step check: {0}")]
    Poles(#[from] PolesError),
}

/// A [`CaseError::Scenario`] of `s` while building `what`.
fn unplaced(s: &DavemlScenario, what: &'static str, reason: impl std::fmt::Display) -> CaseError {
    CaseError::Scenario {
        path: s.path.clone(),
        what,
        reason: reason.to_string(),
    }
}

/// Loads the vehicle's files, trims if asked, and builds the dynamics and the initial state.
pub fn prepare_case(s: &DavemlScenario) -> Result<PreparedCase, CaseError> {
    let mut models = Vec::new();
    for f in &s.vehicle.vehicle_files {
        models.push(Model::from_file(f).map_err(|e| CaseError::Daveml(Box::new(e)))?);
    }
    let guess = match &s.initial {
        Initial::State { state, .. } => state.clone(),
        Initial::Trim { target, .. } => {
            if target.turn != Turn::Straight {
                return Err(unplaced(
                    s,
                    "trim",
                    "a DAVE-ML trim is steady wings-level flight: a trimmed turn is an aircraft file's",
                ));
            }
            trim_state(&s.initial.position(), target, 0.0)
        }
    };
    let (driven, signals) = driven_slots(s);
    let vehicle = DavemlVehicle::new(VehicleSpec {
        models,
        constants: s.vehicle.constants.clone(),
        driven,
        course_rad: initial_course_rad(&guess),
        feed_start_s: s.vehicle.feed_start_s.clone(),
    })
    .map_err(|e| vehicle_error(s, &e))?;
    // No DAVE-ML variable goes through an actuator: a derivative-dependent signal fed straight
    // to one is refused (at the block, by the scenario parser).
    let actuated = vec![false; s.vehicle.feedback_variables.len()];
    let vehicle = Controlled::new(
        vehicle,
        s.feedback.diagram.clone(),
        EXTRA_STATES,
        add_feedback,
        &actuated,
    )
    .map_err(|e| unplaced(s, "feedback", e))?;
    let mut dynamics = AircraftDynamics {
        environment: Environment {
            earth: s.earth,
            atmosphere: UsStandard1976,
            wind: s.wind.clone(),
        },
        load_model: vehicle,
        schedule: DrivenSchedule::with_breakpoints(
            signals,
            &s.vehicle
                .feed_start_s
                .iter()
                .map(|(_, t)| *t)
                .collect::<Vec<_>>(),
        ),
        euler_every_evaluation: s.stop.needs_euler(),
    };
    let (init, trim) = match (&s.initial, &s.vehicle.trim) {
        (Initial::Trim { target, .. }, Some(adjusted)) => {
            let before: Vec<(VariableRef, f64)> = adjusted
                .adjust
                .iter()
                .filter_map(|name| dynamics.load_model.inner.free_variable(name))
                .map(|v| (v, dynamics.load_model.inner.constant(v)))
                .collect();
            let result = trim_case(&mut dynamics, &s.initial.position(), target, adjusted)
                .map_err(|e| {
                    let site = match &e {
                        TrimError::UnknownVariable(n) => {
                            s.vehicle
                                .sites
                                .error(VariableRole::Adjust, n, e.to_string())
                        }
                        _ => s.vehicle.sites.trim_error(e.to_string()),
                    };
                    site.map_or_else(|| unplaced(s, "trim", &e), CaseError::At)
                })?;
            // `keep_adjusted = false`: the trim gives the state; the flight starts with the
            // variables as the files (or `[vehicle.set]`) state them, as the NESC references
            // fly cases 15 and 16.
            if !adjusted.keep_adjusted {
                for (v, value) in before {
                    dynamics.load_model.inner.set_constant(v, value);
                }
            }
            (result.initial.clone(), Some(result))
        }
        (Initial::State { state, .. }, _) => (state.clone(), None),
        (Initial::Trim { .. }, None) => {
            return Err(unplaced(
                s,
                "trim",
                "a trimmed [initial] needs a [trim] table naming the variables to adjust",
            ));
        }
    };
    let (initial, origin) = initial_rigid(&s.earth, &init);
    let vehicle = &dynamics.load_model.inner;
    let logged = s
        .vehicle
        .logged
        .iter()
        .map(|name| {
            let v = vehicle.any_variable(name).ok_or_else(|| {
                let unknown = CaseError::UnknownLogged(name.clone());
                s.vehicle
                    .sites
                    .error(VariableRole::Log, name, unknown.to_string())
                    .map_or(unknown, CaseError::At)
            })?;
            let units = &vehicle.variable(v).units;
            Ok((format!("{}_{units}", vehicle.variable(v).name), v))
        })
        .collect::<Result<Vec<_>, CaseError>>()?;
    let initial_state = initial.to_vector();
    let step_warning = step_warning(s, &dynamics, &initial_state)?;
    Ok(PreparedCase {
        dynamics,
        initial_state,
        trim,
        logged,
        origin,
        step_warning,
    })
}

/// The poles λ (1/s) of the flown vehicle (rigid body, control law, feedback blocks) at `x0`,
/// the eigenvalues of the Jacobian of everything the integrator carries, on the scenario's
/// Earth model, each with the state that dominates it: what `windaxis modes` shows for a
/// DAVE-ML vehicle and the step check judges.
pub fn vehicle_poles(
    s: &DavemlScenario,
    dynamics: &CaseDynamics,
    x0: &StateVector<CASE_STATES>,
) -> Result<Vec<(Complex<f64>, String)>, PolesError> {
    let used = 13 + dynamics.load_model.state_end();
    let lateral_deviation = |k: usize| k < EXTRA_STATES;
    dominated_poles(
        dynamics,
        x0,
        used,
        |k| match k.checked_sub(EXTRA_STATES) {
            None => "the lateral-deviation state".to_string(),
            Some(k) => feedback_state_name(&s.feedback, k),
        },
        // The lateral deviation is a distance in ft, like a position.
        |k, speed_mps| {
            if lateral_deviation(k) {
                speed_mps / FOOT_M
            } else {
                1.0
            }
        },
    )
}

/// The fixed RK4 step checked against every pole of the flown vehicle (rigid body, control law,
/// feedback blocks) at its initial state ([`crate::step_check`]): refused at
/// `simulation.step_s` when unstable, a warning when coarse or when it cannot be linearised.
fn step_warning(
    s: &DavemlScenario,
    dynamics: &CaseDynamics,
    x0: &StateVector<CASE_STATES>,
) -> Result<Option<String>, CaseError> {
    let Integrator::Rk4 { step_s } = s.simulation.integrator else {
        return Ok(None);
    };
    let poles = vehicle_poles(s, dynamics, x0).map(|poles| {
        poles
            .into_iter()
            .map(|(lambda, state)| Pole {
                name: format!("pole of the flown vehicle (mostly {state})"),
                lambda,
            })
            .collect::<Vec<_>>()
    });
    // A vehicle that cannot be linearised at its start is said, not refused: it may still fly.
    let poles = match poles {
        Ok(poles) => poles,
        Err(e) => {
            return Ok(Some(format!(
                "the step is not checked: {}",
                CaseError::Poles(e)
            )));
        }
    };
    match check_step(step_s, &poles) {
        StepVerdict::Fine => Ok(None),
        StepVerdict::Coarse(warning) => Ok(Some(warning)),
        StepVerdict::Unstable { message, .. } => {
            Err(FileError::at_key(&s.path, &s.text, "simulation.step_s", message).into())
        }
    }
}

/// How a case run ended.
#[derive(Debug, Clone)]
pub struct CaseEnd {
    pub final_time_s: f64,
    pub reason: StopReason,
}

/// Flies the case, calling `sample` with every logged (t, state, record); a sink that fails
/// ends the run as failed, at the time of the sample it did not take.
pub fn fly_case(
    s: &DavemlScenario,
    case: &PreparedCase,
    interrupt: &AtomicBool,
    sample: &mut dyn FnMut(f64, &StateVector<CASE_STATES>, &CaseRecord) -> Result<(), SinkError>,
) -> CaseEnd {
    let flight = Flight {
        simulation: &s.simulation,
        log_rate_hz: s.output.log_rate_hz,
        stop: &s.stop,
    };
    match fly_dynamics(
        &case.dynamics,
        &case.initial_state,
        &flight,
        interrupt,
        sample,
        &mut |_| {},
    ) {
        Ok(end) => CaseEnd {
            final_time_s: end.final_time_s,
            reason: end.reason,
        },
        Err(RunError::Sink { time_s, source }) => CaseEnd {
            final_time_s: time_s,
            reason: StopReason::Failed(source.to_string()),
        },
        Err(e) => CaseEnd {
            final_time_s: 0.0,
            reason: StopReason::Failed(e.to_string()),
        },
    }
}

/// The NESC columns windaxis writes, in order. The inertial and Earth-fixed positions exist
/// on the round models only.
pub fn nesc_columns(earth: &Earth) -> Vec<String> {
    let mut names: Vec<&str> = Vec::new();
    if matches!(earth, Earth::Round(_)) {
        names.extend([
            "eiPosition_ft_X",
            "eiPosition_ft_Y",
            "eiPosition_ft_Z",
            "eiVelocity_ft_s_X",
            "eiVelocity_ft_s_Y",
            "eiVelocity_ft_s_Z",
            "gePosition_ft_X",
            "gePosition_ft_Y",
            "gePosition_ft_Z",
        ]);
    }
    names.extend([
        "feVelocity_ft_s_X",
        "feVelocity_ft_s_Y",
        "feVelocity_ft_s_Z",
        "altitudeMsl_ft",
        "altitudeRateWrtMsl_ft_min",
        "latitude_deg",
        "longitude_deg",
        "localGravity_ft_s2",
        "eulerAngle_deg_Yaw",
        "eulerAngle_deg_Pitch",
        "eulerAngle_deg_Roll",
        "bodyAngularRateWrtEi_deg_s_Roll",
        "bodyAngularRateWrtEi_deg_s_Pitch",
        "bodyAngularRateWrtEi_deg_s_Yaw",
        "speedOfSound_ft_s",
        "airDensity_slug_ft3",
        "ambientPressure_lbf_ft2",
        "ambientTemperature_dgR",
        "aero_bodyForce_lbf_X",
        "aero_bodyForce_lbf_Y",
        "aero_bodyForce_lbf_Z",
        "aero_bodyMoment_ftlbf_L",
        "aero_bodyMoment_ftlbf_M",
        "aero_bodyMoment_ftlbf_N",
        "mach",
        "trueAirspeed_nmi_h",
        "dynamicPressure_lbf_ft2",
    ]);
    names.into_iter().map(String::from).collect()
}

/// One row of [`nesc_columns`] from a sampled state and its record.
pub fn nesc_row(
    earth: &Earth,
    t: f64,
    x: &StateVector<CASE_STATES>,
    r: &CaseRecord,
    row: &mut Vec<f64>,
) {
    row.clear();
    let rigid = RigidBodyState::from_vector(x);
    let n = &r.navigation;
    if let Earth::Round(round) = earth {
        let ecef = round.ecef_position(t, &rigid);
        for v in [rigid.position_m, rigid.velocity_mps, ecef] {
            row.extend(v.iter().map(|c| c / FOOT_M));
        }
    }
    row.extend(n.velocity_ned_mps.iter().map(|c| c / FOOT_M));
    let (lat, lon) = match earth {
        Earth::Round(_) => (n.latitude_rad.to_degrees(), n.longitude_rad.to_degrees()),
        // The flat Earth has no geodetic position of its own.
        Earth::Flat(_) => (f64::NAN, f64::NAN),
    };
    let pressure_lbf_ft2 = POUND_FORCE_N / (FOOT_M * FOOT_M);
    let moment_ftlbf = POUND_FORCE_N * FOOT_M;
    let a = &r.air;
    let d = &r.detail;
    row.extend([
        n.altitude_m / FOOT_M,
        -n.velocity_ned_mps.z / FOOT_M * 60.0,
        lat,
        lon,
        n.gravity_magnitude_mps2 / FOOT_M,
        r.euler.yaw_rad.to_degrees(),
        r.euler.pitch_rad.to_degrees(),
        r.euler.roll_rad.to_degrees(),
        rigid.angular_rate_rps.x.to_degrees(),
        rigid.angular_rate_rps.y.to_degrees(),
        rigid.angular_rate_rps.z.to_degrees(),
        a.speed_of_sound_mps / FOOT_M,
        a.density_kg_m3 / (SLUG_KG / (FOOT_M * FOOT_M * FOOT_M)),
        a.pressure_pa / pressure_lbf_ft2,
        a.temperature_k * 1.8,
        d.aero_force_body_n.x / POUND_FORCE_N,
        d.aero_force_body_n.y / POUND_FORCE_N,
        d.aero_force_body_n.z / POUND_FORCE_N,
        d.aero_moment_body_nm.x / moment_ftlbf,
        d.aero_moment_body_nm.y / moment_ftlbf,
        d.aero_moment_body_nm.z / moment_ftlbf,
        a.mach,
        a.airspeed_mps / NMI_M * 3600.0,
        a.dynamic_pressure_pa / pressure_lbf_ft2,
    ]);
}

/// Flies the case and returns its NESC table (and the end), sending each sample to `log`.
pub fn case_table(
    s: &DavemlScenario,
    case: &PreparedCase,
    interrupt: &AtomicBool,
    log: &mut dyn FnMut(&StateSample, &CaseRecord) -> Result<(), SinkError>,
) -> (Table, CaseEnd) {
    let earth = s.earth;
    let vehicle = &case.dynamics.load_model.inner;
    let mut columns = nesc_columns(&earth);
    columns.extend(case.logged.iter().map(|(column, _)| column.clone()));
    columns.extend(
        s.feedback
            .names
            .iter()
            .map(|n| format!("{FEEDBACK_SIGNAL_PREFIX}{n}")),
    );
    let blocks = s.feedback.names.len();
    let mut table = Table::new(columns);
    let mut row = Vec::with_capacity(table.columns.len());
    let end = fly_case(s, case, interrupt, &mut |t, x, r| {
        nesc_row(&earth, t, x, r, &mut row);
        row.extend(
            case.logged
                .iter()
                .map(|&(_, v)| vehicle.value(&r.detail.inner, v)),
        );
        row.extend_from_slice(&r.detail.controller.values[..blocks]);
        table.push_row(t, &row);
        log(&state_sample(case, t, x, r), r)
    });
    (table, end)
}

/// The MCAP sample of a DAVE-ML vehicle run. Position in the viewers' local frame: NED from
/// the initial point (round Earth: the ECEF displacement in the initial point's NED axes).
pub fn state_sample(
    case: &PreparedCase,
    t: f64,
    x: &StateVector<CASE_STATES>,
    r: &CaseRecord,
) -> StateSample {
    let n = &r.navigation;
    let rigid = RigidBodyState::from_vector(x);
    let position_ned = match (&case.dynamics.environment.earth, &case.origin) {
        (Earth::Round(round), Some((ned, ecef0))) => ned * (round.ecef_position(t, &rigid) - ecef0),
        _ => n.position_ned_m,
    };
    let mut sample = motion_sample(
        r,
        &position_ned,
        n.latitude_rad.to_degrees(),
        n.longitude_rad.to_degrees(),
    );
    let qs = r.air.dynamic_pressure_pa;
    if qs > 0.0 {
        let force = r.detail.aero_force_body_n;
        for (i, c) in sample.coefficients.iter_mut().take(3).enumerate() {
            c.total = force[i] / qs;
            c.static_part = c.total;
        }
    }
    sample.thrust_n = r.detail.thrust_force_body_n.x;
    sample
}

/// The prepared initial state's air data, in the units DAVE-ML commands are usually given in:
/// what absolute commands (`altitudeMslCommand`, `equivalentAirspeedCommand`) are set from.
pub fn initial_air_data_text(case: &PreparedCase) -> Result<String, ModelError> {
    let held = case.dynamics.schedule.controls(0.0);
    let mut r = CaseRecord::default();
    Dynamics::derivatives(
        &case.dynamics,
        0.0,
        &case.initial_state,
        &held,
        &mut r,
        Evaluation::Sample,
    )?;
    let a = &r.air;
    let keas_kt = a.airspeed_mps * (a.density_kg_m3 / SEA_LEVEL_DENSITY_KG_M3).sqrt() / KNOT_MPS;
    Ok(format!(
        "initial: altitude {:.4} ft, true airspeed {:.4} ft/s ({:.4} kt), equivalent airspeed {:.4} kt, Mach {:.5}, alpha {:.6} deg, pitch {:.6} deg, heading {:.6} deg",
        r.navigation.altitude_m / FOOT_M,
        a.airspeed_mps / FOOT_M,
        a.airspeed_mps / KNOT_MPS,
        keas_kt,
        a.mach,
        a.alpha_rad.to_degrees(),
        r.euler.pitch_rad.to_degrees(),
        r.euler.yaw_rad.to_degrees(),
    ))
}
