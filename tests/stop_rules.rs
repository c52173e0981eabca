//! One run driver for both vehicle kinds: `[stop]` (ground contact and signal limits) ends a
//! DAVE-ML vehicle's run exactly as it ends an aircraft file's, at the first step past the rule,
//! without changing the trajectory flown until then. Reference values: the same scenario flown
//! without the rule (its CSV), and the vacuum time of flight 2·v_up/g (drag only shortens it).

mod common;

use std::path::PathBuf;

use common::{CaseTable, nesc_dir, root, run_case, scratch, windaxis};

/// A shipped NESC scenario with `edit` applied to its text, written to the scratch directory.
fn variant(case: &str, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(root().join(format!("scenarios/nesc/{case}.toml"))).unwrap();
    let path = scratch("stop_rules", &format!("{name}.toml"));
    std::fs::write(&path, edit(text)).unwrap();
    path
}

fn column(t: &CaseTable, name: &str) -> Vec<f64> {
    let k = t.names.iter().position(|n| n == name).unwrap();
    t.rows.iter().map(|r| r[k]).collect()
}

/// `stopped` is `free` cut at its last row, every earlier row equal to the digit.
fn assert_prefix(stopped: &CaseTable, free: &CaseTable) {
    assert_eq!(stopped.names, free.names);
    let n = stopped.rows.len();
    assert!(
        n >= 2 && n < free.rows.len(),
        "{n} of {} rows",
        free.rows.len()
    );
    assert_eq!(stopped.rows[..n - 1], free.rows[..n - 1]);
}

#[test]
fn a_daveml_vehicle_stops_at_ground_contact_not_at_its_launch() {
    let nesc = nesc_dir().unwrap();
    // NESC case 10 fires the cannonball from sea level; 65 s is past its landing (62.3 s in vacuum).
    let long = |t: String| t.replace("duration_s = 30.0", "duration_s = 65.0");
    let free = variant("atmos_10_northward_cannonball", "cannonball_free", |t| {
        long(t).replace("[output]", "[stop]\nground_contact = false\n\n[output]")
    });
    let landing = variant("atmos_10_northward_cannonball", "cannonball_landing", long);
    let free = run_case(&nesc, &free, "stop_rules", "cannonball_free");
    let landed = run_case(&nesc, &landing, "stop_rules", "cannonball_landing");
    assert_prefix(&landed, &free);
    let time = column(&landed, "time");
    let altitude = column(&landed, "altitudeMsl_ft");
    let n = altitude.len();
    assert_eq!(altitude[0], 0.0);
    assert!(altitude[1..n - 1].iter().all(|&h| h > 0.0));
    assert!(altitude[n - 1] <= 0.0, "{}", altitude[n - 1]);
    // Vacuum flight time at 1000 ft/s up, g ≥ 9.78 m/s² at the equator: 62.3 s at the most.
    let vacuum_s = 2.0 * 1000.0 * 0.3048 / 9.78;
    assert!(
        time[n - 1] < vacuum_s && time[n - 1] > 0.8 * vacuum_s,
        "{}",
        time[n - 1]
    );
}

#[test]
fn a_daveml_vehicle_stops_when_a_signal_leaves_its_range() {
    let nesc = nesc_dir().unwrap();
    // The tumbling brick's pitch (an Euler angle: filled at every evaluation when a limit reads
    // it) first passes 30° within the case's 30 s.
    let limited = variant("atmos_02_tumbling_brick_no_damping", "brick_limited", |t| {
        t.replace(
            "[output]",
            "[stop]\n[[stop.limits]]\nsignal = \"pitch_deg\"\nmax = 30.0\n\n[output]",
        )
    });
    let free = run_case(
        &nesc,
        &root().join("scenarios/nesc/atmos_02_tumbling_brick_no_damping.toml"),
        "stop_rules",
        "brick_free",
    );
    let stopped = run_case(&nesc, &limited, "stop_rules", "brick_limited");
    assert_prefix(&stopped, &free);
    let pitch = column(&stopped, "eulerAngle_deg_Pitch");
    let n = pitch.len();
    assert!(pitch[..n - 1].iter().all(|&p| p <= 30.0));
    assert!(pitch[n - 1] > 30.0, "{}", pitch[n - 1]);
}

#[test]
fn a_daveml_stop_limit_on_an_aircraft_signal_is_refused_at_its_key() {
    let path = variant(
        "atmos_02_tumbling_brick_no_damping",
        "brick_elevator",
        |t| {
            t.replace(
                "[output]",
                "[stop]\n[[stop.limits]]\nsignal = \"elevator_deg\"\nmax = 5.0\n\n[output]",
            )
        },
    );
    let out = windaxis()
        .current_dir(root())
        .arg("validate")
        .arg(&path)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    let line = std::fs::read_to_string(&path)
        .unwrap()
        .lines()
        .position(|l| l.contains("elevator_deg"))
        .unwrap()
        + 1;
    assert!(
        err.contains(&format!("{}:{line}:", path.display()))
            && err.contains("stop.limits[0].signal")
            && err.contains("unknown signal \"elevator_deg\" for a DAVE-ML vehicle")
            && err.contains("pitch_deg"),
        "{err}"
    );
}
