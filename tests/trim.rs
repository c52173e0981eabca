//! `windaxis trim` (and `modes`) on every kind of file: an aircraft file, an aircraft scenario
//! (its own trim condition) and a DAVE-ML vehicle scenario (its wings-level `[initial]` trim),
//! with the command line's condition changes meaning what the same edit of `[initial]` means.
//! References: the same trim reached another way (the aircraft file at the scenario's
//! condition; the scenario file edited), and the lift balance (at the same weight and density a
//! faster trim needs a smaller lift coefficient, so a smaller α on the lift curve's slope); the
//! α breakpoints of the NESC F-16's F16_aero.dml (ALPHA1, −10 … 45 deg).

mod common;

use std::path::Path;

use common::{json_stdout, nesc_dir, root, scratch, windaxis};

const CASE_11: &str = "scenarios/nesc/atmos_11_trim_check_subsonic_f16.toml";

fn run_json(args: &[&str], file: &Path) -> serde_json::Value {
    let out = windaxis()
        .current_dir(root())
        .env("WINDAXIS_NESC_DIR", nesc_dir().unwrap())
        .args(args)
        .arg(file)
        .arg("--json")
        .output()
        .unwrap();
    json_stdout(&out)
}

/// Case 11 with its `[initial]` airspeed replaced by `airspeed_mps`, as a file.
fn case_11_at(airspeed_mps: f64) -> std::path::PathBuf {
    let text = std::fs::read_to_string(root().join(CASE_11)).unwrap();
    let line = text
        .lines()
        .find(|l| l.starts_with("airspeed_fps"))
        .unwrap();
    let edited = text.replace(line, &format!("airspeed_mps = {airspeed_mps}"));
    let path = scratch("trim", &format!("case_11_at_{airspeed_mps}.toml"));
    std::fs::write(&path, edited).unwrap();
    path
}

#[test]
fn an_aircraft_scenario_trims_as_its_aircraft_at_its_condition() {
    // scenarios/dutch_roll_rudder_doublet.toml: the GTM T2 at 44.2 m/s, 300 m, calm air, no
    // overrides.
    let from_scenario = run_json(
        &["trim"],
        &root().join("scenarios/dutch_roll_rudder_doublet.toml"),
    );
    let from_aircraft = run_json(
        &["trim", "--airspeed-mps", "44.2", "--altitude-m", "300"],
        &root().join("scenarios/aircraft/gtm_t2.toml"),
    );
    assert_eq!(from_scenario, from_aircraft);
    // A change on the command line is the same change of [initial].
    let banked = run_json(
        &["trim", "--bank-deg", "20"],
        &root().join("scenarios/dutch_roll_rudder_doublet.toml"),
    );
    assert!(
        (banked["bank_deg"].as_f64().unwrap() - 20.0).abs() < 1e-9,
        "{banked}"
    );
}

#[test]
fn a_daveml_trim_at_a_changed_airspeed_is_the_trim_of_the_edited_scenario() {
    let own = run_json(&["trim"], &root().join(CASE_11));
    let faster = run_json(&["trim", "--airspeed-mps", "200"], &root().join(CASE_11));
    let edited = run_json(&["trim"], &case_11_at(200.0));
    assert_eq!(faster["alpha_deg"], edited["alpha_deg"]);
    assert_eq!(faster["adjusted"], edited["adjusted"]);
    // Converged: the longitudinal residuals the trim zeroes (u̇, ẇ, q̇).
    for key in ["u_dot_mps2", "w_dot_mps2", "q_dot_rps2"] {
        let r = faster["residuals"][key].as_f64().unwrap();
        assert!(r.abs() < 1e-9, "{key} = {r}");
    }
    // 200 m/s against the case's 172.4 m/s (565.685 ft/s): less lift coefficient, less α.
    let (a_own, a_fast) = (
        own["alpha_deg"].as_f64().unwrap(),
        faster["alpha_deg"].as_f64().unwrap(),
    );
    assert!(a_fast < a_own - 0.5, "α {a_fast} at 200 m/s vs {a_own}");
    // The poles there are those of the edited scenario.
    let poles = |args: &[&str], file: &Path| run_json(args, file)["poles"].clone();
    assert_eq!(
        poles(&["modes", "--airspeed-mps", "200"], &root().join(CASE_11)),
        poles(&["modes"], &case_11_at(200.0))
    );
}

#[test]
fn what_a_daveml_vehicle_cannot_trim_for_is_refused() {
    let refused = |args: &[&str], file: &str| {
        let out = windaxis()
            .current_dir(root())
            .env("WINDAXIS_NESC_DIR", nesc_dir().unwrap())
            .args(args)
            .arg(file)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?} {file}");
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    assert!(refused(&["trim", "--bank-deg", "10"], CASE_11).contains("--bank-deg"));
    // The limits of [initial], named by the option, at the file.
    let gtm = "scenarios/aircraft/gtm_t2.toml";
    let e = refused(&["trim", "--airspeed-mps=-5", "--altitude-m", "0"], gtm);
    assert!(
        e.contains(&format!(
            "{gtm}: --airspeed-mps = -5: the airspeed must be > 0"
        )),
        "{e}"
    );
    let e = refused(&["modes", "--flight-path-deg", "95"], CASE_11);
    assert!(
        e.contains("--flight-path-deg = 95: the flight-path angle"),
        "{e}"
    );
    assert!(refused(&["trim", "--model", "legacy"], CASE_11).contains("--model"));
    // Too slow for the F-16's data: the balance needs α beyond the last breakpoint of
    // F16_aero.dml's ALPHA1 (−10 … 45 deg), where the files hold their tables; the error says
    // so, and that the condition is the command line's, not the file's.
    let e = refused(&["trim", "--airspeed-mps", "50"], CASE_11);
    assert!(e.contains("no trim within the vehicle's data"), "{e}");
    assert!(
        e.contains("angleOfAttack = ") && e.contains("outside -10 … 45 deg"),
        "{e}"
    );
    assert!(e.contains("as changed on the command line"), "{e}");
    // Case 1 starts from an explicit state.
    let case_1 = "scenarios/nesc/atmos_01_dropped_sphere.toml";
    assert!(refused(&["trim"], case_1).contains("nothing to trim"));
    assert!(refused(&["modes", "--airspeed-mps", "100"], case_1).contains("not a trim target"));
}
