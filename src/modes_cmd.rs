//! `windaxis modes`: trim, linearise, eigen-analysis, and the physics.md §5 approximations
//! (JSON schema windaxis.modes.v1, documented in docs/modes.md); the analysis itself is
//! windaxis_scenario::modes.

use std::path::Path;

use serde_json::{Value, json};
use windaxis_analysis::approximations::{
    Approximations, MAGNITUDE_FACTOR, PAPER_KAPPA, PAPER_T_F, PAPER_T_R, PAPER_T_S, Residuals, Row,
    compare, criteria_rows, residuals, within_paper_magnitude,
};
use windaxis_analysis::linearize::{INPUT_NAMES, STATE_NAMES};
use windaxis_analysis::modes::{CONTENT_NAMES, Mode, ModeKind, candidate};
use windaxis_analysis::trim::{TrimTarget, Turn};
pub use windaxis_scenario::modes::{
    Analysis, AnalysisError, analyse_at, refuse_varying_wind, scenario_target,
};

use crate::Failure;
use crate::vehicle::{
    ModelSelection, ModelSet, Vehicle, is_scenario, load_vehicle, trim_json, vehicle_from_scenario,
};
pub use windaxis_scenario::field_path::TrimChange;

impl From<AnalysisError> for Failure {
    fn from(e: AnalysisError) -> Self {
        let bad_input = e.is_bad_input();
        Failure::of(e, bad_input)
    }
}

/// The vehicle of an aircraft file or aircraft scenario with the model set `choice` (none: a
/// scenario's first `[models] run` set, else the corrected set), and the trim condition: the
/// scenario's (else the aircraft file's `[reference_condition]`, else the command line's airspeed
/// and altitude) with the command line's changes.
pub fn vehicle_and_target(
    path: &Path,
    choice: Option<ModelSet>,
    change: &TrimChange,
) -> Result<(Vehicle, TrimTarget), Failure> {
    crate::scenario_cmd::reject_daveml(path)?;
    let (vehicle, base) = if is_scenario(path) {
        let s = crate::scenario_cmd::load(path)?;
        let choice = choice
            .or(s.vehicle.models.first().map(|m| m.model))
            .unwrap_or(ModelSet::Corrected);
        (vehicle_from_scenario(&s, choice)?, scenario_target(&s))
    } else {
        let vehicle = load_vehicle(path, choice.unwrap_or(ModelSet::Corrected))?;
        let base = vehicle.reference_condition.map(|(v, h)| TrimTarget {
            airspeed_mps: v,
            altitude_m: h,
            flight_path_rad: 0.0,
            heading_rad: 0.0,
            turn: Turn::Straight,
        });
        (vehicle, base)
    };
    let mut target = match (base, change.airspeed_mps, change.altitude_m) {
        (Some(t), _, _) => t,
        (None, Some(v), Some(h)) => TrimTarget {
            airspeed_mps: v,
            altitude_m: h,
            flight_path_rad: 0.0,
            heading_rad: 0.0,
            turn: Turn::Straight,
        },
        _ => {
            return Err(Failure::input(format!(
                "{}: no [reference_condition] (nor a trim condition): give --airspeed-mps and --altitude-m",
                path.display()
            )));
        }
    };
    change
        .apply(&mut target)
        .map_err(|e| Failure::input(format!("{}: {e}", path.display())))?;
    Ok((vehicle, target))
}

fn analyse(path: &Path, choice: ModelSet, change: &TrimChange) -> Result<Analysis, Failure> {
    let (vehicle, target) = vehicle_and_target(path, Some(choice), change)?;
    refuse_varying_wind(&vehicle, Some(path))?;
    Ok(analyse_at(vehicle, &target, choice)?)
}

/// Whether [`write_matrices`] may write a file of this name (`<model>_A.csv`, `<model>_B.csv`).
fn writes_matrix(name: &str) -> bool {
    name.ends_with("_A.csv") || name.ends_with("_B.csv")
}

/// Writes `<dir>/<model>_A.csv` and `<model>_B.csv`: a header of column names, then one row per
/// state (state name first).
fn write_matrices(dir: &Path, a: &Analysis) -> Result<(), Failure> {
    std::fs::create_dir_all(dir).map_err(|e| Failure::input(format!("{}: {e}", dir.display())))?;
    let table = |columns: &[&str], value: &dyn Fn(usize, usize) -> f64| {
        let mut text = format!("state,{}\n", columns.join(","));
        for (i, name) in STATE_NAMES.iter().enumerate() {
            let row: Vec<String> = (0..columns.len())
                .map(|j| format!("{:e}", value(i, j)))
                .collect();
            text.push_str(&format!("{name},{}\n", row.join(",")));
        }
        text
    };
    for (suffix, text) in [
        ("A", table(&STATE_NAMES, &|i, j| a.linear.a[(i, j)])),
        ("B", table(&INPUT_NAMES, &|i, j| a.linear.b[(i, j)])),
    ] {
        let path = dir.join(format!("{}_{suffix}.csv", a.name));
        std::fs::write(&path, text)
            .map_err(|e| Failure::input(format!("{}: {e}", path.display())))?;
    }
    Ok(())
}

pub fn run(
    path: &Path,
    condition: &TrimChange,
    model: &ModelSelection,
    json_out: bool,
    csv_dir: Option<&Path>,
) -> Result<(), Failure> {
    if let Some(dir) = csv_dir {
        crate::outputs::Plan::new()
            .input("the aircraft or scenario file", path)
            .output(
                "--csv-dir",
                dir,
                crate::outputs::Kind::Dir {
                    writes: writes_matrix,
                },
            )
            .check()?;
    }
    let analyses = model
        .0
        .iter()
        .map(|&c| analyse(path, c, condition))
        .collect::<Result<Vec<_>, _>>()?;
    if let Some(dir) = csv_dir {
        for a in &analyses {
            write_matrices(dir, a)?;
        }
    }
    if json_out {
        let first = &analyses[0];
        let out = json!({
            "schema": "windaxis.modes.v1",
            "aircraft": first.vehicle.aircraft.name,
            "condition": {
                "airspeed_mps": first.approx.symbols.airspeed_mps,
                "altitude_m": first.linear.x0[9],
                "flight_path_deg": first.trim.flight_path_rad.to_degrees(),
                "bank_deg": first.trim.bank_rad.to_degrees(),
                "turn_rate_dps": first.trim.turn_rate_rps.to_degrees(),
            },
            "state_order": STATE_NAMES,
            "input_order": INPUT_NAMES,
            "models": analyses.iter().map(analysis_json).collect::<Vec<_>>(),
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&out).expect("JSON of numbers")
        );
    } else {
        for a in &analyses {
            print_analysis(a);
        }
    }
    Ok(())
}

fn num(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

fn mode_json(m: &Mode) -> Value {
    json!({
        "kind": m.kind.name(),
        "re": m.eigenvalue.re,
        "im": m.eigenvalue.im,
        "natural_frequency_rps": m.natural_frequency_rps,
        "damping_ratio": m.damping_ratio,
        "period_s": m.period_s,
        "time_constant_s": num(m.time_constant_s),
        "time_to_half_or_double_s": num(m.time_to_half_or_double_s),
        "stable": m.stable,
        "longitudinal_share": m.longitudinal_share,
        "content": CONTENT_NAMES.iter().zip(m.content).map(|(n, c)| (n.to_string(), json!(c))).collect::<serde_json::Map<_, _>>(),
    })
}

fn row_json(r: &Row) -> Value {
    let est = |v: Option<f64>| {
        v.map(|v| {
            json!({"value": num(v), "error": r.error(v).map(num),
                   "error_percent": r.error_percent(v).map(num)})
        })
        .unwrap_or(Value::Null)
    };
    let paper = r
        .literal_paper
        .map(|v| {
            let mut e = est(Some(v));
            e["equation"] = json!(r.paper_equation);
            e
        })
        .unwrap_or(Value::Null);
    json!({
        "mode": r.mode,
        "verdict": r.verdict,
        "quantity": r.quantity,
        "exact": r.exact.map(num),
        "error_kind": if r.absolute_error { "absolute" } else { "percent" },
        "paper": paper,
        "rederived": est(Some(r.literal)),
        "literal": est(Some(r.literal)),
        "literal_paper": est(r.literal_paper),
        "paper_equation": r.paper_equation,
        "traditional": est(Some(r.traditional)),
        "traditional_quartic": est(r.traditional_quartic),
    })
}

fn complex_json(z: nalgebra::Complex<f64>) -> Value {
    json!({"re": num(z.re), "im": num(z.im)})
}

fn magnitudes_json(s: &windaxis_analysis::approximations::ShortSymbols) -> Value {
    let entry = |value: f64, stated: f64, equation: &str| {
        json!({"value": num(value), "paper": stated, "paper_equation": equation,
               "ratio": num(value / stated),
               "within_factor": within_paper_magnitude(value, stated)})
    };
    json!({
        "factor": MAGNITUDE_FACTOR,
        "T_s": entry(s.t_s, PAPER_T_S, "Eq. 12"),
        "T_f": entry(s.t_f, PAPER_T_F, "Eq. 12"),
        "T_r": entry(s.t_r, PAPER_T_R, "Eq. 12"),
        "kappa": entry(s.kappa, PAPER_KAPPA, "Eq. 49"),
    })
}

fn second_order_json(a: &Approximations) -> Value {
    let t = &a.second_order;
    json!({
        "eq35_roll": {"beta_dot": num(t.roll_beta_dot), "beta": num(t.roll_beta),
                      "mu_dot": num(t.roll_mu_dot), "mu": num(t.roll_mu)},
        "eq33_yaw": {"beta_dot": num(t.yaw_beta_dot), "beta": num(t.yaw_beta),
                     "mu_dot": num(t.yaw_mu_dot), "mu": num(t.yaw_mu)},
        "eq32_yaw_mu_dot": num(t.yaw_mu_dot_eq32),
        "roots_eq33_35": t.roots.iter().map(|z| complex_json(*z)).collect::<Vec<_>>(),
        "roots_eq32_35": t.roots_eq32.iter().map(|z| complex_json(*z)).collect::<Vec<_>>(),
    })
}

fn residuals_json(r: &Residuals) -> Value {
    json!({
        "eq39": {"beta_dot": num(r.eq39_beta_dot), "beta": num(r.eq39_beta), "mu": num(r.eq39_mu),
                 "dutch_roll_mu_over_beta": r.dutch_roll_mu_over_beta.map(complex_json),
                 "dutch_roll_mu_over_beta_exact": r.dutch_roll_mu_over_beta_exact.map(complex_json),
                 "relative_error": r.dutch_roll_relative_error.map(num)},
        "eq50": {"beta_over_mu": num(r.eq50_beta_over_mu),
                 "spiral_beta_over_mu_exact": r.spiral_beta_over_mu_exact.map(num),
                 "relative_error": r.spiral_relative_error.map(num)},
    })
}

fn analysis_json(a: &Analysis) -> Value {
    let s = &a.approx.symbols;
    let c = &a.approx.split;
    let cp = &a.approx.common_practice;
    let coeffs = |c: &windaxis_analysis::approximations::StabilityCoefficients| {
        json!({
            "CY_beta": c.cy_beta, "Cl_beta": c.cl_beta, "Cn_beta": c.cn_beta,
            "Cl_p2": c.cl_p2, "Cn_p2": c.cn_p2, "Cl_r1": c.cl_r1, "Cl_r2": c.cl_r2,
            "Cn_r1": c.cn_r1, "Cn_r2": c.cn_r2, "CZ_alpha": c.cz_alpha, "Cm_alpha": c.cm_alpha,
            "Cm_q1": c.cm_q1, "Cm_q2": c.cm_q2, "CL": c.lift, "CD": c.drag,
        })
    };
    json!({
        "model": a.name,
        "description": a.vehicle.model_description,
        "trim": trim_json(&a.vehicle, &a.trim),
        "a": (0..10).map(|i| (0..10).map(|j| a.linear.a[(i, j)]).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "b": (0..10).map(|i| (0..4).map(|j| a.linear.b[(i, j)]).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "modes": a.modes.iter().map(mode_json).collect::<Vec<_>>(),
        "comparison": compare(&a.modes, &a.approx).iter().map(row_json).collect::<Vec<_>>(),
        "criteria": criteria_rows(&a.modes, &a.approx).iter().map(|r| json!({
            "name": r.name, "formula": r.formula, "source": r.source, "value": r.value,
            "stable_by_criterion": r.stable_by_criterion, "exact_stable": r.exact_stable,
        })).collect::<Vec<_>>(),
        "dutch_roll_criteria": {
            "cn_beta_dynamic": num(a.approx.cn_beta_dynamic),
            "dutch_roll_stiffness": num(a.approx.criteria.dutch_roll_stiffness),
            "dutch_roll_stiffness_paper": num(a.approx.criteria.dutch_roll_stiffness_paper),
            "omega2_exact_rps2": candidate(&a.modes, ModeKind::DutchRoll)
                .map(|m| num(m.natural_frequency_rps.powi(2))),
        },
        "closed_loop": a.closed_loop.as_ref().map(|c| json!({
            "extra_states": c.extra_state_names,
            "a": (0..c.model.a.nrows()).map(|i| (0..c.model.a.ncols()).map(|j| c.model.a[(i, j)]).collect::<Vec<_>>()).collect::<Vec<_>>(),
            "modes": c.modes.iter().map(|(m, distance)| {
                let mut j = mode_json(m);
                j["extra_pole_distance"] = num(*distance);
                j
            }).collect::<Vec<_>>(),
        })),
        "validity": {
            "roll_to_dutch_roll_ratio": a.approx.literal.roll_to_dutch_roll_ratio,
            "threshold": windaxis_analysis::approximations::VALIDITY_RATIO,
            "valid": a.approx.literal.valid,
        },
        "symbols": {
            "primed": s.primed, "ixz_stability_kg_m2": s.ixz,
            "L_beta": s.l_beta, "N_beta": s.n_beta, "Y_beta": s.y_beta,
            "L_p2": s.l_p2, "N_p2": s.n_p2, "L_r1": s.l_r1, "L_r2": s.l_r2,
            "N_r1": s.n_r1, "N_r2": s.n_r2, "Z_alpha": s.z_alpha, "M_alpha": s.m_alpha,
            "M_q1": s.m_q1, "M_q2": s.m_q2,
            "T_s": s.t_s, "T_f": s.t_f, "T_r": s.t_r, "kappa": s.kappa,
        },
        "paper_magnitudes": magnitudes_json(s),
        "second_order": second_order_json(&a.approx),
        "residuals": residuals_json(&residuals(&a.linear, &a.modes, &a.approx)),
        "coefficients": { "split": coeffs(c), "common_practice": coeffs(cp) },
        "notes": a.approx.notes,
    })
}

fn fmt(x: f64) -> String {
    if !x.is_finite() {
        "—".into()
    } else if x.abs() >= 1e3 || (x != 0.0 && x.abs() < 1e-3) {
        format!("{x:.3e}")
    } else {
        format!("{x:.4}")
    }
}

fn fmt_err(r: &Row, v: f64) -> String {
    match r.error(v) {
        None => "".into(),
        Some(e) if !e.is_finite() => "—".into(),
        Some(e) if r.absolute_error => format!("{e:+.2e}"),
        Some(e) => format!("{e:+.1}%"),
    }
}

fn print_analysis(a: &Analysis) {
    let t = &a.trim;
    println!(
        "{} — {} model ({})",
        a.vehicle.aircraft.name, a.name, a.vehicle.model_description
    );
    println!(
        "  trim: V {:.2} m/s, h {:.0} m, α {:.3}°, θ {:.3}°, δe {:.3}°, throttle {:.3}",
        a.approx.symbols.airspeed_mps,
        a.linear.x0[9],
        t.alpha_rad.to_degrees(),
        t.pitch_rad.to_degrees(),
        t.controls.elevator_rad.to_degrees(),
        t.controls.throttle
    );
    if t.bank_rad != 0.0 || t.flight_path_rad != 0.0 {
        println!(
            "  steady turn/climb: φ {:.3}°, turn rate {:.4} °/s, γ {:.3}° (linearised about the steady motion; ψ̇ and ḣ of the trim are not perturbations)",
            t.bank_rad.to_degrees(),
            t.turn_rate_rps.to_degrees(),
            t.flight_path_rad.to_degrees()
        );
    }
    println!("  eigenvalues (10-state A: u v w p q r φ θ ψ h):");
    println!(
        "    {:18} {:>11} {:>11} {:>9} {:>8} {:>9} {:>10} {:>10}",
        "mode", "Re λ", "Im λ", "ω_n", "ζ", "period s", "τ s", "t½/t2 s"
    );
    for m in &a.modes {
        println!(
            "    {:18} {:>11.5} {:>11.5} {:>9.4} {:>8.4} {:>9} {:>10} {:>10}",
            m.kind.name(),
            m.eigenvalue.re,
            m.eigenvalue.im,
            m.natural_frequency_rps,
            m.damping_ratio,
            m.period_s.map(fmt).unwrap_or_default(),
            fmt(m.time_constant_s),
            fmt(m.time_to_half_or_double_s)
        );
    }
    if let Some(c) = &a.closed_loop {
        println!(
            "  closed-loop eigenvalues (feedback in the loop; extra states {}):",
            c.extra_state_names.join(" ")
        );
        for (m, distance) in &c.modes {
            println!(
                "    {:18} {:>11.5} {:>11.5} {:>9.4} {:>8.4} {:>9} {:>10}   pole distance {}",
                m.kind.name(),
                m.eigenvalue.re,
                m.eigenvalue.im,
                m.natural_frequency_rps,
                m.damping_ratio,
                m.period_s.map(fmt).unwrap_or_default(),
                fmt(m.time_constant_s),
                fmt(*distance)
            );
        }
    }
    println!(
        "  exact vs approximations — paper: the paper's formula literally (equation given; N_p2 dropped); re-derived: physics.md §5 (N_p2 kept); traditional: the textbook forms with the common-practice derivatives. Errors: % of exact, or absolute (approximation − exact) for the spiral root (its % in brackets) and ζ < 0.05:"
    );
    println!(
        "    {:13} {:13} {:22} {:>10} {:>10} {:>9} {:22} {:>10} {:>9} {:>10} {:>9}",
        "mode",
        "verdict",
        "quantity",
        "exact",
        "paper",
        "err",
        "paper eq.",
        "re-derived",
        "err",
        "tradit.",
        "err"
    );
    for r in compare(&a.modes, &a.approx) {
        let mut line = format!(
            "    {:13} {:13} {:22} {:>10} {:>10} {:>9} {:22} {:>10} {:>9} {:>10} {:>9}",
            r.mode,
            r.verdict.unwrap_or("none"),
            r.quantity,
            r.exact.map(fmt).unwrap_or("—".into()),
            r.literal_paper.map(fmt).unwrap_or_default(),
            r.literal_paper.map(|v| fmt_err(&r, v)).unwrap_or_default(),
            r.paper_equation.unwrap_or("(none in the paper)"),
            fmt(r.literal),
            fmt_err(&r, r.literal),
            fmt(r.traditional),
            fmt_err(&r, r.traditional),
        );
        if let Some(q) = r.traditional_quartic {
            line += &format!("   quartic −a₀/a₁ {} ({})", fmt(q), fmt_err(&r, q));
        }
        println!("{line}");
        if r.absolute_error && r.mode == "spiral" {
            let pct = |v: f64| {
                r.error_percent(v)
                    .map(|e| format!("{e:+.1}%"))
                    .unwrap_or("—".into())
            };
            println!(
                "    {:50} as % of exact: paper {}, re-derived {}, traditional {}{}",
                "",
                r.literal_paper.map(pct).unwrap_or_default(),
                pct(r.literal),
                pct(r.traditional),
                r.traditional_quartic
                    .map(|q| format!(", quartic {}", pct(q)))
                    .unwrap_or_default()
            );
        }
    }
    print_second_order(a);
    let l = &a.approx.literal;
    println!(
        "  validity: |L_p2|/ω_DR = {:.2} {}",
        l.roll_to_dutch_roll_ratio,
        if l.valid {
            "(≥ 3: Dutch-roll/spiral approximations valid)"
        } else {
            "(< 3: INVALID — |L_p2| is not ≫ ω_DR; roll and Dutch roll couple)"
        }
    );
    println!("  stability criteria (κ = {:.4}):", a.approx.symbols.kappa);
    for c in criteria_rows(&a.modes, &a.approx) {
        let exact = match c.exact_stable {
            Some(true) => "stable",
            Some(false) => "unstable",
            None => "—",
        };
        let agree = match c.exact_stable {
            Some(e) if e == c.stable_by_criterion => "agrees",
            Some(_) => "DISAGREES",
            None => "",
        };
        println!(
            "    {:28} {:45} {:30} {:>11} → {:8} exact: {:8} {}",
            c.name,
            c.formula,
            c.source,
            fmt(c.value),
            if c.stable_by_criterion {
                "stable"
            } else {
                "unstable"
            },
            exact,
            agree
        );
    }
    let s = &a.approx.symbols;
    let magnitude = |name: &str, value: f64, stated: f64, unit: &str| {
        let verdict = if within_paper_magnitude(value, stated) {
            format!("within ×{MAGNITUDE_FACTOR} of it")
        } else {
            format!("DIFFERS: {:.3} × the paper's value", value / stated)
        };
        let unit = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        format!(
            "{name} {}{unit} (paper ~{stated}{unit}: {verdict})",
            fmt(value)
        )
    };
    println!(
        "  timescales (paper Eq. 12) and κ = T_f²/(T_s T_r) (Eq. 49) against the paper's stated magnitudes:"
    );
    println!("    {}", magnitude("T_s = V/g", s.t_s, PAPER_T_S, "s"));
    println!(
        "    {}",
        magnitude("T_f = √(I_zz/q̄Sb)", s.t_f, PAPER_T_F, "s")
    );
    println!("    {}", magnitude("T_r = b/2V", s.t_r, PAPER_T_R, "s"));
    println!("    {}", magnitude("κ", s.kappa, PAPER_KAPPA, ""));
    if s.primed {
        println!(
            "  primed L', N' (stability-axis I_xz = {:.4e} kg m²)",
            s.ixz
        );
    }
    for n in &a.approx.notes {
        println!("  note: {n}");
    }
    println!();
}

fn fmt_complex(z: nalgebra::Complex<f64>) -> String {
    if z.im.abs() < 1e-12 {
        fmt(z.re)
    } else {
        format!(
            "{}{}{}i",
            fmt(z.re),
            if z.im < 0.0 { "−" } else { "+" },
            fmt(z.im.abs())
        )
    }
}

/// "+ a x − b y …" with the signs pulled out of the coefficients (the first one included).
fn terms(t: &[(f64, &str)]) -> String {
    t.iter()
        .map(|(c, v)| format!("{} {} {v}", if *c < 0.0 { "−" } else { "+" }, fmt(c.abs())))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The paper's Table 1 and the residuals of Eqs. 39 and 50.
fn print_second_order(a: &Analysis) {
    let t = &a.approx.second_order;
    println!(
        "  paper Table 1, second-order form in (β, μ), μ ≈ φ, Y_p = Y_r = 0 (signs re-derived: the text extraction loses them):"
    );
    println!(
        "    Eq. 35  μ̈ = −L_r1 β̇ + (L_β + (g/V)Y_β L_r2) β + L_p2 μ̇ + (g/V)L_r2 μ  =  {}",
        terms(&[
            (t.roll_beta_dot, "β̇"),
            (t.roll_beta, "β"),
            (t.roll_mu_dot, "μ̇"),
            (t.roll_mu, "μ")
        ])
    );
    println!(
        "    Eq. 33  β̈ − (N_r1 + (g/V)Y_β) β̇ + (N_β + (g/V)Y_β N_r2) β − (g/V) μ̇ + (g/V)N_r2 μ = 0  :  β̈ {} = 0",
        terms(&[
            (t.yaw_beta_dot, "β̇"),
            (t.yaw_beta, "β"),
            (t.yaw_mu_dot, "μ̇"),
            (t.yaw_mu, "μ")
        ])
    );
    println!(
        "    Eq. 32 keeps N_p2: μ̇ coefficient N_p2 − g/V = {}",
        fmt(t.yaw_mu_dot_eq32)
    );
    let roots = |r: &[nalgebra::Complex<f64>; 4]| {
        r.iter()
            .filter(|z| z.im >= -1e-12)
            .map(|z| fmt_complex(*z))
            .collect::<Vec<_>>()
            .join(", ")
    };
    println!(
        "    roots of Eqs. 33 + 35: {};  of Eqs. 32 + 35: {}",
        roots(&t.roots),
        roots(&t.roots_eq32)
    );
    let r = residuals(&a.linear, &a.modes, &a.approx);
    println!("  residuals of the paper's timescale split (μ taken as φ):");
    let pct = |e: Option<f64>| {
        e.map(|e| format!("{:.1}%", 100.0 * e))
            .unwrap_or("—".into())
    };
    println!(
        "    Eq. 39  μ̇_f = (L_r1/L_p2) β̇ − ((L_β + (g/V)Y_β L_r2)/L_p2) β − ((g/V)L_r2/L_p2) μ_f = {}; in the Dutch roll μ/β = {} (exact eigenvector φ/β {}; error {})",
        terms(&[
            (r.eq39_beta_dot, "β̇"),
            (r.eq39_beta, "β"),
            (r.eq39_mu, "μ_f")
        ])
        .trim_start_matches("+ "),
        r.dutch_roll_mu_over_beta
            .map(fmt_complex)
            .unwrap_or("—".into()),
        r.dutch_roll_mu_over_beta_exact
            .map(fmt_complex)
            .unwrap_or("—".into()),
        pct(r.dutch_roll_relative_error)
    );
    println!(
        "    Eq. 50  β_s = −((g/V)N_r2/ω²_nDR) μ_s = {} μ_s (ω² of Eq. 45); exact spiral eigenvector β/φ {} (error {})",
        fmt(r.eq50_beta_over_mu),
        r.spiral_beta_over_mu_exact.map(fmt).unwrap_or("—".into()),
        pct(r.spiral_relative_error)
    );
}
