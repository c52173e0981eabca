//! `compare`: differences between the runs of a scenario and a fit of each run's response.

use windaxis_aero::data::ForceAxes;
use windaxis_analysis::fit::{self, DampedSinusoid, Exponential};

use crate::feedback_file::FEEDBACK_SIGNAL_PREFIX;
use crate::outputs::Output;
use crate::run::RunEnd;
use crate::scenario::{Fit, Scenario};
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

/// The series `compare` needs for a scenario: [`COMPARED`], the analysis signal, [`STEADY`],
/// the feedback blocks.
pub fn series_for(s: &Scenario) -> Series {
    let mut signals = COMPARED.to_vec();
    signals.push(s.analysis.signal);
    signals.extend(STEADY);
    signals.extend((0..s.feedback.names.len()).map(Output::Feedback));
    Series::new(signals, s.models.len())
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
    NotRequested,
}

#[derive(Debug, Clone, PartialEq)]
pub struct RunMetrics {
    pub model: String,
    pub description: String,
    pub stop: String,
    pub final_time_s: f64,
    /// Peak |signal − its value at the window start| in the window.
    pub peak_excursion: f64,
    /// (signal, RMS about zero in the window) of β, p, r, φ: the lateral-directional response
    /// to disturbances such as turbulence.
    pub rms: Vec<(String, f64)>,
    /// (signal, mean over the last [`STEADY_FRACTION`] of the window) of [`STEADY`] and the
    /// feedback blocks (`feedback.<name>`).
    pub steady: Vec<(String, f64)>,
    pub fit: ResponseFit,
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

/// Builds the comparison from the collected series.
pub fn compare(
    s: &Scenario,
    series: &Series,
    ends: &[RunEnd],
    descriptions: &[String],
    force_axes: ForceAxes,
) -> Comparison {
    let analysis_index = COMPARED.len();
    let (w0, w1) = s.analysis.window_s;
    let runs = series
        .runs
        .iter()
        .enumerate()
        .map(|(k, samples)| {
            let window: Vec<&(f64, Vec<f64>)> = samples
                .iter()
                .filter(|(t, _)| *t >= w0 - 1e-9 && *t <= w1 + 1e-9)
                .collect();
            let t: Vec<f64> = window.iter().map(|(t, _)| *t).collect();
            let y: Vec<f64> = window.iter().map(|(_, v)| v[analysis_index]).collect();
            let start = y.first().copied().unwrap_or(0.0);
            let peak_excursion = y.iter().fold(0.0f64, |m, v| m.max((v - start).abs()));
            let fit = match s.analysis.fit {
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
            let rms = COMPARED[..RMS_SIGNALS]
                .iter()
                .enumerate()
                .map(|(j, signal)| {
                    let sum2: f64 = window.iter().map(|(_, v)| v[j] * v[j]).sum();
                    let n = window.len().max(1) as f64;
                    (signal.name(force_axes), (sum2 / n).sqrt())
                })
                .collect();
            let tail: Vec<&Vec<f64>> = window
                .iter()
                .filter(|(t, _)| *t >= w1 - STEADY_FRACTION * (w1 - w0) - 1e-9)
                .map(|(_, v)| v)
                .collect();
            let steady_names = STEADY.iter().map(|o| o.name(force_axes)).chain(
                s.feedback
                    .names
                    .iter()
                    .map(|n| format!("{FEEDBACK_SIGNAL_PREFIX}{n}")),
            );
            let steady = steady_names
                .enumerate()
                .map(|(j, name)| {
                    let sum: f64 = tail.iter().map(|v| v[analysis_index + 1 + j]).sum();
                    (name, sum / tail.len().max(1) as f64)
                })
                .collect();
            RunMetrics {
                model: s.models[k].model.name().to_string(),
                description: descriptions.get(k).cloned().unwrap_or_default(),
                stop: ends
                    .get(k)
                    .map_or("not run".into(), |e| e.reason.to_string()),
                final_time_s: ends.get(k).map_or(0.0, |e| e.final_time_s),
                peak_excursion,
                rms,
                steady,
                fit,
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
        analysis_signal: s.analysis.signal_name.clone(),
        window_s: s.analysis.window_s,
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
}
