//! The wind-axis Euler angles χ, γ, μ as record signals: their finite-difference rates by the
//! paper's Eq. 19 (p_w = μ̇ − χ̇ sin γ, r_w = χ̇ cos γ cos μ − γ̇ sin μ) and by the full 3-2-1
//! kinematic relation (q_w = γ̇ cos μ + χ̇ cos γ sin μ as well) against the logged wind-axis
//! rates; and the body-axis rate signals, whose differences are the logged differences.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use windaxis_aero::data::ForceAxes;
use windaxis_scenario::outputs::{Output, VehicleRecord};
use windaxis_scenario::run::{Sink, SinkError, fly, prepare};

struct Collect {
    signals: Vec<Output>,
    rows: Vec<Vec<f64>>,
}

impl Sink for Collect {
    fn sample(&mut self, _run: usize, r: &VehicleRecord) -> Result<(), SinkError> {
        let mut row: Vec<f64> = self.signals.iter().map(|s| s.value(r)).collect();
        // What the MCAP `/<run>/state` message carries for the same record, in degrees.
        let m = windaxis_scenario::sinks::motion_sample(r, &nalgebra::Vector3::zeros(), 0.0, 0.0);
        row.extend(
            [
                m.chi_rad,
                m.gamma_rad,
                m.mu_rad,
                m.p_w_body_rps,
                m.q_w_body_rps,
                m.r_w_body_rps,
            ]
            .map(f64::to_degrees),
        );
        self.rows.push(row);
        Ok(())
    }
}

/// The Navion (constant derivatives: a smooth model, so that finite differences converge at
/// fourth order; α-tables interpolated linearly, as the GTM's, put kinks in the angular
/// accelerations) in a 10 m/s steady wind from the north-east, flown through smooth aileron,
/// rudder and elevator sines: every signal named as a user would.
fn fly_navion(names: &[&str]) -> Vec<Vec<f64>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let text = r#"
schema_version = 1
name = "wind-axis angles"
aircraft = "aircraft/navion.toml"
[initial]
airspeed_mps = 53.6448
altitude_m = 500.0
heading_deg = 30.0
[wind]
from_deg = 45.0
speed_mps = 10.0
[simulation]
duration_s = 12.0
step_s = 0.0025
[[inputs]]
channel = "aileron"
kind = "sine"
start_s = 0.5
amplitude_deg = 4.0
frequency_hz = 0.3
[[inputs]]
channel = "rudder"
kind = "sine"
start_s = 0.5
amplitude_deg = 3.0
frequency_hz = 0.2
[[inputs]]
channel = "elevator"
kind = "sine"
start_s = 0.5
amplitude_deg = 1.0
frequency_hz = 0.25
[output]
log_rate_hz = 400.0
"#;
    let s = windaxis_scenario::parse_scenario(text, &root.join("wind_axis_angles.toml")).unwrap();
    let models = prepare(&s).unwrap();
    let signals = names
        .iter()
        .map(|n| Output::from_name(n, ForceAxes::Body).unwrap_or_else(|| panic!("{n}")))
        .collect();
    let mut sink = Collect {
        signals,
        rows: Vec::new(),
    };
    fly(
        &s,
        &models,
        0,
        &mut sink,
        &AtomicBool::new(false),
        &mut |_| {},
    )
    .unwrap();
    sink.rows
}

fn unwrap(a: &mut [f64]) {
    for k in 1..a.len() {
        while a[k] - a[k - 1] > std::f64::consts::PI {
            a[k] -= std::f64::consts::TAU;
        }
        while a[k] - a[k - 1] < -std::f64::consts::PI {
            a[k] += std::f64::consts::TAU;
        }
    }
}

#[test]
fn wind_axis_rates_from_the_logged_wind_axis_angles() {
    let rows = fly_navion(&[
        "time_s",
        "chi_deg",
        "gamma_deg",
        "mu_deg",
        "p_w_wind_dps",
        "q_w_wind_dps",
        "r_w_wind_dps",
    ]);
    let col = |j: usize| -> Vec<f64> { rows.iter().map(|r| r[j].to_radians()).collect() };
    let (mut chi, gamma, mut mu) = (col(1), col(2), col(3));
    unwrap(&mut chi);
    unwrap(&mut mu);
    let (pw, qw, rw) = (col(4), col(5), col(6));
    let h = rows[1][0] - rows[0][0];
    assert!((h - 0.0025).abs() < 1e-12);
    // Fourth-order central difference.
    let d =
        |a: &[f64], k: usize| (a[k - 2] - 8.0 * a[k - 1] + 8.0 * a[k + 1] - a[k + 2]) / (12.0 * h);
    let (mut worst19, mut worst_full) = (0.0f64, 0.0f64);
    let (mut max_rate, mut max_mu) = (0.0f64, 0.0f64);
    // Skip the first second (the sines start at 0.5 s: a kink in the angular acceleration).
    // The step is 2.5 ms: the logged α̇, β̇ (and so ω_w) differ from finite differences of the
    // logged α, β by a term of order h² (1.9e-7 rad/s at 5 ms, 4.9e-8 at 2.5 ms on this run),
    // while the body Euler angles match p, q, r to 4e-11 rad/s at either step.
    for k in 400..rows.len() - 2 {
        let (dchi, dgamma, dmu) = (d(&chi, k), d(&gamma, k), d(&mu, k));
        let (sg, cg) = gamma[k].sin_cos();
        let (sm, cm) = mu[k].sin_cos();
        // Paper Eq. 19.
        let p19 = dmu - dchi * sg;
        let r19 = dchi * cg * cm - dgamma * sm;
        worst19 = worst19.max((p19 - pw[k]).abs()).max((r19 - rw[k]).abs());
        // Full relation: q_w too.
        let q = dgamma * cm + dchi * cg * sm;
        worst_full = worst_full
            .max((p19 - pw[k]).abs())
            .max((q - qw[k]).abs())
            .max((r19 - rw[k]).abs());
        max_rate = max_rate.max(pw[k].abs()).max(rw[k].abs());
        max_mu = max_mu.max(mu[k].abs());
    }
    println!(
        "Eq. 19: max |Δ| {worst19:e} rad/s; full: {worst_full:e} rad/s (max |p_w|, |r_w| {max_rate:.3} rad/s, max |μ| {:.1}°)",
        max_mu.to_degrees()
    );
    // The manoeuvre is not trivial: the rates and the bank are large.
    assert!(max_rate > 0.1 && max_mu.to_degrees() > 10.0);
    assert!(worst19 < 1e-7, "{worst19:e}");
    assert!(worst_full < 1e-7, "{worst_full:e}");
}

/// `r_body_dps − r_w_body_dps` is the logged `r_minus_r_w_body_dps`, which is −β̇ cos α
/// (physics.md §3); the wind-axis r_w is a different number; the old names still resolve; the
/// MCAP sample carries the same χ, γ, μ and body-axis ω_w as the CSV.
#[test]
fn rate_differences_mean_what_they_say() {
    let rows = fly_navion(&[
        "chi_deg",
        "gamma_deg",
        "mu_deg",
        "p_w_body_dps",
        "q_w_body_dps",
        "r_body_dps",
        "r_w_body_dps",
        "r_minus_r_w_body_dps",
        "r_w_wind_dps",
        "beta_dot_dps",
        "alpha_deg",
        "r_minus_r_w_dps",
        "r_dps",
    ]);
    let mut apart = 0.0f64;
    for row in &rows {
        for j in 0..5 {
            assert_eq!(row[j], row[13 + j], "MCAP field {j}");
        }
        assert_eq!(row[6], row[18], "MCAP r_w_body");
        let r = &row[5..];
        assert!((r[0] - r[1] - r[2]).abs() < 1e-10, "{r:?}");
        let expected = -r[4] * r[5].to_radians().cos();
        assert!((r[2] - expected).abs() < 1e-9, "{r:?}");
        assert_eq!(r[6], r[2]);
        assert_eq!(r[7], r[0]);
        apart = apart.max((r[1] - r[3]).abs());
    }
    assert!(apart > 0.1, "r_w in body and in wind axes differ: {apart}");
}
