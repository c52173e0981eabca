//! `compare`: differences between two runs of a scenario, a fit of each run's response beside the
//! linear model's root at the same trim, a check that the motion stayed in the linear range,
//! and steady values only where the signal is steady.

use nalgebra::SVector;
use windaxis_aero::actuator::Actuated;
use windaxis_aero::data::ForceAxes;
use windaxis_analysis::fit::{self, DampedSinusoid, Exponential};
use windaxis_analysis::linearize::{
    INPUTS, LinearModel, Reduced, linearize, linearize_augmented, reduce,
};
use windaxis_analysis::modes::{Mode, ModeKind, augmented_modes, modes};
use windaxis_core::error::ModelError;
use windaxis_core::feedback::FeedbackError;
use windaxis_core::vehicle::{AircraftDynamics, ConstantControls};
use windaxis_core::wind::WindField;

use crate::feedback_file::FEEDBACK_SIGNAL_PREFIX;
use crate::outputs::Output;
use crate::run::{PreparedModel, RunEnd, controlled, initial_extra_states};
use crate::scenario::{Fit, Initial, Scenario};
use crate::sinks::Series;

/// The signals whose differences `compare` reports, then the analysis signal.
pub const COMPARED: [Output; 6] = [
    Output::Beta,
    Output::P,
    Output::R,
    Output::Roll,
    Output::Yaw,
    Output::Altitude,
];

/// The first `RMS_SIGNALS` of [`COMPARED`] (β, p, r, φ): each run's RMS in the window.
pub const RMS_SIGNALS: usize = 4;

/// Signals whose steady values (means over the last [`STEADY_FRACTION`] of the analysis
/// window) `compare` reports, with every `[[feedback]]` block's output after them: how much
/// rudder and sideslip a feedback law holds in a steady turn.
pub const STEADY: [Output; 4] = [Output::Rudder, Output::Beta, Output::R, Output::Roll];
/// Share of the analysis window, at its end, the steady values are averaged over.
pub const STEADY_FRACTION: f64 = 0.25;
/// A signal is steady when its drift over the last [`STEADY_FRACTION`] of the window (the
/// least-squares slope there times that duration) is at most this share of its excursion
/// (max − min) over the whole run, from its start (the trim) on.
pub const STEADY_DRIFT_SHARE: f64 = 0.02;
/// A fitted mode and the linear model's root differ noticeably above this relative difference.
pub const FIT_ROOT_TOLERANCE: f64 = 0.10;
/// The motion left the linear range where the linear model flown on the same surface
/// deflections differs from the nonlinear response by more than this share (RMS of the
/// difference over RMS of the nonlinear excursion from the trim, in the analysis window).
pub const LINEAR_RANGE_TOLERANCE: f64 = 0.10;

/// The signals the linear model is flown and compared on, besides the analysis signal:
/// β, p, r, φ.
const LINEAR_CHECKED: [Output; 4] = [Output::Beta, Output::P, Output::R, Output::Roll];
/// The logged signals the linear model's state and inputs are rebuilt from (calm air).
const STATE_SIGNALS: [Output; 14] = [
    Output::Airspeed,
    Output::Alpha,
    Output::Beta,
    Output::P,
    Output::Q,
    Output::R,
    Output::Roll,
    Output::Pitch,
    Output::Yaw,
    Output::Altitude,
    Output::Elevator,
    Output::Aileron,
    Output::Rudder,
    Output::Throttle,
];

/// The series `compare` needs for a scenario: [`COMPARED`], the analysis signal, [`STEADY`],
/// the feedback blocks, then the state and input signals of the linear-range check.
pub fn series_for(s: &Scenario) -> Series {
    let mut signals = COMPARED.to_vec();
    signals.push(s.vehicle.analysis.signal);
    signals.extend(STEADY);
    signals.extend((0..s.feedback.names.len()).map(Output::Feedback));
    signals.extend(STATE_SIGNALS);
    Series::new(signals, s.vehicle.models.len())
}

#[derive(Debug, Clone, PartialEq)]
pub struct SignalDifference {
    pub signal: String,
    pub peak_abs_difference: f64,
    pub time_of_peak_s: f64,
    pub rms_difference: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub enum ResponseFit {
    DampedSinusoid(DampedSinusoid),
    Exponential(Exponential),
    /// The fit was asked for but is not possible (too few samples, no oscillation…).
    Failed(String),
    /// A growing fit of a signal whose excursion from its trim value decays: not reported
    /// (why, with the rejected fit's numbers).
    Rejected(String),
    NotRequested,
}

/// Why a run has no linear root beside its fit, or no linear-range check.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinearCheckError {
    #[error("the run starts from an explicit state, not a trim: no linear model")]
    NoTrim,
    #[error("linearisation: {0}")]
    Linearisation(#[from] ModelError),
    #[error("feedback: {0}")]
    Feedback(#[from] FeedbackError),
    #[error("closed-loop modes: {0}")]
    Modes(#[from] windaxis_analysis::system_poles::PolesError),
    #[error("the linear model has no oscillatory mode")]
    NoOscillatoryMode,
    #[error("the linear model has no real mode")]
    NoRealMode,
    #[error("no fit")]
    NoFit,
    #[error("no fit requested")]
    NotRequested,
    #[error("the scenario has wind: the linear model has no wind input (not done)")]
    Wind,
    #[error("no samples")]
    NoSamples,
    #[error("the linear model's response overflowed")]
    Overflow,
}

/// The linear model's root a fit is set against: the nearest root of the same shape
/// (oscillatory for a damped sinusoid, real for an exponential) of the model linearised at the
/// run's trim (closed loop when the scenario has a feedback law).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearRoot {
    pub mode: &'static str,
    pub eigenvalue_re: f64,
    pub eigenvalue_im: f64,
    pub natural_frequency_rps: f64,
    pub damping_ratio: f64,
    pub period_s: Option<f64>,
    pub time_constant_s: f64,
    pub closed_loop: bool,
}

/// A fit beside its linear root: relative differences |fit − linear|/|linear| of the
/// quantities compared (natural frequency and decay rate of an oscillation; the rate of an
/// exponential).
#[derive(Debug, Clone, PartialEq)]
pub struct FitCheck {
    pub root: LinearRoot,
    pub relative_differences: Vec<(&'static str, f64)>,
}

impl FitCheck {
    pub fn agrees(&self) -> bool {
        self.relative_differences
            .iter()
            .all(|(_, d)| *d <= FIT_ROOT_TOLERANCE)
    }
}

/// The linear model flown on a signal: RMS(linear − nonlinear)/RMS(nonlinear − trim) in the
/// analysis window.
#[derive(Debug, Clone, PartialEq)]
pub struct SignalLinearity {
    pub signal: String,
    pub relative_rms_difference: f64,
    /// RMS of the nonlinear signal about its trim value (trim trajectory in a turn).
    pub rms_excursion: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub enum LinearRange {
    /// Signals with a nonzero excursion, the analysis signal first (when it has a linear
    /// counterpart).
    Checked(Vec<SignalLinearity>),
    /// Why the check was not done.
    NotDone(LinearCheckError),
}

/// A steady value: the mean over the last [`STEADY_FRACTION`] of the window, shown only when
/// `steady`.
#[derive(Debug, Clone, PartialEq)]
pub struct SteadyValue {
    pub signal: String,
    pub mean: f64,
    /// Slope over the last quarter × its duration.
    pub drift: f64,
    /// max − min over the whole run.
    pub excursion: f64,
    pub steady: bool,
}

#[derive(Debug, Clone, PartialEq)]
pub struct RunMetrics {
    pub model: String,
    pub description: String,
    pub stop: String,
    pub final_time_s: f64,
    /// Peak |signal − its value at the window start| in the window.
    pub peak_excursion: f64,
    /// The analysis signal at the window's first and last sample, and its largest |value| over
    /// the whole run.
    pub start_value: f64,
    pub end_value: f64,
    pub peak_abs_value: f64,
    /// (signal, RMS about zero in the window) of β, p, r, φ: the lateral-directional response
    /// to disturbances such as turbulence.
    pub rms: Vec<(String, f64)>,
    /// [`STEADY`] and the feedback blocks (`feedback.<name>`).
    pub steady: Vec<SteadyValue>,
    pub fit: ResponseFit,
    /// The fit beside the linear root (Err: why there is none).
    pub fit_check: Result<FitCheck, LinearCheckError>,
    pub linear_range: LinearRange,
    /// Fit and linear root apart by more than [`FIT_ROOT_TOLERANCE`], signals outside the
    /// linear range, rejected fits.
    pub warnings: Vec<String>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    pub analysis_signal: String,
    pub window_s: (f64, f64),
    pub runs: Vec<RunMetrics>,
    /// Between the first and the second run, on their common samples.
    pub differences: Vec<SignalDifference>,
}

fn angle_difference_deg(a: f64, b: f64) -> f64 {
    (a - b + 180.0).rem_euclid(360.0) - 180.0
}

/// The linear model of a prepared run at its trim, and its modes (closed loop with a feedback
/// law: the rigid-body part of each closed-loop mode).
fn linear_analysis(m: &PreparedModel) -> Result<(LinearModel, Vec<Mode>, bool), LinearCheckError> {
    let trim = m.trim.as_ref().ok_or(LinearCheckError::NoTrim)?;
    let aircraft = &m.vehicle.aircraft;
    let linear = linearize(aircraft, &m.environment, trim)?;
    if m.feedback.is_empty() {
        let modes = modes(&linear);
        return Ok((linear, modes, false));
    }
    let mut relaxed = aircraft.clone();
    relaxed.limits.alpha_min_rad = -80f64.to_radians();
    relaxed.limits.alpha_max_rad = 80f64.to_radians();
    relaxed.limits.beta_max_rad = 80f64.to_radians();
    relaxed.limits.mach_max = None;
    let actuated = Actuated::new(relaxed, m.vehicle.time_constant_s);
    let vehicle = controlled(&actuated, &m.feedback.diagram)?;
    let extra0 = initial_extra_states(&vehicle, &trim.controls);
    let dynamics = AircraftDynamics::new(
        m.environment.clone(),
        vehicle,
        ConstantControls(trim.controls),
    );
    let closed = linearize_augmented(&dynamics, &reduce(&trim.state), &extra0, &trim.controls)?;
    let modes = augmented_modes(&closed)?
        .into_iter()
        .map(|(mode, _)| mode)
        .collect();
    Ok((linear, modes, true))
}

fn root_of(mode: &Mode, closed_loop: bool) -> LinearRoot {
    LinearRoot {
        mode: mode.kind.name(),
        eigenvalue_re: mode.eigenvalue.re,
        eigenvalue_im: mode.eigenvalue.im,
        natural_frequency_rps: mode.natural_frequency_rps,
        damping_ratio: mode.damping_ratio,
        period_s: mode.period_s,
        time_constant_s: mode.time_constant_s,
        closed_loop,
    }
}

fn relative(a: f64, reference: f64) -> f64 {
    (a - reference).abs() / reference.abs().max(1e-300)
}

/// The fit beside the nearest linear root of its shape.
fn check_fit(
    fit: &ResponseFit,
    modes: &[Mode],
    closed_loop: bool,
) -> Result<FitCheck, LinearCheckError> {
    let usable = |m: &&Mode| !matches!(m.kind, ModeKind::Controller | ModeKind::Neutral);
    match fit {
        ResponseFit::DampedSinusoid(d) => {
            let (s, w) = (-d.decay_rate_per_s, d.angular_frequency_rps);
            let m = modes
                .iter()
                .filter(usable)
                .filter(|m| m.eigenvalue.im > 1e-9)
                .min_by(|a, b| {
                    let da = (a.eigenvalue.re - s).hypot(a.eigenvalue.im - w);
                    let db = (b.eigenvalue.re - s).hypot(b.eigenvalue.im - w);
                    da.total_cmp(&db)
                })
                .ok_or(LinearCheckError::NoOscillatoryMode)?;
            Ok(FitCheck {
                root: root_of(m, closed_loop),
                relative_differences: vec![
                    (
                        "natural_frequency",
                        relative(d.natural_frequency_rps, m.natural_frequency_rps),
                    ),
                    ("decay_rate", relative(d.decay_rate_per_s, -m.eigenvalue.re)),
                ],
            })
        }
        ResponseFit::Exponential(e) => {
            let m = modes
                .iter()
                .filter(usable)
                .filter(|m| m.eigenvalue.im.abs() <= 1e-9 && m.eigenvalue.re.abs() > 1e-9)
                .min_by(|a, b| {
                    relative(e.rate_per_s, a.eigenvalue.re)
                        .total_cmp(&relative(e.rate_per_s, b.eigenvalue.re))
                })
                .ok_or(LinearCheckError::NoRealMode)?;
            Ok(FitCheck {
                root: root_of(m, closed_loop),
                relative_differences: vec![("rate", relative(e.rate_per_s, m.eigenvalue.re))],
            })
        }
        ResponseFit::Failed(_) | ResponseFit::Rejected(_) => Err(LinearCheckError::NoFit),
        ResponseFit::NotRequested => Err(LinearCheckError::NotRequested),
    }
}

/// The reduced state (calm air: the airspeed is the ground speed) of the logged
/// [`STATE_SIGNALS`] starting at `v[0]`, and the inputs.
fn state_of(v: &[f64]) -> (Reduced, SVector<f64, INPUTS>) {
    let r = f64::to_radians;
    let (speed, alpha, beta) = (v[0], r(v[1]), r(v[2]));
    let x = Reduced::from_column_slice(&[
        speed * alpha.cos() * beta.cos(),
        speed * beta.sin(),
        speed * alpha.sin() * beta.cos(),
        r(v[3]),
        r(v[4]),
        r(v[5]),
        r(v[6]),
        r(v[7]),
        r(v[8]),
        v[9],
    ]);
    (
        x,
        SVector::<f64, INPUTS>::new(r(v[10]), r(v[11]), r(v[12]), v[13]),
    )
}

/// The value of a signal of the linear model's state, in the signal's unit (None: the signal
/// has no linear counterpart).
fn output_of(signal: Output, x: &Reduced) -> Option<f64> {
    let d = f64::to_degrees;
    let speed = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
    Some(match signal {
        Output::Airspeed => speed,
        Output::Alpha => d(x[2].atan2(x[0])),
        Output::Beta => d((x[1] / speed).asin()),
        Output::P => d(x[3]),
        Output::Q => d(x[4]),
        Output::R => d(x[5]),
        Output::Roll => d(x[6]),
        Output::Pitch => d(x[7]),
        Output::Yaw => d(x[8]),
        Output::Altitude => x[9],
        _ => return None,
    })
}

fn wrap_pi(a: f64) -> f64 {
    (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
}

/// Flies the linear model `ẋ = ẋ₀ + A δx + B δu` on the run's logged surface deflections
/// (linearly interpolated; RK4 with sub-steps) from the logged initial state, and compares it
/// with the nonlinear response on the analysis signal and β, p, r, φ.
fn linear_range(
    s: &Scenario,
    linear: &LinearModel,
    samples: &[(f64, Vec<f64>)],
    state_index: usize,
    signals: &[(Output, usize, String)],
) -> LinearRange {
    if !matches!(s.wind, WindField::Calm) {
        return LinearRange::NotDone(LinearCheckError::Wind);
    }
    let Some(first) = samples.first() else {
        return LinearRange::NotDone(LinearCheckError::NoSamples);
    };
    let (a, b, x0, u0, xdot0) = (linear.a, linear.b, linear.x0, linear.u0, linear.xdot0);
    let norm = a.abs().row_sum().max();
    let (mut dx, _) = state_of(&first.1[state_index..]);
    dx -= x0;
    for i in 6..9 {
        dx[i] = wrap_pi(dx[i]);
    }
    let t_first = first.0;
    let (w0, w1) = s.vehicle.analysis.window_s;
    let mut sums = vec![(0.0f64, 0.0f64, 0usize); signals.len()];
    let mut accumulate = |t: f64, dx: &Reduced, values: &[f64]| {
        if t < w0 - 1e-9 || t > w1 + 1e-9 {
            return;
        }
        let x = x0 + dx;
        let reference = x0 + xdot0 * (t - t_first);
        for (k, (signal, index, _)) in signals.iter().enumerate() {
            let (Some(lin), Some(trim)) = (output_of(*signal, &x), output_of(*signal, &reference))
            else {
                continue;
            };
            let y = values[*index];
            let (e, x) = if *signal == Output::Yaw {
                (angle_difference_deg(lin, y), angle_difference_deg(y, trim))
            } else {
                (lin - y, y - trim)
            };
            sums[k].0 += e * e;
            sums[k].1 += x * x;
            sums[k].2 += 1;
        }
    };
    accumulate(first.0, &dx, &first.1);
    let f = |dx: &Reduced, du: &SVector<f64, INPUTS>| xdot0 + a * dx + b * du;
    for pair in samples.windows(2) {
        let ((ta, va), (tb, vb)) = (&pair[0], &pair[1]);
        let h_total = tb - ta;
        if h_total <= 0.0 {
            continue;
        }
        let (_, ua) = state_of(&va[state_index..]);
        let (_, ub) = state_of(&vb[state_index..]);
        let (dua, dub) = (ua - u0, ub - u0);
        let n = ((h_total * norm / 0.5).ceil() as usize).clamp(1, 10_000);
        let h = h_total / n as f64;
        for k in 0..n {
            let at = |frac: f64| dua + (dub - dua) * frac;
            let (f0, fh, f1) = (
                k as f64 / n as f64,
                (k as f64 + 0.5) / n as f64,
                (k as f64 + 1.0) / n as f64,
            );
            let k1 = f(&dx, &at(f0));
            let k2 = f(&(dx + k1 * (h / 2.0)), &at(fh));
            let k3 = f(&(dx + k2 * (h / 2.0)), &at(fh));
            let k4 = f(&(dx + k3 * h), &at(f1));
            dx += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        }
        if !dx.iter().all(|v| v.is_finite()) {
            return LinearRange::NotDone(LinearCheckError::Overflow);
        }
        accumulate(*tb, &dx, vb);
    }
    let mut out = Vec::new();
    for ((signal, _, name), (e2, x2, n)) in signals.iter().zip(sums) {
        if n == 0 || output_of(*signal, &x0).is_none() {
            continue;
        }
        let rms_excursion = (x2 / n as f64).sqrt();
        if rms_excursion < 1e-6 {
            continue;
        }
        if out.iter().any(|o: &SignalLinearity| &o.signal == name) {
            continue;
        }
        out.push(SignalLinearity {
            signal: name.clone(),
            relative_rms_difference: (e2 / x2).sqrt(),
            rms_excursion,
        });
    }
    LinearRange::Checked(out)
}

/// The least-squares slope of (t, y).
fn slope(t: &[f64], y: &[f64]) -> f64 {
    let n = t.len() as f64;
    if t.len() < 2 {
        return 0.0;
    }
    let (mt, my) = (t.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (a, b) in t.iter().zip(y) {
        sxy += (a - mt) * (b - my);
        sxx += (a - mt) * (a - mt);
    }
    if sxx > 0.0 { sxy / sxx } else { 0.0 }
}

/// Rejects a growing fit of a signal whose excursion from its trim value decays: the largest
/// |y − y_trim| over the last quarter of the window below |y − y_trim| at the window start.
fn reject_growth_of_decay(fit: ResponseFit, t: &[f64], y: &[f64], trim_value: f64) -> ResponseFit {
    let grows = match &fit {
        ResponseFit::Exponential(e) => e.rate_per_s > 0.0,
        ResponseFit::DampedSinusoid(d) => d.decay_rate_per_s < 0.0,
        _ => false,
    };
    let (Some(&t_end), Some(&y_start)) = (t.last(), y.first()) else {
        return fit;
    };
    if !grows {
        return fit;
    }
    let tail_start = t_end - STEADY_FRACTION * (t_end - t[0]);
    let start = (y_start - trim_value).abs();
    let tail = t
        .iter()
        .zip(y)
        .filter(|(ti, _)| **ti >= tail_start)
        .fold(0.0f64, |m, (_, v)| m.max((v - trim_value).abs()));
    if tail < start {
        let growth = match &fit {
            ResponseFit::Exponential(e) => format!(
                "the best exponential with offset grows (rate {:+.5} 1/s about an offset of {:.4})",
                e.rate_per_s, e.offset
            ),
            ResponseFit::DampedSinusoid(d) => format!(
                "the best damped sinusoid grows (decay rate {:+.5} 1/s)",
                d.decay_rate_per_s
            ),
            _ => unreachable!("only growing fits reach here"),
        };
        ResponseFit::Rejected(format!(
            "the excursion from the trim value decays ({start:.4} at the window start, at most {tail:.4} in its last quarter) but {growth}; the signal is not one mode (another mode is mixed in)"
        ))
    } else {
        fit
    }
}

/// Builds the comparison from the collected series.
pub fn compare(
    s: &Scenario,
    series: &Series,
    ends: &[RunEnd],
    models: &[PreparedModel],
    force_axes: ForceAxes,
) -> Comparison {
    let analysis_index = COMPARED.len();
    let steady_count = STEADY.len() + s.feedback.names.len();
    let state_index = analysis_index + 1 + steady_count;
    let (w0, w1) = s.vehicle.analysis.window_s;
    let mut checked: Vec<(Output, usize, String)> = vec![(
        s.vehicle.analysis.signal,
        analysis_index,
        s.vehicle.analysis.signal_name.clone(),
    )];
    checked.extend(LINEAR_CHECKED.iter().map(|o| {
        (
            *o,
            COMPARED.iter().position(|c| c == o).unwrap_or(0),
            o.name(force_axes),
        )
    }));
    let runs = series
        .runs
        .iter()
        .enumerate()
        .map(|(k, samples)| {
            let model = models.get(k);
            let window: Vec<&(f64, Vec<f64>)> = samples
                .iter()
                .filter(|(t, _)| *t >= w0 - 1e-9 && *t <= w1 + 1e-9)
                .collect();
            let t: Vec<f64> = window.iter().map(|(t, _)| *t).collect();
            let y: Vec<f64> = window.iter().map(|(_, v)| v[analysis_index]).collect();
            let start = y.first().copied().unwrap_or(0.0);
            let peak_excursion = y.iter().fold(0.0f64, |m, v| m.max((v - start).abs()));
            let fit = match s.vehicle.analysis.fit {
                Fit::None => ResponseFit::NotRequested,
                Fit::DampedSinusoid => fit::damped_sinusoid(&t, &y).map_or_else(
                    |e| ResponseFit::Failed(e.to_string()),
                    ResponseFit::DampedSinusoid,
                ),
                Fit::Exponential => fit::exponential(&t, &y).map_or_else(
                    |e| ResponseFit::Failed(e.to_string()),
                    ResponseFit::Exponential,
                ),
            };
            // The trim value of the analysis signal: its first logged value when the run
            // starts from a trim.
            let fit = match (&s.initial, samples.first()) {
                (Initial::Trim { .. }, Some((_, v))) => {
                    reject_growth_of_decay(fit, &t, &y, v[analysis_index])
                }
                _ => fit,
            };
            let rms = COMPARED[..RMS_SIGNALS]
                .iter()
                .enumerate()
                .map(|(j, signal)| {
                    let sum2: f64 = window.iter().map(|(_, v)| v[j] * v[j]).sum();
                    let n = window.len().max(1) as f64;
                    (signal.name(force_axes), (sum2 / n).sqrt())
                })
                .collect();
            let tail_start = w1 - STEADY_FRACTION * (w1 - w0) - 1e-9;
            let tail: Vec<&(f64, Vec<f64>)> =
                window.iter().copied().filter(|(t, _)| *t >= tail_start).collect();
            let tail_t: Vec<f64> = tail.iter().map(|(t, _)| *t).collect();
            let tail_duration = match (tail_t.first(), tail_t.last()) {
                (Some(a), Some(b)) => b - a,
                _ => 0.0,
            };
            let steady_names = STEADY.iter().map(|o| o.name(force_axes)).chain(
                s.feedback
                    .names
                    .iter()
                    .map(|n| format!("{FEEDBACK_SIGNAL_PREFIX}{n}")),
            );
            let steady: Vec<SteadyValue> = steady_names
                .enumerate()
                .map(|(j, name)| {
                    let i = analysis_index + 1 + j;
                    let values: Vec<f64> = tail.iter().map(|(_, v)| v[i]).collect();
                    let mean = values.iter().sum::<f64>() / values.len().max(1) as f64;
                    let (lo, hi) = samples
                        .iter()
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (_, v)| {
                            (lo.min(v[i]), hi.max(v[i]))
                        });
                    let excursion = if hi >= lo { hi - lo } else { 0.0 };
                    let drift = slope(&tail_t, &values) * tail_duration;
                    SteadyValue {
                        signal: name,
                        mean,
                        drift,
                        excursion,
                        steady: drift.abs()
                            <= STEADY_DRIFT_SHARE * excursion + 1e-12 * (1.0 + mean.abs()),
                    }
                })
                .collect();
            let linear = model.map(linear_analysis);
            let fit_check = match &linear {
                Some(Ok((_, modes, closed))) => check_fit(&fit, modes, *closed),
                Some(Err(why)) => Err(why.clone()),
                None => Err(LinearCheckError::NoTrim),
            };
            let linear_range = match &linear {
                Some(Ok((lin, _, _))) => linear_range(s, lin, samples, state_index, &checked),
                Some(Err(why)) => LinearRange::NotDone(why.clone()),
                None => LinearRange::NotDone(LinearCheckError::NoTrim),
            };
            let mut warnings = Vec::new();
            if let ResponseFit::Rejected(why) = &fit {
                warnings.push(format!(
                    "fit of {} rejected: {why}",
                    s.vehicle.analysis.signal_name
                ));
            }
            if let Ok(c) = &fit_check
                && !c.agrees()
            {
                let parts: Vec<String> = c
                    .relative_differences
                    .iter()
                    .map(|(q, d)| format!("{q} {:.1} %", 100.0 * d))
                    .collect();
                warnings.push(format!(
                    "the fitted mode and the linear {} root differ by more than {:.0} % ({})",
                    c.root.mode,
                    100.0 * FIT_ROOT_TOLERANCE,
                    parts.join(", ")
                ));
            }
            if let LinearRange::Checked(list) = &linear_range {
                let outside: Vec<String> = list
                    .iter()
                    .filter(|l| l.relative_rms_difference > LINEAR_RANGE_TOLERANCE)
                    .map(|l| format!("{} ({:.0} %)", l.signal, 100.0 * l.relative_rms_difference))
                    .collect();
                if !outside.is_empty() {
                    warnings.push(format!(
                        "the motion left the linear range: the linear model flown on the same surface deflections differs from the nonlinear response by more than {:.0} % RMS in {}",
                        100.0 * LINEAR_RANGE_TOLERANCE,
                        outside.join(", ")
                    ));
                }
            }
            RunMetrics {
                model: s.vehicle.models[k].model.name().to_string(),
                description: model.map(|m| m.description.clone()).unwrap_or_default(),
                stop: ends
                    .get(k)
                    .map_or("not run".into(), |e| e.reason.to_string()),
                final_time_s: ends.get(k).map_or(0.0, |e| e.final_time_s),
                peak_excursion,
                start_value: start,
                end_value: y.last().copied().unwrap_or(0.0),
                peak_abs_value: samples
                    .iter()
                    .fold(0.0f64, |m, (_, v)| m.max(v[analysis_index].abs())),
                rms,
                steady,
                fit,
                fit_check,
                linear_range,
                warnings,
            }
        })
        .collect();
    let mut differences = Vec::new();
    if let [a, b, ..] = series.runs.as_slice() {
        for (j, signal) in COMPARED.iter().enumerate() {
            let mut peak = (0.0f64, 0.0);
            let mut sum2 = 0.0;
            let mut n = 0usize;
            for ((ta, va), (tb, vb)) in a.iter().zip(b.iter()) {
                if (ta - tb).abs() > 1e-9 {
                    break;
                }
                let d = if *signal == Output::Yaw {
                    angle_difference_deg(va[j], vb[j])
                } else {
                    va[j] - vb[j]
                };
                if d.abs() > peak.0 {
                    peak = (d.abs(), *ta);
                }
                sum2 += d * d;
                n += 1;
            }
            differences.push(SignalDifference {
                signal: signal.name(force_axes),
                peak_abs_difference: peak.0,
                time_of_peak_s: peak.1,
                rms_difference: if n > 0 { (sum2 / n as f64).sqrt() } else { 0.0 },
            });
        }
    }
    Comparison {
        analysis_signal: s.vehicle.analysis.signal_name.clone(),
        window_s: s.vehicle.analysis.window_s,
        runs,
        differences,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heading_differences_wrap() {
        assert!((angle_difference_deg(179.0, -179.0) - (-2.0)).abs() < 1e-12);
        assert!((angle_difference_deg(-170.0, 170.0) - 20.0).abs() < 1e-12);
    }

    #[test]
    fn slope_of_a_line_and_of_a_constant() {
        let t = [0.0, 1.0, 2.0, 3.0];
        assert!((slope(&t, &[1.0, 3.0, 5.0, 7.0]) - 2.0).abs() < 1e-12);
        assert_eq!(slope(&t, &[4.0; 4]), 0.0);
    }

    #[test]
    fn a_growing_fit_of_a_decaying_signal_is_rejected() {
        // y = 10 e^(−0.1 t): decays toward its trim value 0.
        let t: Vec<f64> = (0..200).map(|i| i as f64 * 0.1).collect();
        let y: Vec<f64> = t.iter().map(|t| 10.0 * (-0.1 * t).exp()).collect();
        let growing = ResponseFit::Exponential(Exponential {
            rate_per_s: 0.01,
            time_constant_s: -100.0,
            time_to_half_or_double_s: 69.3,
            offset: 50.0,
            amplitude: -40.0,
            r_squared: 0.9,
        });
        assert!(matches!(
            reject_growth_of_decay(growing.clone(), &t, &y, 0.0),
            ResponseFit::Rejected(_)
        ));
        // The same fit of a signal that really grows away from its trim value is kept.
        let up: Vec<f64> = t.iter().map(|t| (0.1 * t).exp()).collect();
        assert_eq!(
            reject_growth_of_decay(growing.clone(), &t, &up, 0.0),
            growing
        );
    }
}
