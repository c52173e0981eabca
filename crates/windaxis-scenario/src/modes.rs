//! The modes of an aircraft vehicle at a trim: trim, linearise, eigen-analysis and the
//! physics.md §5 approximations (what `windaxis modes` prints and `modes --sweep` tabulates).

use std::path::{Path, PathBuf};

use windaxis_aero::model_set::ModelSet;
use windaxis_analysis::approximations::{ApproximationError, Approximations, approximations};
use windaxis_analysis::linearize::{LinearModel, linearize};
use windaxis_analysis::modes::{Mode, modes};
use windaxis_analysis::trim::{TrimPoint, TrimTarget, Turn};
use windaxis_core::error::ModelError;
use windaxis_core::wind::WindField;

use crate::Scenario;
use crate::scenario::Initial;
use crate::vehicle::{ClosedLoop, Vehicle, VehicleError};

/// Why a vehicle could not be analysed.
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    #[error(transparent)]
    Vehicle(#[from] VehicleError),
    /// The linearisation and the approximations do not include the wind-gradient terms.
    #[error("{}[wind.altitude_table]: the wind varies with altitude; `windaxis modes` linearises only in a uniform, steady wind (the wind-gradient terms −C_bn (∂w/∂h) ḣ and the sensed shear rotation are not included). Remove the altitude table (a steady [wind] is accepted) or analyse the aircraft file at the airspeed wanted.", path.as_ref().map(|p| format!("{}: ", p.display())).unwrap_or_default())]
    VaryingWind { path: Option<PathBuf> },
    #[error("linearisation: {0}")]
    Linearisation(ModelError),
    #[error("approximations: {0}")]
    Approximations(ApproximationError),
}

impl AnalysisError {
    /// Whether the input is at fault (exit 2) rather than the computation.
    pub fn is_bad_input(&self) -> bool {
        match self {
            AnalysisError::Vehicle(e) => e.is_bad_input(),
            AnalysisError::VaryingWind { .. } => true,
            AnalysisError::Linearisation(_) | AnalysisError::Approximations(_) => false,
        }
    }
}

/// A vehicle trimmed, linearised and analysed: its modes and the paper's approximations.
pub struct Analysis {
    pub name: &'static str,
    pub vehicle: Vehicle,
    pub trim: TrimPoint,
    pub linear: LinearModel,
    pub modes: Vec<Mode>,
    pub approx: Approximations,
    /// With a scenario's `[[feedback]]` law: the closed loop.
    pub closed_loop: Option<ClosedLoop>,
}

/// The trim target of a scenario: its `[initial]` trim target (turn and climb included), or
/// straight, level flight at the aircraft's reference condition for an explicit initial state.
pub fn scenario_target(s: &Scenario) -> Option<TrimTarget> {
    match &s.initial {
        Initial::Trim { target, .. } => Some(*target),
        Initial::State { .. } => {
            s.vehicle
                .aircraft
                .reference_condition
                .as_ref()
                .map(|r| TrimTarget {
                    airspeed_mps: r.airspeed_mps,
                    altitude_m: r.altitude_m,
                    flight_path_rad: 0.0,
                    heading_rad: 0.0,
                    turn: Turn::Straight,
                })
        }
    }
}

/// Refuses a wind that varies with altitude (see [`modes_wind`]), naming `path` when given.
pub fn refuse_varying_wind(vehicle: &Vehicle, path: Option<&Path>) -> Result<(), AnalysisError> {
    if let WindField::Layered(l) = &vehicle.environment.wind
        && l.altitude_table.is_some()
    {
        return Err(AnalysisError::VaryingWind {
            path: path.map(Path::to_path_buf),
        });
    }
    Ok(())
}

/// The wind `modes` linearises in: a uniform, steady wind as it is; gusts and turbulence
/// dropped (they are disturbances, not part of the trim: the mean wind is kept, and a note
/// says so); a wind that varies with altitude refused (bad input): the linearisation and the
/// approximations do not include the wind-gradient terms.
fn modes_wind(vehicle: &mut Vehicle) -> Result<Option<String>, AnalysisError> {
    refuse_varying_wind(vehicle, None)?;
    let WindField::Layered(l) = &vehicle.environment.wind else {
        return Ok(None);
    };
    if l.gusts.is_empty() && l.turbulence.is_none() {
        return Ok(None);
    }
    let steady = l.steady_ned_mps;
    vehicle.environment.wind = WindField::Steady {
        velocity_ned_mps: steady,
    };
    Ok(Some(format!(
        "gusts and turbulence are disturbances, not part of the trim: linearised in the mean wind ({:.3}, {:.3}, {:.3}) m/s NED",
        steady.x, steady.y, steady.z
    )))
}

/// Trim `vehicle` for `target`, linearise there, identify the modes and form the approximations.
pub fn analyse_at(
    vehicle: Vehicle,
    target: &TrimTarget,
    choice: ModelSet,
) -> Result<Analysis, AnalysisError> {
    let mut vehicle = vehicle;
    let wind_note = modes_wind(&mut vehicle)?;
    let trim = vehicle.trim(target)?;
    let linear = linearize(&vehicle.aircraft, &vehicle.environment, &trim)
        .map_err(AnalysisError::Linearisation)?;
    let modes = modes(&linear);
    let mut approx = approximations(&vehicle.aircraft, &vehicle.environment, &trim)
        .map_err(AnalysisError::Approximations)?;
    let wind = vehicle.environment.wind.steady_ned_mps();
    if wind != nalgebra::Vector3::zeros() {
        approx.notes.push(format!(
            "uniform wind ({:.3}, {:.3}, {:.3}) m/s NED: linearised in air-relative u, v, w, at the true airspeed; the modes and approximations are those of calm air at this airspeed",
            wind.x, wind.y, wind.z
        ));
    }
    approx.notes.extend(wind_note);
    approx.notes.extend(vehicle.round_earth_note.clone());
    let closed_loop = vehicle.closed_loop(&trim)?;
    Ok(Analysis {
        name: choice.name(),
        vehicle,
        trim,
        linear,
        modes,
        closed_loop,
        approx,
    })
}
