//! NESC 6-DOF check cases 1, 2, 3, 4, 6 and 9 (NASA/TM-2015-218675): each scenario in
//! scenarios/nesc/ flown by `windaxis check-case` and compared with the NESC reference
//! trajectories (SIM 04, 05, 06 are the consensus; data in $WINDAXIS_NESC_DIR, default the
//! repository's data/nesc). Pass = max |ours − reference| ≤ max(spread, floor) per variable, the
//! criterion of the issue (floors: altitude 0.01 ft, angles 0.01°, rates 0.001 °/s, velocities
//! 0.01 ft/s).

mod common;

use std::path::PathBuf;

use common::{nesc_dir, root, scratch, windaxis, without_geodetic_position};

fn check(case: &str) -> serde_json::Value {
    let Some(dir) = nesc_dir() else {
        return serde_json::Value::Null;
    };
    let mcap = scratch("nesc", &format!("{case}.mcap"));
    let csv = scratch("nesc", &format!("{case}.csv"));
    let out = windaxis()
        .current_dir(root())
        .env("WINDAXIS_NESC_DIR", &dir)
        .args([
            "check-case",
            &format!("scenarios/nesc/{case}.toml"),
            "--json",
            "-o",
        ])
        .arg(&mcap)
        .arg("--csv")
        .arg(&csv)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{case}: exit {:?}\n{}\n{stdout}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(json["passed"], true);
    // A real MCAP: it reads back through the same verifier the log tests use.
    let summary = windaxis_log::verify::verify(&std::fs::read(&mcap).unwrap()).unwrap();
    let state = &summary.channels["/daveml/state"];
    assert!(state.messages > 100, "{summary:?}");
    json
}

/// The variables every case must judge (not merely show), and the report's own numbers.
fn assert_judged(json: &serde_json::Value, names: &[&str]) {
    if json.is_null() {
        return;
    }
    let vars = json["report"]["variables"].as_array().unwrap();
    for name in names {
        let v = vars
            .iter()
            .find(|v| v["name"] == *name)
            .unwrap_or_else(|| panic!("{name} not compared"));
        assert_eq!(v["verdict"], "pass", "{v:#}");
        let tolerance = v["tolerance"].as_f64().unwrap();
        for r in v["per_reference"].as_array().unwrap() {
            if r["consensus"] == true {
                let d = r["max_abs_diff"].as_f64().unwrap();
                assert!(
                    d <= tolerance,
                    "{name} vs {}: {d} > {tolerance}",
                    r["label"]
                );
            }
        }
    }
}

const TRANSLATION: [&str; 7] = [
    "altitudeMsl_ft",
    "latitude_deg",
    "longitude_deg",
    "feVelocity_ft_s_X",
    "feVelocity_ft_s_Y",
    "feVelocity_ft_s_Z",
    "localGravity_ft_s2",
];
const ROTATION: [&str; 6] = [
    "eulerAngle_deg_Yaw",
    "eulerAngle_deg_Pitch",
    "eulerAngle_deg_Roll",
    "bodyAngularRateWrtEi_deg_s_Roll",
    "bodyAngularRateWrtEi_deg_s_Pitch",
    "bodyAngularRateWrtEi_deg_s_Yaw",
];

#[test]
fn case_01_dropped_sphere_wgs84() {
    let j = check("atmos_01_dropped_sphere");
    assert_judged(&j, &TRANSLATION);
    assert_judged(&j, &ROTATION);
}

#[test]
fn case_02_tumbling_brick_no_damping() {
    let j = check("atmos_02_tumbling_brick_no_damping");
    assert_judged(&j, &TRANSLATION);
    assert_judged(&j, &ROTATION);
}

#[test]
fn case_03_tumbling_brick_with_damping() {
    let j = check("atmos_03_tumbling_brick_damping");
    assert_judged(&j, &TRANSLATION);
    assert_judged(&j, &ROTATION);
    assert_judged(
        &j,
        &[
            "aero_bodyMoment_ftlbf_L",
            "aero_bodyMoment_ftlbf_M",
            "aero_bodyMoment_ftlbf_N",
        ],
    );
}

#[test]
fn case_04_dropped_sphere_round_nonrotating_earth() {
    let j = check("atmos_04_dropped_sphere_round_nonrotating");
    assert_judged(&j, &TRANSLATION);
    assert_judged(&j, &ROTATION);
    assert_judged(
        &j,
        &["aero_bodyForce_lbf_X", "dynamicPressure_lbf_ft2", "mach"],
    );
}

#[test]
fn case_06_dropped_sphere_ellipsoidal_earth() {
    let j = check("atmos_06_dropped_sphere_ellipsoidal");
    assert_judged(&j, &TRANSLATION);
    assert_judged(&j, &ROTATION);
}

#[test]
fn case_09_eastward_cannonball() {
    let j = check("atmos_09_eastward_cannonball");
    assert_judged(&j, &TRANSLATION);
    assert_judged(&j, &ROTATION);
    assert_judged(
        &j,
        &[
            "aero_bodyForce_lbf_X",
            "aero_bodyForce_lbf_Z",
            "dynamicPressure_lbf_ft2",
        ],
    );
}

/// Case 11: the F-16 trimmed by windaxis over the rotating Earth reproduces the references'
/// initial pitch (SIM 05 2.638926°, SIM 04 2.638726°: Atmos_11_sim_0{4,5}.csv, t = 0) and flies
/// 180 s within their spread (altitude ≈ 0.15 ft).
#[test]
fn case_11_f16_trim_and_180_s_of_flight() {
    let j = check("atmos_11_trim_check_subsonic_f16");
    assert_judged(&j, &TRANSLATION[..6]);
    assert_judged(&j, &ROTATION);
    assert_judged(
        &j,
        &["aero_bodyForce_lbf_X", "aero_bodyForce_lbf_Z", "mach"],
    );
    let Some(dir) = nesc_dir() else { return };
    let out = windaxis()
        .current_dir(root())
        .env("WINDAXIS_NESC_DIR", &dir)
        .args([
            "check-case",
            "scenarios/nesc/atmos_11_trim_check_subsonic_f16.toml",
            "-o",
        ])
        .arg(scratch("nesc", "trim11.mcap"))
        .arg("--csv")
        .arg(scratch("nesc", "trim11.csv"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    let alpha: f64 = stderr
        .split("pitch - flight path = ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no trim line in: {stderr}"));
    assert!((alpha - 2.638_926).abs() < 5e-5, "trim pitch {alpha}°");
    // The longitudinal residuals are zeroed (u̇, ẇ to 1e-10 m/s²).
    assert!(stderr.contains("residual u', v', w' = "), "{stderr}");
}

/// Case 13.1: the F-16 with its SAS and autopilot from F16_control.dml, trimmed with the loop
/// closed, climbs on a +100 ft altitude command within the SIM 04/05 spread.
#[test]
fn case_13p1_f16_closed_loop_altitude_change() {
    let j = check("atmos_13p1_subsonic_altitude_change_f16");
    assert_judged(&j, &TRANSLATION[..6]);
    assert_judged(&j, &ROTATION);
}

fn write_scenario(name: &str, text: &str) -> PathBuf {
    let path = scratch("nesc", name);
    std::fs::write(&path, text).unwrap();
    path
}

const MINIMAL: &str = r#"schema_version = 1
name = "bad"

[vehicle]
daveml = ["models/cannonball_aero.dml", "models/cannonball_inertia.dml"]

[earth]
model = "wgs84"

[initial]
altitude_ft = 1000.0

[simulation]
duration_s = 1.0
"#;

fn expect_input_error(name: &str, text: &str, needle: &str) {
    let Some(dir) = nesc_dir() else { return };
    let path = write_scenario(name, text);
    let out = windaxis()
        .env("WINDAXIS_NESC_DIR", &dir)
        .arg("check-case")
        .arg(&path)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains(needle), "expected `{needle}` in: {stderr}");
    assert!(stderr.contains(&path.display().to_string()), "{stderr}");
}

#[test]
fn bad_daveml_scenarios_are_input_errors_naming_line_and_field() {
    expect_input_error(
        "unknown_earth.toml",
        &MINIMAL.replace("model = \"wgs84\"", "model = \"wgs72\""),
        ":8:9: earth.model: unknown value \"wgs72\"",
    );
    expect_input_error(
        "missing_file.toml",
        &MINIMAL.replace("cannonball_aero.dml", "no_such.dml"),
        "vehicle.daveml[0]: cannot find `models/no_such.dml`",
    );
    expect_input_error(
        "unknown_constant.toml",
        &MINIMAL.replace(
            "cannonball_inertia.dml\"]",
            "cannonball_inertia.dml\"]\nset = { noSuchVariable = 1.0 }",
        ),
        ":6:26: vehicle.set.noSuchVariable: `noSuchVariable` names no free variable",
    );
    // Names are checked against the files once they are wired, and reported at their key.
    expect_input_error(
        "driven_unknown.toml",
        &format!(
            "{MINIMAL}\n[[inputs]]\nvariable = \"noSuchInput\"\nkind = \"step\"\nstart_s = 0.5\namplitude = 1.0\n"
        ),
        ":17:12: inputs[0].variable: `noSuchInput` names no free variable",
    );
    expect_input_error(
        "unknown_adjust.toml",
        &MINIMAL.replace(
            "[initial]\naltitude_ft = 1000.0",
            "[initial]\nmode = \"trim\"\naltitude_ft = 1000.0\nairspeed_fps = 100.0\n\n[trim]\nadjust = [\"noSuchControl\"]",
        ),
        ":16:11: trim.adjust[0]: `noSuchControl` is not a free variable",
    );
    // `[vehicle.feed_start_s]`: only a simulator-fed variable, only on the RK4 step grid.
    expect_input_error(
        "feed_start_unfed.toml",
        &format!("{MINIMAL}\n[vehicle.feed_start_s]\ntotalCoefficientOfDrag = 0.5\n"),
        ":17:26: vehicle.feed_start_s.totalCoefficientOfDrag: `totalCoefficientOfDrag` is not fed by a simulator signal",
    );
    expect_input_error(
        "feed_start_off_grid.toml",
        &format!("{MINIMAL}\n[vehicle.feed_start_s]\ntrueAirspeed = 0.005\n"),
        ":17:16: vehicle.feed_start_s.trueAirspeed: the feed of `trueAirspeed` starts at t = 0.005 s, which is not on the 0.01 s step grid of integrator = \"rk4\"; nearest valid times are 0 s and 0.01 s",
    );
    // A missing reference stops check-case (it compares), not validate or run.
    let missing_ref = format!("{MINIMAL}\n[check]\nreferences = [\"data/no_such.csv\"]\n");
    expect_input_error(
        "missing_reference.toml",
        &missing_ref,
        ":17:15: check.references[0]: cannot find `data/no_such.csv`",
    );
    if let Some(dir) = nesc_dir() {
        let out = windaxis()
            .env("WINDAXIS_NESC_DIR", &dir)
            .arg("validate")
            .arg(write_scenario(
                "missing_reference_validate.toml",
                &missing_ref,
            ))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{stderr}");
        assert!(
            stderr.contains("note: ") && stderr.contains("no_such.csv"),
            "{stderr}"
        );
    }
    expect_input_error(
        "sphere_key_on_wgs84.toml",
        &MINIMAL.replace("model = \"wgs84\"", "model = \"wgs84\"\nradius_ft = 1.0"),
        "earth.radius_ft",
    );
}

/// The DAVE-ML trim reproduces the F-16 package's own design trim when flown in that trim's
/// environment: F16_control.dml's initial values (`trimmedAlpha` 2.653813535°,
/// `trimmedPilotControl_long` 0.1296382327486013 → elevator −25 × that = −3.2409558°,
/// `trimmedPilotControl_throttle` 0.1390191130965607 → PLA 13.90191 %) come from a
/// constant-gravity flat-Earth trim at the case-11 condition (10 013 ft, 565.685 ft/s, c.g. 25 %);
/// here the case-11 scenario on a flat Earth with Stevens & Lewis's g = 32.17 ft/s².
#[test]
fn case_11_trim_on_a_flat_earth_reproduces_the_packages_design_trim() {
    let Some(dir) = nesc_dir() else { return };
    let case = std::fs::read_to_string(
        root().join("scenarios/nesc/atmos_11_trim_check_subsonic_f16.toml"),
    )
    .unwrap();
    let flat = case
        .replacen(
            "model = \"wgs84\"",
            "model = \"flat\"\ngravity_fps2 = 32.17",
            1,
        )
        .split("[check]")
        .next()
        .unwrap()
        .to_string();
    let path = write_scenario("flat_11.toml", &without_geodetic_position(&flat));
    let out = windaxis()
        .current_dir(root())
        .env("WINDAXIS_NESC_DIR", &dir)
        .arg("validate")
        .arg(&path)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let value = |after: &str| -> f64 {
        stdout
            .split(after)
            .nth(1)
            .and_then(|r| r.split(' ').next())
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("no `{after}` in: {stdout}"))
    };
    let alpha = value("pitch - flight path = ");
    let elevator = value("elevatorDeflection = ");
    let pla = value("powerLeverAngle = ");
    assert!((alpha - 2.653_813_535).abs() < 5e-4, "alpha {alpha}°");
    assert!(
        (elevator + 25.0 * 0.129_638_232_748_601_3).abs() < 5e-4,
        "elevator {elevator}°"
    );
    assert!((pla - 13.901_911_309_656_07).abs() < 5e-3, "PLA {pla} %");
}

/// `validate` loads, wires and trims a DAVE-ML scenario; commands that need an aircraft file
/// refuse it with the commands that take it (exit 2).
#[test]
fn validate_takes_daveml_scenarios_and_compare_refuses_them() {
    let Some(dir) = nesc_dir() else { return };
    let scenario = "scenarios/nesc/atmos_11_trim_check_subsonic_f16.toml";
    let out = windaxis()
        .current_dir(root())
        .env("WINDAXIS_NESC_DIR", &dir)
        .args(["validate", scenario])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("valid — DAVE-ML vehicle of 3 file(s)"),
        "{stdout}"
    );
    assert!(
        stdout.contains("alpha = pitch - flight path = 2.6389"),
        "{stdout}"
    );
    // `modes` takes it (tests/daveml_modes.rs).
    for command in ["compare", "sweep"] {
        let out = windaxis()
            .current_dir(root())
            .env("WINDAXIS_NESC_DIR", &dir)
            .args([command, scenario])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{command}: {stderr}");
        assert!(
            stderr.contains("a DAVE-ML vehicle scenario"),
            "{command}: {stderr}"
        );
    }
}

/// `[vehicle] log` writes DAVE-ML variables as extra CSV columns, in their own units: case
/// 13.1's `autopilotAltitudeError` is F16_control.dml's altMsl − altCmd, so at every sample it
/// equals the altitude column less the command (10 013 ft, +100 ft from t = 5 s).
#[test]
fn logged_daveml_variables_are_csv_columns() {
    let Some(dir) = nesc_dir() else { return };
    let case = std::fs::read_to_string(
        root().join("scenarios/nesc/atmos_13p1_subsonic_altitude_change_f16.toml"),
    )
    .unwrap()
    .replacen(
        "[vehicle]\n",
        "[vehicle]\nlog = [\"autopilotAltitudeError\", \"elevatorDeflection\"]\n",
        1,
    )
    .replacen("duration_s = 180.0", "duration_s = 20.0", 1);
    let path = write_scenario("logged.toml", &case);
    let t = common::run_case(&dir, &path, "nesc", "logged");
    let col = |name: &str| {
        t.names
            .iter()
            .position(|n| n == name)
            .unwrap_or_else(|| panic!("{name}"))
    };
    let (time, h, err, el) = (
        col("time"),
        col("altitudeMsl_ft"),
        col("autopilotAltitudeError_ft"),
        col("elevatorDeflection_deg"),
    );
    assert_eq!(t.rows.len(), 2001);
    for row in t.rows.iter().filter(|r| (r[time] - 5.0).abs() > 1e-9) {
        let command = 10_013.0 + if row[time] > 5.0 { 100.0 } else { 0.0 };
        assert!(
            (row[err] - (row[h] - command)).abs() < 1e-6,
            "t = {}: error {} ft, altitude {} ft",
            row[time],
            row[err],
            row[h]
        );
        assert!(row[el].abs() <= 25.0, "elevator {}", row[el]);
    }
}

/// `check-case` with no reference flies the case but compares nothing: a distinct outcome,
/// exit 3 and `"verdict": "not compared"` (never exit 0, which means every judged variable
/// passed). With references the JSON verdict is "pass" (exit 0) or "fail" (exit 1).
#[test]
fn check_case_without_references_exits_3_not_compared() {
    let Some(dir) = nesc_dir() else { return };
    let path = write_scenario("no_references.toml", MINIMAL);
    let csv = scratch("nesc", "no_references.csv");
    let out = windaxis()
        .env("WINDAXIS_NESC_DIR", &dir)
        .arg("check-case")
        .arg(&path)
        .arg("--json")
        .arg("-o")
        .arg(scratch("nesc", "no_references.mcap"))
        .arg("--csv")
        .arg(&csv)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("nothing compared"), "{stderr}");
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["verdict"], "not compared", "{json:#}");
    assert_eq!(json["passed"], false);
    // The case was flown: 1 s at the default 0.01 s step, logged at the default 50 Hz.
    let rows = std::fs::read_to_string(&csv).unwrap().lines().count();
    assert_eq!(rows, 1 + 51);

    let out = windaxis()
        .env("WINDAXIS_NESC_DIR", &dir)
        .arg("check-case")
        .arg(&path)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stdout).contains("NOT COMPARED"));
}
