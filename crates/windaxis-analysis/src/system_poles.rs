//! The poles of any flown system at a state: the eigenvalues of the numerical Jacobian ∂ẋ/∂x of
//! its [`Dynamics`] (central differences, δ_j = 1e-6·max(1, |x_j|)), each with the state that
//! dominates its eigenvector. Unlike [`crate::linearize`] (the aircraft's ten rigid-body states)
//! it includes every state the integrator carries: actuators, feedback-law and control-law
//! states, on any Earth model, so the fixed step can be checked against all of them.

use nalgebra::{Complex, DMatrix, DVector};
use windaxis_core::dynamics::Dynamics;
use windaxis_core::error::ModelError;
use windaxis_core::record::Evaluation;
use windaxis_core::state::StateVector;

type C64 = Complex<f64>;

/// Why the poles could not be found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PolesError {
    #[error("the model failed at a perturbed state: {0}")]
    Model(#[from] ModelError),
    #[error("the eigenvalues of the Jacobian did not converge in {MAX_SCHUR_SWEEPS} Schur sweeps")]
    NoConvergence,
}

/// One pole: λ (1/s) and the index of the state with the largest (scaled) eigenvector
/// component.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SystemPole {
    pub lambda: C64,
    pub dominant_state: usize,
}

/// Iterations of the Schur decomposition before it is given up (nalgebra's default, none,
/// loops for ever on some matrices).
const MAX_SCHUR_SWEEPS: usize = 10_000;

/// The relative perturbation of the central differences.
const RELATIVE_STEP: f64 = 1e-6;

/// The poles of `d` at `(t_s, x)` over its first `scales.len()` states (the rest are left out:
/// unused room of the state vector), with the inputs held at their value at `t_s`. `scales`
/// gives each state's characteristic size (e.g. the airspeed for a velocity component, so that
/// δu/V is angle-like): dominance is judged in the scaled states (the eigenvalues do not depend
/// on it, the Jacobian is only transformed by a similarity).
pub fn system_poles<const N: usize, D: Dynamics<N>>(
    d: &D,
    t_s: f64,
    x: &StateVector<N>,
    scales: &[f64],
) -> Result<Vec<SystemPole>, PolesError> {
    let used = scales.len().min(N);
    let held = d.hold(t_s);
    let mut record = d.new_record();
    let mut jacobian = DMatrix::<f64>::zeros(used, used);
    for j in 0..used {
        let delta = RELATIVE_STEP * x[j].abs().max(1.0);
        let mut at = |sign: f64| {
            let mut xp = *x;
            xp[j] += sign * delta;
            d.derivatives(t_s, &xp, &held, &mut record, Evaluation::Intermediate)
        };
        let (plus, minus) = (at(1.0)?, at(-1.0)?);
        for i in 0..used {
            jacobian[(i, j)] = (plus[i] - minus[i]) / (2.0 * delta) * scales[j] / scales[i];
        }
    }
    // The Schur iteration of a non-finite matrix does not end (a difference of finite
    // derivatives can still overflow): refuse it. Column-major: entry k is row k mod `used`.
    if let Some(k) = jacobian.iter().position(|v| !v.is_finite()) {
        return Err(ModelError::NonFiniteDerivative {
            index: k % used,
            value: jacobian[k],
        }
        .into());
    }
    let (mut poles, rest, states) = deflate(jacobian);
    if !states.is_empty() {
        let mut balanced = rest.clone();
        nalgebra::linalg::balancing::balance_parlett_reinsch(&mut balanced);
        let schur = nalgebra::linalg::Schur::try_new(balanced, f64::EPSILON, MAX_SCHUR_SWEEPS)
            .ok_or(PolesError::NoConvergence)?;
        poles.extend(
            schur
                .complex_eigenvalues()
                .iter()
                .map(|&lambda| SystemPole {
                    lambda,
                    dominant_state: states[dominant_state(&rest, lambda)],
                }),
        );
    }
    Ok(poles)
}

/// Splits off, exactly, every state whose column (it feeds nobody) or row (nobody feeds it)
/// has no off-diagonal entry: the matrix is block triangular after a permutation, so its
/// diagonal entry is an eigenvalue (of that state) and the rest are the eigenvalues of the
/// matrix without it. What is left goes to the Schur decomposition, which then no longer
/// meets the decoupled states (positions, unused actuators, lags nothing reads) that keep
/// nalgebra's iteration from converging. Returns the split poles, the rest of the matrix and
/// the original index of each of its states.
fn deflate(mut a: DMatrix<f64>) -> (Vec<SystemPole>, DMatrix<f64>, Vec<usize>) {
    let mut states: Vec<usize> = (0..a.nrows()).collect();
    let mut poles = Vec::new();
    loop {
        let n = a.nrows();
        let decoupled = (0..n).find(|&k| {
            (0..n).all(|i| i == k || a[(i, k)] == 0.0) || (0..n).all(|j| j == k || a[(k, j)] == 0.0)
        });
        let Some(k) = decoupled else { break };
        poles.push(SystemPole {
            lambda: C64::new(a[(k, k)], 0.0),
            dominant_state: states[k],
        });
        a = a.remove_row(k).remove_column(k);
        states.remove(k);
    }
    (poles, a, states)
}

/// The largest component of the eigenvector of `a` for λ, by inverse iteration on (A − λ̃I),
/// λ̃ slightly shifted off λ so that the matrix is invertible.
fn dominant_state(a: &DMatrix<f64>, lambda: C64) -> usize {
    let n = a.nrows();
    let shift = lambda * (1.0 + 1e-10) + C64::new(1e-12, 1e-12);
    let m = DMatrix::<C64>::from_fn(n, n, |i, j| {
        C64::new(a[(i, j)], 0.0) - if i == j { shift } else { C64::new(0.0, 0.0) }
    });
    let lu = m.lu();
    let mut v = DVector::<C64>::from_fn(n, |i, _| C64::new(1.0 + i as f64 * 0.1, 0.0));
    for _ in 0..4 {
        let Some(y) = lu.solve(&v) else { break };
        let norm = y.norm();
        if !(norm.is_finite() && norm > 0.0) {
            break;
        }
        v = y / C64::new(norm, 0.0);
    }
    v.iter()
        .enumerate()
        .max_by(|a, b| a.1.norm().total_cmp(&b.1.norm()))
        .map_or(0, |(i, _)| i)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A damped oscillator (states 0, 1) and a first-order lag (state 2) it does not feed, plus
    /// an unused slot: ẍ + 2ζωẋ + ω²x = 0 and ẏ = −y/τ.
    struct Oscillator {
        omega: f64,
        zeta: f64,
        tau: f64,
    }

    impl Dynamics<4> for Oscillator {
        type Held = ();
        type Record = ();
        fn hold(&self, _t_s: f64) {}
        fn new_record(&self) {}
        fn derivatives(
            &self,
            _t_s: f64,
            x: &StateVector<4>,
            _held: &(),
            _record: &mut (),
            _purpose: Evaluation,
        ) -> Result<StateVector<4>, ModelError> {
            Ok(StateVector::<4>::new(
                x[1],
                -self.omega * self.omega * x[0] - 2.0 * self.zeta * self.omega * x[1],
                -x[2] / self.tau,
                0.0,
            ))
        }
    }

    /// Closed forms: λ = −ζω ± iω√(1 − ζ²) for the oscillator, −1/τ for the lag.
    #[test]
    fn the_poles_of_an_oscillator_and_a_lag() {
        let d = Oscillator {
            omega: 3.0,
            zeta: 0.2,
            tau: 0.05,
        };
        // Away from the origin: the system is linear, the Jacobian the same everywhere.
        let x = StateVector::<4>::new(0.3, -1.0, 2.0, 0.0);
        let mut poles = system_poles(&d, 0.0, &x, &[1.0; 3]).unwrap();
        assert_eq!(poles.len(), 3, "the unused slot is left out");
        poles.sort_by(|a, b| a.lambda.re.total_cmp(&b.lambda.re));
        let lag = poles[0];
        assert!((lag.lambda.re + 20.0).abs() < 1e-6, "{lag:?}");
        assert!(lag.lambda.im.abs() < 1e-9);
        assert_eq!(lag.dominant_state, 2);
        let (re, im) = (-0.2 * 3.0, 3.0 * (1.0_f64 - 0.04).sqrt());
        for p in &poles[1..] {
            assert!((p.lambda.re - re).abs() < 1e-6, "{p:?}");
            assert!((p.lambda.im.abs() - im).abs() < 1e-6, "{p:?}");
            assert!(p.dominant_state < 2, "{p:?}");
        }
    }
}
