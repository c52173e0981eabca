//! The NESC F-16 cases whose reference trajectories are not in ../shared/nesc (12, 13.2, 13.3,
//! 13.4, 15, 16 of NASA/TM-2015-218675): each scenario of scenarios/nesc/ flown by `windaxis
//! run` and checked against what the case commands and what the TM reports of the consensus
//! simulations (SIM 04/05). Case definitions and reference values: NASA/TM-2015-218675 Vol. II,
//! Tables 36–43 and Appendix D (the page is named at each value), and the references' CSVs as
//! read in a published extraction of the set ("CSV"); the circle radius is F16_gnc.dml's
//! `circleRadius_ft` (3 nmi).

mod common;

use std::collections::HashMap;

use common::{nesc_dir, root, run_case};

/// 1 nmi in ft (1852 m / 0.3048 m).
const NMI_FT: f64 = 1852.0 / 0.3048;
/// Sea-level density of the US 1976 atmosphere, slug/ft³ (1.225 kg/m³).
const RHO0_SLUG_FT3: f64 = 1.225 / (14.593_902_937_206_364 / (0.3048 * 0.3048 * 0.3048));
/// WGS-84 equatorial radius, ft.
const A_FT: f64 = 20_925_646.325_46;

/// The columns of a `windaxis run --csv` table by name.
struct Table {
    columns: HashMap<String, Vec<f64>>,
}

impl Table {
    fn col(&self, name: &str) -> &[f64] {
        self.columns
            .get(name)
            .unwrap_or_else(|| panic!("no column {name}"))
    }

    /// The value at time `t_s` (nearest sample).
    fn at(&self, name: &str, t_s: f64) -> f64 {
        let t = self.col("time");
        let i = t
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1 - t_s).abs().total_cmp(&(b.1 - t_s).abs()))
            .unwrap()
            .0;
        self.col(name)[i]
    }

    /// Equivalent airspeed, kt: V_T·√(ρ/ρ₀).
    fn keas(&self, i: usize) -> f64 {
        self.col("trueAirspeed_nmi_h")[i]
            * (self.col("airDensity_slug_ft3")[i] / RHO0_SLUG_FT3).sqrt()
    }
}

/// Flies `scenarios/nesc/<case>.toml` and reads its NESC-format CSV (None: no NESC data here).
fn fly(case: &str) -> Option<Table> {
    fly_file(&root().join(format!("scenarios/nesc/{case}.toml")), case)
}

/// A shipped case with `from` replaced by `to` in its text, flown.
fn fly_variant(case: &str, from: &str, to: &str, name: &str) -> Option<Table> {
    let text = std::fs::read_to_string(root().join(format!("scenarios/nesc/{case}.toml"))).unwrap();
    assert!(text.contains(from), "{case} has no `{from}`");
    let variant = common::scratch("nesc-f16", &format!("{name}.toml"));
    std::fs::write(&variant, text.replace(from, to)).unwrap();
    fly_file(&variant, name)
}

/// `windaxis validate` of a shipped case: its printed trim and initial condition.
fn validate_text(case: &str) -> String {
    let out = common::windaxis()
        .env("WINDAXIS_NESC_DIR", nesc_dir().unwrap())
        .arg("validate")
        .arg(root().join(format!("scenarios/nesc/{case}.toml")))
        .output()
        .unwrap();
    common::success_stdout(&out)
}

fn fly_file(scenario: &std::path::Path, case: &str) -> Option<Table> {
    let dir = nesc_dir()?;
    let table = run_case(&dir, scenario, "nesc-f16", case);
    let mut columns: HashMap<String, Vec<f64>> = HashMap::new();
    for row in &table.rows {
        for (name, v) in table.names.iter().zip(row) {
            columns.entry(name.clone()).or_default().push(*v);
        }
    }
    Some(Table { columns })
}

/// Case 12: the unaugmented F-16 trimmed at Mach 2 (30 013 ft, 2000 ft/s). SIM 05 starts at
/// θ = −0.741576°, Mach 2.01047 (its CSV at t = 0, TM Vol. II p. 63); a trim holds the altitude.
#[test]
fn case_12_supersonic_trim() {
    let Some(t) = fly("atmos_12_trim_check_supersonic_f16") else {
        return;
    };
    let pitch = t.at("eulerAngle_deg_Pitch", 0.0);
    assert!((pitch + 0.741_576).abs() < 2e-6, "trim pitch {pitch}°");
    let mach = t.at("mach", 0.0);
    assert!((mach - 2.010_47).abs() < 1e-5, "Mach {mach}");
    let h = t.col("altitudeMsl_ft");
    let (lo, hi) = h
        .iter()
        .fold((f64::MAX, f64::MIN), |(l, u), &x| (l.min(x), u.max(x)));
    assert!(
        lo > 30_012.5 && hi < 30_013.5,
        "altitude {lo}…{hi} ft over 180 s"
    );
}

/// Case 13.2: at 5 s the airspeed command drops 5 kt, "to 282.98 KEAS" (TM Vol. II p. 269);
/// SIM 04/05 lose about 9.8 ft/s of ground speed (their CSVs).
#[test]
fn case_13p2_airspeed_change() {
    let Some(t) = fly("atmos_13p2_subsonic_airspeed_change_f16") else {
        return;
    };
    let n = t.col("time").len();
    let keas0 = t.keas(0);
    assert!((keas0 - 287.98).abs() < 0.01, "trim KEAS {keas0}");
    let keas = t.keas(n - 1);
    assert!((keas - 282.98).abs() < 0.05, "KEAS at 20 s {keas}");
    let speed = |i: usize| {
        (t.col("feVelocity_ft_s_X")[i].powi(2) + t.col("feVelocity_ft_s_Y")[i].powi(2)).sqrt()
    };
    let loss = speed(0) - speed(n - 1);
    assert!((loss - 9.8).abs() < 0.3, "ground speed lost {loss} ft/s");
}

/// Case 13.3: at 15 s the course command steps from 45° to 60° (TM Vol. II pp. 64–65); the
/// autopilot banks to its 30° limit and the heading reaches ≈ 59.9° at 30 s (CSV).
#[test]
fn case_13p3_heading_change() {
    let Some(t) = fly("atmos_13p3_subsonic_heading_change_f16") else {
        return;
    };
    let psi = t.at("eulerAngle_deg_Yaw", 30.0);
    assert!((psi - 59.9).abs() < 0.2, "heading at 30 s {psi}°");
    let before = t.at("eulerAngle_deg_Yaw", 14.9);
    assert!(
        (before - 45.0).abs() < 0.05,
        "heading before the step {before}°"
    );
    let peak = t
        .col("eulerAngle_deg_Roll")
        .iter()
        .fold(0.0_f64, |m, r| m.max(r.abs()));
    assert!(peak > 25.0 && peak < 36.0, "peak bank {peak}°");
}

/// Case 13.4: at 20 s the course line moves 2000 ft to the right (TM Vol. II p. 65): the F-16
/// banks to ≈ +29.5° at 20.5 s, its heading peaks near 57.9° at 30 s and returns to ≈ 45.2° at
/// 60 s (CSV), 2000 ft right of the old line.
#[test]
fn case_13p4_lateral_side_step() {
    let Some(t) = fly("atmos_13p4_subsonic_lateral_offset_f16") else {
        return;
    };
    // `switch = "after"`: the 20 s row has no side step yet and the 20.1 s row has it, as in
    // SIM 05 (Atmos_13p4_sim_05.csv of the full NESC set: rolling moment 0.00111 ft·lbf at 20 s,
    // 128 437 ft·lbf and roll 4.164° at 20.1 s; with "at" windaxis had 176 335 ft·lbf at 20 s
    // and 4.643° at 20.1 s).
    assert!(t.at("aero_bodyMoment_ftlbf_L", 20.0).abs() < 0.01);
    let l = t.at("aero_bodyMoment_ftlbf_L", 20.1);
    assert!(
        (l - 128_437.0).abs() < 0.005 * 128_437.0,
        "L at 20.1 s: {l}"
    );
    let roll = t.at("eulerAngle_deg_Roll", 20.1);
    assert!((roll - 4.164).abs() < 0.05, "roll at 20.1 s: {roll}°");
    // The scenario comment's numbers for switch = "at".
    let at = fly_variant(
        "atmos_13p4_subsonic_lateral_offset_f16",
        "switch = \"after\"\n",
        "",
        "atmos_13p4_at",
    )
    .unwrap();
    let l_at = at.at("aero_bodyMoment_ftlbf_L", 20.0);
    assert!(
        (l_at - 176_335.0).abs() < 1.0,
        "L at 20 s with \"at\": {l_at}"
    );
    let lead = at.at("eulerAngle_deg_Roll", 20.1) - 4.164;
    assert!((lead - 0.48).abs() < 0.005, "roll lead at 20.1 s: {lead}°");
    let (lat0, lon0) = (t.at("latitude_deg", 0.0), t.at("longitude_deg", 0.0));
    // Offset to the right of the initial 45° line: local north/east over a few nmi (the
    // meridian and prime-vertical radii of curvature at the start).
    let e2 = 6.694_379_990_14e-3;
    let s = lat0.to_radians().sin();
    let w = (1.0 - e2 * s * s).sqrt();
    let (r_m, r_n) = (A_FT * (1.0 - e2) / w.powi(3), A_FT / w);
    let right = |time: f64| {
        let north = (t.at("latitude_deg", time) - lat0).to_radians() * r_m;
        let east =
            (t.at("longitude_deg", time) - lon0).to_radians() * r_n * lat0.to_radians().cos();
        (east - north) * std::f64::consts::FRAC_1_SQRT_2
    };
    assert!(
        right(20.0).abs() < 5.0,
        "off the line before the step: {} ft",
        right(20.0)
    );
    let offset = right(60.0);
    assert!(
        (offset - 2000.0).abs() < 100.0,
        "offset at 60 s {offset} ft"
    );
    for (time, expected, tolerance) in [(30.0, 57.9, 0.2), (60.0, 45.2, 0.2)] {
        let psi = t.at("eulerAngle_deg_Yaw", time);
        assert!(
            (psi - expected).abs() < tolerance,
            "heading at {time} s {psi}°"
        );
    }
    let roll = t.at("eulerAngle_deg_Roll", 20.5);
    assert!((roll - 29.5).abs() < 0.5, "bank at 20.5 s {roll}°");
    // The autopilot's lateral-deviation input (`[vehicle.feed_start_s]`, issue 19): held at 0
    // until the side step at 20 s, as the references hold it; then (from just after 20 s:
    // `switch = "after"`) −2000 ft plus the distance flown to the right of the course line
    // through the 20 s position.
    let time = t.col("time");
    let deviation = t.col("lateralDeviationError_ft");
    for (time, d) in time.iter().zip(deviation) {
        if *time <= 20.0 {
            assert_eq!(*d, 0.0, "lateral deviation input at {time} s");
        }
    }
    let d = t.at("lateralDeviationError_ft", 20.1);
    assert!((d + 2000.0).abs() < 1.0, "deviation input at 20.1 s {d} ft");
    // `right` is a flat approximation about the start: over the ~5.6 nmi flown cos φ changes by
    // 8e-4, so it is good to about 10 ft of the 2000 ft flown across.
    let flown = right(60.0) - right(20.0);
    let d60 = t.at("lateralDeviationError_ft", 60.0);
    assert!(
        (d60 - (flown - 2000.0)).abs() < 20.0,
        "deviation input at 60 s {d60} ft, flown {flown} ft"
    );
}

/// Case 15: F16_gnc.dml's North-Pole navigator flies a counter-clockwise 3 nmi circle round
/// the pole (TM Vol. II Table 42): the distance from the polar axis stays near 3 nmi (its
/// proportional lateral law leaves a small steady offset), longitude sweeps round. The trim (at
/// rest relative to local NED) starts with SIM 05's inertial body rates, (0.0827914,
/// −0.00154103, −1.76395) °/s at t = 0 (CSV; TM Vol. II pp. 310–311).
#[test]
fn case_15_circle_round_the_north_pole() {
    let Some(t) = fly("atmos_15_circle_north_pole_f16") else {
        return;
    };
    let axes = ["Roll", "Pitch", "Yaw"];
    for (axis, sim05) in axes.iter().zip([0.082_791_4, -0.001_541_03, -1.763_95]) {
        let rate = t.at(&format!("bodyAngularRateWrtEi_deg_s_{axis}"), 0.0);
        assert!(
            (rate - sim05).abs() < 5e-6,
            "{axis} rate at t = 0: {rate} °/s"
        );
    }
    let (x, y) = (t.col("gePosition_ft_X"), t.col("gePosition_ft_Y"));
    let time = t.col("time");
    for i in (0..time.len()).filter(|&i| time[i] >= 60.0) {
        let rho = x[i].hypot(y[i]);
        assert!(
            (rho - 3.0 * NMI_FT).abs() < 0.04 * 3.0 * NMI_FT,
            "t = {}: {rho} ft from the pole",
            time[i]
        );
    }
    // Counter-clockwise seen from above the pole: longitude increases.
    let swept: f64 = t
        .col("longitude_deg")
        .windows(2)
        .map(|w| (w[1] - w[0] + 540.0).rem_euclid(360.0) - 180.0)
        .sum();
    assert!(swept > 300.0, "longitude swept {swept}°");
    let h = t.col("altitudeMsl_ft");
    assert!(
        h.iter().all(|h| (h - 10_000.0).abs() < 10.0),
        "altitude left 10 000 ± 10 ft"
    );
    assert!(
        ground_track_is_continuous(&t),
        "a jump in the Earth-fixed position"
    );
    law_starts_from_its_own_trim_constants(&t, 3836.73, 9994.906);
    // The scenario comment's numbers: 3834 ft·lbf at 0.1 s, 9994.90 ft at 180 s, and 9995.59 ft
    // with the trimmed constants kept.
    assert!((t.at("aero_bodyMoment_ftlbf_M", 0.1) - 3834.1).abs() < 0.5);
    assert!((t.at("altitudeMsl_ft", 180.0) - 9994.90).abs() < 0.005);
    let kept = fly_variant(
        "atmos_15_circle_north_pole_f16",
        "keep_adjusted = false\n",
        "",
        "atmos_15_kept",
    )
    .unwrap();
    let h = kept.at("altitudeMsl_ft", 180.0);
    assert!((h - 9995.59).abs() < 0.005, "{h}");
    // The trim the comment quotes: pitch 2.68723° (SIM 05 at t = 0: 2.687221°, within 6e-6°) and
    // the law's stick and throttle trims 0.2393 and 0.1450.
    let pitch = t.at("eulerAngle_deg_Pitch", 0.0);
    assert!((pitch - 2.68723).abs() < 5e-6 && (pitch - 2.687_221).abs() < 6e-6);
    let trim = validate_text("atmos_15_circle_north_pole_f16");
    assert!(
        trim.contains("trimmedPilotControl_throttle = 0.1449")
            && trim.contains("trimmedPilotControl_long = 0.2392"),
        "{trim}"
    );
}

/// Cases 15 and 16 (`[trim] keep_adjusted = false`): the law flies with F16_gnc.dml's own stick
/// and throttle trims from the trimmed state, as the references do: the pitching moment at
/// 0.1 s (`m01`) and the altitude the law settles at (`h180`) are SIM 05's (Atmos_15_sim_05.csv
/// and Atmos_16_sim_05.csv of the full NESC set, rows t = 0.1 and t = 180). With the trimmed
/// constants kept they would be −96 ft·lbf and 0.69 ft higher (case 15).
fn law_starts_from_its_own_trim_constants(t: &Table, m01: f64, h180: f64) {
    let m = t.at("aero_bodyMoment_ftlbf_M", 0.1);
    assert!((m - m01).abs() < 0.01 * m01, "M at 0.1 s: {m} ft·lbf");
    let h = t.at("altitudeMsl_ft", 180.0);
    assert!((h - h180).abs() < 0.02, "altitude at 180 s: {h} ft");
}

/// Case 16: the equator/date-line navigator circles (0°, 180°) at 3 nmi (TM Vol. II Table 43):
/// the run crosses the date line, longitude jumps by 360° there and nothing else jumps.
#[test]
fn case_16_circle_across_the_date_line() {
    let Some(t) = fly("atmos_16_circle_equator_dateline_f16") else {
        return;
    };
    // Distance from the point (0°, 180°), ECEF (−a, 0, 0), across the Earth's surface.
    let (y, z) = (t.col("gePosition_ft_Y"), t.col("gePosition_ft_Z"));
    let time = t.col("time");
    for i in (0..time.len()).filter(|&i| time[i] >= 60.0) {
        let d = y[i].hypot(z[i]);
        assert!(
            (d - 3.0 * NMI_FT).abs() < 0.04 * 3.0 * NMI_FT,
            "t = {}: {d} ft from (0, 180)",
            time[i]
        );
    }
    let lon = t.col("longitude_deg");
    let crossings = lon
        .windows(2)
        .filter(|w| w[0].signum() != w[1].signum() && w[0].abs() > 179.0)
        .count();
    assert!(crossings >= 2, "{crossings} date-line crossings");
    assert!(
        lon.iter().all(|l| l.abs() > 179.0),
        "longitude left the date line"
    );
    assert!(
        ground_track_is_continuous(&t),
        "a jump in the Earth-fixed position"
    );
    law_starts_from_its_own_trim_constants(&t, 1393.56, 9995.4988);
    // The comment's trim values: 0.1675 and 0.1406.
    let trim = validate_text("atmos_16_circle_equator_dateline_f16");
    assert!(
        trim.contains("trimmedPilotControl_throttle = 0.1405")
            && trim.contains("trimmedPilotControl_long = 0.1674"),
        "{trim}"
    );
}

/// No step of the Earth-fixed position longer than the ground speed allows (0.1 s samples).
fn ground_track_is_continuous(t: &Table) -> bool {
    let p = ["gePosition_ft_X", "gePosition_ft_Y", "gePosition_ft_Z"].map(|c| t.col(c));
    let time = t.col("time");
    (1..time.len()).all(|i| {
        let step = (0..3)
            .map(|k| (p[k][i] - p[k][i - 1]).powi(2))
            .sum::<f64>()
            .sqrt();
        step < 600.0 * (time[i] - time[i - 1]) * 1.05
    })
}
