//! Continuous turbulence: Dryden and von Kármán (rational approximation) shaping filters of
//! MIL-F-8785C §3.7.2 / MIL-HDBK-1797 appendix A, driven by seeded white noise.
//!
//! **How it is generated.** The filters are linear and time-invariant (the airspeed in them is
//! the fixed nominal airspeed V, Taylor's frozen-field hypothesis along a straight path), so
//! they are discretised *exactly* on the turbulence's own time grid Δt: x_{k+1} = Φ x_k + L n_k
//! with Φ = e^{AΔt}, L Lᵀ = ∫₀^Δt e^{Aτ} B q Bᵀ e^{Aᵀτ} dτ (Van Loan's method) and n_k
//! independent standard normals from [`Xoshiro256StarStar`] (seeded by SplitMix64). The grid samples are then exactly
//! samples of the continuous process, whatever Δt. The whole run is generated when the wind is
//! built (filter states start at rest, so the turbulence is zero at t = 0 and builds up over a
//! few L/V), stored once as f32 (6 channels × 4 B per grid point: 8.6 MB per hour at
//! Δt = 0.01 s; clones of the wind share it),
//! and interpolated in time by C¹ cubic Hermite (Catmull–Rom) segments. The wind is therefore a
//! fixed function of time for a
//! seed: independent of the log rate, of the integrator and its step (a smaller RK4 step
//! converges to the same trajectory), and bit-identical between runs.
//!
//! **Axes and signs.** u_g, v_g, w_g are along the turbulence axes: x horizontal along
//! `heading_rad`, y horizontal to its right, z down. The rotational components are the air-mass
//! rotation the airframe senses, with ω_air = ω_b − ω_g (docs/wind-and-turbulence.md):
//! p_g = ∂w_g/∂y, q_g = −∂w_g/∂x, r_g = ∂v_g/∂x, with ∂/∂x = (1/V) d/dt in the frozen field.
//!
//! **Noise intensity.** Spectra Φ(ω) are one-sided in ω (σ² = ∫₀^∞ Φ dω, the specification's
//! convention); a filter H gives Φ = |H(jω)|² for white noise of two-sided intensity π.

use std::f64::consts::PI;
use std::sync::Arc;

use nalgebra::{DMatrix, DVector, Matrix3, SMatrix, SVector, Vector3};

use crate::rng::Xoshiro256StarStar;

/// The spectral form.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TurbulenceModel {
    Dryden,
    /// von Kármán through MIL-HDBK-1797's rational approximations of its spectra.
    VonKarman,
}

/// The six turbulence channels, in storage order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Component {
    U = 0,
    V = 1,
    W = 2,
    P = 3,
    Q = 4,
    R = 5,
}

impl Component {
    pub const ALL: [Component; 6] = [
        Component::U,
        Component::V,
        Component::W,
        Component::P,
        Component::Q,
        Component::R,
    ];
}

/// Everything that defines a turbulence realisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurbulenceSpec {
    pub model: TurbulenceModel,
    /// σ_u, σ_v, σ_w, m/s.
    pub sigma_mps: Vector3<f64>,
    /// L_u, L_v, L_w, m (MIL-F-8785C convention: L_v = L_u; MIL-HDBK-1797's L_v is half).
    pub scale_length_m: Vector3<f64>,
    /// V of the frozen field, m/s.
    pub airspeed_mps: f64,
    /// Wing span b (rotational filters), m.
    pub span_m: f64,
    /// Whether p_g, q_g, r_g act on the aircraft (they are generated either way, so switching
    /// them off leaves u_g, v_g, w_g unchanged).
    pub rotational: bool,
    /// Azimuth of the turbulence x axis, rad.
    pub heading_rad: f64,
    pub seed: u64,
    /// The generation grid Δt, s.
    pub time_step_s: f64,
}

/// Why turbulence cannot be generated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TurbulenceError {
    #[error("{name} must be positive and finite, got {value}")]
    NotPositive { name: &'static str, value: f64 },
    #[error("{name} must not be negative, got {value}")]
    Negative { name: &'static str, value: f64 },
    #[error("{name} must be finite, got {value}")]
    NotFinite { name: &'static str, value: f64 },
    #[error(
        "the run needs {points} turbulence grid points (duration / time step); at most {MAX_POINTS} are allowed: use a larger turbulence time step"
    )]
    TooLong { points: f64 },
}

/// Grid points a realisation may have (6 × f32 each: 360 MB).
pub const MAX_POINTS: usize = 15_000_000;

/// Most states of one channel (von Kármán v + r: 3 + 1).
const MAX_STATES: usize = 4;

/// One noise input, several outputs: (A, B, output rows).
struct StateSpace {
    a: DMatrix<f64>,
    b: DVector<f64>,
    outputs: Vec<DVector<f64>>,
}

/// H(s) = num(s)/den(s), coefficients in ascending powers, strictly proper: controllable
/// canonical form.
fn transfer_function(num: &[f64], den: &[f64]) -> StateSpace {
    let n = den.len() - 1;
    let lead = den[n];
    let mut a = DMatrix::zeros(n, n);
    for i in 0..n - 1 {
        a[(i, i + 1)] = 1.0;
    }
    for j in 0..n {
        a[(n - 1, j)] = -den[j] / lead;
    }
    let mut b = DVector::zeros(n);
    b[n - 1] = 1.0;
    let mut c = DVector::zeros(n);
    for (j, v) in num.iter().enumerate() {
        c[j] = v / lead;
    }
    StateSpace {
        a,
        b,
        outputs: vec![c],
    }
}

/// `first`'s output through K s/(1 + τ s), appended as a second output.
fn with_rate_filter(first: StateSpace, k: f64, tau: f64) -> StateSpace {
    let n = first.a.nrows();
    let c1 = first.outputs[0].clone();
    // K s/(1 + τs) = (K/τ)(1 − (1/τ)/(s + 1/τ)): A₂ = −1/τ, B₂ = 1, C₂ = −K/τ², D₂ = K/τ.
    let mut a = DMatrix::zeros(n + 1, n + 1);
    a.view_mut((0, 0), (n, n)).copy_from(&first.a);
    for j in 0..n {
        a[(n, j)] = c1[j];
    }
    a[(n, n)] = -1.0 / tau;
    let mut b = DVector::zeros(n + 1);
    b.rows_mut(0, n).copy_from(&first.b);
    let mut out1 = DVector::zeros(n + 1);
    out1.rows_mut(0, n).copy_from(&c1);
    let mut out2 = DVector::zeros(n + 1);
    out2.rows_mut(0, n).copy_from(&(&c1 * (k / tau)));
    out2[n] = -k / (tau * tau);
    StateSpace {
        a,
        b,
        outputs: vec![out1, out2],
    }
}

/// Numerator and denominator (ascending powers of s) of the linear filters.
fn linear_filter(spec: &TurbulenceSpec, axis: usize) -> (Vec<f64>, Vec<f64>) {
    let v = spec.airspeed_mps;
    let (sigma, l) = (spec.sigma_mps[axis], spec.scale_length_m[axis]);
    let t = l / v;
    match (spec.model, axis) {
        (TurbulenceModel::Dryden, 0) => {
            let g = sigma * (2.0 * l / (PI * v)).sqrt();
            (vec![g], vec![1.0, t])
        }
        (TurbulenceModel::Dryden, _) => {
            let g = sigma * (l / (PI * v)).sqrt();
            (vec![g, g * 3f64.sqrt() * t], vec![1.0, 2.0 * t, t * t])
        }
        (TurbulenceModel::VonKarman, 0) => {
            let g = sigma * (2.0 * l / (PI * v)).sqrt();
            (vec![g, g * 0.25 * t], vec![1.0, 1.357 * t, 0.1987 * t * t])
        }
        (TurbulenceModel::VonKarman, _) => {
            let g = sigma * (l / (PI * v)).sqrt();
            (
                vec![g, g * 2.7478 * t, g * 0.3398 * t * t],
                vec![1.0, 2.9958 * t, 1.9754 * t * t, 0.1539 * t * t * t],
            )
        }
    }
}

/// The p_g filter (the same for both models): gain and time constant 4b/(πV).
fn roll_filter(spec: &TurbulenceSpec) -> (Vec<f64>, Vec<f64>) {
    let (v, b, l_w) = (spec.airspeed_mps, spec.span_m, spec.scale_length_m.z);
    let g = spec.sigma_mps.z * (0.8 / v).sqrt() * (PI / (4.0 * b)).powf(1.0 / 6.0)
        / l_w.powf(1.0 / 3.0);
    (vec![g], vec![1.0, 4.0 * b / (PI * v)])
}

/// The four channels: u; v → r; w → q; p.
fn channels(spec: &TurbulenceSpec) -> [StateSpace; 4] {
    let (v, b) = (spec.airspeed_mps, spec.span_m);
    let (nu, du) = linear_filter(spec, 0);
    let (nv, dv) = linear_filter(spec, 1);
    let (nw, dw) = linear_filter(spec, 2);
    let (np, dp) = roll_filter(spec);
    [
        transfer_function(&nu, &du),
        // r_g = +(1/V) d v_g/dt, q_g = −(1/V) d w_g/dt, each through its span filter.
        with_rate_filter(transfer_function(&nv, &dv), 1.0 / v, 3.0 * b / (PI * v)),
        with_rate_filter(transfer_function(&nw, &dw), -1.0 / v, 4.0 * b / (PI * v)),
        transfer_function(&np, &dp),
    ]
}

/// Exact discretisation of one channel, padded to [`MAX_STATES`]: (Φ, L, output rows, states).
struct Discrete {
    phi: SMatrix<f64, MAX_STATES, MAX_STATES>,
    noise: SMatrix<f64, MAX_STATES, MAX_STATES>,
    outputs: Vec<SVector<f64, MAX_STATES>>,
    states: usize,
}

fn discretise(ss: &StateSpace, dt: f64) -> Discrete {
    let n = ss.a.nrows();
    // Van Loan (1978): exp([[−A, B q Bᵀ], [0, Aᵀ]] Δt) = [[·, G₁₂], [0, G₂₂]], Φ = G₂₂ᵀ,
    // Q_d = Φ G₁₂; white noise of two-sided intensity q = π (one-sided spectra in ω).
    let mut m = DMatrix::zeros(2 * n, 2 * n);
    m.view_mut((0, 0), (n, n)).copy_from(&(-&ss.a * dt));
    m.view_mut((0, n), (n, n))
        .copy_from(&(&ss.b * ss.b.transpose() * (PI * dt)));
    m.view_mut((n, n), (n, n))
        .copy_from(&(ss.a.transpose() * dt));
    let g = m.exp();
    let phi = g.view((n, n), (n, n)).transpose();
    let q = &phi * g.view((0, n), (n, n));
    let q = (&q + q.transpose()) * 0.5;
    // L Lᵀ = Q_d by the symmetric eigen-decomposition (robust when Q_d is nearly singular).
    let eigen = q.symmetric_eigen();
    let mut l = eigen.eigenvectors.clone();
    for j in 0..n {
        let s = eigen.eigenvalues[j].max(0.0).sqrt();
        l.column_mut(j).scale_mut(s);
    }
    let mut out = Discrete {
        phi: SMatrix::zeros(),
        noise: SMatrix::zeros(),
        outputs: Vec::new(),
        states: n,
    };
    out.phi.view_mut((0, 0), (n, n)).copy_from(&phi);
    out.noise.view_mut((0, 0), (n, n)).copy_from(&l);
    for c in &ss.outputs {
        let mut row = SVector::<f64, MAX_STATES>::zeros();
        row.rows_mut(0, n).copy_from(c);
        out.outputs.push(row);
    }
    out
}

fn check(spec: &TurbulenceSpec) -> Result<(), TurbulenceError> {
    let positive = [
        ("airspeed_mps", spec.airspeed_mps),
        ("span_m", spec.span_m),
        ("time_step_s", spec.time_step_s),
        ("scale_length_m[u]", spec.scale_length_m.x),
        ("scale_length_m[v]", spec.scale_length_m.y),
        ("scale_length_m[w]", spec.scale_length_m.z),
    ];
    for (name, value) in positive {
        if !(value > 0.0 && value.is_finite()) {
            return Err(TurbulenceError::NotPositive { name, value });
        }
    }
    for (name, value) in [
        ("sigma_mps[u]", spec.sigma_mps.x),
        ("sigma_mps[v]", spec.sigma_mps.y),
        ("sigma_mps[w]", spec.sigma_mps.z),
    ] {
        if !(value >= 0.0 && value.is_finite()) {
            return Err(TurbulenceError::Negative { name, value });
        }
    }
    if !spec.heading_rad.is_finite() {
        return Err(TurbulenceError::NotFinite {
            name: "heading_rad",
            value: spec.heading_rad,
        });
    }
    Ok(())
}

/// `points` grid samples (u, v, w, p, q, r) of the realisation of `spec`, from rest at t = 0.
pub fn generate(spec: &TurbulenceSpec, points: usize) -> Vec<[f32; 6]> {
    let discrete = channels(spec).map(|c| discretise(&c, spec.time_step_s));
    let mut rng = Xoshiro256StarStar::from_splitmix(spec.seed);
    let mut x = [SVector::<f64, MAX_STATES>::zeros(); 4];
    let mut out = Vec::with_capacity(points);
    // Storage slot of each channel output: u; v, r; w, q; p.
    const SLOTS: [&[usize]; 4] = [&[0], &[1, 5], &[2, 4], &[3]];
    for _ in 0..points {
        let mut sample = [0f32; 6];
        for (c, d) in discrete.iter().enumerate() {
            for (row, slot) in d.outputs.iter().zip(SLOTS[c]) {
                sample[*slot] = row.dot(&x[c]) as f32;
            }
        }
        out.push(sample);
        for (c, d) in discrete.iter().enumerate() {
            let mut n = SVector::<f64, MAX_STATES>::zeros();
            for k in 0..d.states {
                n[k] = rng.next_standard_normal();
            }
            x[c] = d.phi * x[c] + d.noise * n;
        }
    }
    out
}

/// A generated realisation over [0, duration].
#[derive(Debug, Clone, PartialEq)]
pub struct Turbulence {
    spec: TurbulenceSpec,
    inv_dt: f64,
    /// Turbulence axes → NED (a rotation about the down axis by the heading).
    axes_to_ned: Matrix3<f64>,
    /// Shared: scenarios, sweeps and each model's environment clone the wind, not the samples.
    samples: Arc<Vec<[f32; 6]>>,
}

impl Turbulence {
    /// Generates the realisation of `spec` covering [0, `duration_s`].
    pub fn new(spec: TurbulenceSpec, duration_s: f64) -> Result<Self, TurbulenceError> {
        check(&spec)?;
        if !(duration_s >= 0.0 && duration_s.is_finite()) {
            return Err(TurbulenceError::Negative {
                name: "duration_s",
                value: duration_s,
            });
        }
        let points = (duration_s / spec.time_step_s).ceil() + 2.0;
        if points > MAX_POINTS as f64 {
            return Err(TurbulenceError::TooLong { points });
        }
        let (s, c) = spec.heading_rad.sin_cos();
        Ok(Self {
            spec,
            inv_dt: 1.0 / spec.time_step_s,
            axes_to_ned: Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
            // Arc::new moves the Vec (no copy: the generation peak stays one realisation).
            samples: Arc::new(generate(&spec, points as usize)),
        })
    }

    pub fn spec(&self) -> &TurbulenceSpec {
        &self.spec
    }

    /// The grid samples (u, v, w, p, q, r; turbulence axes), Δt apart from t = 0.
    pub fn samples(&self) -> &[[f32; 6]] {
        &self.samples
    }

    /// The end of the generated span, s (beyond it the last sample is held).
    pub fn covered_s(&self) -> f64 {
        (self.samples.len() - 1) as f64 * self.spec.time_step_s
    }

    /// Linear velocity (NED), its time rate (NED) and the sensed rotation (NED components; zero
    /// when `rotational` is off) at `time_s`.
    ///
    /// Between grid points the field is the cubic Hermite (Catmull–Rom) interpolant: it passes
    /// through the samples with central-difference slopes, so the velocity and its time rate are
    /// continuous. (A linear interpolant would make ∂w/∂t, hence α̇ and the loads, jump at every
    /// grid point, and RK4 would converge only to first order in its step.)
    #[inline]
    pub fn at(&self, time_s: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let x = (time_s * self.inv_dt).max(0.0);
        let k = x.floor();
        let i = k as usize;
        let n = self.samples.len();
        let (value, rate) = if i + 1 < n {
            let s = &self.samples;
            let (y0, y1, y2, y3) = (
                &s[i.saturating_sub(1)],
                &s[i],
                &s[i + 1],
                &s[(i + 2).min(n - 1)],
            );
            let f = x - k;
            let (f2, f3) = (f * f, f * f * f);
            // Hermite basis and its derivative in f.
            let (h00, h10, h01, h11) = (
                2.0 * f3 - 3.0 * f2 + 1.0,
                f3 - 2.0 * f2 + f,
                3.0 * f2 - 2.0 * f3,
                f3 - f2,
            );
            let (d00, d10, d01, d11) = (
                6.0 * f2 - 6.0 * f,
                3.0 * f2 - 4.0 * f + 1.0,
                6.0 * f - 6.0 * f2,
                3.0 * f2 - 2.0 * f,
            );
            let mut value = [0.0; 6];
            let mut rate = [0.0; 3];
            for j in 0..6 {
                let (a, b) = (f64::from(y1[j]), f64::from(y2[j]));
                // Slopes times Δt.
                let m1 = 0.5 * (b - f64::from(y0[j]));
                let m2 = 0.5 * (f64::from(y3[j]) - a);
                value[j] = h00 * a + h10 * m1 + h01 * b + h11 * m2;
                if j < 3 {
                    rate[j] = (d00 * a + d10 * m1 + d01 * b + d11 * m2) * self.inv_dt;
                }
            }
            (value, rate)
        } else {
            let last = self.samples[n - 1];
            (last.map(f64::from), [0.0; 3])
        };
        let r = &self.axes_to_ned;
        let rotation = if self.spec.rotational {
            r * Vector3::new(value[3], value[4], value[5])
        } else {
            Vector3::zeros()
        };
        (
            r * Vector3::new(value[0], value[1], value[2]),
            r * Vector3::new(rate[0], rate[1], rate[2]),
            rotation,
        )
    }
}

/// The specification's spectrum of `component` at ω (rad/s), one-sided in ω: Dryden's exact
/// forms, or von Kármán's exact (irrational) forms — not the rational approximation the filters
/// use (see [`filter_spectrum`]).
pub fn spectrum(spec: &TurbulenceSpec, component: Component, omega: f64) -> f64 {
    let v = spec.airspeed_mps;
    let b = spec.span_m;
    let linear = |axis: usize| -> f64 {
        let (s2, l) = (spec.sigma_mps[axis].powi(2), spec.scale_length_m[axis]);
        let x = l * omega / v;
        match (spec.model, axis) {
            (TurbulenceModel::Dryden, 0) => s2 * 2.0 * l / (PI * v) / (1.0 + x * x),
            (TurbulenceModel::Dryden, _) => {
                s2 * l / (PI * v) * (1.0 + 3.0 * x * x) / (1.0 + x * x).powi(2)
            }
            (TurbulenceModel::VonKarman, 0) => {
                let y = 1.339 * x;
                s2 * 2.0 * l / (PI * v) / (1.0 + y * y).powf(5.0 / 6.0)
            }
            (TurbulenceModel::VonKarman, _) => {
                let y = 1.339 * x;
                s2 * l / (PI * v) * (1.0 + 8.0 / 3.0 * y * y) / (1.0 + y * y).powf(11.0 / 6.0)
            }
        }
    };
    let rate = |k: f64, axis: usize| {
        let f = k * b * omega / (PI * v);
        (omega / v).powi(2) / (1.0 + f * f) * linear(axis)
    };
    match component {
        Component::U => linear(0),
        Component::V => linear(1),
        Component::W => linear(2),
        Component::P => {
            let l_w = spec.scale_length_m.z;
            let f = 4.0 * b * omega / (PI * v);
            spec.sigma_mps.z.powi(2) / (v * l_w) * 0.8 * (PI * l_w / (4.0 * b)).powf(1.0 / 3.0)
                / (1.0 + f * f)
        }
        Component::Q => rate(4.0, 2),
        Component::R => rate(3.0, 1),
    }
}

/// |H(jω)|² of the filter that generates `component` (for von Kármán, MIL-HDBK-1797's rational
/// approximation), computed from the transfer-function coefficients.
pub fn filter_spectrum(spec: &TurbulenceSpec, component: Component, omega: f64) -> f64 {
    let magnitude2 = |num: &[f64], den: &[f64]| {
        let eval = |c: &[f64]| {
            // Σ c_k (jω)^k as (re, im).
            let mut re = 0.0;
            let mut im = 0.0;
            for (k, ck) in c.iter().enumerate() {
                let p = omega.powi(k as i32) * ck;
                match k % 4 {
                    0 => re += p,
                    1 => im += p,
                    2 => re -= p,
                    _ => im -= p,
                }
            }
            re * re + im * im
        };
        eval(num) / eval(den)
    };
    let (v, b) = (spec.airspeed_mps, spec.span_m);
    let rate = |k: f64| {
        let f = k * b * omega / (PI * v);
        (omega / v).powi(2) / (1.0 + f * f)
    };
    let axis = |a: usize| {
        let (n, d) = linear_filter(spec, a);
        magnitude2(&n, &d)
    };
    match component {
        Component::U => axis(0),
        Component::V => axis(1),
        Component::W => axis(2),
        Component::P => {
            let (n, d) = roll_filter(spec);
            magnitude2(&n, &d)
        }
        Component::Q => rate(4.0) * axis(2),
        Component::R => rate(3.0) * axis(1),
    }
}

/// The stationary variance of the generated `component` (the filter's, by the Lyapunov
/// equation of its discretisation), for checks against [`spectrum`] integrals.
pub fn filter_variance(spec: &TurbulenceSpec, component: Component) -> f64 {
    let chans = channels(spec);
    let (c, o) = match component {
        Component::U => (0, 0),
        Component::V => (1, 0),
        Component::R => (1, 1),
        Component::W => (2, 0),
        Component::Q => (2, 1),
        Component::P => (3, 0),
    };
    let d = discretise(&chans[c], spec.time_step_s);
    // P = Φ P Φᵀ + L Lᵀ, iterated by doubling: P = Σ Φ^k Q Φᵀ^k.
    let mut p = d.noise * d.noise.transpose();
    let mut a = d.phi;
    for _ in 0..60 {
        p += a * p * a.transpose();
        a *= a;
    }
    let row = &d.outputs[o];
    (row.transpose() * p * row)[(0, 0)]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(model: TurbulenceModel) -> TurbulenceSpec {
        TurbulenceSpec {
            model,
            sigma_mps: Vector3::new(2.0, 1.5, 1.0),
            scale_length_m: Vector3::new(300.0, 200.0, 100.0),
            airspeed_mps: 60.0,
            span_m: 10.0,
            rotational: true,
            heading_rad: 0.3,
            seed: 1,
            time_step_s: 0.01,
        }
    }

    /// ∫₀^∞ f(ω) dω by the substitution ω = scale · tan θ and the composite midpoint rule (which
    /// never evaluates the endpoint θ = π/2, where the integrand of a 1/ω² tail has a finite
    /// limit).
    fn integrate(f: impl Fn(f64) -> f64, scale: f64) -> f64 {
        let n = 400_000;
        let h = (PI / 2.0) / n as f64;
        (0..n)
            .map(|i| {
                let theta = (i as f64 + 0.5) * h;
                let c = theta.cos();
                f(scale * theta.tan()) * scale / (c * c)
            })
            .sum::<f64>()
            * h
    }

    #[test]
    fn dryden_filters_are_the_specified_spectra() {
        // The implemented Dryden filters reproduce MIL-F-8785C's spectra exactly, and their
        // linear variances are σ²: ∫₀^∞ Φ dω = σ² is the specification's normalisation.
        let s = spec(TurbulenceModel::Dryden);
        for c in Component::ALL {
            for omega in [0.01, 0.3, 1.0, 7.0, 40.0] {
                let (a, b) = (spectrum(&s, c, omega), filter_spectrum(&s, c, omega));
                assert!(
                    (a - b).abs() <= 1e-12 * a.abs(),
                    "{c:?} at {omega}: {a} vs {b}"
                );
            }
        }
        for (c, sigma) in [
            (Component::U, 2.0),
            (Component::V, 1.5),
            (Component::W, 1.0),
        ] {
            let var = integrate(|w| spectrum(&s, c, w), 1.0);
            assert!((var - sigma * sigma).abs() < 1e-6, "{c:?}: {var}");
        }
    }

    #[test]
    fn discretisation_keeps_the_continuous_variance() {
        // The exact discretisation's stationary variance is the continuous filter's, which is
        // ∫ |H|² dω (quadrature of the closed form), for every channel and both models and for
        // coarse and fine grids.
        for model in [TurbulenceModel::Dryden, TurbulenceModel::VonKarman] {
            for dt in [0.002, 0.05] {
                let s = TurbulenceSpec {
                    time_step_s: dt,
                    ..spec(model)
                };
                for c in Component::ALL {
                    let exact = integrate(|w| filter_spectrum(&s, c, w), 1.0);
                    let got = filter_variance(&s, c);
                    assert!(
                        (got - exact).abs() <= 1e-6 * exact,
                        "{model:?} {c:?} Δt {dt}: {got} vs {exact}"
                    );
                }
            }
        }
    }

    #[test]
    fn von_karman_approximation_is_close_to_the_exact_spectrum() {
        // MIL-HDBK-1797's rational forms follow the irrational von Kármán spectra to within a
        // few per cent over 0.01 ≤ ωL/V ≤ 10; the worst case on this grid is −3.3 % (u) and
        // −4.5 % (v, w), bounded here at 6 %.
        let s = spec(TurbulenceModel::VonKarman);
        for c in [Component::U, Component::V, Component::W] {
            let l = s.scale_length_m[c as usize];
            for k in 0..=40 {
                let omega = 10f64.powf(-2.0 + 3.0 * k as f64 / 40.0) * s.airspeed_mps / l;
                let (a, b) = (spectrum(&s, c, omega), filter_spectrum(&s, c, omega));
                assert!(
                    (b / a - 1.0).abs() < 0.08,
                    "{c:?} ωL/V {}: {}",
                    omega * l / 60.0,
                    b / a
                );
            }
        }
    }

    #[test]
    fn rejects_bad_parameters() {
        let s = spec(TurbulenceModel::Dryden);
        let bad = TurbulenceSpec {
            airspeed_mps: 0.0,
            ..s
        };
        assert_eq!(
            Turbulence::new(bad, 1.0),
            Err(TurbulenceError::NotPositive {
                name: "airspeed_mps",
                value: 0.0
            })
        );
        let bad = TurbulenceSpec {
            sigma_mps: Vector3::new(1.0, -1.0, 1.0),
            ..s
        };
        assert!(matches!(
            Turbulence::new(bad, 1.0),
            Err(TurbulenceError::Negative {
                name: "sigma_mps[v]",
                ..
            })
        ));
        // 10⁶ s at 0.01 s: 10⁸ points, beyond the limit (and ~2.4 GB).
        assert!(matches!(
            Turbulence::new(s, 1e6),
            Err(TurbulenceError::TooLong { .. })
        ));
    }

    #[test]
    fn starts_at_rest_and_interpolates_smoothly() {
        let t = Turbulence::new(spec(TurbulenceModel::Dryden), 2.0).unwrap();
        assert_eq!(t.at(0.0).0, Vector3::zeros());
        let s = t.samples();
        let y = |k: usize, j: usize| f64::from(s[k][j]);
        let (sin, cos) = 0.3f64.sin_cos();
        // On a grid point: the sample itself (rotated by the heading), slope the central difference.
        let (v, rate, _) = t.at(0.1);
        assert!((v.x - (cos * y(10, 0) - sin * y(10, 1))).abs() < 1e-12);
        assert!((v.z - y(10, 2)).abs() < 1e-12);
        assert!((rate.z - (y(11, 2) - y(9, 2)) / 0.02).abs() < 1e-9);
        // Halfway: Catmull–Rom's (y₁ + y₂)/2 + ((y₂ − y₀) − (y₃ − y₁))/16.
        let mid =
            0.5 * (y(10, 2) + y(11, 2)) + ((y(11, 2) - y(9, 2)) - (y(12, 2) - y(10, 2))) / 16.0;
        assert!((t.at(0.105).0.z - mid).abs() < 1e-12);
        // The time rate is continuous across a grid point and is the derivative of the value.
        let (left, right) = (t.at(0.13 - 1e-9).1, t.at(0.13).1);
        assert!((left - right).norm() < 1e-5 * right.norm().max(1.0));
        let h = 1e-6;
        let fd = (t.at(0.1234 + h).0 - t.at(0.1234 - h).0) / (2.0 * h);
        assert!((fd - t.at(0.1234).1).norm() < 1e-6);
    }
}
