//! Trim of a DAVE-ML vehicle on any Earth model: steady, wings-level flight at a geodetic
//! position, heading, altitude, airspeed and flight-path angle.
//!
//! Definition: the body is at rest relative to the local NED frame (body rates relative to NED
//! zero, so relative to inertial space they are the Earth rate plus the transport rate), the
//! air-relative velocity has no sideslip, and the accelerations relative to local NED vanish:
//! the body-frame derivative of the Earth-relative velocity, f + b (b carries gravitation,
//! Coriolis and the frame rotation, docs/earth-models.md), and the angular acceleration
//! ω̇_b/i. The unknowns are α (pitch θ = α + γ) and the DAVE-ML variables the scenario names
//! (`[trim] adjust`). A wings-level, zero-sideslip state cannot cancel the lateral accelerations
//! of a rotating Earth (the Coriolis and transport terms, ~0.017 m/s² at 170 m/s and 36° N), so
//! by default the residuals zeroed are those of the plane of symmetry, u̇, ẇ, q̇
//! ([`TrimResiduals::Longitudinal`]); [`TrimResiduals::All`] adds v̇, ṗ, ṙ (for adjusted
//! variables that can cancel them). They are solved in the least-squares sense by
//! Levenberg–Marquardt with central-difference Jacobians, to 1e-10 m/s² (angular accelerations
//! weighted by 10 m); all six are reported.

use nalgebra::{DMatrix, DVector, Vector3};
use windaxis_analysis::trim::TrimTarget;
use windaxis_core::attitude::EulerAngles;
use windaxis_core::dynamics::Dynamics;
use windaxis_core::earth::geodetic::Geodetic;
use windaxis_core::earth::{EarthModel, RatesRelativeTo};
use windaxis_core::error::ModelError;
use windaxis_core::record::Evaluation;
use windaxis_core::state::{ANGULAR_RATE, RigidBodyState};

use windaxis_daveml::vehicle::VariableRef;

use crate::case_dynamics::{CASE_STATES, CaseDynamics, CaseRecord};
use crate::daveml_scenario::{AdjustedTrim, TrimResiduals};
use crate::initial::{InitialVelocity, StartState, initial_rigid};

/// Residual norm at which the trim is converged, m/s².
pub const TRIM_TOLERANCE_MPS2: f64 = 1e-10;
/// Length that turns angular accelerations into residuals comparable with m/s².
const ANGULAR_WEIGHT_M: f64 = 10.0;
const MAX_ITERATIONS: usize = 100;

/// A converged trim.
#[derive(Debug, Clone, PartialEq)]
pub struct TrimResult {
    pub initial: StartState,
    pub alpha_rad: f64,
    /// Each adjusted variable, its value (own units) and units.
    pub adjusted: Vec<(String, f64, String)>,
    /// Accelerations relative to NED at the trim: u̇, v̇, ẇ (m/s², body axes) and ṗ, q̇, ṙ
    /// (rad/s²).
    pub residual: [f64; 6],
    pub iterations: usize,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrimError {
    #[error("`{0}` is not a free variable of the vehicle's files")]
    UnknownVariable(String),
    #[error("the model failed during the trim: {0}")]
    Model(#[from] ModelError),
    #[error(
        "no trim: the residual stalled at {residual_mps2:.3e} m/s² after {iterations} iterations (α = {alpha_deg:.4}°, {adjusted}; u̇, v̇, ẇ, ṗ, q̇, ṙ = {residual:?}); the condition may be outside the vehicle's envelope or the adjusted variables may not control it (adjust more of them, e.g. aileron and rudder for a lateral residual)"
    )]
    NotConverged {
        residual_mps2: f64,
        residual: [f64; 6],
        iterations: usize,
        alpha_deg: f64,
        adjusted: String,
    },
    #[error(
        "no trim within the vehicle's data: the balance found (α = {alpha_deg:.4}°) puts {held}, where the files hold their tables at the end value or limit the variable: it is a property of that hold, not of the data (the condition is outside the envelope the files describe)"
    )]
    OutsideData { alpha_deg: f64, held: String },
}

/// A trim to solve: the condition at its position, and the residuals it zeroes.
struct Problem<'a> {
    position: Geodetic,
    target: &'a TrimTarget,
    residuals: TrimResiduals,
}

/// The initial state of the trim condition `target` at `position` at angle of attack α.
pub fn trim_state(position: &Geodetic, target: &TrimTarget, alpha_rad: f64) -> StartState {
    trim_state_in_wind(position, target, alpha_rad, &Vector3::zeros())
}

fn trim_state_in_wind(
    position: &Geodetic,
    t: &TrimTarget,
    alpha_rad: f64,
    wind_ned_mps: &Vector3<f64>,
) -> StartState {
    let (sg, cg) = t.flight_path_rad.sin_cos();
    let (sp, cp) = t.heading_rad.sin_cos();
    let air = Vector3::new(cg * cp, cg * sp, -sg) * t.airspeed_mps;
    StartState {
        position: *position,
        velocity: InitialVelocity::Ned(air + wind_ned_mps),
        euler: EulerAngles {
            roll_rad: 0.0,
            pitch_rad: alpha_rad + t.flight_path_rad,
            yaw_rad: t.heading_rad,
        },
        body_rates_rps: Vector3::zeros(),
        rates_relative_to: RatesRelativeTo::Ned,
    }
}

fn residual(
    d: &CaseDynamics,
    t: &Problem,
    alpha_rad: f64,
) -> Result<([f64; 6], StartState), ModelError> {
    evaluated(d, t, alpha_rad).map(|(r, init, _)| (r, init))
}

/// The residual, the initial state and the record of the evaluation at α.
fn evaluated(
    d: &CaseDynamics,
    t: &Problem,
    alpha_rad: f64,
) -> Result<([f64; 6], StartState, CaseRecord), ModelError> {
    let env = &d.environment;
    let wind = env
        .wind
        .sample(0.0, &Vector3::zeros(), t.position.altitude_m)
        .velocity_ned_mps;
    let init = trim_state_in_wind(&t.position, t.target, alpha_rad, &wind);
    let (rigid, _) = initial_rigid(&env.earth, &init);
    let x = rigid.to_vector::<CASE_STATES>();
    let mut record = Dynamics::<CASE_STATES>::new_record(d);
    let held = Dynamics::<CASE_STATES>::hold(d, 0.0);
    let dx = d.derivatives(0.0, &x, &held, &mut record, Evaluation::Sample)?;
    let rigid = RigidBodyState::from_vector(&x);
    let mass = windaxis_core::vehicle::LoadModel::mass(&d.load_model).mass_kg();
    let a = record.force_body_n / mass
        + env
            .earth
            .earth_relative_acceleration_bias(&rigid, &record.navigation);
    Ok((
        [
            a.x,
            a.y,
            a.z,
            dx[ANGULAR_RATE],
            dx[ANGULAR_RATE + 1],
            dx[ANGULAR_RATE + 2],
        ],
        init,
        record,
    ))
}

/// The trim's unknowns (α, fed to the files as `angleOfAttack`, and the adjusted variables)
/// where a file holds its tables or limits the variable: each as "name = value units outside
/// lo … hi units (file)".
fn held_unknowns(d: &CaseDynamics, slots: &[VariableRef], record: &CaseRecord) -> Vec<String> {
    let vehicle = &d.load_model.inner;
    let describe = |v: VariableRef, value: f64, lo: f64, hi: f64| {
        let info = vehicle.variable(v);
        format!(
            "{} = {value:.4} {u} outside {lo} … {hi} {u} ({})",
            info.name,
            vehicle.model(v.0).source_name(),
            u = info.units
        )
    };
    let is_unknown = |v: VariableRef| {
        let name = &vehicle.variable(v).name;
        name == "angleOfAttack"
            || slots.contains(&v)
            || slots.iter().any(|&s| &vehicle.variable(s).name == name)
    };
    let mut held: Vec<(VariableRef, String)> = vehicle
        .held_inputs(&record.detail.inner)
        .into_iter()
        .filter(|(v, _)| is_unknown(*v))
        .map(|(v, h)| (v, describe(v, h.value, h.lo, h.hi)))
        .collect();
    // An adjusted variable's own minValue/maxValue: the file clamps what the trim sets (said
    // once per variable: not again when a table already holds it).
    for &v in slots {
        let info = vehicle.variable(v);
        let value = vehicle.constant(v);
        let (lo, hi) = (
            info.min_value.unwrap_or(f64::NEG_INFINITY),
            info.max_value.unwrap_or(f64::INFINITY),
        );
        let said = held
            .iter()
            .any(|&(w, _)| vehicle.variable(w).name == info.name);
        if !(lo..=hi).contains(&value) && !said {
            held.push((v, describe(v, value, lo, hi)));
        }
    }
    held.into_iter().map(|(_, text)| text).collect()
}

/// The residuals (of u̇, v̇, ẇ, ṗ, q̇, ṙ) the trim zeroes.
fn residual_indices(which: TrimResiduals) -> &'static [usize] {
    match which {
        TrimResiduals::Longitudinal => &[0, 2, 4],
        TrimResiduals::All => &[0, 1, 2, 3, 4, 5],
    }
}

fn weighted(r: &[f64; 6], which: TrimResiduals) -> DVector<f64> {
    let idx = residual_indices(which);
    DVector::from_iterator(
        idx.len(),
        idx.iter()
            .map(|&i| if i < 3 { r[i] } else { r[i] * ANGULAR_WEIGHT_M }),
    )
}

/// Starting angles of attack, rad: Levenberg–Marquardt cannot leave a region where a limiter in
/// the vehicle's files (a throttle floor, a stick stop) zeroes a column of the Jacobian, so
/// the trim starts again from the next guess and keeps the best.
const ALPHA_STARTS_RAD: [f64; 6] = [0.05, 0.02, 0.08, 0.0, 0.12, -0.03];

fn set_all(d: &mut CaseDynamics, slots: &[(usize, usize)], u: &DVector<f64>) {
    for (k, &slot) in slots.iter().enumerate() {
        d.load_model.inner.set_constant(slot, u[k + 1]);
    }
}

/// Levenberg–Marquardt from `u`; returns the best point, its cost and the iterations taken.
fn solve_from(
    d: &mut CaseDynamics,
    t: &Problem,
    slots: &[(usize, usize)],
    mut u: DVector<f64>,
) -> Result<(DVector<f64>, f64, usize), ModelError> {
    let n = u.len();
    let eval = |d: &mut CaseDynamics, u: &DVector<f64>| {
        set_all(d, slots, u);
        residual(d, t, u[0]).map(|(r, _)| weighted(&r, t.residuals))
    };
    let mut lambda = 1e-3;
    let mut r = eval(d, &u)?;
    let mut cost = r.norm();
    let mut iterations = 0;
    while cost > TRIM_TOLERANCE_MPS2 && iterations < MAX_ITERATIONS {
        iterations += 1;
        let mut jac = DMatrix::zeros(r.len(), n);
        for j in 0..n {
            let h = if j == 0 {
                1e-7
            } else {
                1e-6 * u[j].abs().max(1.0)
            };
            let mut up = u.clone();
            up[j] += h;
            let mut down = u.clone();
            down[j] -= h;
            jac.set_column(j, &((eval(d, &up)? - eval(d, &down)?) / (2.0 * h)));
        }
        let jtj = jac.transpose() * &jac;
        let jtr = jac.transpose() * &r;
        let mut improved = false;
        for _ in 0..20 {
            let mut a = jtj.clone();
            for i in 0..n {
                a[(i, i)] += lambda * jtj[(i, i)].max(1e-12);
            }
            let Some(step) = a.lu().solve(&(-&jtr)) else {
                lambda *= 10.0;
                continue;
            };
            let trial = &u + step;
            if let Ok(rt) = eval(d, &trial) {
                let c = rt.norm();
                if c < cost {
                    u = trial;
                    r = rt;
                    cost = c;
                    lambda = (lambda / 10.0).max(1e-12);
                    improved = true;
                    break;
                }
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    Ok((u, cost, iterations))
}

/// Trims `d` (adjusting its vehicle's constants in place) for the condition `target` at
/// `position`, varying and zeroing what `adjusted` says.
pub fn trim_case(
    d: &mut CaseDynamics,
    position: &Geodetic,
    target: &TrimTarget,
    adjusted: &AdjustedTrim,
) -> Result<TrimResult, TrimError> {
    let t = &Problem {
        position: *position,
        target,
        residuals: adjusted.residuals,
    };
    let slots = adjusted
        .adjust
        .iter()
        .map(|name| {
            d.load_model
                .inner
                .free_variable(name)
                .ok_or_else(|| TrimError::UnknownVariable(name.clone()))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut start = DVector::zeros(1 + slots.len());
    for (k, &slot) in slots.iter().enumerate() {
        start[k + 1] = d.load_model.inner.constant(slot);
    }
    let mut best: Option<(DVector<f64>, f64, usize)> = None;
    let mut iterations = 0;
    for alpha in ALPHA_STARTS_RAD {
        start[0] = alpha;
        let Ok((u, cost, k)) = solve_from(d, t, &slots, start.clone()) else {
            continue;
        };
        iterations += k;
        if best.as_ref().is_none_or(|b| cost < b.1) {
            best = Some((u, cost, k));
        }
        if cost <= TRIM_TOLERANCE_MPS2 {
            break;
        }
    }
    let (u, cost, _) = match best {
        Some(b) => b,
        None => {
            set_all(d, &slots, &start);
            return Err(residual(d, t, start[0]).err().map_or(
                TrimError::NotConverged {
                    residual_mps2: f64::NAN,
                    residual: [f64::NAN; 6],
                    iterations: 0,
                    alpha_deg: f64::NAN,
                    adjusted: String::new(),
                },
                TrimError::Model,
            ));
        }
    };
    set_all(d, &slots, &u);
    let (r, initial, record) = evaluated(d, t, u[0])?;
    let adjusted: Vec<(String, f64, String)> = adjusted
        .adjust
        .iter()
        .zip(&slots)
        .map(|(name, &(m, s))| {
            (
                name.clone(),
                d.load_model.inner.constant((m, s)),
                d.load_model.inner.variable((m, s)).units.clone(),
            )
        })
        .collect();
    if cost > TRIM_TOLERANCE_MPS2 {
        return Err(TrimError::NotConverged {
            residual_mps2: cost,
            residual: r,
            iterations,
            alpha_deg: u[0].to_degrees(),
            adjusted: adjusted
                .iter()
                .map(|(n, v, u)| format!("{n} = {v} {u}"))
                .collect::<Vec<_>>()
                .join(", "),
        });
    }
    let held = held_unknowns(d, &slots, &record);
    if !held.is_empty() {
        return Err(TrimError::OutsideData {
            alpha_deg: u[0].to_degrees(),
            held: held.join("; "),
        });
    }
    Ok(TrimResult {
        initial,
        alpha_rad: u[0],
        adjusted,
        residual: r,
        iterations,
    })
}
