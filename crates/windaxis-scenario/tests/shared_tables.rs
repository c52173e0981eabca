//! One `[initial]` and one `[[inputs]]` table for both vehicle kinds (docs/scenario-format.md):
//! the keys both take mean the same in both, and what belongs to one kind only is refused in the
//! other at its key. Reference values: the rotation that takes NED to body axes (3-2-1 Euler angles),
//! and the WGS-84 Earth rate ω_E = 7.292115e-5 rad/s (the NESC constant of `[earth]`).

use std::path::Path;

use nalgebra::Vector3;
use windaxis_core::attitude::{EulerAngles, quaternion_from_euler};
use windaxis_core::earth::round::WGS84_ROTATION_RATE_RPS;
use windaxis_core::state::RigidBodyState;
use windaxis_scenario::daveml_scenario::parse_daveml_scenario;
use windaxis_scenario::run::{place_on, prepare};
use windaxis_scenario::{FileError, Scenario, parse_scenario};

fn scenarios() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

/// The GTM T2 from an explicit state: `earth` (an `[earth]` table or nothing) and the
/// `[initial]` keys after `mode = "state"` and the altitude.
fn gtm_state(earth: &str, initial: &str) -> Result<Scenario, FileError> {
    let text = format!(
        "schema_version = 1\nname = \"state\"\naircraft = \"aircraft/gtm_t2.toml\"\n{earth}\n[initial]\nmode = \"state\"\naltitude_m = 300.0\n{initial}\n[simulation]\nduration_s = 2.0\nstep_s = 0.005\n"
    );
    parse_scenario(&text, &scenarios().join("state.toml"))
}

/// NESC case 1 (scenarios/nesc/atmos_01_dropped_sphere.toml) with `from` replaced by `to`.
fn nesc_case_1(from: &str, to: &str) -> Result<(), FileError> {
    let path = scenarios().join("nesc/atmos_01_dropped_sphere.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains(from), "{from}");
    parse_daveml_scenario(&text.replacen(from, to, 1), &path).map(|_| ())
}

/// An aircraft file's explicit state may give its velocity in NED as a DAVE-ML vehicle's does:
/// v_NED = R(φ, θ, ψ) v_body gives the same initial state as v_body itself.
#[test]
fn an_aircraft_state_in_ned_axes_is_the_same_state_in_body_axes() {
    let euler_deg: [f64; 3] = [5.0, 3.0, 30.0];
    let body = Vector3::new(44.0, 1.5, 2.5);
    let rotation = quaternion_from_euler(&EulerAngles {
        roll_rad: euler_deg[0].to_radians(),
        pitch_rad: euler_deg[1].to_radians(),
        yaw_rad: euler_deg[2].to_radians(),
    });
    let ned = rotation * body;
    let euler = format!(
        "euler_deg = [{}, {}, {}]\nbody_rates_dps = [1, -2, 3]\nelevator_deg = -1.0\nthrottle = 0.4\n",
        euler_deg[0], euler_deg[1], euler_deg[2]
    );
    let in_body = gtm_state(
        "",
        &format!(
            "velocity_body_mps = [{}, {}, {}]\n{euler}",
            body.x, body.y, body.z
        ),
    )
    .unwrap();
    let in_ned = gtm_state(
        "",
        &format!(
            "velocity_ned_mps = [{}, {}, {}]\n{euler}",
            ned.x, ned.y, ned.z
        ),
    )
    .unwrap();
    let (a, b) = (
        &prepare(&in_body).unwrap()[0],
        &prepare(&in_ned).unwrap()[0],
    );
    assert_eq!(a.initial_controls, b.initial_controls);
    let (ra, rb) = (
        RigidBodyState::from_vector(&a.initial_state),
        RigidBodyState::from_vector(&b.initial_state),
    );
    assert_eq!(ra.position_m, rb.position_m);
    assert_eq!(ra.attitude, rb.attitude);
    assert_eq!(ra.angular_rate_rps, rb.angular_rate_rps);
    assert!(
        (ra.velocity_mps - rb.velocity_mps).norm() < 1e-12 * body.norm(),
        "{} vs {}",
        ra.velocity_mps,
        rb.velocity_mps
    );
    // Neither velocity: an aircraft file's model needs airspeed.
    let e = gtm_state("", &euler).unwrap_err();
    assert_eq!(e.field, "initial.velocity_body_mps", "{e}");
    assert!(e.reason.contains("velocity_ned_mps"), "{e}");
}

/// Over rotating WGS-84 an aircraft file's explicit body rates are relative to the frame
/// `body_rates_relative_to` names, as a DAVE-ML vehicle's: zero rates relative to the Earth are
/// the Earth rate relative to inertial space, zero rates relative to inertial space are none,
/// and zero rates relative to local NED (an aircraft file's default) add the transport rate of a
/// northward flight, V/(M + h), M the WGS-84 meridian radius of curvature a(1 − e²)/(1 − e²
/// sin²φ)^(3/2).
#[test]
fn an_aircraft_state_honours_the_frame_of_its_body_rates() {
    let earth = "[earth]\nmodel = \"wgs84\"\n";
    let placed = |frame: &str| {
        let s = gtm_state(
            earth,
            &format!("latitude_deg = 37.1\nvelocity_body_mps = [44.2, 0, 0]\n{frame}"),
        )
        .unwrap();
        let flat = prepare(&s).unwrap()[0].initial_state;
        RigidBodyState::from_vector(&place_on(&s, &flat)).angular_rate_rps
    };
    let relative_to_earth = placed("body_rates_relative_to = \"earth\"");
    let relative_to_inertial = placed("body_rates_relative_to = \"inertial\"");
    assert!(
        relative_to_inertial.norm() < 1e-18,
        "{relative_to_inertial}"
    );
    assert!(
        (relative_to_earth.norm() - WGS84_ROTATION_RATE_RPS).abs() < 1e-15,
        "|ω| = {:e}",
        relative_to_earth.norm()
    );
    let relative_to_ned = placed("");
    assert_eq!(relative_to_ned, placed("body_rates_relative_to = \"ned\""));
    let (a_m, f) = (6_378_137.0, 1.0 / 298.257223563);
    let e2 = f * (2.0 - f);
    let sin_lat = 37.1f64.to_radians().sin();
    let meridian_m = a_m * (1.0 - e2) / (1.0 - e2 * sin_lat * sin_lat).powf(1.5);
    let transport_rps = 44.2 / (meridian_m + 300.0);
    let moved = (relative_to_ned - relative_to_earth).norm();
    assert!(
        (moved - transport_rps).abs() < 1e-6 * transport_rps,
        "{moved:e} vs V/(M + h) = {transport_rps:e}"
    );
}

/// What belongs to one kind only is refused in the other, at its key, saying why.
#[test]
fn keys_of_the_other_vehicle_kind_are_refused_at_their_key() {
    // A DAVE-ML vehicle's controls are its variables.
    let e = nesc_case_1(
        "altitude_ft = 30000.0\n",
        "altitude_ft = 30000.0\nelevator_deg = 2\n",
    )
    .unwrap_err();
    assert_eq!(e.field, "initial.elevator_deg", "{e}");
    assert!(e.reason.contains("[vehicle.set]"), "{e}");
    // A DAVE-ML trim is wings level.
    let e = nesc_case_1(
        "altitude_ft = 30000.0\n",
        "altitude_ft = 30000.0\nbank_deg = 20\n",
    )
    .unwrap_err();
    assert_eq!(e.field, "initial.bank_deg", "{e}");
    assert!(e.reason.contains("wings-level"), "{e}");
    // Over the flat Earth there is no geodetic position, for either kind.
    let e = nesc_case_1("model = \"wgs84\"", "model = \"flat\"").unwrap_err();
    assert_eq!(e.field, "initial.latitude_deg", "{e}");
    let e = gtm_state("", "latitude_deg = 10\nvelocity_body_mps = [44.2, 0, 0]").unwrap_err();
    assert_eq!(e.field, "initial.latitude_deg", "{e}");
    // The same limits in both: |γ| < 90°, |heading| ≤ 360°.
    let e = gtm_state("", "velocity_body_mps = [44.2, 0, 0]\nheading_deg = 10").unwrap_err();
    assert!(e.reason.contains("belongs to mode = \"trim\""), "{e}");
    let trim = |extra: &str| {
        parse_scenario(
            &format!(
                "schema_version = 1\nname = \"t\"\naircraft = \"aircraft/gtm_t2.toml\"\n[initial]\nairspeed_mps = 44.2\naltitude_m = 300\n{extra}\n[simulation]\nduration_s = 1\n"
            ),
            &scenarios().join("t.toml"),
        )
    };
    assert_eq!(
        trim("heading_deg = 361").unwrap_err().field,
        "initial.heading_deg"
    );
    assert_eq!(
        trim("flight_path_deg = 90").unwrap_err().field,
        "initial.flight_path_deg"
    );
    assert!(trim("heading_deg = -360\nflight_path_deg = 89.5").is_ok());
}

/// `[[inputs]]` drive a `channel` of an aircraft file and a `variable` of a DAVE-ML vehicle; the
/// other key is refused, and the old `[[vehicle.inputs]]` says where its entries went.
#[test]
fn inputs_drive_channels_or_variables_by_vehicle_kind() {
    let step = "kind = \"step\"\nstart_s = 1.0\n";
    let aircraft = |input: &str| {
        gtm_state(
            "",
            &format!("velocity_body_mps = [44.2, 0, 0]\n[[inputs]]\n{input}{step}"),
        )
    };
    let s = aircraft("channel = \"rudder\"\namplitude_deg = 2.0\n").unwrap();
    assert_eq!(s.vehicle.inputs.rudder.value(1.0), 2f64.to_radians());
    let e = aircraft("variable = \"rudderDeflection\"\namplitude = 2.0\n").unwrap_err();
    assert_eq!(e.field, "inputs[0].variable", "{e}");
    assert!(e.reason.contains("`channel`"), "{e}");

    let case_1 = "[simulation]";
    let e = nesc_case_1(
        case_1,
        &format!("[[inputs]]\nchannel = \"rudder\"\namplitude_deg = 2.0\n{step}\n{case_1}"),
    )
    .unwrap_err();
    assert_eq!(e.field, "inputs[0].channel", "{e}");
    assert!(e.reason.contains("`variable`"), "{e}");
    let e = nesc_case_1(
        case_1,
        &format!("[[inputs]]\nvariable = \"totalCoefficientOfDrag\"\namplitude_deg = 2.0\n{step}\n{case_1}"),
    )
    .unwrap_err();
    assert_eq!(e.field, "inputs[0].amplitude_deg", "{e}");
    let e = nesc_case_1(
        case_1,
        &format!("[[vehicle.inputs]]\nvariable = \"totalCoefficientOfDrag\"\namplitude = 0.1\n{step}\n{case_1}"),
    )
    .unwrap_err();
    assert_eq!(e.field, "vehicle.inputs", "{e}");
    assert!(e.reason.contains("top-level `[[inputs]]`"), "{e}");
}
