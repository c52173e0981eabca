//! `[[inputs]]` on DAVE-ML variables take every kind `[[inputs]]` on channels do, with the
//! same keys and meaning (docs/scenario-format.md): the same entry on a DAVE-ML variable and on
//! the throttle (whose amplitude, a fraction, is not converted either) gives the same signal;
//! the values follow the shapes' definitions; the errors name the line and field.
//!
//! The scenario is case 13.1's (scenarios/nesc/atmos_13p1_*.toml, RK4 at 0.005 s) with its
//! DAVE-ML paths made absolute in $WINDAXIS_NESC_DIR (default the repository's data/nesc); a
//! missing one fails the tests.

mod common;

use std::f64::consts::{PI, TAU};
use std::path::{Path, PathBuf};

use windaxis_scenario::daveml_scenario::{DavemlScenario, load_daveml_scenario};
use windaxis_scenario::scenario::InputTarget;
use windaxis_scenario::signals::Signal;
use windaxis_scenario::{FileError, Scenario, parse_scenario};

const DEG: f64 = PI / 180.0;

/// Case 13.1 with `inputs` in place of its `[[inputs]]`, written to a scratch file.
fn vehicle_scenario(name: &str, inputs: &str) -> Option<(PathBuf, String)> {
    let nesc = common::nesc_dir()?;
    let template = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenarios/nesc/atmos_13p1_subsonic_altitude_change_f16.toml"),
    )
    .unwrap();
    let start = template.find("[[inputs]]").unwrap();
    let end = template.find("[earth]").unwrap();
    let text = format!("{}{inputs}\n{}", &template[..start], &template[end..])
        .replace("\"models/", &format!("\"{}/models/", nesc.display()))
        .replace("\"data/", &format!("\"{}/data/", nesc.display()));
    let dir = std::env::temp_dir().join(format!("windaxis-vehicle-inputs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, &text).unwrap();
    Some((path, text))
}

fn load(name: &str, inputs: &str) -> Option<DavemlScenario> {
    let (path, _) = vehicle_scenario(name, inputs)?;
    Some(load_daveml_scenario(&path).unwrap_or_else(|e| panic!("{e}")))
}

/// The error of case 13.1 with `inputs`, and the text written.
fn load_error(name: &str, inputs: &str) -> Option<(FileError, PathBuf, String)> {
    let (path, text) = vehicle_scenario(name, inputs)?;
    match load_daveml_scenario(&path) {
        Ok(_) => panic!("{name}: accepted"),
        Err(e) => Some((e, path, text)),
    }
}

/// An aircraft scenario (the glider of the crate's test data) with `inputs`, RK4 at 0.005 s.
fn aircraft_scenario(inputs: &str) -> Result<Scenario, FileError> {
    let text = format!(
        "schema_version = 1\nname = \"channels\"\naircraft = \"../aircraft/glider.toml\"\n[initial]\nairspeed_mps = 50\naltitude_m = 1000\n[simulation]\nduration_s = 180\nintegrator = \"rk4\"\nstep_s = 0.005\n{inputs}"
    );
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/scenarios/good/channels.toml");
    parse_scenario(&text, &path)
}

/// The 1-based line of the `n`-th (0-based) line of `text` that starts with `prefix`.
fn line_of(text: &str, prefix: &str, n: usize) -> usize {
    text.lines()
        .enumerate()
        .filter(|(_, l)| l.starts_with(prefix))
        .nth(n)
        .unwrap_or_else(|| panic!("no line {n} starting with {prefix}"))
        .0
        + 1
}

fn signal_of<'a>(s: &'a DavemlScenario, variable: &str) -> &'a Signal {
    &s.vehicle
        .inputs
        .iter()
        .find(|d| d.target == InputTarget::Variable(variable.to_owned()))
        .unwrap_or_else(|| panic!("no input on {variable}"))
        .signal
}

#[track_caller]
fn assert_close(a: f64, b: f64, tolerance: f64) {
    assert!((a - b).abs() <= tolerance, "{a} != {b} (±{tolerance})");
}

/// The kind keys of one entry of every kind (docs/scenario-format.md, `[[inputs]]`), all on
/// the 0.005 s grid.
const KIND_BODIES: [&str; 7] = [
    "kind = \"step\"\nstart_s = 5.0\n",
    "kind = \"pulse\"\nstart_s = 5.0\nwidth_s = 0.25\n",
    "kind = \"doublet\"\nstart_s = 5.0\nwidth_s = 1.5\n",
    "kind = \"3-2-1-1\"\nstart_s = 60.0\nunit_s = 2.0\n",
    "kind = \"ramp\"\nstart_s = 5.0\nduration_s = 10.0\n",
    "kind = \"sine\"\nstart_s = 20.0\nfrequency_hz = 0.1\nduration_s = 30.0\nphase_deg = 30.0\n",
    "kind = \"chirp\"\nstart_s = 100.0\nduration_s = 20.0\nstart_frequency_hz = 0.05\nend_frequency_hz = 0.5\nsweep = \"logarithmic\"\n",
];

/// Every kind on a variable gives the signal the same entry gives on the throttle, whose
/// amplitude is unconverted too, component for component.
#[test]
fn every_kind_on_a_variable_is_the_kind_on_a_channel() {
    for body in KIND_BODIES {
        let Some(v) = load(
            "kind.toml",
            &format!("[[inputs]]\nvariable = \"altitudeMslCommand\"\n{body}amplitude = 0.25\n"),
        ) else {
            return;
        };
        let a = aircraft_scenario(&format!(
            "[[inputs]]\nchannel = \"throttle\"\n{body}amplitude = 0.25\n"
        ))
        .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(v.vehicle.inputs.len(), 1);
        assert_eq!(
            v.vehicle.inputs[0].target,
            InputTarget::Variable("altitudeMslCommand".to_owned())
        );
        assert_eq!(
            v.vehicle.inputs[0].signal, a.vehicle.inputs.throttle,
            "{body}"
        );
    }
}

/// A sine and a 3-2-1-1 on DAVE-ML variables (with the template's step, which they sum with)
/// against their definitions, in the variables' own units (ft, deg): no conversion, where the
/// same amplitude on the rudder (`amplitude_deg`) is converted to rad.
#[test]
fn sine_and_3211_on_variables_follow_their_definitions() {
    let sine = "kind = \"sine\"\nstart_s = 20.0\nfrequency_hz = 0.1\nduration_s = 30.0\nphase_deg = 30.0\n";
    let doublet3211 = "kind = \"3-2-1-1\"\nstart_s = 60.0\nunit_s = 2.0\n";
    let Some(v) = load(
        "sine_3211.toml",
        &format!(
            "[[inputs]]\nvariable = \"altitudeMslCommand\"\nkind = \"step\"\nstart_s = 5.0\namplitude = 100.0\n\n\
             [[inputs]]\nvariable = \"altitudeMslCommand\"\n{sine}amplitude = 50.0\n\n\
             [[inputs]]\nvariable = \"trueBaseCourseCommand\"\n{doublet3211}amplitude = 2.0\n"
        ),
    ) else {
        return;
    };
    // Entries on the same variable sum: two variables, altitude with two components.
    assert_eq!(v.vehicle.inputs.len(), 2);
    let altitude = signal_of(&v, "altitudeMslCommand");
    assert_eq!(altitude.components.len(), 2);
    // 100 ft from 5 s; + 50 sin(2π · 0.1 Hz · (t − 20 s) + 30°) on [20 s, 50 s).
    let sine_ft = |t: f64| 50.0 * (TAU * 0.1 * (t - 20.0) + PI / 6.0).sin();
    for (t, expected) in [
        (4.995, 0.0),
        (5.0, 100.0),
        (19.995, 100.0),
        (20.0, 125.0), // 50 sin 30°
        (22.5, 100.0 + sine_ft(22.5)),
        (37.3, 100.0 + sine_ft(37.3)),
        (50.0, 100.0), // the end is exclusive
    ] {
        assert_close(altitude.value(t), expected, 1e-12);
    }
    // 22.5 s is a quarter period after 20 s: 50 sin(90° + 30°) = 25√3.
    assert_close(altitude.value(22.5), 100.0 + 25.0 * 3f64.sqrt(), 1e-12);
    // 2 deg (the command's unit): +A for 3 units of 2 s, −A for 2, +A for 1, −A for 1.
    let course = signal_of(&v, "trueBaseCourseCommand");
    for (t, expected) in [
        (59.995, 0.0),
        (60.0, 2.0),
        (65.995, 2.0),
        (66.0, -2.0),
        (69.995, -2.0),
        (70.0, 2.0),
        (72.0, -2.0),
        (73.995, -2.0),
        (74.0, 0.0),
    ] {
        assert_eq!(course.value(t), expected, "t = {t}");
    }
    // The same entries on aircraft channels: amplitude_deg on the rudder is converted to rad.
    let a = aircraft_scenario(&format!(
        "[[inputs]]\nchannel = \"rudder\"\n{sine}amplitude_deg = 50.0\n\n[[inputs]]\nchannel = \"aileron\"\n{doublet3211}amplitude_deg = 2.0\n"
    ))
    .unwrap_or_else(|e| panic!("{e}"));
    for t in [20.0, 22.5, 37.3, 50.0, 60.0, 66.0, 70.0, 72.0, 74.0] {
        // The variable's sine, less the step, in degrees.
        assert_close(
            a.vehicle.inputs.rudder.value(t),
            (altitude.value(t) - 100.0) * DEG,
            1e-14,
        );
        assert_close(
            a.vehicle.inputs.aileron.value(t),
            course.value(t) * DEG,
            1e-15,
        );
    }
}

const SINE: &str = "[[inputs]]\nvariable = \"altitudeMslCommand\"\nkind = \"step\"\nstart_s = 5.0\namplitude = 100.0\n\n[[inputs]]\nvariable = \"altitudeMslCommand\"\nkind = \"sine\"\nstart_s = 20.0\nfrequency_hz = 0.1\namplitude = 50.0\n";

/// Bad entries: FILE:LINE:COL: FIELD: REASON at the key (or the entry's header when a key is
/// missing), with the reasons of `[[inputs]]` (`variable` for `channel`).
#[test]
fn bad_vehicle_inputs_name_the_line_and_field() {
    // A key of another kind.
    let Some((e, path, text)) = load_error(
        "foreign_key.toml",
        &SINE.replace(
            "frequency_hz = 0.1\n",
            "frequency_hz = 0.1\nwidth_s = 1.0\n",
        ),
    ) else {
        return;
    };
    assert_eq!(e.file, path.display().to_string());
    assert_eq!(
        (e.line, e.column, e.field.as_str()),
        // At the value, after `width_s = `.
        (line_of(&text, "width_s", 0), 11, "inputs[1].width_s")
    );
    assert_eq!(
        e.reason,
        "`width_s` does not belong to kind = \"sine\" (its keys: `variable`, `kind`, `start_s`, `frequency_hz`, `duration_s`, `phase_deg`, `amplitude`)"
    );
    // The aircraft parser says the same of the same entry on a channel.
    let a = aircraft_scenario(
        "[[inputs]]\nchannel = \"throttle\"\nkind = \"sine\"\nstart_s = 20.0\nfrequency_hz = 0.1\nwidth_s = 1.0\namplitude = 0.5\n",
    )
    .unwrap_err();
    assert_eq!(a.reason.replace("`channel`", "`variable`"), e.reason);

    // A missing required key: at the entry's header.
    let (e, _, text) = load_error(
        "missing_frequency.toml",
        &SINE.replace("frequency_hz = 0.1\n", ""),
    )
    .unwrap();
    assert_eq!(
        (e.line, e.field.as_str()),
        (line_of(&text, "[[inputs]]", 1), "inputs[1].frequency_hz")
    );
    assert_eq!(
        e.reason,
        "missing field `frequency_hz`: kind = \"sine\" needs `start_s`, `frequency_hz`, `amplitude`"
    );

    // A breakpoint off the 0.005 s RK4 grid.
    let (e, _, text) = load_error(
        "off_grid.toml",
        &SINE.replace("start_s = 20.0\n", "start_s = 20.0025\n"),
    )
    .unwrap();
    let header = line_of(&text, "[[inputs]]", 1);
    assert_eq!(
        (e.line, e.field.as_str()),
        (line_of(&text, "start_s = 20.0025", 0), "inputs[1].start_s")
    );
    assert_eq!(
        e.reason,
        format!(
            "the sine on altitudeMslCommand of inputs[1] (line {header}) switches at t = 20.0025 s, which is not on the 0.005 s step grid of integrator = \"rk4\"; nearest valid times are 20 s and 20.005 s"
        )
    );

    // An unknown kind lists all seven.
    let (e, _, text) = load_error(
        "unknown_kind.toml",
        &SINE.replace("kind = \"sine\"", "kind = \"square\""),
    )
    .unwrap();
    assert_eq!(
        (e.line, e.field.as_str()),
        (line_of(&text, "kind = \"square\"", 0), "inputs[1].kind")
    );
    assert_eq!(
        e.reason,
        "unknown value \"square\"; accepted: \"step\", \"pulse\", \"doublet\", \"3-2-1-1\", \"ramp\", \"sine\", \"chirp\""
    );

    // A missing amplitude.
    let (e, _, _) = load_error(
        "missing_amplitude.toml",
        &SINE.replace("amplitude = 50.0\n", ""),
    )
    .unwrap();
    assert_eq!(e.field, "inputs[1].amplitude");
    assert!(e.reason.starts_with("missing field `amplitude`"), "{e}");
}
