//! The modes over a sweep (`windaxis modes --sweep PATH=MIN:MAX:N`): the modes and the
//! physics.md §5 approximations over the cartesian product of swept field paths (the grammar of
//! `windaxis sweep`, [`crate::field_path`]), one trim + linearisation per point and model, in
//! parallel (rayon); results are in point order, so they do not depend on the thread count.
//! Also the directional criteria against the exact Dutch-roll frequency: C_nβ,dyn (paper Eq.
//! 57), the Dutch-roll stiffness combinations of physics.md §5, and their correlation with the
//! exact ω²_DR over the sweep. Documented in docs/modes.md §6.

use rayon::prelude::*;
use windaxis_aero::model_set::ModelSet;
use windaxis_analysis::approximations::Row;
use windaxis_analysis::modes::{ModeKind, candidate};

use crate::Scenario;
use crate::campaign::Campaign;
use crate::field_path::{self, FieldPathError};
use crate::modes::{Analysis, analyse_at, scenario_target};
use crate::vehicle::vehicle_from_scenario;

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
    pub models: Vec<(&'static str, Result<PointModel, PointError>)>,
}

/// Why a point of the sweep has no modes for a model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PointError {
    /// A swept value the field cannot take.
    #[error(transparent)]
    Field(#[from] FieldPathError),
    /// The scenario starts from an explicit state and its aircraft states no reference
    /// condition.
    #[error("no trim condition")]
    NoTrim,
    /// The vehicle could not be built, trimmed or analysed there: the error's message.
    #[error("{0}")]
    Model(String),
    #[error("panicked")]
    Panicked,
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

fn evaluate(s: &Scenario, choice: ModelSet) -> Result<PointModel, PointError> {
    let target = scenario_target(s).ok_or(PointError::NoTrim)?;
    let vehicle = vehicle_from_scenario(s, choice).map_err(|e| PointError::Model(e.to_string()))?;
    let analysis =
        analyse_at(vehicle, &target, choice).map_err(|e| PointError::Model(e.to_string()))?;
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
                        Some(e) => Err(PointError::Field(e.clone())),
                        None => std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                            evaluate(&s, c)
                        }))
                        .unwrap_or(Err(PointError::Panicked)),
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
