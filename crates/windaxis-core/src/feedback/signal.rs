//! The derived signals a controller reads, from one evaluation's [`FlightCondition`] (and, for
//! the load factor, its loads). SI: rad, rad/s, m/s, m, Pa.

use nalgebra::Vector3;

use crate::attitude::EulerAngles;
use crate::vehicle::FlightCondition;

/// A signal a controller may read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Signal {
    Airspeed,
    Alpha,
    Beta,
    Mach,
    DynamicPressure,
    Altitude,
    /// Body rates relative to the air mass, body axes (ω_air).
    P,
    Q,
    R,
    /// Angular velocity of the wind axes in wind-axis components (p_w, q_w, r_w).
    PW,
    QW,
    RW,
    /// r − r_w in body z components (= β̇ cos α): what the body does relative to the wind axes.
    RMinusRW,
    /// 3-2-1 Euler angles of the body relative to local NED.
    Roll,
    Pitch,
    Yaw,
    AlphaDot,
    BetaDot,
    /// −n_z: specific force along −z_b over standard gravity (1 in level flight).
    LoadFactor,
}

impl Signal {
    /// Whether the value depends on the current state derivatives: α̇ and β̇ (so ω_w and
    /// r − r_w too) come out of the α̇/β̇ solve, the load factor out of the loads. Fed straight
    /// back to a surface, such a signal closes an algebraic loop with that solve.
    pub fn depends_on_derivatives(self) -> bool {
        matches!(
            self,
            Signal::AlphaDot
                | Signal::BetaDot
                | Signal::PW
                | Signal::QW
                | Signal::RW
                | Signal::RMinusRW
                | Signal::LoadFactor
        )
    }

    /// Whether the value needs the Euler angles.
    pub fn needs_euler(self) -> bool {
        matches!(self, Signal::Roll | Signal::Pitch | Signal::Yaw)
    }

    /// Whether the value needs the angles α or β themselves (their sines and cosines are always
    /// there).
    pub fn needs_air_angles(self) -> bool {
        matches!(self, Signal::Alpha | Signal::Beta)
    }

    /// The value at `source`; `euler` must be the source's Euler angles when
    /// [`Signal::needs_euler`].
    #[inline]
    pub fn value(self, source: &SignalSource<'_>, euler: &EulerAngles) -> f64 {
        let f = source.flight;
        let wind_axes = || f.air.body_to_wind() * f.omega_wind_body_rps;
        match self {
            Signal::Airspeed => f.air.airspeed_mps,
            Signal::Alpha => f.air.alpha_rad,
            Signal::Beta => f.air.beta_rad,
            Signal::Mach => f.air.mach,
            Signal::DynamicPressure => f.air.dynamic_pressure_pa,
            Signal::Altitude => f.navigation.altitude_m,
            Signal::P => f.omega_air_body_rps.x,
            Signal::Q => f.omega_air_body_rps.y,
            Signal::R => f.omega_air_body_rps.z,
            Signal::PW => wind_axes().x,
            Signal::QW => wind_axes().y,
            Signal::RW => wind_axes().z,
            Signal::RMinusRW => f.omega_air_body_rps.z - f.omega_wind_body_rps.z,
            Signal::Roll => euler.roll_rad,
            Signal::Pitch => euler.pitch_rad,
            Signal::Yaw => euler.yaw_rad,
            Signal::AlphaDot => f.alpha_dot_rps,
            Signal::BetaDot => f.beta_dot_rps,
            Signal::LoadFactor => -source.load_factor_body.z,
        }
    }
}

/// Where a controller reads its signals at one evaluation.
#[derive(Debug, Clone, Copy)]
pub struct SignalSource<'a> {
    pub flight: &'a FlightCondition<'a>,
    /// Specific force over standard gravity, body axes. Zero while the loads are still being
    /// solved (the provisional evaluation before the α̇/β̇ solve, see
    /// [`crate::feedback::Controlled`]); the final evaluation has the solved value.
    pub load_factor_body: Vector3<f64>,
}
