//! Geodetic coordinates on an ellipsoid of revolution (a sphere is the case f = 0).
//!
//! ECEF → geodetic uses Vermeille's closed form (J. Geodesy 78, 2004, "Direct transformation
//! from geocentric coordinates to geodetic coordinates"): exact, no iteration, valid at the poles
//! (x = y = 0) and for any longitude; it fails only within ~43 km of the Earth's centre
//! (where r < e² a), far outside any flight.

use nalgebra::{Matrix3, Vector3};

/// An ellipsoid of revolution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ellipsoid {
    /// Equatorial radius a, m.
    pub equatorial_radius_m: f64,
    /// Flattening f = (a − b)/a (0 for a sphere).
    pub flattening: f64,
}

/// Geodetic latitude, longitude (rad) and height above the ellipsoid (m).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Geodetic {
    pub latitude_rad: f64,
    pub longitude_rad: f64,
    pub altitude_m: f64,
}

impl Ellipsoid {
    /// First eccentricity squared, e² = f (2 − f).
    #[inline]
    pub fn eccentricity_squared(&self) -> f64 {
        self.flattening * (2.0 - self.flattening)
    }

    /// Prime-vertical radius of curvature N(φ) from sin φ.
    #[inline]
    pub fn prime_vertical_radius_m(&self, sin_latitude: f64) -> f64 {
        self.equatorial_radius_m
            / (1.0 - self.eccentricity_squared() * sin_latitude * sin_latitude).sqrt()
    }

    /// Meridian radius of curvature M(φ) from sin φ.
    #[inline]
    pub fn meridian_radius_m(&self, sin_latitude: f64) -> f64 {
        let e2 = self.eccentricity_squared();
        let d = 1.0 - e2 * sin_latitude * sin_latitude;
        self.equatorial_radius_m * (1.0 - e2) / (d * d.sqrt())
    }

    /// Earth-fixed (ECEF) position of a geodetic point.
    pub fn ecef_from_geodetic(&self, g: &Geodetic) -> Vector3<f64> {
        let (sin_lat, cos_lat) = g.latitude_rad.sin_cos();
        let (sin_lon, cos_lon) = g.longitude_rad.sin_cos();
        let n = self.prime_vertical_radius_m(sin_lat);
        let horizontal = (n + g.altitude_m) * cos_lat;
        Vector3::new(
            horizontal * cos_lon,
            horizontal * sin_lon,
            (n * (1.0 - self.eccentricity_squared()) + g.altitude_m) * sin_lat,
        )
    }

    /// Geodetic coordinates of an ECEF position (Vermeille 2004, closed form).
    pub fn geodetic_from_ecef(&self, r: &Vector3<f64>) -> Geodetic {
        let a = self.equatorial_radius_m;
        let e2 = self.eccentricity_squared();
        let e4 = e2 * e2;
        let rho2 = r.x * r.x + r.y * r.y;
        let rho = rho2.sqrt();
        let p = rho2 / (a * a);
        let q = (1.0 - e2) * r.z * r.z / (a * a);
        let r6 = (p + q - e4) / 6.0;
        let s = e4 * p * q / (4.0 * r6 * r6 * r6);
        let t = (1.0 + s + (s * (2.0 + s)).sqrt()).cbrt();
        let u = r6 * (1.0 + t + 1.0 / t);
        let v = (u * u + e4 * q).sqrt();
        let w = e2 * (u + v - q) / (2.0 * v);
        let k = (u + v + w * w).sqrt() - w;
        let d = k * rho / (k + e2);
        let dz = (d * d + r.z * r.z).sqrt();
        Geodetic {
            latitude_rad: 2.0 * r.z.atan2(d + dz),
            // atan2 is exact on the date line (±π) and at the poles gives 0 for (0, 0).
            longitude_rad: r.y.atan2(r.x),
            altitude_m: (k + e2 - 1.0) / k * dz,
        }
    }
}

/// C_ne: ECEF components → local NED components at a geodetic latitude and longitude.
pub fn ned_from_ecef(latitude_rad: f64, longitude_rad: f64) -> Matrix3<f64> {
    let (sl, cl) = latitude_rad.sin_cos();
    let (so, co) = longitude_rad.sin_cos();
    Matrix3::new(
        -sl * co,
        -sl * so,
        cl, // north
        -so,
        co,
        0.0, // east
        -cl * co,
        -cl * so,
        -sl, // down
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    const WGS84: Ellipsoid = Ellipsoid {
        equatorial_radius_m: 6_378_137.0,
        flattening: 1.0 / 298.257_223_563,
    };

    /// Independent check: Bowring's iteration on the parametric latitude, run to convergence.
    fn geodetic_by_iteration(e: &Ellipsoid, r: &Vector3<f64>) -> Geodetic {
        let a = e.equatorial_radius_m;
        let f = e.flattening;
        let b = a * (1.0 - f);
        let e2 = e.eccentricity_squared();
        let ep2 = e2 / (1.0 - e2);
        let rho = (r.x * r.x + r.y * r.y).sqrt();
        let mut beta = r.z.atan2((1.0 - f) * rho);
        let mut lat = 0.0;
        for _ in 0..50 {
            let (sb, cb) = beta.sin_cos();
            lat = (r.z + ep2 * b * sb * sb * sb).atan2(rho - e2 * a * cb * cb * cb);
            let next = ((1.0 - f) * lat.sin()).atan2(lat.cos());
            if (next - beta).abs() < 1e-16 {
                break;
            }
            beta = next;
        }
        let (sl, cl) = lat.sin_cos();
        Geodetic {
            latitude_rad: lat,
            longitude_rad: r.y.atan2(r.x),
            altitude_m: rho * cl + r.z * sl - a * (1.0 - e2 * sl * sl).sqrt(),
        }
    }

    #[test]
    fn round_trip_everywhere_including_poles_and_date_line() {
        let lats = [
            -90.0,
            -89.999_999,
            -45.0,
            0.0,
            1e-9,
            36.019_166_67,
            89.9,
            90.0,
        ];
        let lons = [
            -180.0,
            -179.999_999,
            -75.674_444,
            0.0,
            90.0,
            179.999_999,
            180.0,
        ];
        let alts = [-10_000.0, 0.0, 3_052.0, 9_144.0, 100_000.0, 1_000_000.0];
        for &lat in &lats {
            for &lon in &lons {
                for &h in &alts {
                    let g = Geodetic {
                        latitude_rad: f64::to_radians(lat),
                        longitude_rad: f64::to_radians(lon),
                        altitude_m: h,
                    };
                    let r = WGS84.ecef_from_geodetic(&g);
                    let back = WGS84.geodetic_from_ecef(&r);
                    let again = WGS84.ecef_from_geodetic(&back);
                    // Position closes to a micrometre (double rounding at 6.4e6 m is ~1e-9 m).
                    assert!(
                        (again - r).norm() < 1e-6,
                        "{lat} {lon} {h}: {}",
                        (again - r).norm()
                    );
                    assert!((back.altitude_m - h).abs() < 1e-6, "{lat} {lon} {h}");
                    assert!((back.latitude_rad - g.latitude_rad).abs() < 1e-13);
                    let iterated = geodetic_by_iteration(&WGS84, &r);
                    assert!((iterated.latitude_rad - back.latitude_rad).abs() < 1e-13);
                    assert!((iterated.altitude_m - back.altitude_m).abs() < 1e-6);
                }
            }
        }
    }

    #[test]
    fn sphere_gives_geocentric_latitude_and_radius_minus_r() {
        let sphere = Ellipsoid {
            equatorial_radius_m: 6_371_000.0,
            flattening: 0.0,
        };
        let r = Vector3::new(3.0e6, 4.0e6, 5.0e6);
        let g = sphere.geodetic_from_ecef(&r);
        assert!((g.altitude_m - (r.norm() - 6_371_000.0)).abs() < 1e-7);
        assert!((g.latitude_rad - (5.0f64).atan2(5.0)).abs() < 1e-15);
        assert!((g.longitude_rad - (4.0f64).atan2(3.0)).abs() < 1e-15);
    }

    #[test]
    fn ned_axes_point_where_they_should() {
        // At lat 0, lon 0: north = +z_ecef, east = +y_ecef, down = −x_ecef.
        let c = ned_from_ecef(0.0, 0.0);
        assert_eq!(c * Vector3::z(), Vector3::new(1.0, 0.0, 0.0));
        assert_eq!(c * Vector3::y(), Vector3::new(0.0, 1.0, 0.0));
        assert_eq!(c * Vector3::x(), Vector3::new(0.0, 0.0, -1.0));
        // Orthonormal anywhere.
        let c = ned_from_ecef(0.7, -2.1);
        assert!((c * c.transpose() - Matrix3::identity()).norm() < 1e-15);
    }
}
