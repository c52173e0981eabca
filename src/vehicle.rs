//! Loading an aircraft file into a flyable vehicle with the chosen aerodynamic model.

use std::path::Path;

use serde_json::json;
use windaxis_aero::actuator::Actuated;
use windaxis_aero::aircraft::Aircraft;
use windaxis_aero::model::DerivativeModel;
use windaxis_analysis::linearize::{
    AugmentedModel, linearize_augmented, reduce_in_wind, uniform_wind,
};
use windaxis_analysis::modes::{Mode, augmented_modes};
use windaxis_analysis::trim::{TrimError, TrimPoint, TrimTarget, trim};
use windaxis_core::atmosphere::UsStandard1976;
use windaxis_core::earth::FlatEarth;
use windaxis_core::vehicle::{AircraftDynamics, ConstantControls, Environment};
use windaxis_core::wind::WindField;
use windaxis_scenario::AircraftSpec;
use windaxis_scenario::feedback_file::FEEDBACK_SIGNAL_PREFIX;
use windaxis_scenario::run::{
    controlled, initial_extra_states, local_flat_earth, model_data, round_earth_note,
};
use windaxis_scenario::scenario::{Feedback, Initial, Override, Scenario};
use windaxis_scenario::scenario_file::DEFAULT_ACTUATOR_TIME_CONSTANT_S;

use crate::Failure;

pub use windaxis_aero::model_set::ModelSet;
use windaxis_aero::model_set::UnknownModelSet;

/// Several model sets, as `--model` takes them where several are flown: one name, `both`
/// (corrected, common-practice), `all`, or a comma-separated list.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ModelSelection(pub Vec<ModelSet>);

/// The clap parser of a [`ModelSelection`].
pub fn parse_selection(text: &str) -> Result<ModelSelection, UnknownModelSet> {
    windaxis_aero::model_set::parse_selection(text).map(ModelSelection)
}

/// The clap parser of one [`ModelSet`].
pub fn parse_set(text: &str) -> Result<ModelSet, UnknownModelSet> {
    ModelSet::parse(text)
}

/// An aircraft ready to fly, and how its model was obtained.
pub struct Vehicle {
    pub aircraft: Aircraft<DerivativeModel>,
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
    windaxis_scenario::error::read_limited(path)
        .ok()
        .and_then(|text| toml::from_str::<toml::Table>(&text).ok())
        .is_some_and(|t| t.get("aircraft").is_some_and(toml::Value::is_str))
}

/// The vehicle of an aircraft spec with the model set `model` ([`ModelSet::data`]), then
/// `overrides`, in `wind`.
fn build(
    mut spec: AircraftSpec,
    aircraft_path: &Path,
    model: ModelSet,
    overrides: &[Override],
    environment: Environment<FlatEarth, UsStandard1976>,
    reference_condition: Option<(f64, f64)>,
) -> Result<Vehicle, Failure> {
    let (data, description) = model_data(&spec.aero, model, overrides);
    spec.aero = data;
    let aircraft = spec
        .build()
        .map_err(|e| Failure::input(format!("{}: aero: {e}", aircraft_path.display())))?;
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
pub fn vehicle_from_scenario(s: &Scenario, model: ModelSet) -> Result<Vehicle, Failure> {
    let overrides = s
        .models
        .iter()
        .find(|r| r.model == model)
        .map(|r| r.overrides.clone())
        .unwrap_or_default();
    let reference = match &s.initial {
        Initial::Trim(t) => Some((t.airspeed_mps, t.altitude_m)),
        Initial::State { .. } => reference_of(&s.aircraft),
    };
    let mut v = build(
        s.aircraft.clone(),
        &s.aircraft_path,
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
    v.aircraft.control_limits = s.control_limits;
    v.feedback = s.feedback.clone();
    v.actuator_time_constant_s = s.actuator_time_constant_s;
    Ok(v)
}

/// The vehicle of an aircraft file with the model set `model`, in calm air.
pub fn load_vehicle(path: &Path, model: ModelSet) -> Result<Vehicle, Failure> {
    let spec = windaxis_scenario::load_aircraft(path).map_err(|e| Failure::input(e.to_string()))?;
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
    pub fn closed_loop(&self, trim: &TrimPoint) -> Result<Option<ClosedLoop>, Failure> {
        if self.feedback.is_empty() {
            return Ok(None);
        }
        let mut aircraft = self.aircraft.clone();
        aircraft.limits.alpha_min_rad = -80f64.to_radians();
        aircraft.limits.alpha_max_rad = 80f64.to_radians();
        aircraft.limits.beta_max_rad = 80f64.to_radians();
        aircraft.limits.mach_max = None;
        let actuated = Actuated::new(aircraft, self.actuator_time_constant_s);
        let vehicle = controlled(&actuated, &self.feedback.diagram)
            .map_err(|e| Failure::input(format!("feedback: {e}")))?;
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
        let wind = uniform_wind(&self.environment.wind)
            .map_err(|e| Failure::input(format!("closed-loop linearisation: {e}")))?;
        let model = linearize_augmented(
            &dynamics,
            &reduce_in_wind(&trim.state, &wind),
            &extra0,
            &trim.controls,
        )
        .map_err(|e| Failure::run(format!("closed-loop linearisation: {e}")))?;
        let modes =
            augmented_modes(&model).map_err(|e| Failure::run(format!("closed-loop modes: {e}")))?;
        Ok(Some(ClosedLoop {
            model,
            extra_state_names,
            modes,
        }))
    }

    pub fn trim(&self, target: &TrimTarget) -> Result<TrimPoint, Failure> {
        // An impossible trim is bad input (exit 2), as inside a scenario (README, exit codes).
        trim(&self.aircraft, &self.environment, target)
            .map_err(|e: TrimError| Failure::input(format!("no trim: {e}")))
    }
}

pub fn trim_json(v: &Vehicle, p: &TrimPoint) -> serde_json::Value {
    json!({
        "aircraft": v.aircraft.name,
        "model_set": v.model_set.name(),
        "model": v.model_description,
        "alpha_deg": p.alpha_rad.to_degrees(),
        "beta_deg": p.beta_rad.to_degrees(),
        "pitch_deg": p.pitch_rad.to_degrees(),
        "bank_deg": p.bank_rad.to_degrees(),
        "turn_rate_dps": p.turn_rate_rps.to_degrees(),
        "flight_path_deg": p.flight_path_rad.to_degrees(),
        "elevator_deg": p.controls.elevator_rad.to_degrees(),
        "aileron_deg": p.controls.aileron_rad.to_degrees(),
        "rudder_deg": p.controls.rudder_rad.to_degrees(),
        "throttle": p.controls.throttle,
        "lift_coefficient": p.lift_coefficient,
        "thrust_n": p.thrust_n,
        "residuals": {
            "u_dot_mps2": p.residuals[0], "v_dot_mps2": p.residuals[1], "w_dot_mps2": p.residuals[2],
            "p_dot_rps2": p.residuals[3], "q_dot_rps2": p.residuals[4], "r_dot_rps2": p.residuals[5],
        },
        "iterations": p.iterations,
    })
}

pub fn print_trim(v: &Vehicle, p: &TrimPoint) {
    println!("{} — {}", v.aircraft.name, v.model_description);
    println!(
        "  α {:9.4}°   β {:9.4}°   θ {:9.4}°   φ {:9.4}°   turn rate {:8.4} °/s   γ {:7.3}°",
        p.alpha_rad.to_degrees(),
        p.beta_rad.to_degrees(),
        p.pitch_rad.to_degrees(),
        p.bank_rad.to_degrees(),
        p.turn_rate_rps.to_degrees(),
        p.flight_path_rad.to_degrees()
    );
    println!(
        "  elevator {:8.4}°   aileron {:8.4}°   rudder {:8.4}°   throttle {:.4}   thrust {:.1} N   C_L {:.4}",
        p.controls.elevator_rad.to_degrees(),
        p.controls.aileron_rad.to_degrees(),
        p.controls.rudder_rad.to_degrees(),
        p.controls.throttle,
        p.thrust_n,
        p.lift_coefficient
    );
    println!(
        "  residuals: u̇ {:.1e}  v̇ {:.1e}  ẇ {:.1e} m/s²   ṗ {:.1e}  q̇ {:.1e}  ṙ {:.1e} rad/s²   ({} iterations)",
        p.residuals[0],
        p.residuals[1],
        p.residuals[2],
        p.residuals[3],
        p.residuals[4],
        p.residuals[5],
        p.iterations
    );
}
