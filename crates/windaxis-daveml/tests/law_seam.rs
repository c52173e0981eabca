//! The F-16 control law runs on the core controller seam: F16_control.dml is recognised as a
//! law, its commands reach the airframe through `Controlled`, and the closed-loop vehicle's
//! loads equal those of the bare airframe whose surfaces and throttle are set, as constants, to
//! the law's outputs computed by evaluating F16_control.dml on its own (an independent path
//! through the same files).
//!
//! Source of the files: the NESC 6-DOF check cases, NASA/TM-2015-218675 (F16_package).

mod common;

use nalgebra::{Matrix3, Vector3};
use windaxis_core::airdata::AirData;
use windaxis_core::atmosphere::{Atmosphere, UsStandard1976};
use windaxis_core::feedback::ControlledDetail;
use windaxis_core::record::Record;
use windaxis_core::vehicle::{FlightCondition, LoadModel};
use windaxis_daveml::Model;
use windaxis_daveml::vehicle::{Constant, DavemlVehicle, DrivenInputs, VehicleSpec};

const FT: f64 = 0.3048;

fn f16(dir: &std::path::Path, files: &[&str]) -> Vec<Model> {
    files
        .iter()
        .map(|f| {
            Model::from_file(&dir.join("models/F16_package/F16_S119_source").join(f))
                .unwrap_or_else(|e| panic!("{e}"))
        })
        .collect()
}

fn constant(variable: &str, value: f64) -> Constant {
    Constant {
        variable: variable.to_string(),
        value,
    }
}

#[test]
fn f16_control_law_commands_the_airframe_through_the_controller_seam() {
    let Some(dir) = common::nesc_dir() else {
        return;
    };
    let airframe = ["F16_aero.dml", "F16_prop.dml", "F16_inertia.dml"];
    let switches = vec![
        constant("stabilityAugmentationOn_disc", 1.0),
        constant("autopilotOn_disc", 1.0),
        constant("altitudeMslCommand", 10_100.0),
        constant("equivalentAirspeedCommand", 290.0),
        constant("lateralDeviationError", 150.0),
        constant("trueBaseCourseCommand", 45.0),
    ];
    let mut all = vec!["F16_control.dml"];
    all.extend(airframe);
    let closed = DavemlVehicle::new(VehicleSpec {
        models: f16(&dir, &all),
        constants: switches,
        ..VehicleSpec::default()
    })
    .unwrap();
    assert!(closed.is_law(0), "F16_control.dml is the law");
    assert!((1..4).all(|k| !closed.is_law(k)), "aero, prop, inertia");

    // A perturbed flight condition: 10 000 ft, 560 ft/s, α 4°, β 2°, rates, banked 10°.
    let air_state = UsStandard1976.air(10_000.0 * FT).unwrap();
    let (alpha, beta) = (4f64.to_radians(), 2f64.to_radians());
    let v = 560.0 * FT;
    let velocity = Vector3::new(
        v * alpha.cos() * beta.cos(),
        v * beta.sin(),
        v * alpha.sin() * beta.cos(),
    );
    let air = AirData::new(velocity, &air_state);
    let (roll, pitch, yaw) = (10f64.to_radians(), 3f64.to_radians(), 50f64.to_radians());
    let euler = windaxis_core::attitude::EulerAngles {
        roll_rad: roll,
        pitch_rad: pitch,
        yaw_rad: yaw,
    };
    let body_from_ned: Matrix3<f64> = windaxis_core::attitude::quaternion_from_euler(&euler)
        .to_rotation_matrix()
        .matrix()
        .transpose();
    let mut navigation = Record::<()>::default().navigation;
    navigation.altitude_m = 10_000.0 * FT;
    navigation.body_from_ned = body_from_ned;
    let rates = Vector3::new(0.05, -0.02, 0.03);
    let extra = [0.0];
    let flight = FlightCondition {
        time_s: 0.0,
        air: &air,
        navigation: &navigation,
        omega_air_body_rps: rates,
        alpha_dot_rps: 0.0,
        beta_dot_rps: 0.0,
        omega_wind_body_rps: rates,
        extra_states: &extra,
    };
    let mut detail = ControlledDetail::default();
    let loads = closed
        .loads(&flight, &DrivenInputs::default(), &mut detail)
        .unwrap();

    // The law on its own: F16_control.dml fed by hand in its own units (deg, kt, ft, rad/s).
    let law = &f16(&dir, &["F16_control.dml"])[0];
    let mut ws = law.workspace();
    let keas = v * (air_state.density_kg_m3 / 1.225).sqrt() / (1852.0 / 3600.0);
    let fed = [
        ("stabilityAugmentationOn_disc", 1.0),
        ("autopilotOn_disc", 1.0),
        ("altitudeMslCommand", 10_100.0),
        ("equivalentAirspeedCommand", 290.0),
        ("lateralDeviationError", 150.0),
        ("trueBaseCourseCommand", 45.0),
        ("altitudeMsl", 10_000.0),
        ("equivalentAirspeed", keas),
        ("angleOfAttack", 4.0),
        ("angleOfSideslip", 2.0),
        ("eulerAngle_Roll", 10.0),
        ("eulerAngle_Pitch", 3.0),
        ("eulerAngle_Yaw", 50.0),
        ("bodyAngularRate_Roll", rates.x),
        ("bodyAngularRate_Pitch", rates.y),
        ("bodyAngularRate_Yaw", rates.z),
    ];
    for (name, value) in fed {
        let slot = law.slot_by_name(name).unwrap_or_else(|| panic!("{name}"));
        ws.set(slot, value);
    }
    law.evaluate(&mut ws).unwrap();
    let outputs = [
        "elevatorDeflection",
        "aileronDeflection",
        "rudderDeflection",
        "powerLeverAngle",
    ];
    let by_hand: Vec<f64> = outputs
        .iter()
        .map(|n| ws.get(law.slot_by_name(n).unwrap()))
        .collect();
    // The autopilot is engaged and away from its trim: every command is nonzero.
    assert!(by_hand.iter().all(|u| u.abs() > 1e-6), "{by_hand:?}");

    // The seam's commands (SI: rad, and the throttle's percent as a fraction of 1) are those
    // outputs, and the aero file saw them in its own units (deg).
    let aero_ws = &detail.workspaces()[0];
    let aero = closed.model(1);
    for (name, expected) in outputs.iter().zip(&by_hand).take(3) {
        let seen = aero_ws.get(aero.slot_by_name(name).unwrap());
        assert!(
            (seen - expected).abs() < 1e-12,
            "{name}: {seen} vs {expected}"
        );
    }
    for (c, expected) in detail.controller.channels[..3].iter().zip(&by_hand) {
        assert!(
            (c - expected.to_radians()).abs() < 1e-14,
            "{c} vs {expected}°"
        );
    }

    // The bare airframe with the surfaces and throttle held at the law's outputs.
    let bare = DavemlVehicle::new(VehicleSpec {
        models: f16(&dir, &airframe),
        constants: outputs
            .iter()
            .zip(&by_hand)
            .map(|(n, &u)| constant(n, u))
            .collect(),
        ..VehicleSpec::default()
    })
    .unwrap();
    let mut bare_detail = ControlledDetail::default();
    let bare_loads = bare
        .loads(&flight, &DrivenInputs::default(), &mut bare_detail)
        .unwrap();
    let f = (loads.value.force_body_n - bare_loads.value.force_body_n).norm();
    let m = (loads.value.moment_body_nm - bare_loads.value.moment_body_nm).norm();
    assert!(
        f < 1e-9 * bare_loads.value.force_body_n.norm(),
        "force differs by {f} N"
    );
    assert!(
        m < 1e-9 * bare_loads.value.moment_body_nm.norm(),
        "moment differs by {m} N m"
    );
}
