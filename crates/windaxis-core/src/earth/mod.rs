//! Earth models behind one interface.
//!
//! An Earth model says what the 13 rigid-body slots mean, derives the navigation quantities
//! (altitude, local-level attitude, Earth-relative velocity and rates, gravity) from them, and
//! supplies the translational equations. The rotational equations (rates relative to inertial
//! space, Euler's equation) and the quaternion kinematics are common to all models.

pub mod geodetic;
pub mod round;

use nalgebra::{Matrix3, Vector3};

pub use round::{RatesRelativeTo, RoundEarth};

use crate::attitude::{EulerAngles, body_to_reference, euler_from_matrix};
use crate::gravity::Gravity;
use crate::state::RigidBodyState;

/// Navigation quantities derived from the rigid-body states at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Navigation {
    /// C_bn: NED components → body components (local-level attitude).
    pub body_from_ned: Matrix3<f64>,
    /// Position relative to the flat-Earth origin, NED, m (round models: from their
    /// `local_origin` in its NED axes, zero without one).
    pub position_ned_m: Vector3<f64>,
    /// Height above the reference surface (flat: −z_ned; round: geodetic altitude), m.
    pub altitude_m: f64,
    /// Geodetic latitude and longitude, rad (flat Earth: 0; a map position comes from the
    /// scenario's reference point).
    pub latitude_rad: f64,
    pub longitude_rad: f64,
    /// CG velocity relative to the Earth, NED and body components, m/s.
    pub velocity_ned_mps: Vector3<f64>,
    pub velocity_earth_body_mps: Vector3<f64>,
    /// Body angular rate relative to the Earth and to the local NED frame, body axes, rad/s.
    pub omega_body_wrt_earth_rps: Vector3<f64>,
    pub omega_body_wrt_ned_rps: Vector3<f64>,
    /// Body angular rate relative to inertial space (what rate gyros measure), body axes, rad/s.
    pub omega_body_wrt_inertial_rps: Vector3<f64>,
    /// Gravity acceleration in body axes, m/s².
    pub gravity_body_mps2: Vector3<f64>,
    /// |gravitation|, m/s².
    pub gravity_magnitude_mps2: f64,
}

impl Navigation {
    /// 3-2-1 Euler angles of the body relative to local NED.
    #[inline]
    pub fn euler(&self) -> EulerAngles {
        euler_from_matrix(&self.body_from_ned.transpose())
    }
}

/// Time derivatives of position and velocity slots.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TranslationalRates {
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
}

pub trait EarthModel: Send + Sync {
    /// Navigation quantities of a state at simulation time `time_s` (a rotating Earth has
    /// turned by ω_E·t since time 0).
    fn navigation(&self, time_s: f64, rigid: &RigidBodyState) -> Navigation;

    /// Derivatives of the position and velocity slots for a specific force (non-gravitational
    /// force per unit mass) in body axes.
    fn translational_rates(
        &self,
        rigid: &RigidBodyState,
        nav: &Navigation,
        specific_force_body_mps2: &Vector3<f64>,
    ) -> TranslationalRates;

    /// b such that the body-frame derivative of the Earth-relative velocity in body components
    /// is `specific_force + b`. Needed for the exact α̇, β̇.
    fn earth_relative_acceleration_bias(
        &self,
        rigid: &RigidBodyState,
        nav: &Navigation,
    ) -> Vector3<f64>;
}

/// Flat, non-rotating Earth: NED is inertial. Slots: NED position, body-axis velocity,
/// quaternion body→NED, body rates (physics.md §2).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FlatEarth {
    pub gravity: Gravity,
}

impl EarthModel for FlatEarth {
    #[inline]
    fn navigation(&self, _time_s: f64, rigid: &RigidBodyState) -> Navigation {
        let ned_from_body = body_to_reference(&rigid.attitude);
        let body_from_ned = ned_from_body.transpose();
        let altitude_m = -rigid.position_m.z;
        let g = self.gravity.magnitude_mps2(altitude_m);
        Navigation {
            body_from_ned,
            position_ned_m: rigid.position_m,
            altitude_m,
            latitude_rad: 0.0,
            longitude_rad: 0.0,
            velocity_ned_mps: ned_from_body * rigid.velocity_mps,
            velocity_earth_body_mps: rigid.velocity_mps,
            omega_body_wrt_earth_rps: rigid.angular_rate_rps,
            omega_body_wrt_ned_rps: rigid.angular_rate_rps,
            omega_body_wrt_inertial_rps: rigid.angular_rate_rps,
            gravity_body_mps2: body_from_ned.column(2) * g,
            gravity_magnitude_mps2: g,
        }
    }

    #[inline]
    fn translational_rates(
        &self,
        rigid: &RigidBodyState,
        nav: &Navigation,
        specific_force_body_mps2: &Vector3<f64>,
    ) -> TranslationalRates {
        TranslationalRates {
            position: nav.velocity_ned_mps,
            velocity: specific_force_body_mps2 + self.earth_relative_acceleration_bias(rigid, nav),
        }
    }

    #[inline]
    fn earth_relative_acceleration_bias(
        &self,
        rigid: &RigidBodyState,
        nav: &Navigation,
    ) -> Vector3<f64> {
        // m (v̇_b + ω × v_b) = F + m g_b
        nav.gravity_body_mps2 - rigid.angular_rate_rps.cross(&rigid.velocity_mps)
    }
}

/// The Earth models a scenario can choose. An enum, so one vehicle type flies over any of them;
/// the match costs a predicted branch per evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Earth {
    Flat(FlatEarth),
    Round(RoundEarth),
}

impl EarthModel for Earth {
    #[inline]
    fn navigation(&self, time_s: f64, rigid: &RigidBodyState) -> Navigation {
        match self {
            Earth::Flat(e) => e.navigation(time_s, rigid),
            Earth::Round(e) => e.navigation(time_s, rigid),
        }
    }

    #[inline]
    fn translational_rates(
        &self,
        rigid: &RigidBodyState,
        nav: &Navigation,
        specific_force_body_mps2: &Vector3<f64>,
    ) -> TranslationalRates {
        match self {
            Earth::Flat(e) => e.translational_rates(rigid, nav, specific_force_body_mps2),
            Earth::Round(e) => e.translational_rates(rigid, nav, specific_force_body_mps2),
        }
    }

    #[inline]
    fn earth_relative_acceleration_bias(
        &self,
        rigid: &RigidBodyState,
        nav: &Navigation,
    ) -> Vector3<f64> {
        match self {
            Earth::Flat(e) => e.earth_relative_acceleration_bias(rigid, nav),
            Earth::Round(e) => e.earth_relative_acceleration_bias(rigid, nav),
        }
    }
}
