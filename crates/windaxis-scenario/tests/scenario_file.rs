//! Scenario files (docs/scenario-format.md, "Scenario files"): bad scenarios are rejected with
//! the file, line, column, field and reason; good ones convert to SI with the exact unit
//! definitions and the documented defaults; every input kind gives the signal it describes.
//! Also the aircraft files' `[reference_condition]` (parse, write, read back).

use std::f64::consts::{PI, TAU};
use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use windaxis_aero::aircraft::ChannelLimits;
use windaxis_aero::data::{PITCH, ROLL, Variable, YAW};
use windaxis_aero::model::Controls;
use windaxis_analysis::trim::{TrimTarget, Turn};
use windaxis_core::attitude::EulerAngles;
use windaxis_core::earth::RatesRelativeTo;
use windaxis_core::earth::geodetic::Geodetic;
use windaxis_core::integrate::adaptive::AdaptiveSettings;
use windaxis_core::wind::WindField;
use windaxis_scenario::initial::{InitialVelocity, StartState};
use windaxis_scenario::outputs::{CoefficientPart, Output};
use windaxis_scenario::scenario::{
    DEFAULT_START_TIME_UNIX_NS, Fit, Initial, Integrator, ModelSet, Override, Scenario,
};
use windaxis_scenario::signals::{Component, Signal, Switch};
use windaxis_scenario::{
    FileError, ReferenceCondition, load_aircraft, load_scenario, parse_aircraft, parse_scenario,
    parse_utc_time_ns, write_aircraft,
};

// Exact unit definitions, written out here independently of the crate's constants.
const FT: f64 = 0.3048;
const KT: f64 = 1852.0 / 3600.0;
const DEG: f64 = PI / 180.0;
const PER_DEG: f64 = 180.0 / PI;

fn data(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/scenarios")
        .join(path)
}

fn good(name: &str) -> Scenario {
    load_scenario(&data(&format!("good/{name}.toml"))).unwrap_or_else(|e| panic!("{e}"))
}

fn bad(name: &str) -> (String, FileError) {
    let p = data(&format!("bad/{name}.toml"));
    match load_scenario(&p) {
        Ok(_) => panic!("{name}: accepted"),
        Err(e) => (p.display().to_string(), e),
    }
}

#[track_caller]
fn assert_close(a: f64, b: f64, tolerance: f64) {
    assert!((a - b).abs() <= tolerance, "{a} != {b} (±{tolerance})");
}

// ---------------------------------------------------------------------------------------------
// Bad scenarios: one fixture per case (tests/data/scenarios/bad/NAME.toml, a small valid
// scenario with one change; line 1 says which), each with the line, field path and a reason
// substring expected. The file named is always the scenario file.

/// (fixture, line, field, reason substring)
const BAD: &[(&str, usize, &str, &str)] = &[
    // TOML and the schema
    ("syntax_error", 11, "simulation.duration_s", "invalid TOML"),
    (
        "unknown_key",
        11,
        "simulation.duration",
        "unknown field `duration`; did you mean `duration_s`?",
    ),
    (
        "unknown_unit",
        7,
        "initial.airspeed_knots",
        "accepted spellings: `airspeed_mps`, `airspeed_fps`, `airspeed_kt`",
    ),
    (
        "unknown_top_level_key",
        5,
        "colour",
        "unknown field `colour`",
    ),
    (
        "schema_version",
        2,
        "schema_version",
        "unsupported schema version 2",
    ),
    ("missing_initial", 1, "initial", "missing field `initial`"),
    (
        "missing_duration",
        10,
        "simulation.duration_s",
        "missing field `duration_s`",
    ),
    // the aircraft
    (
        "missing_aircraft",
        4,
        "aircraft",
        "cannot read the aircraft file",
    ),
    // [simulation]
    (
        "negative_duration",
        11,
        "simulation.duration_s",
        "the duration must be positive, got -5",
    ),
    (
        "duration_off_grid",
        11,
        "simulation.duration_s",
        "not a whole number of 0.01 s steps (integrator = \"rk4\"); nearest valid durations: 10 s and 10.01 s",
    ),
    (
        "tolerance_with_rk4",
        12,
        "simulation.relative_tolerance",
        "applies to integrator = \"adaptive\" only",
    ),
    (
        "bad_tolerance",
        13,
        "simulation.absolute_tolerance",
        "the absolute tolerance must be positive and finite, got 0",
    ),
    (
        "bad_start_time",
        12,
        "simulation.start_time",
        "2023-02 has no day 29 (2023 is not a leap year)",
    ),
    (
        "start_time_offset",
        12,
        "simulation.start_time",
        "only UTC (`Z`) is accepted, not the offset `+01:00`",
    ),
    // [[inputs]]
    (
        "unknown_channel",
        14,
        "inputs[0].channel",
        "unknown value \"spoiler\"; accepted: \"elevator\", \"aileron\", \"rudder\", \"flap\", \"throttle\"",
    ),
    (
        "unknown_kind",
        15,
        "inputs[0].kind",
        "unknown value \"square\"; accepted: \"step\", \"pulse\", \"doublet\", \"3-2-1-1\", \"ramp\", \"sine\", \"chirp\"",
    ),
    (
        "key_of_other_kind",
        17,
        "inputs[0].width_s",
        "`width_s` does not belong to kind = \"step\"",
    ),
    (
        "missing_kind_key",
        13,
        "inputs[0].width_s",
        "missing field `width_s`: kind = \"pulse\" needs `start_s`, `width_s`, `amplitude_deg`",
    ),
    (
        "wrong_amplitude_unit",
        17,
        "inputs[0].amplitude",
        "a rudder input takes `amplitude_deg` (degrees)",
    ),
    (
        "throttle_amplitude_deg",
        17,
        "inputs[0].amplitude_deg",
        "a throttle input takes `amplitude` (a fraction of full throttle)",
    ),
    (
        "off_grid_breakpoint",
        22,
        "inputs[1].start_s",
        "the doublet on rudder of inputs[1] (line 19) switches at t = 1.005 s, which is not on the 0.01 s step grid of integrator = \"rk4\"; nearest valid times are 1 s and 1.01 s",
    ),
    (
        "off_grid_width",
        17,
        "inputs[0].width_s",
        "switches at t = 1.333 s, which is not on the 0.01 s step grid of integrator = \"rk4\"; nearest valid times are 1.33 s and 1.34 s",
    ),
    // [initial], [wind]
    (
        "bank_and_turn_rate",
        10,
        "initial.turn_rate_dps",
        "both `bank_deg` and `turn_rate_dps` given",
    ),
    (
        "state_key_in_trim",
        9,
        "initial.euler_deg",
        "`euler_deg` belongs to mode = \"state\"",
    ),
    (
        "two_airspeeds",
        8,
        "initial.airspeed_kt",
        "both `airspeed_mps` and `airspeed_kt` given",
    ),
    (
        "wind_both_forms",
        15,
        "wind.from_deg",
        "`velocity_ned_mps` and `from_deg` both given",
    ),
    // Every spelling docs/scenario-format.md lists for the speed (issue 19: `speed_fps` was
    // missing from the message).
    (
        "wind_from_without_speed",
        13,
        "wind.speed_mps",
        "`from_deg` needs the wind speed (give one of `speed_mps`, `speed_fps` or `speed_kt`)",
    ),
    // [models]
    (
        "bad_override_path",
        15,
        "models.corrected.overrides.aero.CX.alpha_per_rad",
        "`CX` is not a coefficient of this aircraft (force_axes = \"lift_drag\"",
    ),
    (
        "override_wrong_model",
        14,
        "models.corrected.overrides.aero.Cm.q_per_rad",
        "`q_per_rad` is a rate term of the Bryan (legacy, common-practice) model; [models.corrected.overrides] applies to the corrected set",
    ),
    (
        "override_unknown_term",
        14,
        "models.common-practice.overrides.aero.Cn.r_per_radian",
        "unknown term key `r_per_radian`; did you mean `r_per_rad`?",
    ),
    (
        "override_model_not_run",
        16,
        "models.legacy",
        "`run` does not include \"legacy\"",
    ),
    (
        "duplicate_model",
        14,
        "models.run[1]",
        "\"corrected\" is listed twice",
    ),
    (
        "empty_run",
        14,
        "models.run",
        "`run` needs at least one model set",
    ),
    (
        "unknown_mapping",
        14,
        "models.legacy_mapping",
        "`legacy_mapping` was removed: name the model sets in `run`",
    ),
    // [controls]
    (
        "control_limits_inverted",
        14,
        "controls.elevator.max_deg",
        "the limits are inverted: max_deg = -30 is below min_deg = -25 (the aircraft file's)",
    ),
    (
        "actuator_time_constant",
        14,
        "controls.actuator_time_constant_s",
        "must be positive, got 0",
    ),
    (
        "unknown_control_channel",
        13,
        "controls.spoiler",
        "unknown field `spoiler`",
    ),
    // [stop], [output], [analysis]
    (
        "unknown_signal",
        14,
        "stop.limits[0].signal",
        "unknown signal \"beta\"; signal names (force_axes = \"lift_drag\"): time_s, airspeed_mps, alpha_deg, beta_deg,",
    ),
    (
        "stop_limit_without_range",
        13,
        "stop.limits[0]",
        "needs `min` and/or `max`",
    ),
    (
        "unknown_analysis_signal",
        14,
        "analysis.signal",
        "unknown signal \"CX_1\"",
    ),
    (
        "window_outside_run",
        14,
        "analysis.window_s",
        "must be increasing and inside the run [0, 10] s",
    ),
    (
        "log_rate_zero",
        14,
        "output.log_rate_hz",
        "the log rate must be positive, got 0",
    ),
    (
        "log_rate_above_step_rate",
        14,
        "output.log_rate_hz",
        "at most one sample per step",
    ),
];

/// Fixtures whose error is in another file (tested on their own below).
const ELSEWHERE: &[&str] = &["broken_aircraft"];

#[test]
fn every_bad_fixture_is_rejected_with_file_line_field_and_reason() {
    let mut failures = Vec::new();
    for &(name, line, field, reason) in BAD {
        let (file, e) = bad(name);
        let ok = e.file == file
            && e.line == line
            && e.field == field
            && e.reason.contains(reason)
            && e.column >= 1;
        if !ok {
            failures.push(format!(
                "{name}: expected line {line}, field `{field}`, reason containing {reason:?}\n    got {e}"
            ));
        }
        // The Display is FILE:LINE:COLUMN: FIELD: REASON.
        let display = format!("{file}:{}:{}: {}: {}", e.line, e.column, e.field, e.reason);
        if e.to_string() != display {
            failures.push(format!("{name}: Display {e} != {display}"));
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn every_bad_fixture_is_in_the_table() {
    for entry in std::fs::read_dir(data("bad")).unwrap() {
        let name = entry.unwrap().path();
        let stem = name.file_stem().unwrap().to_str().unwrap().to_owned();
        assert!(
            BAD.iter().any(|(n, ..)| *n == stem) || ELSEWHERE.contains(&stem.as_str()),
            "{stem}.toml has no expectation in BAD"
        );
    }
}

#[test]
fn columns_point_at_the_offending_text() {
    // `start_s = 1.005`: the value, column 11.
    let (_, e) = bad("off_grid_breakpoint");
    assert_eq!((e.line, e.column), (22, 11));
    // An unknown key: its first character.
    let (_, e) = bad("unknown_key");
    assert_eq!((e.line, e.column), (11, 1));
    // `run = ["corrected", "corrected"]`: the second string.
    let (_, e) = bad("duplicate_model");
    assert_eq!((e.line, e.column), (14, 21));
    // A dotted override key: the key's last part (`aero.Cm.q_per_rad`).
    let (_, e) = bad("override_wrong_model");
    assert_eq!((e.line, e.column), (14, 9));
}

#[test]
fn a_missing_aircraft_file_names_the_scenario_the_field_and_the_resolved_path() {
    let (file, e) = bad("missing_aircraft");
    assert_eq!(e.file, file);
    assert_eq!((e.line, e.column, e.field.as_str()), (4, 12, "aircraft"));
    let resolved = data("bad").join("../aircraft/no_such_aircraft.toml");
    assert!(e.reason.contains(&resolved.display().to_string()), "{e}");
    assert!(e.reason.contains("No such file"), "{e}");
}

#[test]
fn errors_of_the_aircraft_file_pass_through_unchanged() {
    let (_, e) = bad("broken_aircraft");
    let aircraft = data("bad").join("../aircraft/broken.toml");
    assert_eq!(e, load_aircraft(&aircraft).unwrap_err());
    assert_eq!(e.file, aircraft.display().to_string());
    assert_eq!((e.line, e.field.as_str()), (4, "colour"));
}

#[test]
fn an_unreadable_scenario_names_the_path() {
    let p = data("no/such/scenario.toml");
    let e = load_scenario(&p).unwrap_err();
    assert_eq!(e.file, p.display().to_string());
    assert_eq!((e.line, e.column, e.field.as_str()), (0, 0, ""));
    assert!(e.reason.contains("cannot read the file"), "{e}");
}

#[test]
fn parse_scenario_uses_the_given_path_for_errors_and_relative_paths() {
    let text = "schema_version = 1\nname = \"inline\"\naircraft = \"../aircraft/glider.toml\"\n\n[initial]\nairspeed_mps = 50\naltitude_m = 1000\n\n[simulation]\nduration_s = 2\n\n[output]\ncsv = \"x.csv\"\n";
    let path = data("good/inline.toml");
    let s = parse_scenario(text, &path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.path, path);
    assert_eq!(s.text, text);
    assert_eq!(s.output.csv, Some(data("good").join("x.csv")));
    let e = parse_scenario(&text.replace("duration_s = 2", "duration_s = 0"), &path).unwrap_err();
    assert_eq!(e.file, path.display().to_string());
    assert_eq!((e.line, e.field.as_str()), (10, "simulation.duration_s"));
}

// ---------------------------------------------------------------------------------------------
// Good scenarios: SI values against the exact unit definitions, and the defaults.

#[test]
fn full_scenario_converts_every_table_to_si() {
    let s = good("full");
    let dir = data("good");
    assert_eq!(s.name, "Full scenario");
    assert_eq!(s.description.as_deref(), Some("Every table of the format."));
    assert_eq!(s.path, dir.join("full.toml"));
    assert_eq!(
        s.text,
        std::fs::read_to_string(dir.join("full.toml")).unwrap()
    );
    let aircraft = dir.join("../aircraft/glider.toml");
    assert_eq!(s.vehicle.aircraft_path, aircraft);
    assert_eq!(
        s.vehicle.aircraft_text,
        std::fs::read_to_string(&aircraft).unwrap()
    );
    assert_eq!(s.vehicle.aircraft, load_aircraft(&aircraft).unwrap());

    // [models]: in the order of `run`; overrides per rad, in file order.
    assert_eq!(s.vehicle.models.len(), 3);
    assert_eq!(s.vehicle.models[0].model, ModelSet::Legacy);
    assert_eq!(s.vehicle.models[2].model, ModelSet::CommonPractice);
    assert!(s.vehicle.models[2].overrides.is_empty());
    assert_eq!(
        s.vehicle.models[0].overrides,
        [Override {
            field: "aero.Cm.alphadot_per_rad".into(),
            coefficient: PITCH,
            variable: Variable::AlphaDot,
            value: -5.0,
        }]
    );
    assert_eq!(s.vehicle.models[1].model, ModelSet::Corrected);
    assert_eq!(
        s.vehicle.models[1].overrides,
        [
            Override {
                field: "aero.Cn.r2_per_rad".into(),
                coefficient: YAW,
                variable: Variable::R2,
                value: -0.1,
            },
            Override {
                field: "aero.Cl.beta_per_deg".into(),
                coefficient: ROLL,
                variable: Variable::Beta,
                value: -0.0015 * PER_DEG,
            },
            Override {
                field: "aero.Cm.q1_per_rad".into(),
                coefficient: PITCH,
                variable: Variable::Q1,
                value: -15.0,
            },
        ]
    );

    // [initial]: knots, feet, degrees.
    assert_eq!(
        s.initial,
        Initial::Trim {
            latitude_rad: 0.0,
            longitude_rad: 0.0,
            target: TrimTarget {
                airspeed_mps: 120.0 * KT,
                altitude_m: 5000.0 * FT,
                flight_path_rad: 2.0 * DEG,
                heading_rad: 90.0 * DEG,
                turn: Turn::Bank {
                    bank_rad: 30.0 * DEG
                },
            }
        }
    );
    // [wind]: from 270° (a west wind) blows towards the east.
    assert_eq!(
        s.wind,
        WindField::Steady {
            velocity_ned_mps: Vector3::new(0.0, 20.0 * KT, 0.0)
        }
    );

    // [simulation]
    assert_eq!(s.simulation.duration_s, 20.0);
    assert_eq!(s.simulation.integrator, Integrator::Rk4 { step_s: 0.005 });
    assert_eq!(
        s.simulation.start_time_unix_ns, 1_709_188_215_250_000_000,
        "2024-02-29T06:30:15.25Z"
    );

    // [[inputs]]
    assert_eq!(
        s.vehicle.inputs.rudder,
        Signal {
            components: vec![Component::Doublet {
                start_s: 1.0,
                width_s: 0.5,
                amplitude: 5.0 * DEG
            }],
            switch: Switch::At,
        }
    );
    assert_eq!(
        s.vehicle.inputs.throttle,
        Signal {
            components: vec![Component::Step {
                start_s: 2.0,
                amplitude: 0.1
            }],
            switch: Switch::At,
        }
    );
    assert!(
        s.vehicle.inputs.elevator.is_empty()
            && s.vehicle.inputs.aileron.is_empty()
            && s.vehicle.inputs.flap.is_empty()
    );
    assert_eq!(s.vehicle.inputs.breakpoints_s(), [1.0, 1.5, 2.0]);

    // [controls]: merged into the aircraft's limits.
    assert_eq!(s.vehicle.actuator_time_constant_s, 0.1);
    let c = &s.vehicle.control_limits;
    assert_eq!(
        c.elevator,
        ChannelLimits {
            min: -25.0 * DEG,
            max: 15.0 * DEG,
            rate_max_per_s: Some(40.0 * DEG)
        }
    );
    assert_eq!(
        c.throttle,
        ChannelLimits {
            min: 0.1,
            max: 1.0,
            rate_max_per_s: Some(0.5)
        }
    );
    assert_eq!(c.aileron, ChannelLimits::unlimited());
    assert_eq!(c.rudder, s.vehicle.aircraft.control_limits.rudder);

    // [stop]
    assert!(!s.stop.ground_contact);
    assert_eq!(s.stop.limits.len(), 2);
    let (a, b) = (&s.stop.limits[0], &s.stop.limits[1]);
    assert_eq!(
        (a.signal, a.name.as_str(), a.min, a.max),
        (Output::Alpha, "alpha_deg", None, Some(15.0))
    );
    assert_eq!(
        (b.signal, b.min, b.max),
        (
            Output::Coefficient(YAW, CoefficientPart::One),
            Some(-0.5),
            Some(0.5)
        )
    );

    // [output]: paths relative to the scenario's directory.
    let o = &s.output;
    assert_eq!(o.mcap, Some(dir.join("out/full.mcap")));
    assert_eq!(o.csv, Some(dir.join("out/full.csv")));
    assert_eq!(
        (
            o.log_rate_hz,
            o.reference_latitude_deg,
            o.reference_longitude_deg
        ),
        (40.0, 47.5, 8.5)
    );

    // [analysis]
    let a = &s.vehicle.analysis;
    assert_eq!(
        (a.signal, a.signal_name.as_str(), a.window_s, a.fit),
        (
            Output::RMinusRW,
            "r_minus_r_w_dps",
            (2.0, 18.0),
            Fit::Exponential
        )
    );
}

#[test]
fn minimal_scenario_takes_the_documented_defaults() {
    let s = good("minimal");
    assert_eq!(s.description, None);
    let models: Vec<(ModelSet, usize)> = s
        .vehicle
        .models
        .iter()
        .map(|m| (m.model, m.overrides.len()))
        .collect();
    assert_eq!(
        models,
        [(ModelSet::Corrected, 0), (ModelSet::CommonPractice, 0)],
        "the default pair: corrected and common-practice"
    );
    assert_eq!(
        s.initial,
        Initial::Trim {
            latitude_rad: 0.0,
            longitude_rad: 0.0,
            target: TrimTarget {
                airspeed_mps: 50.0,
                altitude_m: 1000.0,
                flight_path_rad: 0.0,
                heading_rad: 0.0,
                turn: Turn::Straight,
            }
        }
    );
    assert_eq!(s.wind, WindField::Calm);
    assert_eq!(s.simulation.duration_s, 10.0);
    assert_eq!(s.simulation.integrator, Integrator::Rk4 { step_s: 0.01 });
    assert_eq!(s.simulation.start_time_unix_ns, DEFAULT_START_TIME_UNIX_NS);
    assert_eq!(DEFAULT_START_TIME_UNIX_NS, 946_728_000 * 1_000_000_000);
    assert!(s.vehicle.inputs.breakpoints_s().is_empty());
    assert_eq!(s.vehicle.control_limits, s.vehicle.aircraft.control_limits);
    assert_eq!(s.vehicle.actuator_time_constant_s, 0.05);
    assert!(s.stop.ground_contact && s.stop.limits.is_empty());
    let o = &s.output;
    assert_eq!((&o.mcap, &o.csv), (&None, &None));
    assert_eq!(
        (
            o.log_rate_hz,
            o.reference_latitude_deg,
            o.reference_longitude_deg
        ),
        (50.0, 37.4, -122.1)
    );
    let a = &s.vehicle.analysis;
    assert_eq!(
        (a.signal, a.signal_name.as_str(), a.window_s, a.fit),
        (Output::Beta, "beta_deg", (0.0, 10.0), Fit::DampedSinusoid)
    );
}

#[test]
fn state_scenario_with_adaptive_integrator_and_wind_vector() {
    let s = good("state");
    let models: Vec<ModelSet> = s.vehicle.models.iter().map(|m| m.model).collect();
    assert_eq!(models, [ModelSet::Corrected]);
    assert_eq!(
        s.initial,
        Initial::State {
            state: StartState {
                position: Geodetic {
                    latitude_rad: 0.0,
                    longitude_rad: 0.0,
                    altitude_m: 1000.0 * FT,
                },
                velocity: InitialVelocity::Body(Vector3::new(160.0, 0.0, 8.0) * FT),
                euler: EulerAngles {
                    roll_rad: 10.0 * DEG,
                    pitch_rad: 3.0 * DEG,
                    yaw_rad: 45.0 * DEG
                },
                body_rates_rps: Vector3::new(1.0, -2.0, 3.0) * DEG,
                // An aircraft file's default frame (docs/scenario-format.md, `[initial]`).
                rates_relative_to: RatesRelativeTo::Ned,
            },
            controls: Controls {
                elevator_rad: -2.0 * DEG,
                aileron_rad: 0.0,
                rudder_rad: 1.5 * DEG,
                flap_rad: 0.0,
                throttle: 0.6
            },
        }
    );
    assert_eq!(
        s.wind,
        WindField::Steady {
            velocity_ned_mps: Vector3::new(3.0, -4.0, 0.5)
        }
    );
    assert_eq!(
        s.simulation.integrator,
        Integrator::Adaptive(AdaptiveSettings::new(1e-8, 1e-7, 0.0).unwrap())
    );
    // A TOML date-time (unquoted) is accepted as well as a string.
    assert_eq!(s.simulation.start_time_unix_ns, 1_234_567_890_000_000_000);
    // Off the 0.01 s grid, which only RK4 needs.
    assert_eq!(
        s.vehicle.inputs.elevator.components,
        [Component::Doublet {
            start_s: 1.005,
            width_s: 0.333,
            amplitude: DEG
        }]
    );
    assert_eq!(s.vehicle.analysis.window_s, (0.0, 12.345));
}

#[test]
fn wind_from_a_direction_blows_towards_the_opposite_one() {
    let wind = |from: &str| {
        let text = format!(
            "schema_version = 1\nname = \"w\"\naircraft = \"../aircraft/glider.toml\"\n[initial]\nairspeed_mps = 50\naltitude_m = 1000\n[simulation]\nduration_s = 1\n[wind]\n{from}\n"
        );
        match parse_scenario(&text, &data("good/wind.toml"))
            .unwrap_or_else(|e| panic!("{e}"))
            .wind
        {
            WindField::Steady { velocity_ned_mps } => velocity_ned_mps,
            other => panic!("not a steady wind: {other:?}"),
        }
    };
    assert_eq!(
        wind("from_deg = 0\nspeed_mps = 10"),
        Vector3::new(-10.0, 0.0, 0.0)
    );
    assert_eq!(
        wind("from_deg = 90\nspeed_mps = 10"),
        Vector3::new(0.0, -10.0, 0.0)
    );
    assert_eq!(
        wind("from_deg = 270\nspeed_kt = 10"),
        Vector3::new(0.0, 10.0 * KT, 0.0)
    );
    let v = wind("from_deg = 225\nspeed_mps = 10");
    assert_close(v.x, 10.0 / 2f64.sqrt(), 1e-14);
    assert_close(v.y, 10.0 / 2f64.sqrt(), 1e-14);
}

/// A small valid scenario with `extra` appended, parsed as if it were `good/inline.toml`.
fn inline(extra: &str) -> Result<Scenario, FileError> {
    let text = format!(
        "schema_version = 1\nname = \"inline\"\naircraft = \"../aircraft/glider.toml\"\n[initial]\nairspeed_mps = 50\naltitude_m = 1000\n[simulation]\nduration_s = 10\n{extra}"
    );
    parse_scenario(&text, &data("good/inline.toml"))
}

/// The three model sets in `run`, the common-practice set's overrides (Bryan term keys), the
/// accepted alias and the refused words.
#[test]
fn model_sets_in_run_and_their_overrides() {
    let s = inline(
        "[models]\nrun = [\"common-practice\", \"legacy\"]\n[models.common-practice.overrides]\n\"aero.Cn.r_per_rad\" = -0.2\n",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let sets: Vec<ModelSet> = s.vehicle.models.iter().map(|m| m.model).collect();
    assert_eq!(sets, [ModelSet::CommonPractice, ModelSet::Legacy]);
    assert_eq!(s.vehicle.models[0].overrides[0].variable, Variable::R);
    assert_eq!(s.vehicle.models[0].overrides[0].value, -0.2);
    // The split's keys are not the common-practice set's.
    let e = inline(
        "[models]\nrun = [\"common-practice\"]\n[models.common-practice.overrides]\n\"aero.Cn.r1_per_rad\" = -0.2\n",
    )
    .unwrap_err();
    assert!(
        e.reason
            .contains("[models.common-practice.overrides] applies to the common-practice set"),
        "{e}"
    );
    let s = inline("[models]\nrun = [\"common_practice\"]\n").unwrap();
    assert_eq!(s.vehicle.models[0].model, ModelSet::CommonPractice);
    let e = inline("[models]\nrun = [\"both\"]\n").unwrap_err();
    assert_eq!(e.field, "models.run[0]");
    assert!(e.reason.contains("names several model sets"), "{e}");
    let e = inline("[models]\nrun = [\"legacy\"]\nlegacy_mapping = \"exact\"\n").unwrap_err();
    assert!(e.reason.contains("here write \"legacy\""), "{e}");
}

#[test]
fn override_keys_may_be_quoted_dotted_or_sub_tables() {
    let forms = [
        "[models.corrected.overrides]\n\"aero.Cn.r2_per_rad\" = -0.1\n",
        "[models.corrected.overrides]\naero.Cn.r2_per_rad = -0.1\n",
        "[models.corrected.overrides.aero.Cn]\nr2_per_rad = -0.1\n",
        "[models.corrected]\noverrides = { aero = { Cn = { r2_per_rad = -0.1 } } }\n",
    ];
    for form in forms {
        let s = inline(form).unwrap_or_else(|e| panic!("{form}: {e}"));
        assert_eq!(
            s.vehicle.models[0].overrides,
            [Override {
                field: "aero.Cn.r2_per_rad".into(),
                coefficient: YAW,
                variable: Variable::R2,
                value: -0.1,
            }],
            "{form}"
        );
        // The same error, at the same field, whatever the form.
        let e = inline(&form.replace("r2_per_rad", "r_per_rad")).unwrap_err();
        assert_eq!(
            (e.line, e.field.as_str()),
            (10, "models.corrected.overrides.aero.Cn.r_per_rad"),
            "{form}"
        );
        assert!(e.reason.contains("rate term of the Bryan"), "{e}");
    }
    // `lift2` only in CD of a lift/drag aircraft; a term once; a number.
    let e = inline("[models.corrected.overrides]\n\"aero.CL.lift2\" = 0.1\n").unwrap_err();
    assert!(e.reason.contains("only valid in CD"), "{e}");
    let e = inline("[models.corrected.overrides]\n\"aero.Cl.beta_per_rad\" = -0.1\n\"aero.Cl.beta_per_deg\" = -0.001\n").unwrap_err();
    assert_eq!(
        (e.line, e.field.as_str()),
        (11, "models.corrected.overrides.aero.Cl.beta_per_deg")
    );
    assert!(e.reason.contains("override the same term"), "{e}");
    let e =
        inline("[models.corrected.overrides]\n\"aero.Cl.beta_per_rad\" = \"big\"\n").unwrap_err();
    assert!(e.reason.contains("an override is a number"), "{e}");
    let e = inline("[models.corrected.overrides]\n\"Cl.beta_per_rad\" = -0.1\n").unwrap_err();
    assert!(e.reason.contains("`aero.<coefficient>.<term key>`"), "{e}");
}

#[test]
fn inputs_may_be_an_inline_array() {
    // A top-level key: before the first [table].
    let scenario = |entries: &str| {
        let text = format!(
            "schema_version = 1\nname = \"inline\"\naircraft = \"../aircraft/glider.toml\"\ninputs = [\n{entries}]\n[initial]\nairspeed_mps = 50\naltitude_m = 1000\n[simulation]\nduration_s = 10\n"
        );
        parse_scenario(&text, &data("good/inline.toml"))
    };
    let s = scenario(
        "  { channel = \"rudder\", kind = \"step\", start_s = 1, amplitude_deg = 2 },\n  { channel = \"throttle\", kind = \"pulse\", start_s = 2, width_s = 1, amplitude = 0.1 },\n",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.vehicle.inputs.rudder.value(1.0), 2.0 * DEG);
    assert_eq!(s.vehicle.inputs.throttle.value(2.5), 0.1);
    let e = scenario(
        "  { channel = \"rudder\", kind = \"step\", start_s = 1, amplitude_deg = 2 },\n  { channel = \"rudder\", kind = \"step\", start_s = 1.001, amplitude_deg = 2 },\n",
    )
    .unwrap_err();
    assert_eq!((e.line, e.field.as_str()), (6, "inputs[1].start_s"));
    assert!(e.reason.contains("of inputs[1] (line 6)"), "{e}");
    assert!(
        e.reason.contains("nearest valid times are 1 s and 1.01 s"),
        "{e}"
    );
}

/// `switch` (docs/scenario-format.md, "When an input acts"): "after" makes the signal switch for
/// t > t_b (the step's value at its start time is still the old one), the entries on one channel
/// must agree, and another word is refused with the accepted ones.
#[test]
fn switch_after_and_its_errors() {
    let step =
        "[[inputs]]\nchannel = \"rudder\"\nkind = \"step\"\nstart_s = 1.0\namplitude_deg = 2.0\n";
    let s = inline(&format!("{step}switch = \"after\"\n")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.vehicle.inputs.rudder.switch, Switch::After);
    assert_eq!(s.vehicle.inputs.rudder.value(1.0), 0.0);
    assert_eq!(s.vehicle.inputs.rudder.value(1.0 + 1e-9), 2.0 * DEG);
    assert_eq!(
        inline(step).unwrap().vehicle.inputs.rudder.value(1.0),
        2.0 * DEG
    );
    // A second entry on the rudder without `switch` ("at") disagrees: refused at its `kind`.
    let e = inline(&format!("{step}switch = \"after\"\n{step}")).unwrap_err();
    assert_eq!(e.field, "inputs[1].kind", "{e}");
    assert!(
        e.reason
            .contains("differs from the earlier inputs on rudder"),
        "{e}"
    );
    // Another channel may switch its own way.
    let other = step.replace("rudder", "aileron");
    assert!(inline(&format!("{step}switch = \"after\"\n{other}")).is_ok());
    let e = inline(&format!("{step}switch = \"later\"\n")).unwrap_err();
    assert_eq!(e.field, "inputs[0].switch", "{e}");
    assert!(
        e.reason.contains("\"at\"") && e.reason.contains("\"after\""),
        "{e}"
    );
}

#[test]
fn trim_keys_are_errors_in_state_mode() {
    let text = std::fs::read_to_string(data("good/state.toml")).unwrap();
    let bad = text.replace("mode = \"state\"\n", "mode = \"state\"\nbank_deg = 10\n");
    let e = parse_scenario(&bad, &data("good/state.toml")).unwrap_err();
    assert_eq!((e.line, e.field.as_str()), (11, "initial.bank_deg"));
    assert!(e.reason.contains("belongs to mode = \"trim\""), "{e}");
    let bad = text.replace("velocity_body_fps = [160, 0, 8]\n", "");
    let e = parse_scenario(&bad, &data("good/state.toml")).unwrap_err();
    assert_eq!((e.line, e.field.as_str()), (9, "initial.velocity_body_mps"));
}

// ---------------------------------------------------------------------------------------------
// Inputs: every kind, with its signal checked at a few times against its definition.

#[test]
fn every_input_kind_gives_its_signal() {
    let s = good("inputs");
    let i = &s.vehicle.inputs;
    let d = DEG;
    // elevator: step 2° at 1 s + sine 1° at 0.5 Hz, phase 90°, from 5 s for 4 s.
    for (t, v) in [
        (0.5, 0.0),
        (1.0, 2.0),
        (4.99, 2.0),
        (5.0, 3.0),
        (6.0, 1.0),
        (9.0, 2.0),
    ] {
        assert_close(i.elevator.value(t), v * d, 1e-15);
    }
    assert_close(
        i.elevator.value(5.3),
        2.0 * d + d * (TAU * 0.5 * 0.3 + PI / 2.0).sin(),
        1e-15,
    );
    // aileron: pulse 3° from 1 s for 0.5 s + linear chirp 2°, 0.5 → 1.5 Hz from 10 s over 5 s.
    for (t, v) in [
        (0.99, 0.0),
        (1.0, 3.0),
        (1.49, 3.0),
        (1.5, 0.0),
        (15.0, 0.0),
    ] {
        assert_close(i.aileron.value(t), v * d, 1e-15);
    }
    let tau: f64 = 2.0;
    let phase = TAU * (0.5 * tau + 0.5 * (1.5 - 0.5) / 5.0 * tau * tau);
    assert_close(i.aileron.value(12.0), 2.0 * d * phase.sin(), 1e-15);
    // rudder: doublet ±5° from 1 s, 0.5 s each way + logarithmic chirp 1°, 0.1 → 2 Hz from 10 s.
    for (t, v) in [
        (0.99, 0.0),
        (1.0, 5.0),
        (1.49, 5.0),
        (1.5, -5.0),
        (1.99, -5.0),
        (2.0, 0.0),
    ] {
        assert_close(i.rudder.value(t), v * d, 1e-15);
    }
    let k = (2.0f64 / 0.1).ln() / 5.0;
    let tau: f64 = 3.0;
    let phase = TAU * 0.1 * ((k * tau).exp() - 1.0) / k;
    assert_close(i.rudder.value(13.0), d * phase.sin(), 1e-15);
    // flap: 3-2-1-1 of 1° from 0.5 s, unit 0.25 s.
    for (t, v) in [
        (0.49, 0.0),
        (0.5, 1.0),
        (1.24, 1.0),
        (1.25, -1.0),
        (1.74, -1.0),
        (1.75, 1.0),
        (2.0, -1.0),
        (2.24, -1.0),
        (2.25, 0.0),
    ] {
        assert_close(i.flap.value(t), v * d, 1e-15);
    }
    // throttle: ramp to 0.2 from 2 s over 4 s + endless sine 0.05 at 0.25 Hz from 0 s.
    let sine = |t: f64| 0.05 * (TAU * 0.25 * t).sin();
    for (t, v) in [(1.0, 0.0), (2.0, 0.0), (4.0, 0.1), (6.0, 0.2), (19.0, 0.2)] {
        assert_close(i.throttle.value(t), v + sine(t), 1e-15);
    }
    // The breakpoints are on the 0.01 s grid (checked at load) and are those of the shapes.
    assert_eq!(
        i.breakpoints_s(),
        [
            0.0, 0.5, 1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 5.0, 6.0, 9.0, 10.0, 15.0
        ]
    );
}

// ---------------------------------------------------------------------------------------------
// start_time: RFC 3339 in UTC to Unix nanoseconds.

#[test]
fn start_times_convert_to_unix_nanoseconds() {
    const S: u64 = 1_000_000_000;
    for (text, ns) in [
        ("1970-01-01T00:00:00Z", 0),
        ("2000-01-01T12:00:00Z", 946_728_000 * S),
        ("2009-02-13T23:31:30Z", 1_234_567_890 * S),
        ("2038-01-19T03:14:07Z", 2_147_483_647 * S),
        ("1972-06-30T23:59:59Z", 78_796_799 * S),
        ("2000-02-29T00:00:00Z", 951_782_400 * S),
        ("2100-03-01T00:00:00Z", 4_107_542_400 * S),
        ("2024-02-29T06:30:15.25Z", 1_709_188_215 * S + 250_000_000),
        ("2000-01-01T12:00:00.000000001Z", 946_728_000 * S + 1),
        ("2554-07-21T23:34:33.709551615Z", u64::MAX),
    ] {
        assert_eq!(parse_utc_time_ns(text), Ok(ns), "{text}");
    }
}

#[test]
fn bad_start_times_are_rejected_with_a_reason() {
    for (text, reason) in [
        ("2000-01-01T12:00:00+00:00", "only UTC (`Z`) is accepted"),
        ("2000-01-01T12:00:00-05:00", "not the offset `-05:00`"),
        ("2000-01-01T12:00:00", "no time zone"),
        ("2000-01-01 12:00:00Z", "expected YYYY-MM-DDTHH:MM:SS"),
        ("2000-01-01t12:00:00z", "expected YYYY-MM-DDTHH:MM:SS"),
        ("2000-1-01T12:00:00Z", "expected YYYY-MM-DDTHH:MM:SS"),
        ("2000-01-01T12:00:00Zjunk", "expected YYYY-MM-DDTHH:MM:SS"),
        ("", "expected YYYY-MM-DDTHH:MM:SS"),
        ("2000-13-01T00:00:00Z", "month 13 does not exist"),
        ("2000-00-01T00:00:00Z", "month 00 does not exist"),
        ("2000-04-31T00:00:00Z", "2000-04 has no day 31"),
        ("2000-01-00T00:00:00Z", "has no day 00"),
        ("1900-02-29T00:00:00Z", "1900 is not a leap year"),
        ("2100-02-29T00:00:00Z", "2100 is not a leap year"),
        ("2000-01-01T24:00:00Z", "not a time of day"),
        ("2000-01-01T23:60:00Z", "not a time of day"),
        ("2016-12-31T23:59:60Z", "leap second"),
        ("1969-12-31T23:59:59Z", "before 1970"),
        ("2554-07-21T23:34:33.709551616Z", "not representable"),
        ("2000-01-01T12:00:00.Z", "must be followed by digits"),
        (
            "2000-01-01T12:00:00.1234567891Z",
            "at most 9 fractional digits",
        ),
    ] {
        match parse_utc_time_ns(text) {
            Ok(ns) => panic!("{text}: accepted as {ns}"),
            Err(e) => assert!(e.0.contains(reason), "{text}: {e}"),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The documented example scenario (docs/scenario-format.md, "Example") parses against the
// shipped aircraft.

#[test]
fn documented_example_scenario_parses() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let doc = std::fs::read_to_string(root.join("docs/scenario-format.md")).unwrap();
    let start = doc
        .find("#### Example")
        .expect("the scenario section has an example");
    let body = &doc[start..];
    let open = body.find("```toml\n").expect("a toml block") + "```toml\n".len();
    let close = body[open..].find("```").unwrap();
    let text = &body[open..open + close];
    let s = parse_scenario(text, &root.join("scenarios/example.toml"))
        .unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(
        s.vehicle.aircraft_path,
        root.join("scenarios/aircraft/navion.toml")
    );
    assert!(!s.vehicle.inputs.rudder.is_empty());
}

// ---------------------------------------------------------------------------------------------
// Aircraft files: `[reference_condition]`.

#[test]
fn reference_condition_parses_writes_and_reads_back() {
    let glider = data("aircraft/glider.toml");
    let spec = load_aircraft(&glider).unwrap();
    assert_eq!(
        spec.reference_condition,
        Some(ReferenceCondition {
            airspeed_mps: 100.0 * KT,
            altitude_m: 3000.0 * FT,
            source: "book".into(),
            note: None,
        })
    );
    let text = write_aircraft(&spec, "");
    assert!(
        text.contains("\n[reference_condition]\nairspeed_mps = "),
        "{text}"
    );
    let back = parse_aircraft(&text, "written.toml").unwrap_or_else(|e| panic!("{e}\n{text}"));
    // SI numbers are written exactly.
    assert_eq!(back.reference_condition, spec.reference_condition);

    // An estimated condition needs a note; the note is kept.
    let base = std::fs::read_to_string(&glider).unwrap();
    let estimated = base.replace(
        "altitude_ft = 3000\nsource = \"book\"",
        "altitude_ft = 3000\nsource = \"estimated\"\nnote = \"typical cruise\"",
    );
    let spec = parse_aircraft(&estimated, "estimated.toml").unwrap();
    let r = spec.reference_condition.clone().unwrap();
    assert_eq!(
        (r.source.as_str(), r.note.as_deref()),
        ("estimated", Some("typical cruise"))
    );
    let back = parse_aircraft(&write_aircraft(&spec, ""), "written.toml").unwrap();
    assert_eq!(back.reference_condition, spec.reference_condition);
    let e = parse_aircraft(
        &estimated.replace("note = \"typical cruise\"\n", ""),
        "x.toml",
    )
    .unwrap_err();
    assert_eq!(
        (e.line, e.field.as_str()),
        (12, "reference_condition.source")
    );
    assert!(e.reason.contains("needs a `note`"), "{e}");
    // Exactly one spelling of each quantity; the source must be a citation key.
    let e = parse_aircraft(
        &base.replace("airspeed_kt = 100", "airspeed_kt = 100\nairspeed_mps = 51"),
        "x.toml",
    )
    .unwrap_err();
    assert_eq!(e.field, "reference_condition.airspeed_mps");
    assert!(e.reason.contains("give exactly one of"), "{e}");
    let e = parse_aircraft(&base.replace("altitude_ft = 3000\n", ""), "x.toml").unwrap_err();
    assert_eq!(
        (e.line, e.field.as_str()),
        (9, "reference_condition.altitude_m")
    );
    let e = parse_aircraft(
        &base.replace("airspeed_kt = 100", "airspeed_kt = -1"),
        "x.toml",
    )
    .unwrap_err();
    assert!(e.reason.contains("the airspeed must be positive"), "{e}");
    let e = parse_aircraft(
        &base.replace(
            "altitude_ft = 3000\nsource = \"book\"",
            "altitude_ft = 3000\nsource = \"bok\"",
        ),
        "x.toml",
    )
    .unwrap_err();
    assert_eq!(e.field, "reference_condition.source");
    // No reference condition: None, and none written.
    let start = base.find("[reference_condition]").unwrap();
    let end = base.find("[geometry]").unwrap();
    let without = format!("{}{}", &base[..start], &base[end..]);
    let spec = parse_aircraft(&without, "x.toml").unwrap();
    assert_eq!(spec.reference_condition, None);
    assert!(!write_aircraft(&spec, "").contains("reference_condition"));
}

#[test]
fn shipped_aircraft_state_their_reference_condition() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/aircraft");
    for (file, airspeed_mps, altitude_m, source) in [
        ("navion.toml", 176.0 * FT, 0.0, "nelson"),
        ("cessna172.toml", 110.0 * KT, 5000.0 * FT, "estimated"),
        (
            "boeing747_cruise.toml",
            871.0 * FT,
            40_000.0 * FT,
            "heffley_jewell",
        ),
        ("gtm_t2.toml", 44.16, 0.0, "gtm"),
    ] {
        let spec = load_aircraft(&dir.join(file)).unwrap_or_else(|e| panic!("{e}"));
        let r = spec
            .reference_condition
            .unwrap_or_else(|| panic!("{file}: no [reference_condition]"));
        assert_eq!(
            (r.airspeed_mps, r.altitude_m, r.source.as_str()),
            (airspeed_mps, altitude_m, source),
            "{file}"
        );
    }
}
