//! `windaxis modes` of a DAVE-ML vehicle: the poles of the NESC F-16 (case 11's trim over the
//! rotating WGS-84 Earth) against the same F-16 trimmed at the same condition over a flat Earth
//! with the same gravity. The round Earth adds, to first order, the rates 2Ω (Coriolis) and V/R
//! (transport) to the linear model, and apparent accelerations (Coriolis 2ΩV, centripetal
//! Ω²R ≤ 0.034 m/s²) that move the trim by the fraction ε = (2ΩV + Ω²R)/g of its load; the
//! modes, functions of the trim, move by about ε·|λ|. So each aircraft mode (|λ| ≥ 0.005 rad/s;
//! the near-zero position, heading and altitude poles differ in kind between the two Earths) is
//! within 2Ω + V/R + ε·|λ| of the flat one. Ω = 7.292115e-5 rad/s, R = 6 378 137 m (WGS-84).

mod common;

use common::{nesc_dir, root, scratch, windaxis, without_geodetic_position};
use nalgebra::Complex;

fn poles(scenario: &std::path::Path) -> Vec<Complex<f64>> {
    let out = windaxis()
        .current_dir(root())
        .env("WINDAXIS_NESC_DIR", nesc_dir().unwrap())
        .args(["modes", "--json"])
        .arg(scenario)
        .output()
        .unwrap();
    let json = common::json_stdout(&out);
    assert_eq!(json["schema"], "windaxis.vehicle_poles.v1");
    assert_eq!(json["trimmed"], true);
    json["poles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| Complex::new(p["re"].as_f64().unwrap(), p["im"].as_f64().unwrap()))
        .collect()
}

#[test]
fn the_f16_modes_over_the_rotating_earth_are_the_flat_earth_ones_within_its_rates() {
    let round = root().join("scenarios/nesc/atmos_11_trim_check_subsonic_f16.toml");
    let text = std::fs::read_to_string(&round).unwrap();
    // The local gravity of case 11's initial point (its CSV's localGravity_ft_s2 at t = 0).
    let g = 9.8110777969142;
    let flat = scratch("daveml_modes", "f16_flat.toml");
    let flat_text = without_geodetic_position(&text.replace(
        "[earth]\nmodel = \"wgs84\"\n",
        &format!("[earth]\nmodel = \"flat\"\ngravity_mps2 = {g}\n"),
    ));
    assert_ne!(flat_text, text);
    std::fs::write(&flat, flat_text).unwrap();
    let (round, flat) = (poles(&round), poles(&flat));
    let omega = 7.292115e-5;
    let radius = 6_378_137.0;
    let v = 565.685424949238 * 0.3048;
    let epsilon = (2.0 * omega * v + omega * omega * radius) / g;
    let modes: Vec<&Complex<f64>> = flat.iter().filter(|l| l.norm() >= 0.005).collect();
    // Short period, phugoid, Dutch roll (one of each pair), roll and spiral.
    assert_eq!(modes.len(), 5, "{flat:?}");
    for l in modes {
        let nearest = round
            .iter()
            .map(|r| (r - l).norm())
            .fold(f64::INFINITY, f64::min);
        let bound = 2.0 * omega + v / radius + epsilon * l.norm();
        assert!(
            nearest <= bound,
            "{l}: nearest round-Earth pole {nearest:e} > {bound:e}"
        );
    }
    // VALIDATION.md's table ("Poles of any flown vehicle"), to its six decimals: (flat, WGS-84).
    let table = [
        ((-0.010120, 0.0), (-0.009899, 0.0)),
        ((-0.006241, 0.080115), (-0.006240, 0.079826)),
        ((-1.131341, 2.233292), (-1.131247, 2.233302)),
        ((-2.956231, 0.0), (-2.957442, 0.0)),
        ((-0.388784, 3.295692), (-0.388450, 3.294133)),
    ];
    let listed = |poles: &[Complex<f64>], (re, im): (f64, f64)| {
        poles
            .iter()
            .any(|p| (p.re - re).abs() <= 5e-7 && (p.im - im).abs() <= 5e-7)
    };
    for (on_flat, on_wgs84) in table {
        assert!(listed(&flat, on_flat), "{on_flat:?} not in {flat:?}");
        assert!(listed(&round, on_wgs84), "{on_wgs84:?} not in {round:?}");
    }
}

/// A DAVE-ML trim is wings level: a turn is an aircraft file's (tests/trim.rs: the options that
/// change its condition).
#[test]
fn options_of_aircraft_files_only_are_refused_for_a_daveml_vehicle() {
    let out = windaxis()
        .current_dir(root())
        .args([
            "modes",
            "scenarios/nesc/atmos_11_trim_check_subsonic_f16.toml",
            "--bank-deg",
            "15",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--bank-deg is for aircraft files"), "{err}");
}
