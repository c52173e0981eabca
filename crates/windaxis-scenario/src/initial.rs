//! How a run starts, for every vehicle kind: trimmed for a condition, or an explicit state, at a
//! geodetic position (latitude and longitude over a round Earth). Parsed from `[initial]` by
//! [`crate::initial_file`] (docs/scenario-format.md).

use nalgebra::{Matrix3, Vector3};
use windaxis_aero::model::Controls;
use windaxis_analysis::trim::TrimTarget;
use windaxis_core::attitude::{EulerAngles, quaternion_from_euler};
use windaxis_core::earth::geodetic::{Geodetic, ned_from_ecef};
use windaxis_core::earth::{Earth, RatesRelativeTo};
use windaxis_core::state::RigidBodyState;

/// How the initial velocity is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InitialVelocity {
    /// Relative to the Earth, local NED components.
    Ned(Vector3<f64>),
    /// Relative to the Earth, body components.
    Body(Vector3<f64>),
}

/// An explicit start state.
#[derive(Debug, Clone, PartialEq)]
pub struct StartState {
    /// Latitude and longitude (0 over the flat Earth) and altitude.
    pub position: Geodetic,
    pub velocity: InitialVelocity,
    /// Attitude relative to local NED.
    pub euler: EulerAngles,
    pub body_rates_rps: Vector3<f64>,
    pub rates_relative_to: RatesRelativeTo,
}

impl StartState {
    /// The velocity relative to the Earth in local NED axes.
    pub fn velocity_ned_mps(&self) -> Vector3<f64> {
        match self.velocity {
            InitialVelocity::Ned(v) => v,
            InitialVelocity::Body(v) => quaternion_from_euler(&self.euler) * v,
        }
    }

    /// The velocity relative to the Earth in body axes.
    pub fn velocity_body_mps(&self) -> Vector3<f64> {
        match self.velocity {
            InitialVelocity::Ned(v) => quaternion_from_euler(&self.euler).inverse() * v,
            InitialVelocity::Body(v) => v,
        }
    }
}

/// How the run starts.
#[derive(Debug, Clone, PartialEq)]
pub enum Initial {
    /// Trimmed (by each model of an aircraft file; by the adjusted variables of a DAVE-ML
    /// vehicle) for `target`, at this latitude and longitude (0 over the flat Earth).
    Trim {
        latitude_rad: f64,
        longitude_rad: f64,
        target: TrimTarget,
    },
    /// An explicit state; `controls` are an aircraft file's control positions (zero for a
    /// DAVE-ML vehicle, whose controls are its variables).
    State {
        state: StartState,
        controls: Controls,
    },
}

impl Initial {
    /// Where the run starts.
    pub fn position(&self) -> Geodetic {
        match self {
            Initial::Trim {
                latitude_rad,
                longitude_rad,
                target,
            } => Geodetic {
                latitude_rad: *latitude_rad,
                longitude_rad: *longitude_rad,
                altitude_m: target.altitude_m,
            },
            Initial::State { state, .. } => state.position,
        }
    }

    /// The trim condition, if the run starts trimmed.
    pub fn trim_target_mut(&mut self) -> Option<&mut TrimTarget> {
        match self {
            Initial::Trim { target, .. } => Some(target),
            Initial::State { .. } => None,
        }
    }

    /// The speed at the start: the airspeed of a trim, the speed relative to the Earth of an
    /// explicit state, m/s.
    pub fn speed_mps(&self) -> f64 {
        match self {
            Initial::Trim { target, .. } => target.airspeed_mps,
            Initial::State { state, .. } => state.velocity_body_mps().norm(),
        }
    }
}

/// A local NED frame at a point: ECEF → NED there, and the point's ECEF position.
pub type LocalOrigin = (Matrix3<f64>, Vector3<f64>);

/// The rigid-body state of a geodetic initial condition on any of the Earth models, and (round
/// Earth) the initial point's NED axes and ECEF position.
pub fn initial_rigid(earth: &Earth, init: &StartState) -> (RigidBodyState, Option<LocalOrigin>) {
    match earth {
        Earth::Round(round) => {
            let velocity_ned = init.velocity_ned_mps();
            let rigid = round.initial_state(
                0.0,
                &init.position,
                &velocity_ned,
                &init.euler,
                &init.body_rates_rps,
                init.rates_relative_to,
            );
            let ecef = round.ellipsoid.ecef_from_geodetic(&init.position);
            let ned = ned_from_ecef(init.position.latitude_rad, init.position.longitude_rad);
            (rigid, Some((ned, ecef)))
        }
        Earth::Flat(_) => {
            let rigid = RigidBodyState {
                position_m: Vector3::new(0.0, 0.0, -init.position.altitude_m),
                velocity_mps: init.velocity_body_mps(),
                attitude: *quaternion_from_euler(&init.euler).quaternion(),
                // On the flat Earth the Earth is the inertial frame (and NED does not turn).
                angular_rate_rps: init.body_rates_rps,
            };
            (rigid, None)
        }
    }
}
