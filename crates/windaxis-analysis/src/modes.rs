//! Eigenvalues, eigenvectors and mode identification of a [`LinearModel`].
//!
//! Eigenvalues: nalgebra's real Schur form (`complex_eigenvalues`) of the 10×10 A (of a closed
//! loop: [`system_poles::eigenvalues`], which cannot hang on decoupled states). Eigenvectors:
//! inverse iteration on (A − λ̃I), λ̃ = λ(1 + 1e-10) + 1e-12, in complex arithmetic.
//!
//! Identification is by eigenvector content, never by sorting magnitudes. Each eigenvector is
//! expressed in characteristic, angle-like variables: δV/V₀, δα, δβ (exact Jacobian of the
//! air-data angles at the trim), p/Λ, q/Λ, r/Λ (the attitude change a rate causes over one
//! time constant), φ, θ, ψ, and δh·Λ/V₀ (the flight-path change an altitude motion implies),
//! with Λ = max(|λ|, [`RATE_SCALE_FLOOR`]); the squared magnitudes, normalised to sum 1, are
//! the mode's content. The heading integrator ψ is reported but not used to classify (for slow
//! roots it swamps everything: ψ ≈ r/λ). The longitudinal share is that of {V, α, q, θ, h} in
//! {V, α, q, θ, h, β, p, r, φ}: above 0.95 the mode is longitudinal, below 0.05 lateral, otherwise
//! coupled. Then:
//! - longitudinal complex pair: short period if α carries more than [`DOMINANT`] of the
//!   (α, V) content, phugoid if V does; otherwise "unidentified";
//! - longitudinal real root: "longitudinal real" (height/speed mode, split short period);
//! - lateral complex pair: Dutch roll if (β, r) carry more than [`DUTCH_ROLL_YAW_SHARE`] of the
//!   lateral content, otherwise "coupled" (a roll-dominated oscillation: roll and Dutch roll
//!   mixed, as on the 747 in cruise);
//! - lateral real root: roll if (p, φ) carry more than [`DOMINANT`], spiral if (β, r) do;
//!   otherwise "unidentified";
//! - |λ| < 1e-6 s⁻¹: a neutral root (the heading integrator).

use nalgebra::{Complex, DMatrix, SMatrix};

use crate::linearize::{AugmentedModel, LinearModel, STATES, wind_variable_map};
use crate::system_poles::{self, PolesError, eigenvalues};

type C64 = Complex<f64>;

/// Share above which a content is "dominant".
pub const DOMINANT: f64 = 0.6;
/// Share of (β, r) in the lateral content above which a lateral pair is the Dutch roll.
pub const DUTCH_ROLL_YAW_SHARE: f64 = 0.5;
/// Smallest |λ| (s⁻¹) the rates are scaled by in the content.
pub const RATE_SCALE_FLOOR: f64 = 0.01;
/// Roots below this magnitude (s⁻¹) are neutral.
pub const NEUTRAL: f64 = 1e-6;
/// A closed-loop mode whose eigenvalue λ lies this close, relatively, to an extra state's own
/// pole a_kk (|λ − a_kk| < CONTROLLER_POLE_DISTANCE·|λ|) is a [`ModeKind::Controller`] mode:
/// that state (actuator, filter) moves far from its quasi-static following of its input.
/// (The measure is unit-free, which an eigenvector share over states of mixed units is not.)
pub const CONTROLLER_POLE_DISTANCE: f64 = 0.25;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModeKind {
    ShortPeriod,
    Phugoid,
    Roll,
    DutchRoll,
    Spiral,
    /// A neutral root (heading, or altitude without density gradient).
    Neutral,
    /// Longitudinal real root (height mode, split short period…).
    LongitudinalReal,
    /// Content mixed between the identified shapes or between the two planes.
    Coupled,
    /// A mode of the extra states (actuators, feedback filters) of a closed-loop model (see
    /// [`CONTROLLER_POLE_DISTANCE`]).
    Controller,
    Unidentified,
}

impl ModeKind {
    pub fn name(self) -> &'static str {
        match self {
            ModeKind::ShortPeriod => "short_period",
            ModeKind::Phugoid => "phugoid",
            ModeKind::Roll => "roll",
            ModeKind::DutchRoll => "dutch_roll",
            ModeKind::Spiral => "spiral",
            ModeKind::Neutral => "neutral",
            ModeKind::LongitudinalReal => "longitudinal_real",
            ModeKind::Coupled => "coupled",
            ModeKind::Controller => "controller",
            ModeKind::Unidentified => "unidentified",
        }
    }
}

/// One mode (a real root or a complex pair, listed once with Im λ ≥ 0).
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    pub kind: ModeKind,
    pub eigenvalue: C64,
    /// Characteristic content [V, β, α, p, q, r, φ, θ, ψ, h] (squared magnitudes summing to 1).
    pub content: [f64; STATES],
    /// Share of the content in the longitudinal variables.
    pub longitudinal_share: f64,
    /// Undamped natural frequency |λ| (rad/s), damping ratio −Re λ/|λ| (1 or −1 for real roots).
    pub natural_frequency_rps: f64,
    pub damping_ratio: f64,
    /// Damped frequency Im λ and period 2π/Im λ (None for real roots).
    pub damped_frequency_rps: f64,
    pub period_s: Option<f64>,
    /// −1/Re λ (negative: divergence).
    pub time_constant_s: f64,
    /// ln 2/|Re λ|: to half amplitude when stable, to double when unstable.
    pub time_to_half_or_double_s: f64,
    pub stable: bool,
}

/// The characteristic-variable names of [`Mode::content`].
pub const CONTENT_NAMES: [&str; STATES] = [
    "V", "beta", "alpha", "p", "q", "r", "phi", "theta", "psi", "h",
];

/// Eigenvector of A for λ by inverse iteration (complex arithmetic,
/// [`system_poles::eigenvector`]).
pub fn eigenvector(a: &SMatrix<f64, STATES, STATES>, lambda: C64) -> [C64; STATES] {
    let v = system_poles::eigenvector(
        &DMatrix::from_column_slice(STATES, STATES, a.as_slice()),
        lambda,
    );
    std::array::from_fn(|i| v[i])
}

fn classify(content: &[f64; STATES], lambda: C64) -> (ModeKind, f64) {
    let [v, beta, alpha, p, q, r, phi, theta, _psi, h] = *content;
    let lon = v + alpha + q + theta + h;
    let lat = beta + p + r + phi;
    let lon_share = lon / (lon + lat).max(1e-300);
    if lambda.norm() < NEUTRAL {
        return (ModeKind::Neutral, lon_share);
    }
    let complex = lambda.im.abs() > 1e-9;
    let kind = if lon_share > 0.95 {
        if !complex {
            ModeKind::LongitudinalReal
        } else {
            let sa = alpha / (alpha + v).max(1e-300);
            if sa > DOMINANT {
                ModeKind::ShortPeriod
            } else if sa < 1.0 - DOMINANT {
                ModeKind::Phugoid
            } else {
                ModeKind::Unidentified
            }
        }
    } else if lon_share < 0.05 {
        let yaw = (beta + r) / lat.max(1e-300);
        if complex {
            if yaw > DUTCH_ROLL_YAW_SHARE {
                ModeKind::DutchRoll
            } else {
                ModeKind::Coupled
            }
        } else if yaw < 1.0 - DOMINANT {
            ModeKind::Roll
        } else if yaw > DOMINANT {
            ModeKind::Spiral
        } else {
            ModeKind::Unidentified
        }
    } else {
        ModeKind::Coupled
    };
    (kind, lon_share)
}

/// Eigen-analysis of the 10-state model: every mode (complex pairs once).
pub fn modes(model: &LinearModel) -> Vec<Mode> {
    let a = model.a;
    let t = wind_variable_map(&model.x0);
    let mut out: Vec<Mode> = a
        .complex_eigenvalues()
        .iter()
        .filter_map(|&lambda| upper_half(lambda))
        .map(|lambda| characterise(lambda, &eigenvector(&a, lambda), &t, &model.x0))
        .collect();
    out.sort_by(|a, b| b.eigenvalue.norm().total_cmp(&a.eigenvalue.norm()));
    out
}

/// λ with Im λ ≥ 0 (a real root with round-off imaginary part made real); None for the lower
/// member of a pair.
fn upper_half(lambda: C64) -> Option<C64> {
    if lambda.im < -1e-9 {
        None
    } else if lambda.im.abs() <= 1e-9 {
        Some(C64::new(lambda.re, 0.0))
    } else {
        Some(lambda)
    }
}

/// Eigen-analysis of a closed-loop model (the 10 rigid states followed by extra states):
/// every mode with its smallest relative distance min_k |λ − a_kk|/|λ| to an extra state's own
/// pole; modes closer than [`CONTROLLER_POLE_DISTANCE`] are [`ModeKind::Controller`], the rest
/// are identified by the rigid-body part of their eigenvector as in [`modes`].
pub fn augmented_modes(model: &AugmentedModel) -> Result<Vec<(Mode, f64)>, PolesError> {
    let a = &model.a;
    let n = a.nrows();
    let t = wind_variable_map(&model.x0);
    let mut out: Vec<(Mode, f64)> = eigenvalues(a)?
        .into_iter()
        .filter_map(upper_half)
        .map(|lambda| {
            let x = system_poles::eigenvector(a, lambda);
            let rigid: [C64; STATES] = std::array::from_fn(|i| x[i]);
            let distance = (STATES..n)
                .map(|k| (lambda - a[(k, k)]).norm() / lambda.norm().max(1e-300))
                .fold(f64::INFINITY, f64::min);
            let mut mode = characterise(lambda, &rigid, &t, &model.x0);
            if distance < CONTROLLER_POLE_DISTANCE {
                mode.kind = ModeKind::Controller;
            }
            (mode, distance)
        })
        .collect();
    out.sort_by(|a, b| b.0.eigenvalue.norm().total_cmp(&a.0.eigenvalue.norm()));
    Ok(out)
}

/// The mode of eigenvalue λ with rigid-body eigenvector part `x`.
fn characterise(
    lambda: C64,
    x: &[C64; STATES],
    t: &SMatrix<f64, STATES, STATES>,
    x0: &crate::linearize::Reduced,
) -> Mode {
    let v0 = (x0[0].powi(2) + x0[1].powi(2) + x0[2].powi(2)).sqrt();
    // Characteristic variables.
    let mut y = [C64::new(0.0, 0.0); STATES];
    for (i, yi) in y.iter_mut().enumerate() {
        for (j, xj) in x.iter().enumerate() {
            *yi += *xj * t[(i, j)];
        }
    }
    // Rates are scaled by max(|λ|, RATE_SCALE_FLOOR): below it a tiny rate would stand for
    // a large attitude change and swamp the content of a slow root.
    let mag = lambda.norm().max(RATE_SCALE_FLOOR);
    y[0] /= v0;
    for yi in &mut y[3..6] {
        *yi /= mag;
    }
    y[9] *= mag / v0;
    let mut content = y.map(|c| c.norm_sqr());
    let total: f64 = content.iter().sum();
    for c in &mut content {
        *c /= total.max(1e-300);
    }
    let (kind, lon_share) = classify(&content, lambda);
    let wn = lambda.norm();
    // A neutral root is reported as λ = 0 (its computed value is round-off).
    let re = if kind == ModeKind::Neutral {
        0.0
    } else {
        lambda.re
    };
    Mode {
        kind,
        eigenvalue: if kind == ModeKind::Neutral {
            C64::new(0.0, 0.0)
        } else {
            lambda
        },
        content,
        longitudinal_share: lon_share,
        natural_frequency_rps: wn,
        damping_ratio: if wn > 0.0 && re != 0.0 { -re / wn } else { 0.0 },
        damped_frequency_rps: lambda.im,
        period_s: (lambda.im > 0.0).then(|| std::f64::consts::TAU / lambda.im),
        time_constant_s: if re != 0.0 { -1.0 / re } else { f64::INFINITY },
        time_to_half_or_double_s: if re != 0.0 {
            std::f64::consts::LN_2 / re.abs()
        } else {
            f64::INFINITY
        },
        stable: re < 0.0,
    }
}

/// The first mode of a kind.
pub fn find(modes: &[Mode], kind: ModeKind) -> Option<&Mode> {
    modes.iter().find(|m| m.kind == kind)
}

/// The mode to compare with an approximation of `kind`: the identified one, else the closest
/// candidate (then its `kind` says "coupled"/"unidentified"): for the Dutch roll the lateral
/// complex pair with the largest (β, r) share, for the roll the fastest real lateral root that
/// is not the spiral, for the spiral the slowest non-neutral real lateral root that is not the
/// roll, for the short period (phugoid) the fastest (slowest) longitudinal complex pair.
pub fn candidate(modes: &[Mode], kind: ModeKind) -> Option<&Mode> {
    if let Some(m) = find(modes, kind) {
        return Some(m);
    }
    let rigid = |m: &&Mode| !matches!(m.kind, ModeKind::Neutral | ModeKind::Controller);
    let lateral = |m: &&Mode| m.longitudinal_share < 0.5 && rigid(m);
    let longitudinal = |m: &&Mode| m.longitudinal_share >= 0.5 && rigid(m);
    let complex = |m: &&Mode| m.eigenvalue.im > 0.0;
    let yaw = |m: &Mode| (m.content[1] + m.content[5]) / m.content.iter().sum::<f64>();
    let by_speed = |a: &&Mode, b: &&Mode| a.eigenvalue.norm().total_cmp(&b.eigenvalue.norm());
    match kind {
        ModeKind::DutchRoll => modes
            .iter()
            .filter(lateral)
            .filter(complex)
            .max_by(|a, b| yaw(a).total_cmp(&yaw(b))),
        ModeKind::Roll => modes
            .iter()
            .filter(lateral)
            .filter(|m| !complex(m) && m.kind != ModeKind::Spiral)
            .max_by(by_speed),
        ModeKind::Spiral => modes
            .iter()
            .filter(lateral)
            .filter(|m| !complex(m) && m.kind != ModeKind::Roll)
            .min_by(by_speed),
        ModeKind::ShortPeriod => modes
            .iter()
            .filter(longitudinal)
            .filter(complex)
            .max_by(by_speed),
        ModeKind::Phugoid => modes
            .iter()
            .filter(longitudinal)
            .filter(complex)
            .min_by(by_speed),
        _ => None,
    }
}
