//! Field paths of a scenario that a sweep may vary (docs/scenario-format.md, "Sweeps"), and
//! [`apply`]: a copy of the scenario with one field set, re-validated where needed.
//!
//! Grammar (values in SI, or in the unit of the derivative's term key):
//! - `initial.airspeed_mps`, `initial.altitude_m`, `initial.flight_path_deg`,
//!   `initial.bank_deg`, `initial.turn_rate_dps`, `initial.heading_deg` (trim `[initial]` only);
//! - `simulation.duration_s` (RK4: must stay a whole number of steps);
//! - `wind.velocity_ned_mps.0` / `.1` / `.2` (north, east, down);
//! - `aero.<coefficient>.<term key>`: the term replaced by a constant in every model that has
//!   it (a rate term of one model applies to that model only), as a scenario override;
//! - `mass.mass_kg`, `geometry.span_m`.

use windaxis_aero::data::{AXIAL, ForceAxes, ModelKind, Variable, coefficient_name};
use windaxis_analysis::trim::{TrimTarget, Turn};
use windaxis_core::integrate::FixedStep;
use windaxis_core::integrate::fixed::GridError;
use windaxis_core::mass::MassProperties;

use crate::aircraft_file::{TERM_KEYS, TermUnit};
use crate::initial_file::{FLIGHT_PATH_LIMIT_DEG, MAX_HEADING_DEG};
use crate::scenario::{Initial, Integrator, Scenario};

/// The accepted forms, for error messages.
pub const ACCEPTED: &str = "initial.airspeed_mps, initial.altitude_m, initial.flight_path_deg, initial.bank_deg, initial.turn_rate_dps, initial.heading_deg, simulation.duration_s, wind.velocity_ned_mps.0|1|2, aero.<coefficient>.<term key> (e.g. aero.Cn.r2_per_rad, aero.Cl.beta_per_deg), mass.mass_kg, geometry.span_m";

/// A field a sweep may vary.
#[derive(Debug, Clone, PartialEq)]
pub enum Field {
    Airspeed,
    Altitude,
    FlightPath,
    Bank,
    TurnRate,
    Heading,
    Duration,
    /// Component 0, 1, 2 (north, east, down).
    Wind(usize),
    /// A derivative: coefficient slot, variable, unit of the key.
    Aero {
        coefficient: usize,
        variable: Variable,
        unit: TermUnit,
    },
    Mass,
    Span,
}

/// A parsed field path: the text as written and the field.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldPath {
    pub text: String,
    pub field: Field,
}

/// Why a field path cannot be varied, or not to a value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FieldPathError {
    /// The path names no field a sweep may vary (in this scenario).
    #[error("`{path}`: {reason}; accepted field paths: {ACCEPTED}")]
    Unknown { path: String, reason: String },
    /// An `initial.*` path on a scenario that does not start from a trim.
    #[error("{path}: the scenario's [initial] is not a trim target")]
    NotTrimmed { path: String },
    /// The value is not one the field may take.
    #[error("{path} = {value}: {reason}")]
    Value {
        path: String,
        value: f64,
        reason: String,
    },
    /// A duration that is not a whole number of RK4 steps.
    #[error("{path} = {value} (step {step_s} s): {source}")]
    Step {
        path: String,
        value: f64,
        step_s: f64,
        source: GridError,
    },
}

impl FieldPathError {
    fn value(path: &str, value: f64, reason: &str) -> Self {
        FieldPathError::Value {
            path: path.to_owned(),
            value,
            reason: reason.to_owned(),
        }
    }
}

fn bad(path: &str, why: &str) -> FieldPathError {
    FieldPathError::Unknown {
        path: path.to_owned(),
        reason: why.to_owned(),
    }
}

/// Parses `path` and checks it against the scenario (its aircraft's force axes, its models, its
/// initial mode).
pub fn parse(path: &str, s: &Scenario) -> Result<FieldPath, FieldPathError> {
    let segments: Vec<&str> = path.split('.').collect();
    let trim = matches!(s.initial, Initial::Trim { .. });
    let field = match segments.as_slice() {
        ["initial", key] => {
            let f = match *key {
                "airspeed_mps" => Field::Airspeed,
                "altitude_m" => Field::Altitude,
                "flight_path_deg" => Field::FlightPath,
                "bank_deg" => Field::Bank,
                "turn_rate_dps" => Field::TurnRate,
                "heading_deg" => Field::Heading,
                _ => return Err(bad(path, "unknown [initial] field")),
            };
            if !trim {
                return Err(bad(
                    path,
                    "the scenario's [initial] is mode = \"state\"; initial.* paths vary a trim target",
                ));
            }
            f
        }
        ["simulation", "duration_s"] => Field::Duration,
        ["wind", "velocity_ned_mps", i] => match *i {
            "0" => Field::Wind(0),
            "1" => Field::Wind(1),
            "2" => Field::Wind(2),
            _ => {
                return Err(bad(
                    path,
                    "the wind component is 0 (north), 1 (east) or 2 (down)",
                ));
            }
        },
        ["mass", "mass_kg"] => Field::Mass,
        ["geometry", "span_m"] => Field::Span,
        ["aero", coefficient, term] => {
            let axes = s.vehicle.aircraft.aero.force_axes;
            let names: Vec<&str> = (0..6).map(|i| coefficient_name(i, axes)).collect();
            let Some(slot) = names.iter().position(|c| c == coefficient) else {
                return Err(bad(
                    path,
                    &format!(
                        "`{coefficient}` is not a coefficient of this aircraft (its coefficients: {})",
                        names.join(", ")
                    ),
                ));
            };
            let Some(&(_, variable, unit)) = TERM_KEYS.iter().find(|(k, _, _)| k == term) else {
                let keys: Vec<&str> = TERM_KEYS.iter().map(|(k, _, _)| *k).collect();
                return Err(bad(
                    path,
                    &format!("unknown term key `{term}` (term keys: {})", keys.join(", ")),
                ));
            };
            if variable == Variable::Lift2 && !(slot == AXIAL && axes == ForceAxes::LiftDrag) {
                return Err(bad(
                    path,
                    "`lift2` is only valid in CD of a force_axes = \"lift_drag\" aircraft",
                ));
            }
            let file_kind = s.vehicle.aircraft.aero.kind;
            if variable.model().is_some_and(|k| k != file_kind) {
                return Err(bad(
                    path,
                    &format!(
                        "`{term}` is a rate term of the other model: the aircraft file's data are {} (a sweep edits the file's own terms, before each model run derives its set from them)",
                        match file_kind {
                            ModelKind::Corrected => "corrected (p1, q1, r1, p2, q2, r2 terms)",
                            ModelKind::Legacy => "legacy (p, q, r, alphadot, betadot terms)",
                        }
                    ),
                ));
            }
            Field::Aero {
                coefficient: slot,
                variable,
                unit,
            }
        }
        _ => return Err(bad(path, "unknown field path")),
    };
    Ok(FieldPath {
        text: path.to_string(),
        field,
    })
}

/// Changes to a trim condition given as values (a command line's `--airspeed-mps`, …): each
/// given one replaces the condition's, with the limits of `[initial]`; errors name the option.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TrimChange {
    pub airspeed_mps: Option<f64>,
    pub altitude_m: Option<f64>,
    pub bank_deg: Option<f64>,
    pub turn_rate_dps: Option<f64>,
    pub flight_path_deg: Option<f64>,
}

impl TrimChange {
    pub fn is_empty(&self) -> bool {
        *self == TrimChange::default()
    }

    /// A copy of `s` (of any vehicle kind) with these changes to its trim condition; one that
    /// starts from an explicit state has none to change.
    pub fn applied_to<V: Clone>(&self, s: &Scenario<V>) -> Result<Scenario<V>, FieldPathError> {
        let mut out = s.clone();
        if self.is_empty() {
            return Ok(out);
        }
        let Some(target) = out.initial.trim_target_mut() else {
            let given = self.given().into_iter().find(|g| g.2.is_some());
            return Err(FieldPathError::NotTrimmed {
                path: given.map_or("", |g| g.1).to_owned(),
            });
        };
        self.apply(target)?;
        Ok(out)
    }

    fn given(&self) -> [(Field, &'static str, Option<f64>); 5] {
        [
            (Field::Airspeed, "--airspeed-mps", self.airspeed_mps),
            (Field::Altitude, "--altitude-m", self.altitude_m),
            (Field::Bank, "--bank-deg", self.bank_deg),
            (Field::TurnRate, "--turn-rate-dps", self.turn_rate_dps),
            (Field::FlightPath, "--flight-path-deg", self.flight_path_deg),
        ]
    }

    /// Applies the given values to `target` (a turn by its bank or its rate, not both).
    pub fn apply(&self, target: &mut TrimTarget) -> Result<(), FieldPathError> {
        if let (Some(_), Some(rate)) = (self.bank_deg, self.turn_rate_dps) {
            return Err(FieldPathError::value(
                "--turn-rate-dps",
                rate,
                "a coordinated turn is set by its bank angle or by its turn rate; give one",
            ));
        }
        for (field, name, value) in self.given() {
            if let Some(value) = value {
                set_trim_field(target, &field, name, value)?;
            }
        }
        Ok(())
    }
}

/// Sets the trim-target `field` (airspeed … heading; m/s, m, degrees) of `target` to `value`,
/// with the limits of `[initial]`; `name` names it in errors. Another field is an error.
fn set_trim_field(
    target: &mut TrimTarget,
    field: &Field,
    name: &str,
    value: f64,
) -> Result<(), FieldPathError> {
    let invalid = |reason: &str| FieldPathError::value(name, value, reason);
    if !value.is_finite() {
        return Err(invalid("not a finite number"));
    }
    match field {
        Field::Airspeed => {
            if value <= 0.0 {
                return Err(invalid("the airspeed must be > 0"));
            }
            target.airspeed_mps = value;
        }
        Field::Altitude => target.altitude_m = value,
        Field::FlightPath => {
            if value.abs() >= FLIGHT_PATH_LIMIT_DEG {
                return Err(invalid(&format!(
                    "the flight-path angle must be within (−{FLIGHT_PATH_LIMIT_DEG}°, {FLIGHT_PATH_LIMIT_DEG}°)"
                )));
            }
            target.flight_path_rad = value.to_radians();
        }
        Field::Bank => {
            if value.abs() >= crate::scenario_file::MAX_TRIM_BANK_DEG {
                return Err(invalid(&format!(
                    "|bank| must be below {}°",
                    crate::scenario_file::MAX_TRIM_BANK_DEG
                )));
            }
            target.turn = Turn::Bank {
                bank_rad: value.to_radians(),
            };
        }
        Field::TurnRate => {
            target.turn = Turn::Rate {
                turn_rate_rps: value.to_radians(),
            };
        }
        Field::Heading => {
            if value.abs() > MAX_HEADING_DEG {
                return Err(invalid(&format!(
                    "the heading must be within ±{MAX_HEADING_DEG}°"
                )));
            }
            target.heading_rad = value.to_radians();
        }
        _ => {
            return Err(FieldPathError::Unknown {
                path: name.to_owned(),
                reason: "not a field of the trim condition".into(),
            });
        }
    }
    Ok(())
}

/// A copy of `s` with the field of `path` set to `value` (SI, or the unit of the term key).
pub fn apply(s: &Scenario, path: &FieldPath, value: f64) -> Result<Scenario, FieldPathError> {
    let p = &path.text;
    let invalid = |reason: &str| FieldPathError::value(p, value, reason);
    if !value.is_finite() {
        return Err(invalid("not a finite number"));
    }
    let mut out = s.clone();
    match &path.field {
        Field::Airspeed
        | Field::Altitude
        | Field::FlightPath
        | Field::Bank
        | Field::TurnRate
        | Field::Heading => {
            let target = out
                .initial
                .trim_target_mut()
                .ok_or_else(|| FieldPathError::NotTrimmed { path: p.clone() })?;
            set_trim_field(target, &path.field, p, value)?;
        }
        Field::Duration => {
            if value <= 0.0 {
                return Err(invalid("the duration must be > 0"));
            }
            if let Integrator::Rk4 { step_s } = s.simulation.integrator {
                FixedStep::new(0.0, step_s, value).map_err(|source| FieldPathError::Step {
                    path: p.clone(),
                    value,
                    step_s,
                    source,
                })?;
            }
            out.simulation.duration_s = value;
            out.wind = out
                .wind
                .covering(value)
                .map_err(|e| invalid(&format!("turbulence: {e}")))?;
            // Keep the analysis window inside the run.
            let (w0, w1) = out.vehicle.analysis.window_s;
            if w1 > value {
                out.vehicle.analysis.window_s = if w0 < value {
                    (w0, value)
                } else {
                    (0.0, value)
                };
            }
        }
        Field::Wind(i) => {
            // The steady part; gusts, turbulence and an altitude table superpose on it.
            let mut v = s.wind.steady_ned_mps();
            v[*i] = value;
            out.wind = s.wind.with_steady(v);
        }
        Field::Aero {
            coefficient,
            variable,
            unit,
        } => {
            // The aircraft file's term: every model run (the common-practice legacy set
            // included) derives its data from it.
            out.vehicle.aircraft.aero.set_constant(
                *coefficient,
                *variable,
                value * unit.to_si_factor(),
                "scenario",
                format!("sweep {p} = {value}"),
            );
        }
        Field::Mass => {
            out.vehicle.aircraft.mass =
                MassProperties::new(value, *s.vehicle.aircraft.mass.components())
                    .map_err(|e| invalid(&e.to_string()))?;
        }
        Field::Span => {
            if value <= 0.0 {
                return Err(invalid("the span must be > 0"));
            }
            out.vehicle.aircraft.geometry.span_m = value;
        }
    }
    Ok(out)
}
