//! Wind: the velocity of the air mass relative to the Earth, NED components, and the rotation
//! of the air mass the airframe senses. Conventions: docs/wind-and-turbulence.md.
//!
//! A [`WindField`] is calm, steady, or [`LayeredWind`]: a mean wind (steady or tabulated
//! against altitude) plus discrete gusts plus continuous turbulence, superposed.

mod altitude_table;
mod gust;
pub mod intensity;
pub mod turbulence;

use nalgebra::{Matrix3, Vector3};

pub use altitude_table::{AltitudeTable, AltitudeTableError};
pub use gust::{DiscreteGust, GustShape, GustStart};
pub use turbulence::{Turbulence, TurbulenceError, TurbulenceModel, TurbulenceSpec};

/// The air mass's velocity and its rates of change at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindSample {
    /// Wind velocity, NED, m/s (the direction the air moves *towards*).
    pub velocity_ned_mps: Vector3<f64>,
    /// ∂w/∂t at a fixed point, NED, m/s².
    pub time_rate_ned_mps2: Vector3<f64>,
    /// ∂w/∂x_ned (row i = component, column j = NED direction), 1/s. An altitude table gives
    /// column 2 (∂w/∂z_down = −∂w/∂h).
    pub gradient_ned_per_s: Matrix3<f64>,
    /// The turbulence's rotational components (p_g, q_g, r_g rotated to NED), rad/s: the part of
    /// the sensed air-mass rotation that is not a spatial gradient of this sample.
    pub rotation_ned_rps: Vector3<f64>,
    /// The part of `velocity_ned_mps` from gusts and turbulence (the rest is the mean wind).
    pub gust_velocity_ned_mps: Vector3<f64>,
    /// ∂/∂t of `gust_velocity_ned_mps` at a fixed point, m/s².
    pub gust_time_rate_ned_mps2: Vector3<f64>,
}

impl WindSample {
    pub const CALM: WindSample = WindSample {
        velocity_ned_mps: Vector3::new(0.0, 0.0, 0.0),
        time_rate_ned_mps2: Vector3::new(0.0, 0.0, 0.0),
        gradient_ned_per_s: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        rotation_ned_rps: Vector3::new(0.0, 0.0, 0.0),
        gust_velocity_ned_mps: Vector3::new(0.0, 0.0, 0.0),
        gust_time_rate_ned_mps2: Vector3::new(0.0, 0.0, 0.0),
    };

    /// dw/dt along a path moving with `velocity_ned_mps`: ∂w/∂t + (∂w/∂x) ṗ.
    #[inline]
    pub fn rate_along_path(&self, velocity_ned_mps: &Vector3<f64>) -> Vector3<f64> {
        self.time_rate_ned_mps2 + self.gradient_ned_per_s * velocity_ned_mps
    }

    /// ω_g, body axes: the air-mass rotation the airframe senses, so that ω_air = ω_b − ω_g.
    ///
    /// The turbulence's (p_g, q_g, r_g) plus the same lifting-surface reading of the spatial
    /// gradient G_b = C_bn G C_nb (MIL-F-8785C's definitions p_g = ∂w/∂y, q_g = −∂w/∂x,
    /// r_g = ∂v/∂x in body axes, signs for ω_air = ω_b − ω_g): a wing sees the variation of the
    /// flow normal to it along its span, a tail the variation along the fuselage. Not ½ curl w:
    /// level flight through a horizontal wind's vertical shear (∂u/∂z only) gives ω_g = 0.
    #[inline]
    pub fn air_rotation_body_rps(&self, body_from_ned: &Matrix3<f64>) -> Vector3<f64> {
        if self.gradient_ned_per_s == Matrix3::zeros() && self.rotation_ned_rps == Vector3::zeros()
        {
            // Calm, steady and uniform winds: skip two matrix products in the hot loop.
            return Vector3::zeros();
        }
        let g = body_from_ned * self.gradient_ned_per_s * body_from_ned.transpose();
        body_from_ned * self.rotation_ned_rps + Vector3::new(g[(2, 1)], -g[(2, 0)], g[(1, 0)])
    }
}

/// A mean wind plus gusts plus turbulence, superposed.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LayeredWind {
    /// The steady part, NED, m/s.
    pub steady_ned_mps: Vector3<f64>,
    /// The horizontal wind against altitude, added to the steady part.
    pub altitude_table: Option<AltitudeTable>,
    pub gusts: Vec<DiscreteGust>,
    pub turbulence: Option<Turbulence>,
}

impl LayeredWind {
    #[inline]
    fn sample(&self, time_s: f64, position_ned_m: &Vector3<f64>, altitude_m: f64) -> WindSample {
        let mut s = WindSample {
            velocity_ned_mps: self.steady_ned_mps,
            ..WindSample::CALM
        };
        if let Some(table) = &self.altitude_table {
            let (w, dw_dh) = table.at(altitude_m);
            s.velocity_ned_mps.x += w.x;
            s.velocity_ned_mps.y += w.y;
            s.gradient_ned_per_s[(0, 2)] = -dw_dh.x;
            s.gradient_ned_per_s[(1, 2)] = -dw_dh.y;
        }
        for gust in &self.gusts {
            let (v, rate, gradient) = gust.at(time_s, position_ned_m);
            s.gust_velocity_ned_mps += v;
            s.gust_time_rate_ned_mps2 += rate;
            s.gradient_ned_per_s += gradient;
        }
        if let Some(turbulence) = &self.turbulence {
            let (v, rate, rotation) = turbulence.at(time_s);
            s.gust_velocity_ned_mps += v;
            s.gust_time_rate_ned_mps2 += rate;
            s.rotation_ned_rps = rotation;
        }
        s.velocity_ned_mps += s.gust_velocity_ned_mps;
        s.time_rate_ned_mps2 = s.gust_time_rate_ned_mps2;
        s
    }
}

/// Wind models. An enum (not a trait object) so the hot loop stays monomorphic.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum WindField {
    /// No wind.
    #[default]
    Calm,
    /// The same wind everywhere, at all times.
    Steady { velocity_ned_mps: Vector3<f64> },
    /// Mean wind (steady and/or by altitude) + gusts + turbulence.
    Layered(Box<LayeredWind>),
}

impl WindField {
    #[inline]
    pub fn sample(
        &self,
        time_s: f64,
        position_ned_m: &Vector3<f64>,
        altitude_m: f64,
    ) -> WindSample {
        match self {
            WindField::Calm => WindSample::CALM,
            WindField::Steady { velocity_ned_mps } => WindSample {
                velocity_ned_mps: *velocity_ned_mps,
                ..WindSample::CALM
            },
            WindField::Layered(layered) => layered.sample(time_s, position_ned_m, altitude_m),
        }
    }

    /// The steady part (the whole wind for `Steady`).
    pub fn steady_ned_mps(&self) -> Vector3<f64> {
        match self {
            WindField::Calm => Vector3::zeros(),
            WindField::Steady { velocity_ned_mps } => *velocity_ned_mps,
            WindField::Layered(l) => l.steady_ned_mps,
        }
    }

    /// The same field with its steady part replaced.
    pub fn with_steady(&self, velocity_ned_mps: Vector3<f64>) -> WindField {
        match self {
            WindField::Layered(l) => WindField::Layered(Box::new(LayeredWind {
                steady_ned_mps: velocity_ned_mps,
                ..(**l).clone()
            })),
            _ => WindField::Steady { velocity_ned_mps },
        }
    }

    /// The same field with its turbulence (if any) generated to cover [0, `duration_s`]. The
    /// realisation is a prefix-stable sequence: a longer run starts with the same turbulence.
    pub fn covering(&self, duration_s: f64) -> Result<WindField, TurbulenceError> {
        match self {
            WindField::Layered(l) => match &l.turbulence {
                Some(t) if t.covered_s() < duration_s => {
                    Ok(WindField::Layered(Box::new(LayeredWind {
                        turbulence: Some(Turbulence::new(*t.spec(), duration_s)?),
                        ..(**l).clone()
                    })))
                }
                _ => Ok(self.clone()),
            },
            _ => Ok(self.clone()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shear_gradient_and_sensed_rotation() {
        // North wind growing 0.02 /s with altitude: ∂w_N/∂z_down = −0.02.
        let table = AltitudeTable::new(vec![0.0, 1000.0], &[0.0, 20.0], &[0.0, 0.0]).unwrap();
        let wind = WindField::Layered(Box::new(LayeredWind {
            altitude_table: Some(table),
            ..Default::default()
        }));
        let s = wind.sample(0.0, &Vector3::zeros(), 500.0);
        assert_eq!(s.velocity_ned_mps, Vector3::new(10.0, 0.0, 0.0));
        assert_eq!(s.gradient_ned_per_s[(0, 2)], -0.02);
        // Climbing at 10 m/s: dw/dt along the path = (dw/dh) ḣ = 0.2 m/s² north.
        let along = s.rate_along_path(&Vector3::new(50.0, 0.0, -10.0));
        assert!((along - Vector3::new(0.2, 0.0, 0.0)).norm() < 1e-15);
        // Level, heading north: no sensed rotation (a horizontal-wind shear is ∂u/∂z only).
        assert_eq!(
            s.air_rotation_body_rps(&Matrix3::identity()),
            Vector3::zeros()
        );
        // Pitched up by θ the nose is higher, in more wind, whose body-z part grows along body x.
        let theta: f64 = 0.2;
        let (st, ct) = theta.sin_cos();
        // C_bn for pitch θ.
        let c_bn = Matrix3::new(ct, 0.0, -st, 0.0, 1.0, 0.0, st, 0.0, ct);
        let omega = s.air_rotation_body_rps(&c_bn);
        // G_b[2][0] = Σ C_bn[2][i] G[i][2] C_nb[2][0] = st · (−0.02) · (−st).
        assert!((omega.y - (-(st * 0.02 * st))).abs() < 1e-15);
    }
}
