//! The record of derived signals: filled once per equations-of-motion evaluation and read by
//! sinks, controllers and linearisation. Readers never recompute what is here.

use nalgebra::Vector3;

use crate::airdata::AirData;
use crate::attitude::EulerAngles;
use crate::earth::Navigation;
use crate::wind::WindSample;

/// What an evaluation is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Evaluation {
    /// An intermediate integrator stage (RK4's k2–k4, Dormand–Prince's stages): only the state
    /// derivative and the model's own detail are computed; nobody reads the rest of the record.
    Intermediate,
    /// The evaluation at a grid point (RK4's k1): the record is filled (observers and stop
    /// events read it), output-only fields (Euler angles) excepted.
    Stage,
    /// A sampled point: the record is complete, Euler angles included.
    Sample,
}

/// Derived signals of one evaluation. `D` is the load model's own detail (coefficients and
/// their parts, controls applied).
#[derive(Debug, Clone, PartialEq)]
pub struct Record<D> {
    pub time_s: f64,
    pub navigation: Navigation,
    /// Euler angles of the body relative to local NED; filled on [`Evaluation::Sample`] (and on
    /// every evaluation when a controller needs them).
    pub euler: EulerAngles,
    pub air: AirData,
    pub alpha_dot_rps: f64,
    pub beta_dot_rps: f64,
    /// Body rates relative to the air mass (what the aerodynamics sees), body axes.
    pub omega_air_body_rps: Vector3<f64>,
    /// Angular velocity of the wind axes, body components.
    pub omega_wind_body_rps: Vector3<f64>,
    /// Angular velocity of the wind axes in wind-axis components: (p_w, q_w, r_w).
    pub omega_wind_wind_rps: Vector3<f64>,
    /// Total non-gravitational force and moment about the CG, body axes.
    pub force_body_n: Vector3<f64>,
    pub moment_body_nm: Vector3<f64>,
    /// Specific force over standard gravity, body axes (n_z < 0 in level flight, so the usual
    /// "load factor" is −n_z).
    pub load_factor_body: Vector3<f64>,
    /// The wind at the vehicle: mean + gusts + turbulence, their rates and sensed rotation.
    pub wind: WindSample,
    pub detail: D,
}

impl<D: Default> Default for Record<D> {
    fn default() -> Self {
        Record {
            time_s: 0.0,
            navigation: Navigation {
                body_from_ned: nalgebra::Matrix3::identity(),
                position_ned_m: Vector3::zeros(),
                altitude_m: 0.0,
                latitude_rad: 0.0,
                longitude_rad: 0.0,
                velocity_ned_mps: Vector3::zeros(),
                velocity_earth_body_mps: Vector3::zeros(),
                omega_body_wrt_earth_rps: Vector3::zeros(),
                omega_body_wrt_ned_rps: Vector3::zeros(),
                omega_body_wrt_inertial_rps: Vector3::zeros(),
                gravity_body_mps2: Vector3::zeros(),
                gravity_magnitude_mps2: 0.0,
            },
            euler: EulerAngles::default(),
            air: AirData::default(),
            alpha_dot_rps: 0.0,
            beta_dot_rps: 0.0,
            omega_air_body_rps: Vector3::zeros(),
            omega_wind_body_rps: Vector3::zeros(),
            omega_wind_wind_rps: Vector3::zeros(),
            force_body_n: Vector3::zeros(),
            moment_body_nm: Vector3::zeros(),
            load_factor_body: Vector3::zeros(),
            wind: WindSample::CALM,
            detail: D::default(),
        }
    }
}
