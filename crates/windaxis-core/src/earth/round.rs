//! Round Earth models: a sphere or an ellipsoid of revolution, rotating or not, with point-mass
//! or J2 gravitation. Integrated in inertial (ECI) coordinates.
//!
//! Slots: ECI position, ECI inertial velocity, quaternion body→ECI, body rates relative to
//! inertial space. The ECI frame coincides with the Earth-fixed (ECEF) frame at simulation time
//! 0 and the Earth turns about the common z axis at `rotation_rate_rps`. Altitude, latitude and
//! longitude are geodetic; NED is the local geodetic north-east-down frame.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

use super::geodetic::{Ellipsoid, Geodetic, ned_from_ecef};
use super::{EarthModel, Navigation, TranslationalRates};
use crate::attitude::{EulerAngles, body_to_reference, quaternion_from_euler};
use crate::state::RigidBodyState;

/// WGS-84 constants as used by the NESC check cases (NASA/TM-2015-218675; ../shared/nesc/README).
pub const WGS84_EQUATORIAL_RADIUS_M: f64 = 6_378_137.0;
pub const WGS84_INVERSE_FLATTENING: f64 = 298.257_223_563;
pub const WGS84_GM_M3PS2: f64 = 3.986_004_418e14;
pub const WGS84_J2: f64 = 1.082_629_82e-3;
pub const WGS84_ROTATION_RATE_RPS: f64 = 7.292_115e-5;

/// Which frame given body rates are relative to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RatesRelativeTo {
    Earth,
    Inertial,
    /// The local NED frame (which turns relative to the Earth as the vehicle moves over it:
    /// the transport rate). Zero rates relative to NED is steady wings-level flight.
    Ned,
}

/// A sphere or ellipsoid, rotating or not, with J2 gravitation (J2 = 0: point mass).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoundEarth {
    pub ellipsoid: Ellipsoid,
    /// GM, m³/s².
    pub gravitational_parameter_m3ps2: f64,
    /// Second zonal harmonic (with the equatorial radius as reference radius).
    pub j2: f64,
    /// Earth rotation rate about the polar axis, rad/s (0: non-rotating).
    pub rotation_rate_rps: f64,
    /// Where [`Navigation::position_ned_m`] is measured from: the ECEF displacement from this
    /// point in its NED axes (what a viewer's local frame shows); `None`: left zero.
    pub local_origin: Option<LocalFrame>,
}

/// A local NED frame at a point: ECEF → NED there, and the point's ECEF position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFrame {
    pub ned_from_ecef: Matrix3<f64>,
    pub origin_ecef_m: Vector3<f64>,
}

impl RoundEarth {
    /// The WGS-84 rotating ellipsoid with J2 gravitation.
    pub const WGS84: RoundEarth = RoundEarth {
        ellipsoid: Ellipsoid {
            equatorial_radius_m: WGS84_EQUATORIAL_RADIUS_M,
            flattening: 1.0 / WGS84_INVERSE_FLATTENING,
        },
        gravitational_parameter_m3ps2: WGS84_GM_M3PS2,
        j2: WGS84_J2,
        rotation_rate_rps: WGS84_ROTATION_RATE_RPS,
        local_origin: None,
    };

    /// A sphere with inverse-square gravitation, turning at `rotation_rate_rps` (0 allowed).
    pub fn sphere(
        radius_m: f64,
        gravitational_parameter_m3ps2: f64,
        rotation_rate_rps: f64,
    ) -> Self {
        RoundEarth {
            ellipsoid: Ellipsoid {
                equatorial_radius_m: radius_m,
                flattening: 0.0,
            },
            gravitational_parameter_m3ps2,
            j2: 0.0,
            rotation_rate_rps,
            local_origin: None,
        }
    }

    /// This Earth with [`Navigation::position_ned_m`] measured from `point` (its NED axes).
    pub fn with_local_origin(self, point: &Geodetic) -> Self {
        RoundEarth {
            local_origin: Some(LocalFrame {
                ned_from_ecef: ned_from_ecef(point.latitude_rad, point.longitude_rad),
                origin_ecef_m: self.ellipsoid.ecef_from_geodetic(point),
            }),
            ..self
        }
    }

    /// C_ei: ECI components → ECEF components at time t.
    #[inline]
    pub fn ecef_from_eci(&self, time_s: f64) -> Matrix3<f64> {
        let (s, c) = (self.rotation_rate_rps * time_s).sin_cos();
        Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0)
    }

    /// Earth's angular velocity relative to inertial space, ECI (= ECEF) components.
    #[inline]
    pub fn earth_rate(&self) -> Vector3<f64> {
        Vector3::new(0.0, 0.0, self.rotation_rate_rps)
    }

    /// Gravitational acceleration (no centrifugal term) at a position, in the same components
    /// (ECI or ECEF: the field is symmetric about z).
    #[inline]
    pub fn gravitation(&self, r: &Vector3<f64>) -> Vector3<f64> {
        let r2 = r.norm_squared();
        let rn = r2.sqrt();
        let mu_r3 = self.gravitational_parameter_m3ps2 / (r2 * rn);
        let a = self.ellipsoid.equatorial_radius_m;
        let k = 1.5 * self.j2 * a * a / r2;
        let z2 = 5.0 * r.z * r.z / r2;
        let horizontal = -mu_r3 * (1.0 + k * (1.0 - z2));
        Vector3::new(
            horizontal * r.x,
            horizontal * r.y,
            -mu_r3 * (1.0 + k * (3.0 - z2)) * r.z,
        )
    }

    /// Rigid-body slots for a geodetic position at time t: velocity relative to the Earth in
    /// local NED, attitude relative to local NED, body rates relative to `rates_relative_to`.
    pub fn initial_state(
        &self,
        time_s: f64,
        position: &Geodetic,
        velocity_ned_mps: &Vector3<f64>,
        euler: &EulerAngles,
        body_rates_rps: &Vector3<f64>,
        rates_relative_to: RatesRelativeTo,
    ) -> RigidBodyState {
        let eci_from_ecef = self.ecef_from_eci(time_s).transpose();
        let r_i = eci_from_ecef * self.ellipsoid.ecef_from_geodetic(position);
        let eci_from_ned = eci_from_ecef
            * ned_from_ecef(position.latitude_rad, position.longitude_rad).transpose();
        let v_i = eci_from_ned * velocity_ned_mps + self.earth_rate().cross(&r_i);
        let eci_from_body =
            eci_from_ned * quaternion_from_euler(euler).to_rotation_matrix().matrix();
        let attitude =
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(eci_from_body));
        let body_from_eci = eci_from_body.transpose();
        let omega = match rates_relative_to {
            RatesRelativeTo::Inertial => *body_rates_rps,
            RatesRelativeTo::Earth => body_rates_rps + body_from_eci * self.earth_rate(),
            RatesRelativeTo::Ned => {
                body_rates_rps
                    + body_from_eci
                        * (self.earth_rate()
                            + eci_from_ned * self.transport_rate(position, velocity_ned_mps))
            }
        };
        RigidBodyState {
            position_m: r_i,
            velocity_mps: v_i,
            attitude: *attitude.quaternion(),
            angular_rate_rps: omega,
        }
    }

    /// Angular velocity of local NED relative to the Earth, NED components, at a geodetic
    /// position moving with `velocity_ned_mps` relative to the Earth. Its third component
    /// carries tan φ and is undefined at a pole, where heading is; there it is taken as zero.
    #[inline]
    pub fn transport_rate(
        &self,
        position: &Geodetic,
        velocity_ned_mps: &Vector3<f64>,
    ) -> Vector3<f64> {
        let (sin_lat, cos_lat) = position.latitude_rad.sin_cos();
        let east_radius = self.ellipsoid.prime_vertical_radius_m(sin_lat) + position.altitude_m;
        let north_radius = self.ellipsoid.meridian_radius_m(sin_lat) + position.altitude_m;
        let longitude_term = velocity_ned_mps.y / east_radius;
        Vector3::new(
            longitude_term,
            -velocity_ned_mps.x / north_radius,
            if cos_lat.abs() > 1e-12 {
                -longitude_term * sin_lat / cos_lat
            } else {
                0.0
            },
        )
    }

    /// ECEF position of a state at time t.
    #[inline]
    pub fn ecef_position(&self, time_s: f64, rigid: &RigidBodyState) -> Vector3<f64> {
        self.ecef_from_eci(time_s) * rigid.position_m
    }
}

impl EarthModel for RoundEarth {
    #[inline]
    fn navigation(&self, time_s: f64, rigid: &RigidBodyState) -> Navigation {
        let body_from_eci = body_to_reference(&rigid.attitude).transpose();
        let ecef_from_eci = self.ecef_from_eci(time_s);
        let ecef_m = ecef_from_eci * rigid.position_m;
        let geo = self.ellipsoid.geodetic_from_ecef(&ecef_m);
        let ned_from_eci = ned_from_ecef(geo.latitude_rad, geo.longitude_rad) * ecef_from_eci;
        let body_from_ned = body_from_eci * ned_from_eci.transpose();
        let earth_rate = self.earth_rate();
        let velocity_rel_eci = rigid.velocity_mps - earth_rate.cross(&rigid.position_m);
        let velocity_ned_mps = ned_from_eci * velocity_rel_eci;
        let omega_body_wrt_earth_rps = rigid.angular_rate_rps - body_from_eci * earth_rate;
        let transport = self.transport_rate(&geo, &velocity_ned_mps);
        let gravity = self.gravitation(&rigid.position_m);
        Navigation {
            body_from_ned,
            position_ned_m: self.local_origin.map_or_else(Vector3::zeros, |o| {
                o.ned_from_ecef * (ecef_m - o.origin_ecef_m)
            }),
            altitude_m: geo.altitude_m,
            latitude_rad: geo.latitude_rad,
            longitude_rad: geo.longitude_rad,
            velocity_ned_mps,
            velocity_earth_body_mps: body_from_eci * velocity_rel_eci,
            omega_body_wrt_earth_rps,
            omega_body_wrt_ned_rps: omega_body_wrt_earth_rps - body_from_ned * transport,
            omega_body_wrt_inertial_rps: rigid.angular_rate_rps,
            gravity_body_mps2: body_from_eci * gravity,
            gravity_magnitude_mps2: gravity.norm(),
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
            position: rigid.velocity_mps,
            velocity: body_to_reference(&rigid.attitude)
                * (specific_force_body_mps2 + nav.gravity_body_mps2),
        }
    }

    #[inline]
    fn earth_relative_acceleration_bias(
        &self,
        rigid: &RigidBodyState,
        nav: &Navigation,
    ) -> Vector3<f64> {
        // v_rel,b = C_bi (v_i − ω_ie × r_i); differentiating in the body frame:
        // d/dt v_rel,b = f + C_bi g_i − C_bi (ω_ie × v_i) − ω_b/i × v_rel,b.
        let body_from_eci = body_to_reference(&rigid.attitude).transpose();
        let earth_rate_body = body_from_eci * self.earth_rate();
        nav.gravity_body_mps2
            - earth_rate_body.cross(&(body_from_eci * rigid.velocity_mps))
            - rigid.angular_rate_rps.cross(&nav.velocity_earth_body_mps)
    }
}
