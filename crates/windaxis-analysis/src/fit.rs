//! Fits of a response's shape: a damped sinusoid (period, damping ratio), an exponential
//! (time constant), or several modes shared by several signals ([`modal_sum`]), by variable
//! projection — for fixed nonlinear parameters (σ, ω, λ) the model is linear in its amplitudes,
//! solved exactly; the nonlinear ones are found by Levenberg–Marquardt on the projected residual.

use nalgebra::{DMatrix, DVector, Vector2};

/// y(t) ≈ c + e^(−σ τ) (a cos ωτ + b sin ωτ), τ = t − t₀.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampedSinusoid {
    pub decay_rate_per_s: f64,
    pub angular_frequency_rps: f64,
    pub period_s: f64,
    pub damping_ratio: f64,
    pub natural_frequency_rps: f64,
    pub offset: f64,
    pub amplitude: f64,
    /// 1 − SS_res / SS_tot.
    pub r_squared: f64,
}

/// y(t) ≈ c + a e^(λ τ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exponential {
    pub rate_per_s: f64,
    /// −1/λ for a decaying response (λ < 0); negative for a divergence.
    pub time_constant_s: f64,
    /// ln 2 / |λ|: time to half (λ < 0) or double (λ > 0) amplitude.
    pub time_to_half_or_double_s: f64,
    pub offset: f64,
    pub amplitude: f64,
    pub r_squared: f64,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    #[error("{0} samples are too few to fit")]
    TooFewSamples(usize),
    #[error("the signal is constant in the window: nothing to fit")]
    Constant,
    #[error("no oscillation in the window (no zero crossing)")]
    NoOscillation,
    #[error("the fit did not converge")]
    NoConvergence,
}

/// Linear least squares of y on the columns of `basis`; returns (coefficients, SS_res).
fn linear_fit(basis: &DMatrix<f64>, y: &DVector<f64>) -> Option<(DVector<f64>, f64)> {
    let svd = basis.clone().svd(true, true);
    let coef = svd.solve(y, 1e-12).ok()?;
    let res = basis * &coef - y;
    Some((coef, res.norm_squared()))
}

fn total_sum_of_squares(y: &[f64]) -> f64 {
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    y.iter().map(|v| (v - mean).powi(2)).sum()
}

/// Minimises |residual(p)|² by Levenberg–Marquardt on a numerical Jacobian of the residual
/// vector (any number of parameters).
fn minimise(
    mut p: DVector<f64>,
    residual: &dyn Fn(&DVector<f64>) -> Option<DVector<f64>>,
) -> Option<DVector<f64>> {
    let m = p.len();
    let mut r = residual(&p)?;
    let mut lambda = 1e-3;
    for _ in 0..200 {
        let n = r.len();
        let mut jac = DMatrix::<f64>::zeros(n, m);
        for j in 0..m {
            let h = 1e-7 * p[j].abs().max(1e-3);
            let mut up = p.clone();
            up[j] += h;
            let mut dn = p.clone();
            dn[j] -= h;
            let d = (residual(&up)? - residual(&dn)?) / (2.0 * h);
            jac.set_column(j, &d);
        }
        let jtj = jac.transpose() * &jac;
        let jtr = jac.transpose() * &r;
        let mut improved = false;
        for _ in 0..40 {
            let mut a = jtj.clone();
            for i in 0..m {
                a[(i, i)] += lambda * jtj[(i, i)].max(1e-300);
            }
            let Some(step) = a.lu().solve(&(-&jtr)) else {
                lambda *= 10.0;
                continue;
            };
            let trial = &p + &step;
            if let Some(rt) = residual(&trial)
                && rt.norm_squared() < r.norm_squared()
            {
                let gain = r.norm_squared() - rt.norm_squared();
                p = trial;
                r = rt;
                lambda = (lambda * 0.3).max(1e-15);
                improved = true;
                if gain <= 1e-15 * r.norm_squared().max(1e-300)
                    || step.amax() < 1e-13 * p.amax().max(1.0)
                {
                    return Some(p);
                }
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            return Some(p);
        }
    }
    Some(p)
}

/// [`minimise`] over two parameters.
fn minimise2(
    p: Vector2<f64>,
    residual: &dyn Fn(&Vector2<f64>) -> Option<DVector<f64>>,
) -> Option<Vector2<f64>> {
    let r = |q: &DVector<f64>| residual(&Vector2::new(q[0], q[1]));
    minimise(DVector::from_column_slice(p.as_slice()), &r).map(|q| Vector2::new(q[0], q[1]))
}

/// Fits a damped sinusoid to (t, y) samples.
pub fn damped_sinusoid(t: &[f64], y: &[f64]) -> Result<DampedSinusoid, FitError> {
    let n = t.len().min(y.len());
    if n < 8 {
        return Err(FitError::TooFewSamples(n));
    }
    let (t, y) = (&t[..n], &y[..n]);
    let sst = total_sum_of_squares(y);
    if sst <= 0.0 {
        return Err(FitError::Constant);
    }
    let t0 = t[0];
    let mean = y.iter().sum::<f64>() / n as f64;
    // Initial ω from the mean spacing of zero crossings of y − mean; σ from the envelope.
    let crossings: Vec<f64> = (1..n)
        .filter(|&i| (y[i - 1] - mean).signum() != (y[i] - mean).signum())
        .map(|i| {
            let (a, b) = (y[i - 1] - mean, y[i] - mean);
            t[i - 1] + (t[i] - t[i - 1]) * a / (a - b)
        })
        .collect();
    if crossings.is_empty() {
        return Err(FitError::NoOscillation);
    }
    let span = t[n - 1] - t0;
    // Starting frequencies: from the spacing of the zero crossings when there are several; a
    // heavily damped response (one crossing) is started from a range of frequencies.
    let omegas: Vec<f64> = if crossings.len() >= 2 {
        let half_period =
            (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
        vec![std::f64::consts::PI / half_period]
    } else {
        [0.5, 1.0, 2.0, 4.0, 8.0]
            .iter()
            .map(|k| k * std::f64::consts::PI / span)
            .collect()
    };
    let yv = DVector::from_column_slice(y);
    let basis = |p: &Vector2<f64>| {
        let (sigma, omega) = (p[0], p[1]);
        DMatrix::from_fn(n, 3, |i, j| {
            let tau = t[i] - t0;
            let e = (-sigma * tau).exp();
            match j {
                0 => 1.0,
                1 => e * (omega * tau).cos(),
                _ => e * (omega * tau).sin(),
            }
        })
    };
    let residual = |p: &Vector2<f64>| -> Option<DVector<f64>> {
        let b = basis(p);
        let (coef, _) = linear_fit(&b, &yv)?;
        let r = b * coef - &yv;
        r.iter().all(|v| v.is_finite()).then_some(r)
    };
    // Start from a few decay rates (and frequencies) and keep the best.
    let mut best: Option<(Vector2<f64>, f64)> = None;
    let starts = omegas
        .iter()
        .flat_map(|&w| [0.0, 0.5 / span, 2.0 / span, 0.3 * w, w].map(|s| (s, w)));
    for (sigma0, omega0) in starts {
        if let Some(p) = minimise2(Vector2::new(sigma0, omega0), &residual)
            && let Some(r) = residual(&p)
        {
            let ss = r.norm_squared();
            if best.is_none_or(|(_, b)| ss < b) {
                best = Some((p, ss));
            }
        }
    }
    let (p, ss) = best.ok_or(FitError::NoConvergence)?;
    let (coef, _) = linear_fit(&basis(&p), &yv).ok_or(FitError::NoConvergence)?;
    let (sigma, omega) = (p[0], p[1].abs());
    let wn = (sigma * sigma + omega * omega).sqrt();
    Ok(DampedSinusoid {
        decay_rate_per_s: sigma,
        angular_frequency_rps: omega,
        period_s: std::f64::consts::TAU / omega,
        damping_ratio: sigma / wn,
        natural_frequency_rps: wn,
        offset: coef[0],
        amplitude: (coef[1] * coef[1] + coef[2] * coef[2]).sqrt(),
        r_squared: 1.0 - ss / sst,
    })
}

/// Fits c + a e^(λ τ) to (t, y) samples.
pub fn exponential(t: &[f64], y: &[f64]) -> Result<Exponential, FitError> {
    let n = t.len().min(y.len());
    if n < 4 {
        return Err(FitError::TooFewSamples(n));
    }
    let (t, y) = (&t[..n], &y[..n]);
    let sst = total_sum_of_squares(y);
    if sst <= 0.0 {
        return Err(FitError::Constant);
    }
    let t0 = t[0];
    let span = t[n - 1] - t0;
    let yv = DVector::from_column_slice(y);
    let basis = |lambda: f64| {
        DMatrix::from_fn(n, 2, |i, j| {
            if j == 0 {
                1.0
            } else {
                (lambda * (t[i] - t0)).exp()
            }
        })
    };
    let residual = |p: &Vector2<f64>| -> Option<DVector<f64>> {
        let b = basis(p[0]);
        let (coef, _) = linear_fit(&b, &yv)?;
        let r = b * coef - &yv;
        r.iter().all(|v| v.is_finite()).then_some(r)
    };
    // The second parameter is unused (kept at 1 so minimise2 stays two-dimensional).
    let mut best: Option<(f64, f64)> = None;
    for k in [-10.0, -3.0, -1.0, -0.3, 0.3, 1.0, 3.0] {
        if let Some(p) = minimise2(Vector2::new(k / span, 1.0), &residual)
            && let Some(r) = residual(&p)
        {
            let ss = r.norm_squared();
            if best.is_none_or(|(_, b)| ss < b) {
                best = Some((p[0], ss));
            }
        }
    }
    let (lambda, ss) = best.ok_or(FitError::NoConvergence)?;
    let (coef, _) = linear_fit(&basis(lambda), &yv).ok_or(FitError::NoConvergence)?;
    Ok(Exponential {
        rate_per_s: lambda,
        time_constant_s: -1.0 / lambda,
        time_to_half_or_double_s: std::f64::consts::LN_2 / lambda.abs(),
        offset: coef[0],
        amplitude: coef[1],
        r_squared: 1.0 - ss / sst,
    })
}

/// One oscillatory mode of a [`ModalFit`]: e^(−στ)(a cos ωτ + b sin ωτ) per signal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FittedOscillation {
    pub decay_rate_per_s: f64,
    pub angular_frequency_rps: f64,
    pub period_s: f64,
    pub damping_ratio: f64,
    pub natural_frequency_rps: f64,
}

/// Several signals fitted with shared modes: signal k ≈ c_k + Σ oscillations + Σ_j d_kj e^(λ_j τ)
/// (τ = t − t₀; the amplitudes are per signal, the rates σ, ω, λ shared).
#[derive(Debug, Clone, PartialEq)]
pub struct ModalFit {
    pub oscillations: Vec<FittedOscillation>,
    /// The real roots λ_j (1/s).
    pub rates_per_s: Vec<f64>,
    /// 1 − SS_res / SS_tot over all signals, each normalised by its own SS_tot.
    pub r_squared: f64,
}

/// Fits `signals` (each sampled at `t`) with `oscillations.len()` damped sinusoids (started at
/// (σ, ω)) and `rates.len()` exponentials (started at λ) shared by all signals, by variable
/// projection: for fixed (σ, ω, λ) the offsets and amplitudes of every signal are a linear
/// least-squares solve; the nonlinear parameters are found by Levenberg–Marquardt on the
/// projected residual. Each signal is normalised by its own RMS deviation so all weigh alike.
pub fn modal_sum(
    t: &[f64],
    signals: &[&[f64]],
    oscillations: &[(f64, f64)],
    rates: &[f64],
) -> Result<ModalFit, FitError> {
    let n = signals.iter().map(|s| s.len()).fold(t.len(), usize::min);
    let params = 2 * oscillations.len() + rates.len();
    if n < 4 * (params + 1) {
        return Err(FitError::TooFewSamples(n));
    }
    let t0 = t[0];
    let mut ys = Vec::with_capacity(signals.len());
    for s in signals {
        let sst = total_sum_of_squares(&s[..n]);
        if sst <= 0.0 {
            return Err(FitError::Constant);
        }
        let scale = (sst / n as f64).sqrt();
        ys.push(DVector::from_iterator(n, s[..n].iter().map(|v| v / scale)));
    }
    let no = oscillations.len();
    let basis = |p: &DVector<f64>| {
        DMatrix::from_fn(n, 1 + params, |i, j| {
            let tau = t[i] - t0;
            match j {
                0 => 1.0,
                j if j <= 2 * no => {
                    let k = (j - 1) / 2;
                    let (sigma, omega) = (p[2 * k], p[2 * k + 1]);
                    let e = (-sigma * tau).exp();
                    if (j - 1) % 2 == 0 {
                        e * (omega * tau).cos()
                    } else {
                        e * (omega * tau).sin()
                    }
                }
                j => (p[j - 1] * tau).exp(),
            }
        })
    };
    let residual = |p: &DVector<f64>| -> Option<DVector<f64>> {
        let b = basis(p);
        let mut out = DVector::zeros(n * ys.len());
        for (k, y) in ys.iter().enumerate() {
            let (coef, _) = linear_fit(&b, y)?;
            out.rows_mut(k * n, n).copy_from(&(&b * coef - y));
        }
        out.iter().all(|v| v.is_finite()).then_some(out)
    };
    let mut p0 = DVector::zeros(params);
    for (k, (sigma, omega)) in oscillations.iter().enumerate() {
        p0[2 * k] = *sigma;
        p0[2 * k + 1] = *omega;
    }
    for (j, lambda) in rates.iter().enumerate() {
        p0[2 * no + j] = *lambda;
    }
    let p = minimise(p0, &residual).ok_or(FitError::NoConvergence)?;
    let ss = residual(&p).ok_or(FitError::NoConvergence)?.norm_squared();
    // Each normalised signal has SS_tot = n.
    let sst = (n * ys.len()) as f64;
    Ok(ModalFit {
        oscillations: (0..no)
            .map(|k| {
                let (sigma, omega) = (p[2 * k], p[2 * k + 1].abs());
                let wn = (sigma * sigma + omega * omega).sqrt();
                FittedOscillation {
                    decay_rate_per_s: sigma,
                    angular_frequency_rps: omega,
                    period_s: std::f64::consts::TAU / omega,
                    damping_ratio: sigma / wn,
                    natural_frequency_rps: wn,
                }
            })
            .collect(),
        rates_per_s: (0..rates.len()).map(|j| p[2 * no + j]).collect(),
        r_squared: 1.0 - ss / sst,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_an_exact_damped_sinusoid() {
        // ζ = 0.15, ω_n = 2.3 rad/s, offset 0.4, phase 0.7.
        let (zeta, wn) = (0.15, 2.3);
        let (sigma, wd) = (zeta * wn, wn * (1.0f64 - zeta * zeta).sqrt());
        let t: Vec<f64> = (0..600).map(|i| 2.0 + i as f64 * 0.02).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&t| 0.4 + 3.0 * (-sigma * (t - 2.0)).exp() * (wd * (t - 2.0) + 0.7).cos())
            .collect();
        let f = damped_sinusoid(&t, &y).unwrap();
        assert!((f.damping_ratio - zeta).abs() < 1e-8, "{f:?}");
        assert!((f.natural_frequency_rps - wn).abs() < 1e-8);
        assert!((f.period_s - std::f64::consts::TAU / wd).abs() < 1e-8);
        assert!((f.offset - 0.4).abs() < 1e-8 && (f.amplitude - 3.0).abs() < 1e-7);
        assert!(f.r_squared > 1.0 - 1e-12);
        // Heavily damped (ζ = 0.7): one zero crossing in the window is enough.
        let (zeta, wn) = (0.7, 3.0);
        let (sigma, wd) = (zeta * wn, wn * (1.0f64 - zeta * zeta).sqrt());
        let y: Vec<f64> = t
            .iter()
            .map(|&t| 2.0 * (-sigma * (t - 2.0)).exp() * (wd * (t - 2.0) + 0.2).cos())
            .collect();
        let f = damped_sinusoid(&t[..200], &y[..200]).unwrap();
        assert!(
            (f.damping_ratio - zeta).abs() < 1e-6 && (f.natural_frequency_rps - wn).abs() < 1e-6,
            "{f:?}"
        );
    }

    #[test]
    fn recovers_decay_and_growth() {
        for (lambda, a) in [(-0.8, 2.0), (0.05, -1.0)] {
            let t: Vec<f64> = (0..400).map(|i| i as f64 * 0.05).collect();
            let y: Vec<f64> = t.iter().map(|&t| 1.5 + a * (lambda * t).exp()).collect();
            let f = exponential(&t, &y).unwrap();
            assert!(
                (f.rate_per_s - lambda).abs() < 1e-7 * lambda.abs().max(1.0),
                "{f:?}"
            );
            assert!((f.amplitude - a).abs() < 1e-6);
        }
    }

    #[test]
    fn recovers_shared_modes_from_two_signals() {
        // One oscillation (σ 0.006, ω 0.94: a lightly damped Dutch roll) and two real roots
        // (−0.87 and −0.017: roll and spiral), with different amplitudes in each signal.
        let t: Vec<f64> = (0..3000).map(|i| i as f64 * 0.02).collect();
        let y = |a: f64, b: f64, c: f64, d: f64| -> Vec<f64> {
            t.iter()
                .map(|&t| {
                    0.1 + (-0.006 * t).exp() * (a * (0.94 * t).cos() + b * (0.94 * t).sin())
                        + c * (-0.87 * t).exp()
                        + d * (-0.017 * t).exp()
                })
                .collect()
        };
        let (y1, y2) = (y(1.0, 0.3, -2.0, 0.5), y(0.2, -0.1, 0.7, 3.0));
        // Started 20–30 % away from the true rates.
        let f = modal_sum(&t, &[&y1, &y2], &[(0.008, 0.75)], &[-1.1, -0.013]).unwrap();
        let o = f.oscillations[0];
        assert!((o.decay_rate_per_s - 0.006).abs() < 1e-9, "{f:?}");
        assert!((o.angular_frequency_rps - 0.94).abs() < 1e-9);
        assert!((f.rates_per_s[0] + 0.87).abs() < 1e-8 && (f.rates_per_s[1] + 0.017).abs() < 1e-9);
        assert!(f.r_squared > 1.0 - 1e-12);
        assert_eq!(
            modal_sum(&t[..10], &[&y1[..10]], &[(0.01, 1.0)], &[-1.0]),
            Err(FitError::TooFewSamples(10))
        );
    }

    #[test]
    fn a_poor_fit_reports_its_quality() {
        // A square wave is not a damped sinusoid: R² must say so.
        let t: Vec<f64> = (0..500).map(|i| i as f64 * 0.02).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&t| if (t * 0.7).fract() < 0.5 { 1.0 } else { -1.0 })
            .collect();
        let f = damped_sinusoid(&t, &y).unwrap();
        assert!(f.r_squared < 0.9, "{f:?}");
        assert_eq!(
            damped_sinusoid(&t[..5], &y[..5]),
            Err(FitError::TooFewSamples(5))
        );
        assert_eq!(
            damped_sinusoid(&t, &vec![1.0; 500]),
            Err(FitError::Constant)
        );
    }
}
