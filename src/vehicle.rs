//! The command line's side of vehicles: the `--model` parsers, the trim's printout and JSON,
//! and the exit code of a [`VehicleError`].

use serde_json::json;
use windaxis_analysis::trim::TrimPoint;

use crate::Failure;

pub use windaxis_aero::model_set::ModelSet;
use windaxis_aero::model_set::UnknownModelSet;
pub use windaxis_scenario::vehicle::{
    Vehicle, VehicleError, is_scenario, load_vehicle, vehicle_from_scenario,
};

/// Several model sets, as `--model` takes them where several are flown: one name, `both`
/// (corrected, common-practice), `all`, or a comma-separated list.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ModelSelection(pub Vec<ModelSet>);

/// The clap parser of a [`ModelSelection`].
pub fn parse_selection(text: &str) -> Result<ModelSelection, UnknownModelSet> {
    windaxis_aero::model_set::parse_selection(text).map(ModelSelection)
}

/// The clap parser of one [`ModelSet`].
pub fn parse_set(text: &str) -> Result<ModelSet, UnknownModelSet> {
    ModelSet::parse(text)
}

impl From<VehicleError> for Failure {
    fn from(e: VehicleError) -> Self {
        let bad_input = e.is_bad_input();
        Failure::of(e, bad_input)
    }
}

/// A trim's six residuals u̇, v̇, ẇ (m/s²), ṗ, q̇, ṙ (rad/s²) by name, for every kind of trim.
pub fn residuals_json(r: &[f64; 6]) -> serde_json::Value {
    json!({
        "u_dot_mps2": r[0], "v_dot_mps2": r[1], "w_dot_mps2": r[2],
        "p_dot_rps2": r[3], "q_dot_rps2": r[4], "r_dot_rps2": r[5],
    })
}

pub fn trim_json(v: &Vehicle, p: &TrimPoint) -> serde_json::Value {
    json!({
        "aircraft": v.aircraft.name,
        "model_set": v.model_set.name(),
        "model": v.model_description,
        "alpha_deg": p.alpha_rad.to_degrees(),
        "beta_deg": p.beta_rad.to_degrees(),
        "pitch_deg": p.pitch_rad.to_degrees(),
        "bank_deg": p.bank_rad.to_degrees(),
        "turn_rate_dps": p.turn_rate_rps.to_degrees(),
        "flight_path_deg": p.flight_path_rad.to_degrees(),
        "elevator_deg": p.controls.elevator_rad.to_degrees(),
        "aileron_deg": p.controls.aileron_rad.to_degrees(),
        "rudder_deg": p.controls.rudder_rad.to_degrees(),
        "throttle": p.controls.throttle,
        "lift_coefficient": p.lift_coefficient,
        "thrust_n": p.thrust_n,
        "residuals": residuals_json(&p.residuals),
        "iterations": p.iterations,
    })
}

pub fn print_trim(v: &Vehicle, p: &TrimPoint) {
    println!("{} — {}", v.aircraft.name, v.model_description);
    println!(
        "  α {:9.4}°   β {:9.4}°   θ {:9.4}°   φ {:9.4}°   turn rate {:8.4} °/s   γ {:7.3}°",
        p.alpha_rad.to_degrees(),
        p.beta_rad.to_degrees(),
        p.pitch_rad.to_degrees(),
        p.bank_rad.to_degrees(),
        p.turn_rate_rps.to_degrees(),
        p.flight_path_rad.to_degrees()
    );
    println!(
        "  elevator {:8.4}°   aileron {:8.4}°   rudder {:8.4}°   throttle {:.4}   thrust {:.1} N   C_L {:.4}",
        p.controls.elevator_rad.to_degrees(),
        p.controls.aileron_rad.to_degrees(),
        p.controls.rudder_rad.to_degrees(),
        p.controls.throttle,
        p.thrust_n,
        p.lift_coefficient
    );
    println!(
        "  residuals: u̇ {:.1e}  v̇ {:.1e}  ẇ {:.1e} m/s²   ṗ {:.1e}  q̇ {:.1e}  ṙ {:.1e} rad/s²   ({} iterations)",
        p.residuals[0],
        p.residuals[1],
        p.residuals[2],
        p.residuals[3],
        p.residuals[4],
        p.residuals[5],
        p.iterations
    );
}
