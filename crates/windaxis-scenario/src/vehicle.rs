//! An aircraft file loaded into a vehicle ready to trim, linearise and fly, with the chosen
//! model set: from the file alone, or as a scenario flies it (overrides, control limits, wind,
//! feedback law, the local flat Earth of its start).

use std::path::{Path, PathBuf};

use windaxis_aero::actuator::Actuated;
use windaxis_aero::aircraft::Aircraft;
use windaxis_aero::data::DataError;
use windaxis_aero::model::DerivativeModel;
use windaxis_aero::model_set::ModelSet;
use windaxis_analysis::linearize::{
    AugmentedModel, linearize_augmented, reduce_in_wind, uniform_wind,
};
use windaxis_analysis::modes::{Mode, augmented_modes};
use windaxis_analysis::system_poles::PolesError;
use windaxis_analysis::trim::{TrimError, TrimPoint, TrimTarget, trim};
use windaxis_core::atmosphere::UsStandard1976;
use windaxis_core::earth::FlatEarth;
use windaxis_core::error::ModelError;
use windaxis_core::feedback::FeedbackError;
use windaxis_core::vehicle::{AircraftDynamics, ConstantControls, Environment};
use windaxis_core::wind::WindField;

use crate::AircraftSpec;
use crate::error::FileError;
use crate::feedback_file::FEEDBACK_SIGNAL_PREFIX;
use crate::run::{
    controlled, initial_extra_states, local_flat_earth, model_data, round_earth_note,
};
use crate::scenario::{Feedback, Initial, Override, Scenario};
use crate::scenario_file::DEFAULT_ACTUATOR_TIME_CONSTANT_S;

/// Why a vehicle could not be built, trimmed or linearised.
#[derive(Debug, thiserror::Error)]
pub enum VehicleError {
    /// The aircraft file.
    #[error(transparent)]
    File(#[from] FileError),
    /// The aircraft file's aerodynamic data.
    #[error("{}: aero: {source}", path.display())]
    Aero { path: PathBuf, source: DataError },
    /// The feedback law could not be put in the loop.
    #[error("feedback: {0}")]
    Feedback(FeedbackError),
    /// The wind is not one the closed loop can be linearised in.
    #[error("closed-loop linearisation: {0}")]
    Wind(ModelError),
    #[error("closed-loop linearisation: {0}")]
    Linearisation(ModelError),
    #[error("closed-loop modes: {0}")]
    Modes(PolesError),
    #[error("no trim: {0}")]
    Trim(TrimError),
}

impl VehicleError {
    /// Whether the input is at fault (a file, a law, an impossible trim: exit 2, as inside a
    /// scenario) rather than the computation.
    pub fn is_bad_input(&self) -> bool {
        !matches!(
            self,
            VehicleError::Linearisation(_) | VehicleError::Modes(_)
        )
    }
}

/// An aircraft ready to fly, and how its model was obtained.
pub struct Vehicle {
    pub aircraft: Aircraft<DerivativeModel>,
    /// The flat Earth it is trimmed and linearised over: the scenario's, or the local flat
    /// Earth at the start of a round one ([`local_flat_earth`]); the atmosphere and the wind.
    pub environment: Environment<FlatEarth, UsStandard1976>,
    pub model_set: ModelSet,
    /// How the model set was obtained from the file (starts with the set's name).
    pub model_description: String,
    /// (airspeed m/s, altitude m) the file's data belong to, when it says.
    pub reference_condition: Option<(f64, f64)>,
    /// A scenario's `[[feedback]]` law (empty for an aircraft file) and actuator time constant:
    /// with a law, `modes` also linearises the closed loop.
    pub feedback: Feedback,
    pub actuator_time_constant_s: f64,
    /// Over a scenario's round Earth: what the flat-Earth analysis leaves out, in words.
    pub round_earth_note: Option<String>,
}

/// The closed-loop linearisation of a vehicle with a feedback law: the aircraft with its
/// actuators and the law in the loop, at a trim.
pub struct ClosedLoop {
    pub model: AugmentedModel,
    /// Names of the extra states after the 10 rigid ones: `actuator.<channel>_rad`, then
    /// `feedback.<block>` for every block with a state.
    pub extra_state_names: Vec<String>,
    /// Every mode with its relative distance to the nearest extra-state pole (see
    /// `windaxis_analysis::modes::augmented_modes`).
    pub modes: Vec<(Mode, f64)>,
}

/// Whether a file is a scenario (it names an aircraft file) rather than an aircraft file.
pub fn is_scenario(path: &Path) -> bool {
    crate::error::read_limited(path)
        .ok()
        .and_then(|text| toml::from_str::<toml::Table>(&text).ok())
        .is_some_and(|t| t.get("aircraft").is_some_and(toml::Value::is_str))
}

/// The vehicle of an aircraft spec with the model set `model` ([`ModelSet::data`]), then
/// `overrides`, in `environment`.
fn build(
    mut spec: AircraftSpec,
    aircraft_path: &Path,
    model: ModelSet,
    overrides: &[Override],
    environment: Environment<FlatEarth, UsStandard1976>,
    reference_condition: Option<(f64, f64)>,
) -> Result<Vehicle, VehicleError> {
    let (data, description) = model_data(&spec.aero, model, overrides);
    spec.aero = data;
    let aircraft = spec.build().map_err(|source| VehicleError::Aero {
        path: aircraft_path.to_path_buf(),
        source,
    })?;
    Ok(Vehicle {
        aircraft,
        environment,
        model_set: model,
        model_description: description,
        reference_condition,
        feedback: Feedback::none(),
        actuator_time_constant_s: DEFAULT_ACTUATOR_TIME_CONSTANT_S,
        round_earth_note: None,
    })
}

fn reference_of(spec: &AircraftSpec) -> Option<(f64, f64)> {
    spec.reference_condition
        .as_ref()
        .map(|r| (r.airspeed_mps, r.altitude_m))
}

/// The vehicle a scenario flies with `model`: its aircraft and control limits, that model's
/// overrides and wind; the reference condition is the scenario's trim airspeed and altitude (or
/// the aircraft's own for an explicit initial state).
pub fn vehicle_from_scenario(s: &Scenario, model: ModelSet) -> Result<Vehicle, VehicleError> {
    let overrides = s
        .vehicle
        .models
        .iter()
        .find(|r| r.model == model)
        .map(|r| r.overrides.clone())
        .unwrap_or_default();
    let reference = match &s.initial {
        Initial::Trim { target, .. } => Some((target.airspeed_mps, target.altitude_m)),
        Initial::State { .. } => reference_of(&s.vehicle.aircraft),
    };
    let mut v = build(
        s.vehicle.aircraft.clone(),
        &s.vehicle.aircraft_path,
        model,
        &overrides,
        Environment {
            earth: local_flat_earth(s),
            atmosphere: UsStandard1976,
            wind: s.wind.clone(),
        },
        reference,
    )?;
    v.round_earth_note = round_earth_note(s);
    v.aircraft.control_limits = s.vehicle.control_limits;
    v.feedback = s.feedback.clone();
    v.actuator_time_constant_s = s.vehicle.actuator_time_constant_s;
    Ok(v)
}

/// The vehicle of an aircraft file with the model set `model`, in calm air.
pub fn load_vehicle(path: &Path, model: ModelSet) -> Result<Vehicle, VehicleError> {
    let spec = crate::load_aircraft(path)?;
    let reference = reference_of(&spec);
    let calm = Environment {
        earth: FlatEarth::default(),
        atmosphere: UsStandard1976,
        wind: WindField::Calm,
    };
    build(spec, path, model, &[], calm, reference)
}

impl Vehicle {
    /// The closed loop at `trim` (None without a feedback law): the pilot's controls held at
    /// the trim, the actuators at rest there, the law's states at zero. Validity limits are
    /// relaxed as for the open-loop linearisation.
    pub fn closed_loop(&self, trim: &TrimPoint) -> Result<Option<ClosedLoop>, VehicleError> {
        if self.feedback.is_empty() {
            return Ok(None);
        }
        let mut aircraft = self.aircraft.clone();
        aircraft.limits.alpha_min_rad = -80f64.to_radians();
        aircraft.limits.alpha_max_rad = 80f64.to_radians();
        aircraft.limits.beta_max_rad = 80f64.to_radians();
        aircraft.limits.mach_max = None;
        let actuated = Actuated::new(aircraft, self.actuator_time_constant_s);
        let vehicle =
            controlled(&actuated, &self.feedback.diagram).map_err(VehicleError::Feedback)?;
        let extra0 = initial_extra_states(&vehicle, &trim.controls);
        let mut extra_state_names: Vec<String> = actuated
            .channels
            .iter()
            .map(|c| format!("actuator.{}_rad", c.channel.name()))
            .collect();
        extra_state_names.extend(
            self.feedback
                .names
                .iter()
                .zip(&self.feedback.blocks)
                .filter(|(_, b)| b.kind.has_state())
                .map(|(n, _)| format!("{FEEDBACK_SIGNAL_PREFIX}{n}")),
        );
        let dynamics = AircraftDynamics::new(
            self.environment.clone(),
            vehicle,
            ConstantControls(trim.controls),
        );
        let wind = uniform_wind(&self.environment.wind).map_err(VehicleError::Wind)?;
        let model = linearize_augmented(
            &dynamics,
            &reduce_in_wind(&trim.state, &wind),
            &extra0,
            &trim.controls,
        )
        .map_err(VehicleError::Linearisation)?;
        let modes = augmented_modes(&model).map_err(VehicleError::Modes)?;
        Ok(Some(ClosedLoop {
            model,
            extra_state_names,
            modes,
        }))
    }

    pub fn trim(&self, target: &TrimTarget) -> Result<TrimPoint, VehicleError> {
        trim(&self.aircraft, &self.environment, target).map_err(VehicleError::Trim)
    }
}
