//! `windaxis modes --sweep`: the base scenario of the command line, and the sweep's table as
//! CSV and as printed text; the points, criteria and their tracking are
//! windaxis_scenario::modes_sweep.

use std::path::Path;

use windaxis_scenario::Scenario;
use windaxis_scenario::campaign::Sweep;
use windaxis_scenario::modes_sweep::{Point, QUANTITIES, tracking};
use windaxis_scenario::scenario::Initial;

use crate::Failure;
use crate::modes_cmd::{TrimChange, scenario_target};
use crate::vehicle::is_scenario;

/// A scenario that stands for an aircraft file: its model runs (corrected and the
/// common-practice legacy set, as `modes AIRCRAFT`), trimmed straight and level at `(v, h)`.
fn scenario_of_aircraft(path: &Path, v: f64, h: f64) -> Result<Scenario, Failure> {
    let absolute = std::path::absolute(path)
        .map_err(|e| Failure::input(format!("{}: {e}", path.display())))?;
    let quoted = toml::Value::String(absolute.display().to_string()).to_string();
    let text = format!(
        "schema_version = 1\nname = \"modes sweep\"\naircraft = {quoted}\n\n[initial]\nairspeed_mps = {v:?}\naltitude_m = {h:?}\n\n[simulation]\nduration_s = 1.0\nstep_s = 0.01\n"
    );
    windaxis_scenario::parse_scenario(&text, &absolute).map_err(|e| Failure::input(e.to_string()))
}

/// The scenario the sweep starts from: the scenario file (an explicit initial state replaced by
/// its trim at the reference condition, as `modes` does), or one standing for the aircraft file;
/// then the command-line condition ([`TrimChange`], with the limits of `[initial]`).
pub fn base_scenario(path: &Path, args: &TrimChange) -> Result<Scenario, Failure> {
    crate::scenario_cmd::reject_daveml(path)?;
    let mut s = if is_scenario(path) {
        crate::scenario_cmd::load(path)?
    } else {
        let spec =
            windaxis_scenario::load_aircraft(path).map_err(|e| Failure::input(e.to_string()))?;
        let reference = spec.reference_condition.as_ref();
        match (
            args.airspeed_mps.or(reference.map(|r| r.airspeed_mps)),
            args.altitude_m.or(reference.map(|r| r.altitude_m)),
        ) {
            (Some(v), Some(h)) => scenario_of_aircraft(path, v, h)?,
            _ => {
                return Err(Failure::input(format!(
                    "{}: no [reference_condition]: give --airspeed-mps and --altitude-m",
                    path.display()
                )));
            }
        }
    };
    if matches!(s.initial, Initial::State { .. }) {
        let target = scenario_target(&s).ok_or_else(|| {
            Failure::input(format!(
                "{}: an explicit initial state and no [reference_condition] in the aircraft file: nothing to trim for",
                path.display()
            ))
        })?;
        let start = s.initial.position();
        s.initial = Initial::Trim {
            latitude_rad: start.latitude_rad,
            longitude_rad: start.longitude_rad,
            target,
        };
    }
    if let Some(target) = s.initial.trim_target_mut() {
        args.apply(target)
            .map_err(|e| Failure::input(format!("{}: {e}", path.display())))?;
    }
    Ok(s)
}

fn cell(v: Option<f64>) -> String {
    match v {
        Some(v) if v.is_finite() => v.to_string(),
        _ => String::new(),
    }
}

/// The table as CSV: `point,<swept paths>,model,success,error,alpha_deg,` then per compared
/// quantity `<mode>_<quantity>_{exact,literal[,paper],traditional[,quartic]}`, then
/// `dutch_roll_verdict,roll_to_dutch_roll_ratio,cn_beta_dyn,dr_stiffness,dr_stiffness_paper,
/// dr_omega2_exact_per_s2,dr_omega2_exact_nd,trim_elevator_deg,trim_aileron_deg,trim_rudder_deg`.
pub fn csv(sweeps: &[Sweep], points: &[Point]) -> String {
    let mut header: Vec<String> = vec!["point".into()];
    header.extend(sweeps.iter().map(|s| s.path.text.clone()));
    header.extend(["model", "success", "error", "alpha_deg"].map(String::from));
    for (mode, q, _, paper, quartic) in QUANTITIES {
        let base = format!("{mode}_{q}");
        header.push(format!("{base}_exact"));
        header.push(format!("{base}_literal"));
        if paper {
            header.push(format!("{base}_paper"));
        }
        header.push(format!("{base}_traditional"));
        if quartic {
            header.push(format!("{base}_quartic"));
        }
    }
    header.extend(
        [
            "dutch_roll_verdict",
            "roll_to_dutch_roll_ratio",
            "cn_beta_dyn",
            "dr_stiffness",
            "dr_stiffness_paper",
            "dr_omega2_exact_per_s2",
            "dr_omega2_exact_nd",
            "trim_elevator_deg",
            "trim_aileron_deg",
            "trim_rudder_deg",
        ]
        .map(String::from),
    );
    let width = header.len();
    let mut out = header.join(",");
    out.push('\n');
    for p in points {
        for (model, result) in &p.models {
            let mut row: Vec<String> = vec![p.index.to_string()];
            row.extend(p.values.iter().map(|v| v.to_string()));
            row.push(model.to_string());
            match result {
                Err(e) => {
                    row.push("false".into());
                    row.push(format!("\"{}\"", e.to_string().replace('"', "\"\"")));
                    row.resize(width, String::new());
                }
                Ok(m) => {
                    row.push("true".into());
                    row.push(String::new());
                    row.push(m.alpha_deg.to_string());
                    for (mode, q, _, paper, quartic) in QUANTITIES {
                        let r = m.row(mode, q);
                        row.push(cell(r.and_then(|r| r.exact)));
                        row.push(cell(r.map(|r| r.literal)));
                        if paper {
                            row.push(cell(r.and_then(|r| r.literal_paper)));
                        }
                        row.push(cell(r.map(|r| r.traditional)));
                        if quartic {
                            row.push(cell(r.and_then(|r| r.traditional_quartic)));
                        }
                    }
                    let d = &m.directional;
                    row.push(m.dutch_roll_verdict.unwrap_or("none").to_string());
                    row.push(cell(Some(m.roll_to_dutch_roll_ratio)));
                    row.push(cell(Some(d.cn_beta_dyn)));
                    row.push(cell(Some(d.stiffness)));
                    row.push(cell(Some(d.stiffness_paper)));
                    row.push(cell(d.omega2_exact));
                    row.push(cell(d.omega2_exact_nd));
                    row.extend(m.trim_controls_deg.iter().map(|&c| cell(Some(c))));
                }
            }
            out.push_str(&row.join(","));
            out.push('\n');
        }
    }
    out
}

fn short(v: Option<f64>) -> String {
    match v {
        Some(v) if v.is_finite() && (v == 0.0 || (1e-3..1e4).contains(&v.abs())) => {
            format!("{v:.4}")
        }
        Some(v) if v.is_finite() => format!("{v:.3e}"),
        _ => "—".into(),
    }
}

/// The stdout table: per model, exact / literal / paper / traditional of each quantity.
pub fn print_table(sweeps: &[Sweep], points: &[Point]) {
    let Some(first) = points.first() else {
        return;
    };
    let names: Vec<&str> = sweeps.iter().map(|s| s.path.text.as_str()).collect();
    for (k, (model, _)) in first.models.iter().enumerate() {
        println!(
            "{model} model (exact | literal = re-derived, N_p2 kept | paper = the paper's formula literally, N_p2 dropped | traditional, common-practice derivatives):"
        );
        for (n, (mode, q, label, paper, quartic)) in QUANTITIES.into_iter().enumerate() {
            let mut head = format!("  {label:9}");
            for n in &names {
                head += &format!(" {n:>22}");
            }
            head += &format!(" {:>11} {:>11}", "exact", "literal");
            if paper {
                head += &format!(" {:>11}", "paper");
            }
            head += &format!(" {:>11}", "tradit.");
            if quartic {
                head += &format!(" {:>11}", "quartic");
            }
            head += "  verdict";
            println!("{head}");
            for p in points {
                let mut line = format!("  {:9}", "");
                for v in &p.values {
                    line += &format!(" {v:>22.6}");
                }
                match &p.models[k].1 {
                    // The reason once, in the first quantity's table.
                    Err(e) if n == 0 => line += &format!(" no modes: {e}"),
                    Err(_) => line += " no modes",
                    Ok(m) => {
                        let r = m.row(mode, q);
                        line += &format!(
                            " {:>11} {:>11}",
                            short(r.and_then(|r| r.exact)),
                            short(r.map(|r| r.literal))
                        );
                        if paper {
                            line += &format!(" {:>11}", short(r.and_then(|r| r.literal_paper)));
                        }
                        line += &format!(" {:>11}", short(r.map(|r| r.traditional)));
                        if quartic {
                            line +=
                                &format!(" {:>11}", short(r.and_then(|r| r.traditional_quartic)));
                        }
                        line += &format!("  {}", r.and_then(|r| r.verdict).unwrap_or("none"));
                        if mode == "dutch_roll" && q == "natural_frequency_rps" {
                            line += &format!(
                                " (|L_p2|/ω_DR {:.2}{})",
                                m.roll_to_dutch_roll_ratio,
                                if m.roll_to_dutch_roll_ratio
                                    < windaxis_analysis::approximations::VALIDITY_RATIO
                                {
                                    ": INVALID"
                                } else {
                                    ""
                                }
                            );
                        }
                    }
                }
                println!("{line}");
            }
        }
        let mut head = format!("  {:9}", "criteria");
        for n in &names {
            head += &format!(" {n:>22}");
        }
        println!(
            "{head} {:>11} {:>11} {:>11} {:>11} {:>11}",
            "C_nβ,dyn", "stiffness", "stiff.paper", "ω²_DR", "ω²_DR T_f²"
        );
        for p in points {
            let mut line = format!("  {:9}", "");
            for v in &p.values {
                line += &format!(" {v:>22.6}");
            }
            if let Ok(m) = &p.models[k].1 {
                let d = &m.directional;
                line += &format!(
                    " {:>11} {:>11} {:>11} {:>11} {:>11}",
                    short(Some(d.cn_beta_dyn)),
                    short(Some(d.stiffness)),
                    short(Some(d.stiffness_paper)),
                    short(d.omega2_exact),
                    short(d.omega2_exact_nd)
                );
            }
            println!("{line}");
        }
        println!();
    }
    println!(
        "each criterion against the exact ω²_DR over the sweep (Pearson r; slope and RMS deviation against ω²_DR T_f²):"
    );
    println!(
        "  {:10} {:48} {:>9} {:>11} {:>8} {:>9} {:>7}",
        "model", "criterion", "r ω²_DR", "r ω²_DR T_f²", "slope", "RMS dev", "points"
    );
    for t in tracking(points) {
        let f = |r: Option<f64>| r.map_or("—".to_string(), |r| format!("{r:+.4}"));
        println!(
            "  {:10} {:48} {:>9} {:>11} {:>8} {:>9} {:>7}",
            t.model,
            t.criterion,
            f(t.r),
            f(t.r_nd),
            t.slope_nd.map_or("—".into(), |s| format!("{s:.3}")),
            t.rms_deviation_pct
                .map_or("—".into(), |d| format!("{d:.1} %")),
            t.points
        );
    }
}
