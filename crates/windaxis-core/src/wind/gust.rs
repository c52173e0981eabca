//! Discrete "1 − cos" gusts (MIL-F-8785C §3.7.5, MIL-HDBK-1797 §4.9.3.2, appendix A).
//!
//! The gust velocity is a function of a distance x into the gust, either
//! - `Full`: v = (A/2)(1 − cos(2π x/L)) for 0 ≤ x ≤ L, 0 elsewhere (rises and returns to calm), or
//! - `Ramp`: v = (A/2)(1 − cos(π x/L)) for 0 ≤ x ≤ L, A beyond (the specification's form: it
//!   rises over the gust length and holds; two ramps of opposite sign make a full gust).
//!
//! x is either the distance flown at a nominal airspeed since a start time (the whole air mass
//! changes at once: a function of time only), or the distance along a horizontal track from a
//! gust front (a frozen spatial field: it has a spatial gradient, so the airframe also senses
//! its rotation, e.g. q_g = −∂w/∂x for a vertical gust; docs/wind-and-turbulence.md).

use nalgebra::{Matrix3, Vector3};

/// The profile of a gust along its distance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GustShape {
    Full,
    Ramp,
}

/// Where the distance into the gust is measured from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GustStart {
    /// x = V (t − start_s): the gust sweeps over the aircraft at `airspeed_mps` from `start_s`.
    Time { start_s: f64, airspeed_mps: f64 },
    /// x = track · p − distance_m: a front perpendicular to the horizontal unit vector `track_ned`
    /// at `distance_m` along it from the flat-Earth origin's vertical.
    Position {
        track_ned: Vector3<f64>,
        distance_m: f64,
    },
}

/// One 1 − cos gust.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscreteGust {
    /// Peak gust speed A, m/s (either sign: the velocity is A·direction).
    pub amplitude_mps: f64,
    /// Gust length L, m (> 0).
    pub length_m: f64,
    /// Unit vector, NED: the direction the gust air moves towards for A > 0.
    pub direction_ned: Vector3<f64>,
    pub shape: GustShape,
    pub start: GustStart,
}

impl DiscreteGust {
    /// Gust speed and its derivative with respect to x at distance `x` into the gust.
    #[inline]
    pub fn profile(&self, x: f64) -> (f64, f64) {
        let (a, l) = (self.amplitude_mps, self.length_m);
        if x <= 0.0 {
            return (0.0, 0.0);
        }
        match self.shape {
            GustShape::Full if x < l => {
                let k = std::f64::consts::TAU / l;
                let (sin, cos) = (k * x).sin_cos();
                (0.5 * a * (1.0 - cos), 0.5 * a * k * sin)
            }
            GustShape::Full => (0.0, 0.0),
            GustShape::Ramp if x < l => {
                let k = std::f64::consts::PI / l;
                let (sin, cos) = (k * x).sin_cos();
                (0.5 * a * (1.0 - cos), 0.5 * a * k * sin)
            }
            GustShape::Ramp => (a, 0.0),
        }
    }

    /// Velocity (NED), its time rate at a fixed point and its spatial gradient at (t, p).
    #[inline]
    pub fn at(
        &self,
        time_s: f64,
        position_ned_m: &Vector3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>, Matrix3<f64>) {
        match self.start {
            GustStart::Time {
                start_s,
                airspeed_mps,
            } => {
                let (v, dv_dx) = self.profile(airspeed_mps * (time_s - start_s));
                (
                    self.direction_ned * v,
                    self.direction_ned * (dv_dx * airspeed_mps),
                    Matrix3::zeros(),
                )
            }
            GustStart::Position {
                track_ned,
                distance_m,
            } => {
                let (v, dv_dx) = self.profile(track_ned.dot(position_ned_m) - distance_m);
                (
                    self.direction_ned * v,
                    Vector3::zeros(),
                    self.direction_ned * (track_ned * dv_dx).transpose(),
                )
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gust(shape: GustShape) -> DiscreteGust {
        DiscreteGust {
            amplitude_mps: 4.0,
            length_m: 100.0,
            direction_ned: Vector3::new(0.0, 0.0, -1.0),
            shape,
            start: GustStart::Time {
                start_s: 1.0,
                airspeed_mps: 50.0,
            },
        }
    }

    #[test]
    fn one_minus_cosine_values() {
        let g = gust(GustShape::Full);
        // Peak A at x = L/2 (t = 1 + 1 s), zero at both ends, slope A π/L at x = L/4.
        let (v, _, _) = g.at(2.0, &Vector3::zeros());
        assert!((v.z + 4.0).abs() < 1e-12);
        assert_eq!(g.at(1.0, &Vector3::zeros()).0, Vector3::zeros());
        assert_eq!(g.at(3.0, &Vector3::zeros()).0, Vector3::zeros());
        let (_, slope) = g.profile(25.0);
        assert!((slope - 4.0 * std::f64::consts::PI / 100.0).abs() < 1e-12);
        let r = gust(GustShape::Ramp);
        assert!((r.profile(50.0).0 - 2.0).abs() < 1e-12);
        assert_eq!(r.profile(150.0), (4.0, 0.0));
    }

    #[test]
    fn time_rate_is_the_derivative_of_the_velocity() {
        let g = gust(GustShape::Full);
        let t = 1.37;
        let h = 1e-6;
        let fd = (g.at(t + h, &Vector3::zeros()).0 - g.at(t - h, &Vector3::zeros()).0) / (2.0 * h);
        let (_, rate, _) = g.at(t, &Vector3::zeros());
        assert!((fd - rate).norm() < 1e-6);
    }

    #[test]
    fn a_position_gust_has_the_gradient_of_its_field() {
        let g = DiscreteGust {
            start: GustStart::Position {
                track_ned: Vector3::new(0.6, 0.8, 0.0),
                distance_m: 30.0,
            },
            ..gust(GustShape::Full)
        };
        let p = Vector3::new(40.0, 30.0, -200.0);
        let (_, rate, grad) = g.at(0.0, &p);
        assert_eq!(rate, Vector3::zeros());
        for j in 0..3 {
            let mut dp = Vector3::zeros();
            dp[j] = 1e-5;
            let fd = (g.at(0.0, &(p + dp)).0 - g.at(0.0, &(p - dp)).0) / 2e-5;
            assert!((fd - grad.column(j)).norm() < 1e-8, "column {j}");
        }
    }
}
