//! Turbulence intensities σ and scale lengths L by altitude and severity, MIL-F-8785C §3.7.2 /
//! MIL-HDBK-1797 §4.9.2 (appendix A), in MIL-F-8785C's scale-length convention (L_v = L_u at
//! low altitude; MIL-HDBK-1797 writes the same spectra with 2L_v = L_u, 2L_w = h).
//!
//! - Low altitude (h ≤ 1000 ft): L_w = h, L_u = L_v = h/(0.177 + 0.000823 h)^1.2 (h in ft,
//!   floored at 10 ft as the specification's curves start there); σ_w = 0.1 W20 and
//!   σ_u = σ_v = σ_w/(0.177 + 0.000823 h)^0.4, W20 the wind speed at 20 ft (light 15 kt,
//!   moderate 30 kt, severe 45 kt).
//! - Medium/high altitude (h ≥ 2000 ft): L_u = L_v = L_w = 1750 ft (Dryden) or 2500 ft
//!   (von Kármán); σ_u = σ_v = σ_w from the probability-of-exceedance chart
//!   ([`POE_TABLE_FPS`]); light, moderate and severe are the 10⁻², 10⁻³ and 10⁻⁵ curves.
//! - 1000 ft < h < 2000 ft: σ and L interpolated linearly in altitude between the two.

use nalgebra::Vector3;

use super::turbulence::TurbulenceModel;

const FOOT_M: f64 = 0.3048;
const KNOT_MPS: f64 = 1852.0 / 3600.0;

/// Altitudes of the chart's columns, ft.
pub const POE_ALTITUDES_FT: [f64; 12] = [
    500.0, 1750.0, 3750.0, 7500.0, 15000.0, 25000.0, 35000.0, 45000.0, 55000.0, 65000.0, 75000.0,
    80000.0,
];
/// The probability of exceedance of each row.
pub const POE_PROBABILITIES: [f64; 7] = [2e-1, 1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6];
/// σ (ft/s) of medium/high-altitude turbulence: MIL-F-8785C Figure 7 ("Turbulence severity and
/// exceedance probability"; MIL-HDBK-1797 Figure 266), as digitised in JSBSim's FGWinds.cpp
/// and MathWorks' Aerospace Blockset Dryden/von Kármán blocks (the same numbers).
pub const POE_TABLE_FPS: [[f64; 12]; 7] = [
    [3.2, 2.2, 1.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [4.2, 3.6, 3.3, 1.6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0],
    [8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0.0, 0.0, 0.0],
    [
        11.8, 13.0, 16.0, 15.1, 11.6, 9.7, 8.1, 8.2, 7.9, 4.9, 3.2, 2.1,
    ],
    [
        15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1,
    ],
    [
        18.7, 21.5, 28.4, 30.2, 30.7, 31.0, 25.2, 23.1, 17.5, 10.7, 8.4, 7.2,
    ],
];

/// How strong the turbulence is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Severity {
    Light,
    Moderate,
    Severe,
    /// A probability of exceedance in [10⁻⁶, 0.2] (rows interpolated linearly in log₁₀ P).
    ProbabilityOfExceedance(f64),
}

impl Severity {
    pub fn probability(self) -> f64 {
        match self {
            Severity::Light => 1e-2,
            Severity::Moderate => 1e-3,
            Severity::Severe => 1e-5,
            Severity::ProbabilityOfExceedance(p) => p,
        }
    }

    /// W20 of the named severities (MIL-F-8785C §3.7.3.4), m/s.
    pub fn wind_speed_20ft_mps(self) -> Option<f64> {
        match self {
            Severity::Light => Some(15.0 * KNOT_MPS),
            Severity::Moderate => Some(30.0 * KNOT_MPS),
            Severity::Severe => Some(45.0 * KNOT_MPS),
            Severity::ProbabilityOfExceedance(_) => None,
        }
    }
}

/// Why intensities cannot be looked up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IntensityError {
    #[error("the probability of exceedance must lie in [1e-6, 0.2], got {0}")]
    Probability(f64),
    #[error(
        "below 2000 ft the low-altitude model needs the wind speed at 20 ft (W20); give it, or a named severity"
    )]
    NeedWindSpeed20ft,
}

/// σ (ft/s) of the chart at `altitude_ft` for probability `p`: linear in altitude (held beyond
/// the columns) and in log₁₀ p between rows.
pub fn chart_sigma_fps(altitude_ft: f64, p: f64) -> Result<f64, IntensityError> {
    if !(1e-6..=0.2).contains(&p) {
        return Err(IntensityError::Probability(p));
    }
    let row = |r: usize| interpolate(&POE_ALTITUDES_FT, &POE_TABLE_FPS[r], altitude_ft);
    let lp = p.log10();
    let logs = POE_PROBABILITIES.map(f64::log10);
    // Rows go from high to low probability: find the pair bracketing log p.
    let i = (1..logs.len())
        .find(|&i| lp >= logs[i])
        .unwrap_or(logs.len() - 1);
    let f = (logs[i - 1] - lp) / (logs[i - 1] - logs[i]);
    Ok(row(i - 1) + f * (row(i) - row(i - 1)))
}

fn interpolate(x: &[f64], y: &[f64], at: f64) -> f64 {
    if at <= x[0] {
        return y[0];
    }
    let last = x.len() - 1;
    if at >= x[last] {
        return y[last];
    }
    let i = x.partition_point(|v| *v <= at);
    y[i - 1] + (y[i] - y[i - 1]) * (at - x[i - 1]) / (x[i] - x[i - 1])
}

/// (σ_u, σ_v, σ_w) in m/s and (L_u, L_v, L_w) in m at `altitude_m`. `wind_speed_20ft_mps`
/// overrides the severity's W20 (needed below 2000 ft for a bare probability).
pub fn intensities(
    model: TurbulenceModel,
    altitude_m: f64,
    severity: Severity,
    wind_speed_20ft_mps: Option<f64>,
) -> Result<(Vector3<f64>, Vector3<f64>), IntensityError> {
    let h_ft = altitude_m / FOOT_M;
    let p = severity.probability();
    let high_length_ft = match model {
        TurbulenceModel::Dryden => 1750.0,
        TurbulenceModel::VonKarman => 2500.0,
    };
    let high = |h: f64| -> Result<(Vector3<f64>, Vector3<f64>), IntensityError> {
        let s = chart_sigma_fps(h, p)?;
        Ok((Vector3::repeat(s), Vector3::repeat(high_length_ft)))
    };
    let low = |h: f64| -> Result<(Vector3<f64>, Vector3<f64>), IntensityError> {
        let w20_fps = wind_speed_20ft_mps
            .or(severity.wind_speed_20ft_mps())
            .ok_or(IntensityError::NeedWindSpeed20ft)?
            / FOOT_M;
        let h = h.max(10.0);
        let k = 0.177 + 0.000823 * h;
        let sigma_w = 0.1 * w20_fps;
        let sigma_uv = sigma_w / k.powf(0.4);
        let l_uv = h / k.powf(1.2);
        Ok((
            Vector3::new(sigma_uv, sigma_uv, sigma_w),
            Vector3::new(l_uv, l_uv, h),
        ))
    };
    let (sigma_fps, length_ft) = if h_ft >= 2000.0 {
        high(h_ft)?
    } else if h_ft <= 1000.0 {
        low(h_ft)?
    } else {
        let (s0, l0) = low(1000.0)?;
        let (s1, l1) = high(2000.0)?;
        let f = (h_ft - 1000.0) / 1000.0;
        (s0 + (s1 - s0) * f, l0 + (l1 - l0) * f)
    };
    Ok((sigma_fps * FOOT_M, length_ft * FOOT_M))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chart_values_at_columns_and_rows() {
        // Figure 7 values read directly: moderate (1e-3) at 15 000 ft is 8.0 ft/s; severe (1e-5)
        // at 7 500 ft is 23.6 ft/s.
        assert!((chart_sigma_fps(15000.0, 1e-3).unwrap() - 8.0).abs() < 1e-12);
        assert!((chart_sigma_fps(7500.0, 1e-5).unwrap() - 23.6).abs() < 1e-12);
        // Halfway (in log p) between 1e-3 and 1e-4 at 3750 ft: (10.6 + 16.0)/2.
        let p = 10f64.powf(-3.5);
        assert!((chart_sigma_fps(3750.0, p).unwrap() - 13.3).abs() < 1e-9);
        assert!(chart_sigma_fps(3750.0, 0.5).is_err());
    }

    #[test]
    fn low_altitude_model() {
        // MIL-F-8785C §3.7.3.4 at h = 1000 ft: 0.177 + 0.823 = 1, so L_u = L_v = L_w = 1000 ft
        // and σ_u = σ_v = σ_w = 0.1 W20 (moderate: 3 kt).
        let (s, l) = intensities(
            TurbulenceModel::Dryden,
            1000.0 * FOOT_M,
            Severity::Moderate,
            None,
        )
        .unwrap();
        for i in 0..3 {
            assert!((l[i] / FOOT_M - 1000.0).abs() < 1e-9);
            assert!((s[i] - 3.0 * KNOT_MPS).abs() < 1e-12);
        }
        // At 100 ft: k = 0.2593, L_u = 100/k^1.2 = 505.0 ft, σ_u/σ_w = 1/k^0.4 = 1.7165.
        let (s, l) = intensities(
            TurbulenceModel::Dryden,
            100.0 * FOOT_M,
            Severity::Light,
            None,
        )
        .unwrap();
        let k: f64 = 0.2593;
        assert!((l.x / FOOT_M - 100.0 / k.powf(1.2)).abs() < 1e-6);
        assert!((l.z / FOOT_M - 100.0).abs() < 1e-9);
        assert!((s.x / s.z - 1.0 / k.powf(0.4)).abs() < 1e-12);
    }

    #[test]
    fn medium_altitude_and_transition() {
        let (s, l) = intensities(
            TurbulenceModel::VonKarman,
            7500.0 * FOOT_M,
            Severity::Moderate,
            None,
        )
        .unwrap();
        assert!((s.x / FOOT_M - 10.1).abs() < 1e-9);
        assert!((l.y / FOOT_M - 2500.0).abs() < 1e-9);
        // 1500 ft: halfway between the low model at 1000 ft (L 1000 ft) and Dryden's 1750 ft.
        let (_, l) = intensities(
            TurbulenceModel::Dryden,
            1500.0 * FOOT_M,
            Severity::Moderate,
            None,
        )
        .unwrap();
        assert!((l.z / FOOT_M - 1375.0).abs() < 1e-9);
        assert_eq!(
            intensities(
                TurbulenceModel::Dryden,
                300.0,
                Severity::ProbabilityOfExceedance(1e-3),
                None
            ),
            Err(IntensityError::NeedWindSpeed20ft)
        );
    }
}
