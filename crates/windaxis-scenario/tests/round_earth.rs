//! Aircraft-file scenarios over the round Earth models (`[earth]`, `[initial] latitude_deg`):
//! trimmed over the local flat Earth at the start, placed on the round Earth, flown there.
//! Reference values: the same scenario over the flat Earth with the same gravity (the limit
//! R → ∞ without rotation, and the Coriolis acceleration 2Ω × V over WGS-84).

use std::path::Path;
use std::sync::atomic::AtomicBool;

use windaxis_aero::data::ForceAxes;
use windaxis_core::earth::round::WGS84_ROTATION_RATE_RPS;
use windaxis_core::gravity::Gravity;
use windaxis_scenario::outputs::{Output, VehicleRecord};
use windaxis_scenario::run::{Sink, SinkError, fly, local_flat_earth, prepare};
use windaxis_scenario::{Scenario, parse_scenario};

/// Every signal compared, by its user-facing name.
const SIGNALS: [&str; 16] = [
    "time_s",
    "airspeed_mps",
    "alpha_deg",
    "beta_deg",
    "p_body_dps",
    "q_body_dps",
    "r_body_dps",
    "roll_deg",
    "pitch_deg",
    "yaw_deg",
    "chi_deg",
    "gamma_deg",
    "north_m",
    "east_m",
    "altitude_m",
    "elevator_deg",
];

struct Collect {
    signals: Vec<Output>,
    rows: Vec<Vec<f64>>,
}

impl Sink for Collect {
    fn sample(&mut self, _run: usize, r: &VehicleRecord) -> Result<(), SinkError> {
        self.rows
            .push(self.signals.iter().map(|s| s.value(r)).collect());
        Ok(())
    }
}

/// The GTM T2 Dutch-roll doublet of scenarios/dutch_roll_rudder_doublet.toml (20 s, heading
/// north at 44.2 m/s, 300 m) with `earth` (TOML lines: an `[earth]` table and `[initial]` keys
/// put where they belong).
fn scenario(earth: &str, initial: &str) -> Result<Scenario, windaxis_scenario::FileError> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let text = format!(
        r#"
schema_version = 1
name = "round Earth"
aircraft = "aircraft/gtm_t2.toml"
{earth}
[initial]
airspeed_mps = 44.2
altitude_m = 300.0
{initial}
[simulation]
duration_s = 20.0
step_s = 0.005
[[inputs]]
channel = "rudder"
kind = "doublet"
start_s = 1.0
width_s = 0.5
amplitude_deg = 5.0
[output]
log_rate_hz = 20.0
"#
    );
    parse_scenario(&text, &root.join("round_earth.toml"))
}

/// The corrected model's samples of [`SIGNALS`].
fn fly_corrected(s: &Scenario) -> Vec<Vec<f64>> {
    let models = prepare(s).unwrap();
    let signals = SIGNALS
        .iter()
        .map(|n| Output::from_name(n, ForceAxes::Body).unwrap_or_else(|| panic!("{n}")))
        .collect();
    let mut sink = Collect {
        signals,
        rows: Vec::new(),
    };
    fly(
        s,
        &models,
        0,
        &mut sink,
        &AtomicBool::new(false),
        &mut |_| {},
    )
    .unwrap();
    sink.rows
}

fn column(rows: &[Vec<f64>], name: &str) -> Vec<f64> {
    let k = SIGNALS.iter().position(|n| *n == name).unwrap();
    rows.iter().map(|r| r[k]).collect()
}

fn max_abs_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn range(a: &[f64]) -> f64 {
    a.iter().cloned().fold(f64::MIN, f64::max) - a.iter().cloned().fold(f64::MAX, f64::min)
}

/// A non-rotating sphere of radius R = 10⁹ m with the standard gravity at the start is the
/// flat Earth up to the tilt of the local vertical along the path, d/R rad (d ≤ V·T = 884 m
/// flown: 8.8e-7 rad): angles and angular rates within d/R (5.1e-5 in degrees), speeds within
/// V·d/R, positions within d²/R (twice the sphere's drop below the tangent plane) of the flat
/// run. This checks the placing of the trimmed state on the round Earth (velocity, attitude and
/// rates relative to local NED), the local NED origin of north_m/east_m, the geodetic altitude
/// and the Euler angles there.
#[test]
fn a_vast_sphere_flies_as_the_flat_earth() {
    let radius_m: f64 = 1e9;
    let gm = 9.80665 * (radius_m + 300.0).powi(2);
    let sphere = scenario(
        &format!(
            "[earth]\nmodel = \"sphere\"\nradius_m = {radius_m:e}\ngravitational_parameter_m3ps2 = {gm:e}\n"
        ),
        "latitude_deg = 20.0\nlongitude_deg = 40.0",
    )
    .unwrap();
    let flat = scenario("", "").unwrap();
    let (round, flat) = (fly_corrected(&sphere), fly_corrected(&flat));
    assert_eq!(round.len(), flat.len());
    assert_eq!(round.len(), 401);
    let (speed_mps, distance_m) = (44.2, 44.2 * 20.0);
    let tilt_rad = distance_m / radius_m;
    for name in SIGNALS {
        let (r, f) = (column(&round, name), column(&flat, name));
        let bound = if name.ends_with("_deg") || name.ends_with("_dps") {
            tilt_rad.to_degrees()
        } else if name.ends_with("_mps") {
            speed_mps * tilt_rad
        } else if name.ends_with("_m") {
            distance_m * tilt_rad
        } else {
            0.0
        };
        let d = max_abs_difference(&r, &f);
        assert!(d <= bound, "{name}: differs by {d:e}, bound {bound:e}");
    }
    // The doublet's response is there: the comparison is not of two steady flights.
    assert!(range(&column(&flat, "beta_deg")) > 10.0);
}

/// Over rotating WGS-84 at 37.1° N, compared with the flat Earth whose gravity is WGS-84's
/// effective gravity at the start ([`local_flat_earth`]): the same trim to the digit (the same
/// model trimmed at the same gravity); the flight starts at the local origin; and the largest
/// new force, the Coriolis acceleration 2ΩV sin φ of the northward flight (pushing east), moves
/// the path sideways by no more than its double integral ½·2ΩV sin φ·T² over T = 20 s (the
/// aircraft, weathercock-stable, turns into it rather than drifting further: 0.58 m against
/// 0.78 m here). The transport-rate (V/R) and gravity-gradient terms are 1e-5 of g and below.
#[test]
fn over_wgs84_the_earths_rotation_pushes_a_northward_flight_east() {
    let latitude_deg: f64 = 37.1;
    let wgs84 = scenario(
        "[earth]\nmodel = \"wgs84\"\n",
        &format!("latitude_deg = {latitude_deg}\nlongitude_deg = -76.4"),
    )
    .unwrap();
    let Gravity::Constant {
        acceleration_mps2: g,
    } = local_flat_earth(&wgs84).gravity
    else {
        panic!("the local flat Earth has a constant gravity");
    };
    // Somigliana's normal gravity at 37.1° (9.79915 m/s²) less the free-air gradient
    // 3.086e-6 s⁻² × 300 m: 9.79822 m/s²; the J2 field differs from it by 1e-5 of g.
    assert!((g - 9.79822).abs() < 1e-4, "{g}");
    // The value docs/scenario-format.md and VALIDATION.md quote.
    assert!((g - 9.79826).abs() < 5e-6, "{g}");
    let flat = scenario(
        &format!("[earth]\nmodel = \"flat\"\ngravity_mps2 = {g:e}\n"),
        "",
    )
    .unwrap();
    let (round, flat) = (fly_corrected(&wgs84), fly_corrected(&flat));
    assert_eq!(round.len(), flat.len());
    assert_eq!(
        column(&round, "elevator_deg")[0],
        column(&flat, "elevator_deg")[0]
    );
    assert!(column(&round, "north_m")[0].abs() < 1e-6);
    assert!(column(&round, "east_m")[0].abs() < 1e-6);
    assert!((column(&round, "altitude_m")[0] - 300.0).abs() < 1e-6);
    let duration_s = 20.0;
    let coriolis_mps2 = 2.0 * WGS84_ROTATION_RATE_RPS * 44.2 * latitude_deg.to_radians().sin();
    let bound_m = 0.5 * coriolis_mps2 * duration_s * duration_s;
    let drift_m = max_abs_difference(&column(&round, "east_m"), &column(&flat, "east_m"));
    assert!(
        drift_m <= bound_m && drift_m > 0.3 * bound_m,
        "east drift {drift_m} m, bound {bound_m} m"
    );
    // The numbers VALIDATION.md and docs/scenario-format.md quote.
    assert!((bound_m - 0.78).abs() < 0.005, "{bound_m}");
    assert!((drift_m - 0.58).abs() < 0.005, "{drift_m}");
}

/// Latitude and longitude are for the round models, within ±90° and ±180°.
#[test]
fn a_start_position_needs_a_round_earth() {
    let e = scenario("", "latitude_deg = 37.1").unwrap_err();
    assert_eq!(e.field, "initial.latitude_deg");
    assert!(e.reason.contains("round Earth"), "{e}");
    let e = scenario("[earth]\nmodel = \"flat\"\n", "longitude_deg = 10").unwrap_err();
    assert_eq!(e.field, "initial.longitude_deg");
    let e = scenario("[earth]\nmodel = \"wgs84\"\n", "latitude_deg = 91").unwrap_err();
    assert_eq!(e.field, "initial.latitude_deg");
    assert!(e.reason.contains("[−90°, 90°]"), "{e}");
    let e = scenario("[earth]\nmodel = \"wgs84\"\n", "longitude_deg = -181").unwrap_err();
    assert_eq!(e.field, "initial.longitude_deg");
    assert!(e.reason.contains("[−180°, 180°]"), "{e}");
}
