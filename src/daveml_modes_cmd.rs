//! `windaxis modes` of a DAVE-ML vehicle scenario: the poles of the flown vehicle at its
//! initial condition (trimmed when the scenario asks), on the scenario's Earth model, each with
//! its natural frequency, damping and the state that dominates it.

use std::path::Path;

use nalgebra::Complex;
use serde_json::{Value, json};
use windaxis_scenario::check_case::vehicle_poles;

use crate::Failure;
use crate::check_case_cmd::{refuse_aircraft_options, retrimmed};
use crate::modes_cmd::TrimChange;

/// The frame of the linearised states (the poles do not depend on it at an equilibrium).
const STATES: &str = "the integrator's: position and velocity in the Earth model's frame (inertial, Earth-centred on the round models), attitude quaternion, body rates, then the vehicle's own states";

/// ωn (rad/s) and ζ of λ; a real pole's ζ is ±1 (−1 growing).
fn frequency_damping(lambda: Complex<f64>) -> (f64, f64) {
    let wn = lambda.norm();
    let zeta = if wn > 0.0 { -lambda.re / wn } else { 0.0 };
    (wn, zeta)
}

/// The poles with Im λ ≥ 0 (one of each complex pair), slowest first.
fn shown(mut poles: Vec<(Complex<f64>, String)>) -> Vec<(Complex<f64>, String)> {
    poles.retain(|(lambda, _)| lambda.im >= 0.0);
    poles.sort_by(|a, b| a.0.norm().total_cmp(&b.0.norm()));
    poles
}

/// The poles at the scenario's condition, or at its trim condition with `--airspeed-mps`,
/// `--altitude-m` or `--flight-path-deg` changed; the options of aircraft files only (a turn, a
/// sweep, the matrices) are refused (exit 2).
pub fn run(
    path: &Path,
    condition: &TrimChange,
    sweeps: &[String],
    csv_dir: Option<&Path>,
    json_out: bool,
) -> Result<(), Failure> {
    refuse_aircraft_options(
        path,
        &[
            ("--bank-deg", condition.bank_deg.is_some()),
            ("--turn-rate-dps", condition.turn_rate_dps.is_some()),
            ("--sweep", !sweeps.is_empty()),
            ("--csv-dir", csv_dir.is_some()),
        ],
    )?;
    let (s, case) = retrimmed(path, condition)?;
    let poles = vehicle_poles(&s, &case.dynamics, &case.initial_state)
        .map_err(|e| Failure::run(format!("{}: {e}", path.display())))?;
    let poles = shown(poles);
    if json_out {
        let rows: Vec<Value> = poles
            .iter()
            .map(|(lambda, state)| {
                let (wn, zeta) = frequency_damping(*lambda);
                json!({
                    "dominated_by": state,
                    "re": lambda.re,
                    "im": lambda.im,
                    "wn_rad_s": wn,
                    "zeta": zeta,
                })
            })
            .collect();
        let out = json!({
            "schema": "windaxis.vehicle_poles.v1",
            "scenario": s.name,
            "trimmed": case.trim.is_some(),
            "states": STATES,
            "poles": rows,
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&out).expect("JSON of numbers")
        );
        return Ok(());
    }
    println!(
        "{}: poles of the flown vehicle at its {} initial state ({} states, one of each complex pair)",
        s.name,
        if case.trim.is_some() {
            "trimmed"
        } else {
            "given"
        },
        13 + case.dynamics.load_model.state_end(),
    );
    println!("states: {STATES}");
    println!(
        "{:>14} {:>14} {:>11} {:>8}  dominated by",
        "Re λ (1/s)", "Im λ (rad/s)", "ωn (rad/s)", "ζ"
    );
    for (lambda, state) in &poles {
        let (wn, zeta) = frequency_damping(*lambda);
        println!(
            "{:>14.6} {:>14.6} {:>11.6} {:>8.4}  {state}",
            lambda.re, lambda.im, wn, zeta
        );
    }
    Ok(())
}
