//! `windaxis modes --sweep PATH=MIN:MAX:N`: the modes and the physics.md §5 approximations over
//! the cartesian product of swept field paths (the grammar of `windaxis sweep`,
//! windaxis_scenario::field_path), one trim + linearisation per point and model, in parallel
//! (rayon); results are in point order, so they do not depend on the thread count.
//! Also the directional criteria against the exact Dutch-roll frequency: C_nβ,dyn (paper Eq.
//! 57), the Dutch-roll stiffness combinations of physics.md §5, and their correlation with the
//! exact ω²_DR over the sweep (issue #9 item 3). Documented in docs/modes.md §6.

use std::path::Path;

use rayon::prelude::*;
use windaxis_analysis::approximations::Row;
use windaxis_analysis::modes::{ModeKind, candidate};
use windaxis_scenario::Scenario;
use windaxis_scenario::campaign::{Campaign, Sweep};
use windaxis_scenario::field_path;
use windaxis_scenario::scenario::Initial;

use crate::Failure;
use crate::modes_cmd::{Analysis, ConditionArgs, analyse_at, scenario_target};
use crate::vehicle::{ModelSet, is_scenario, vehicle_from_scenario};

/// The compared quantities of `approximations::compare`, in table order: (mode, quantity,
/// short name, has the paper's own form (N_p2 dropped: Eqs. 37, 45, 46, 54), has the quartic
/// spiral estimate).
pub const QUANTITIES: [(&str, &str, &str, bool, bool); 9] = [
    ("roll", "eigenvalue_per_s", "roll λ", true, false),
    ("dutch_roll", "natural_frequency_rps", "DR ω", true, false),
    ("dutch_roll", "two_zeta_omega_per_s", "DR 2ζω", true, false),
    ("dutch_roll", "damping_ratio", "DR ζ", true, false),
    ("spiral", "eigenvalue_per_s", "spiral λ", true, true),
    (
        "short_period",
        "natural_frequency_rps",
        "SP ω",
        false,
        false,
    ),
    ("short_period", "damping_ratio", "SP ζ", false, false),
    ("phugoid", "natural_frequency_rps", "ph ω", false, false),
    ("phugoid", "damping_ratio", "ph ζ", false, false),
];

/// Directional-stiffness criteria at one point (non-dimensional) and the exact ω²_DR.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Directional {
    /// C_nβ,dyn = C_nβ cos α − (I_zz/I_xx) C_lβ sin α (`approximations::cn_beta_dynamic`).
    pub cn_beta_dyn: f64,
    /// C_nβ − (C_lβ/C_lp2)(C_np2 − κ) and the paper's C_nβ + κ C_lβ/C_lp2 (stability axes).
    pub stiffness: f64,
    pub stiffness_paper: f64,
    /// Exact ω²_DR (rad²/s²) of the Dutch-roll root (None without a lateral complex pair) and
    /// made non-dimensional like the criteria: ω²_DR T_f² = ω²_DR I_zz/(q̄Sb).
    pub omega2_exact: Option<f64>,
    pub omega2_exact_nd: Option<f64>,
}

/// One model at one point.
#[derive(Debug, Clone, PartialEq)]
pub struct PointModel {
    pub alpha_deg: f64,
    /// The trim's elevator, aileron and rudder (deg): in a turn, the controls that hold it.
    pub trim_controls_deg: [f64; 3],
    pub rows: Vec<Row>,
    pub directional: Directional,
    pub roll_to_dutch_roll_ratio: f64,
    pub dutch_roll_verdict: Option<&'static str>,
}

/// One point of the sweep: its index, the swept values (sweep order) and each model's result
/// (Err: why it has no modes, e.g. no trim).
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    pub index: usize,
    pub values: Vec<f64>,
    pub models: Vec<(&'static str, Result<PointModel, String>)>,
}

impl PointModel {
    pub fn row(&self, mode: &str, quantity: &str) -> Option<&Row> {
        self.rows
            .iter()
            .find(|r| r.mode == mode && r.quantity == quantity)
    }
}

/// C_nβ,dyn and the stiffness criteria of an analysis.
pub fn directional(a: &Analysis) -> Directional {
    let ap = &a.approx;
    let omega2 = candidate(&a.modes, ModeKind::DutchRoll).map(|m| m.natural_frequency_rps.powi(2));
    Directional {
        cn_beta_dyn: ap.cn_beta_dynamic,
        stiffness: ap.criteria.dutch_roll_stiffness,
        stiffness_paper: ap.criteria.dutch_roll_stiffness_paper,
        omega2_exact: omega2,
        omega2_exact_nd: omega2.map(|w2| w2 * ap.symbols.t_f.powi(2)),
    }
}

fn point_model(a: &Analysis) -> PointModel {
    PointModel {
        alpha_deg: a.trim.alpha_rad.to_degrees(),
        trim_controls_deg: [
            a.trim.controls.elevator_rad.to_degrees(),
            a.trim.controls.aileron_rad.to_degrees(),
            a.trim.controls.rudder_rad.to_degrees(),
        ],
        rows: windaxis_analysis::approximations::compare(&a.modes, &a.approx),
        directional: directional(a),
        roll_to_dutch_roll_ratio: a.approx.literal.roll_to_dutch_roll_ratio,
        dutch_roll_verdict: candidate(&a.modes, ModeKind::DutchRoll).map(|m| m.kind.name()),
    }
}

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
/// then the command-line condition, set through the same field paths.
pub fn base_scenario(path: &Path, args: &ConditionArgs) -> Result<Scenario, Failure> {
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
        s.initial = Initial::Trim(target);
    }
    let set = [
        ("initial.airspeed_mps", args.airspeed_mps),
        ("initial.altitude_m", args.altitude_m),
        ("initial.bank_deg", args.bank_deg),
        ("initial.flight_path_deg", args.flight_path_deg),
    ];
    for (p, value) in set {
        if let Some(value) = value {
            let fp = field_path::parse(p, &s).map_err(Failure::input)?;
            s = field_path::apply(&s, &fp, value).map_err(Failure::input)?;
        }
    }
    Ok(s)
}

fn evaluate(s: &Scenario, choice: ModelSet) -> Result<PointModel, String> {
    let target = scenario_target(s).ok_or("no trim condition")?;
    let vehicle = vehicle_from_scenario(s, choice).map_err(|f| f.message)?;
    let analysis = analyse_at(vehicle, &target, choice).map_err(|f| f.message)?;
    Ok(point_model(&analysis))
}

/// Every point of `campaign` (its sweeps; metrics and shard unused) for each model, in
/// parallel; in point order (an indexed parallel collect keeps it).
pub fn compute(base: &Scenario, campaign: &Campaign, choices: &[ModelSet]) -> Vec<Point> {
    (0..campaign.run_count())
        .into_par_iter()
        .map(|index| {
            let values = campaign.point(index);
            let mut s = base.clone();
            let mut failed = None;
            for (sweep, v) in campaign.sweeps.iter().zip(&values) {
                match field_path::apply(&s, &sweep.path, *v) {
                    Ok(next) => s = next,
                    Err(e) => {
                        failed = Some(e);
                        break;
                    }
                }
            }
            let models = choices
                .iter()
                .map(|&c| {
                    let name = c.name();
                    let result = match &failed {
                        Some(e) => Err(e.clone()),
                        None => std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                            evaluate(&s, c)
                        }))
                        .unwrap_or_else(|_| Err("panicked".into())),
                    };
                    (name, result)
                })
                .collect();
            Point {
                index,
                values,
                models,
            }
        })
        .collect()
}

/// Pearson's correlation coefficient (None for fewer than 3 pairs or a constant series).
pub fn correlation(pairs: &[(f64, f64)]) -> Option<f64> {
    let n = pairs.len();
    if n < 3 {
        return None;
    }
    let (mx, my) = pairs
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
    let (mx, my) = (mx / n as f64, my / n as f64);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (x, y) in pairs {
        sxy += (x - mx) * (y - my);
        sxx += (x - mx).powi(2);
        syy += (y - my).powi(2);
    }
    let r = sxy / (sxx * syy).sqrt();
    r.is_finite().then_some(r)
}

/// A directional criterion's value at one point.
pub type Criterion = fn(&Directional) -> f64;

/// The criteria correlated with the exact ω²_DR: (name, value of a point).
pub const CRITERIA: [(&str, Criterion); 3] = [
    (
        "C_nβ,dyn = C_nβ cos α − (I_zz/I_xx) C_lβ sin α",
        |d| d.cn_beta_dyn,
    ),
    ("C_nβ − (C_lβ/C_lp2)(C_np2 − κ)", |d| d.stiffness),
    ("C_nβ + κ C_lβ/C_lp2 (paper)", |d| d.stiffness_paper),
];

/// How one criterion tracks the exact Dutch-roll stiffness over a sweep (one model).
#[derive(Debug, Clone, PartialEq)]
pub struct Tracking {
    pub model: &'static str,
    pub criterion: &'static str,
    /// Pearson r with ω²_DR and with ω²_DR T_f².
    pub r: Option<f64>,
    pub r_nd: Option<f64>,
    /// Least-squares slope of the criterion against ω²_DR T_f² (1: it moves as the exact value).
    pub slope_nd: Option<f64>,
    /// RMS of criterion/(ω²_DR T_f²) − 1, percent.
    pub rms_deviation_pct: Option<f64>,
    pub points: usize,
}

/// Each criterion against the exact ω²_DR, per model, over the points with a Dutch-roll pair.
pub fn tracking(points: &[Point]) -> Vec<Tracking> {
    let Some(first) = points.first() else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for (k, (model, _)) in first.models.iter().enumerate() {
        let ok: Vec<&Directional> = points
            .iter()
            .filter_map(|p| p.models[k].1.as_ref().ok())
            .map(|m| &m.directional)
            .filter(|d| d.omega2_exact.is_some())
            .collect();
        for (name, value) in CRITERIA {
            let pairs = |y: fn(&Directional) -> Option<f64>| -> Vec<(f64, f64)> {
                ok.iter().filter_map(|d| Some((value(d), y(d)?))).collect()
            };
            let nd = pairs(|d| d.omega2_exact_nd);
            let n = nd.len() as f64;
            // (criterion, exact) pairs: slope of criterion on exact.
            let slope = (nd.len() >= 2).then(|| {
                let mean_c = nd.iter().map(|(c, _)| c).sum::<f64>() / n;
                let mean_e = nd.iter().map(|(_, e)| e).sum::<f64>() / n;
                let sce: f64 = nd.iter().map(|(c, e)| (c - mean_c) * (e - mean_e)).sum();
                let see: f64 = nd.iter().map(|(_, e)| (e - mean_e).powi(2)).sum();
                sce / see
            });
            let rms = (!nd.is_empty()).then(|| {
                100.0 * (nd.iter().map(|(x, y)| (x / y - 1.0).powi(2)).sum::<f64>() / n).sqrt()
            });
            out.push(Tracking {
                model,
                criterion: name,
                r: correlation(&pairs(|d| d.omega2_exact)),
                r_nd: correlation(&nd),
                slope_nd: slope.filter(|v| v.is_finite()),
                rms_deviation_pct: rms.filter(|v| v.is_finite()),
                points: ok.len(),
            });
        }
    }
    out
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
                    row.push(format!("\"{}\"", e.replace('"', "\"\"")));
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A criterion exactly twice the exact stiffness: r = 1, slope 2, RMS deviation 100 %; one
    /// that moves as the exact value plus a constant: slope 1.
    #[test]
    fn tracking_of_a_scaled_and_an_offset_criterion() {
        let points: Vec<Point> = [0.05, 0.07, 0.09, 0.11]
            .iter()
            .enumerate()
            .map(|(index, &e)| Point {
                index,
                values: vec![index as f64],
                models: vec![(
                    "corrected",
                    Ok(PointModel {
                        alpha_deg: 0.0,
                        trim_controls_deg: [0.0; 3],
                        rows: Vec::new(),
                        directional: Directional {
                            cn_beta_dyn: 2.0 * e,
                            stiffness: e + 0.01,
                            stiffness_paper: e,
                            omega2_exact: Some(100.0 * e),
                            omega2_exact_nd: Some(e),
                        },
                        roll_to_dutch_roll_ratio: 5.0,
                        dutch_roll_verdict: Some("dutch_roll"),
                    }),
                )],
            })
            .collect();
        let t = tracking(&points);
        assert_eq!(t.len(), 3);
        let near = |a: Option<f64>, b: f64| (a.unwrap() - b).abs() < 1e-12;
        assert!(near(t[0].r_nd, 1.0) && near(t[0].slope_nd, 2.0));
        assert!(near(t[0].rms_deviation_pct, 100.0) && t[0].points == 4);
        assert!(near(t[1].slope_nd, 1.0) && near(t[2].rms_deviation_pct, 0.0));
    }

    /// Anscombe's quartet, set I (Anscombe 1973, "Graphs in statistical analysis", The
    /// American Statistician 27(1), 17–21): r = 0.816 for every set.
    #[test]
    fn pearson_r_of_anscombes_first_set() {
        let x = [10.0, 8.0, 13.0, 9.0, 11.0, 14.0, 6.0, 4.0, 12.0, 7.0, 5.0];
        let y = [
            8.04, 6.95, 7.58, 8.81, 8.33, 9.96, 7.24, 4.26, 10.84, 4.82, 5.68,
        ];
        let pairs: Vec<(f64, f64)> = x.into_iter().zip(y).collect();
        let r = correlation(&pairs).unwrap();
        assert!((r - 0.816).abs() < 5e-4, "{r}");
        let flipped: Vec<(f64, f64)> = pairs.iter().map(|(a, b)| (*a, -b)).collect();
        assert!((correlation(&flipped).unwrap() + r).abs() < 1e-12);
        assert_eq!(correlation(&pairs[..2]), None);
        assert_eq!(correlation(&[(1.0, 2.0); 5]), None);
    }
}
