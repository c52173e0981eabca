//! Monte Carlo campaigns: N samples, each drawing every varied field from its distribution with
//! the pinned generator of [`crate::rng::run_rng`] (seeded by the campaign seed and the sample
//! index, so the draws do not depend on the thread count or the run order).

use super::CampaignError;
use crate::field_path::{self, FieldPath};
use crate::rng::{Xoshiro256StarStar, run_rng};
use crate::scenario::Scenario;

/// Rejected draws of a truncated normal after which a sample gives up (its run then fails).
/// The bounds must reach within [`TRUNCATION_REACH_SD`] of the mean, so the acceptance is above
/// 3·10⁻⁵ and giving up has a probability below e⁻³⁰.
pub const MAX_DRAWS: usize = 1_000_000;
/// A bound of a truncated normal must lie within this many standard deviations of the mean.
pub const TRUNCATION_REACH_SD: f64 = 4.0;

/// The distribution of one varied field.
#[derive(Debug, Clone, PartialEq)]
pub enum Distribution {
    /// Normal(mean, sd), truncated to [min, max] (±∞ when unbounded) by rejection.
    Normal {
        mean: f64,
        sd: f64,
        min: f64,
        max: f64,
    },
    /// Uniform on [min, max).
    Uniform { min: f64, max: f64 },
}

impl Distribution {
    pub fn normal(mean: f64, sd: f64, min: f64, max: f64) -> Result<Distribution, CampaignError> {
        if !mean.is_finite() || !sd.is_finite() || sd <= 0.0 {
            return Err(CampaignError::Definition(format!(
                "normal: the mean must be finite and the sd finite and > 0 (mean {mean}, sd {sd})"
            )));
        }
        if min.is_nan() || max.is_nan() || min >= max {
            return Err(CampaignError::Definition(format!(
                "normal: the bounds must have min < max (got {min}, {max})"
            )));
        }
        let reach = TRUNCATION_REACH_SD * sd;
        if min >= mean + reach || max <= mean - reach {
            return Err(CampaignError::Definition(format!(
                "normal: the bounds [{min}, {max}] must reach within {TRUNCATION_REACH_SD} sd of the mean {mean} (sd {sd})"
            )));
        }
        Ok(Distribution::Normal { mean, sd, min, max })
    }

    pub fn uniform(min: f64, max: f64) -> Result<Distribution, CampaignError> {
        if !min.is_finite() || !max.is_finite() || min >= max {
            return Err(CampaignError::Definition(format!(
                "uniform: min and max must be finite with min < max (got {min}, {max})"
            )));
        }
        Ok(Distribution::Uniform { min, max })
    }

    /// Parses `normal:MEAN,SD`, `normal:MEAN,SD,MIN,MAX` (an empty bound: unbounded on that
    /// side) or `uniform:MIN,MAX`.
    pub fn parse(text: &str) -> Result<Distribution, CampaignError> {
        let form = "a distribution is normal:MEAN,SD, normal:MEAN,SD,MIN,MAX (truncated; leave a bound empty for none) or uniform:MIN,MAX";
        let Some((name, args)) = text.split_once(':') else {
            return Err(CampaignError::spec(text, form));
        };
        let args: Vec<&str> = args.split(',').map(str::trim).collect();
        let num = |t: &str, unbounded: f64| -> Result<f64, CampaignError> {
            if t.is_empty() && unbounded.is_infinite() {
                return Ok(unbounded);
            }
            t.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    CampaignError::spec(text, format!("`{t}` is not a finite number; {form}"))
                })
        };
        let nan = f64::NAN;
        match (name.trim(), args.as_slice()) {
            ("normal", [mean, sd]) => Distribution::normal(
                num(mean, nan)?,
                num(sd, nan)?,
                f64::NEG_INFINITY,
                f64::INFINITY,
            ),
            ("normal", [mean, sd, min, max]) => Distribution::normal(
                num(mean, nan)?,
                num(sd, nan)?,
                num(min, f64::NEG_INFINITY)?,
                num(max, f64::INFINITY)?,
            ),
            ("uniform", [min, max]) => Distribution::uniform(num(min, nan)?, num(max, nan)?),
            _ => Err(CampaignError::spec(text, form)),
        }
        .map_err(|e| e.within(text))
    }

    /// One draw; NaN if a truncated normal found no value within its bounds in [`MAX_DRAWS`].
    pub fn sample(&self, rng: &mut Xoshiro256StarStar) -> f64 {
        match *self {
            Distribution::Uniform { min, max } => {
                // min + (max − min)·u can round up to max: keep the range half-open.
                let x = min + (max - min) * rng.next_f64();
                if x < max { x } else { min }
            }
            Distribution::Normal { mean, sd, min, max } => (0..MAX_DRAWS)
                .map(|_| mean + sd * rng.next_standard_normal())
                .find(|x| (min..=max).contains(x))
                .unwrap_or(f64::NAN),
        }
    }

    /// Values the field must accept (checked when the campaign is set up).
    fn representative(&self) -> Vec<f64> {
        match *self {
            Distribution::Normal { mean, .. } => vec![mean],
            Distribution::Uniform { min, max } => vec![min, 0.5 * (min + max)],
        }
    }
}

/// One varied field: `PATH=DISTRIBUTION`.
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    pub path: FieldPath,
    pub distribution: Distribution,
}

impl Vary {
    /// Checks the distribution's representative values against the field.
    pub fn new(
        path: FieldPath,
        distribution: Distribution,
        s: &Scenario,
    ) -> Result<Vary, CampaignError> {
        for v in distribution.representative() {
            field_path::apply(s, &path, v)?;
        }
        Ok(Vary { path, distribution })
    }

    /// Parses `PATH=normal:MEAN,SD[,MIN,MAX]` or `PATH=uniform:MIN,MAX`.
    pub fn parse(spec: &str, s: &Scenario) -> Result<Vary, CampaignError> {
        let Some((path, dist)) = spec.split_once('=') else {
            return Err(CampaignError::spec(
                spec,
                "a varied field is PATH=normal:MEAN,SD[,MIN,MAX] or PATH=uniform:MIN,MAX (e.g. aero.Cn.r2_per_rad=normal:-0.1,0.02)",
            ));
        };
        let path = field_path::parse(path.trim(), s)?;
        let distribution = Distribution::parse(dist.trim())?;
        Vary::new(path, distribution, s).map_err(|e| e.within(spec))
    }
}

/// `--monte-carlo N --seed S` and the varied fields.
#[derive(Debug, Clone, PartialEq)]
pub struct MonteCarlo {
    /// Samples (≥ 1).
    pub runs: usize,
    pub seed: u64,
    pub vary: Vec<Vary>,
}

impl MonteCarlo {
    /// The values of sample `k`, in `vary` order (NaN: see [`Distribution::sample`]).
    pub fn draw(&self, k: usize) -> Vec<f64> {
        let mut rng = run_rng(self.seed, k as u64);
        self.vary
            .iter()
            .map(|v| v.distribution.sample(&mut rng))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grammar() {
        assert_eq!(
            Distribution::parse("normal:-0.1,0.02").unwrap(),
            Distribution::Normal {
                mean: -0.1,
                sd: 0.02,
                min: f64::NEG_INFINITY,
                max: f64::INFINITY
            }
        );
        assert_eq!(
            Distribution::parse("normal:50,5,,60").unwrap(),
            Distribution::Normal {
                mean: 50.0,
                sd: 5.0,
                min: f64::NEG_INFINITY,
                max: 60.0
            }
        );
        assert_eq!(
            Distribution::parse("uniform:40,60").unwrap(),
            Distribution::Uniform {
                min: 40.0,
                max: 60.0
            }
        );
        for bad in [
            "normal:1",
            "normal:1,0",
            "normal:1,-2",
            "normal:0,1,5,",
            "normal:0,1,2,1",
            "uniform:2,1",
            "uniform:1,",
            "gamma:1,2",
            "normal:nan,1",
        ] {
            assert!(Distribution::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn truncated_normal_stays_in_bounds_with_the_right_mean() {
        // Normal(0, 1) truncated to [0, ∞) is the half-normal: mean √(2/π) = 0.79788…
        let d = Distribution::normal(0.0, 1.0, 0.0, f64::INFINITY).unwrap();
        let mut rng = run_rng(3, 0);
        let n = 100_000;
        let xs: Vec<f64> = (0..n).map(|_| d.sample(&mut rng)).collect();
        assert!(xs.iter().all(|&x| x >= 0.0));
        let mean = xs.iter().sum::<f64>() / n as f64;
        // sd of the half-normal √(1 − 2/π) = 0.603; 5 standard errors.
        assert!(
            (mean - (2.0 / std::f64::consts::PI).sqrt()).abs() < 5.0 * 0.603 / (n as f64).sqrt(),
            "{mean}"
        );
        // Uniform(40, 60): mean 50 ± 5·(20/√12)/√n.
        let u = Distribution::uniform(40.0, 60.0).unwrap();
        let us: Vec<f64> = (0..n).map(|_| u.sample(&mut rng)).collect();
        assert!(us.iter().all(|x| (40.0..60.0).contains(x)));
        let mean = us.iter().sum::<f64>() / n as f64;
        assert!((mean - 50.0).abs() < 5.0 * 20.0 / 12f64.sqrt() / (n as f64).sqrt());
    }
}
