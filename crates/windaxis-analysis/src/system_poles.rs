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
    Ok(eigenvalues(&jacobian)?
        .into_iter()
        .map(|lambda| SystemPole {
            lambda,
            dominant_state: eigenvector(&jacobian, lambda)
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.norm().total_cmp(&b.1.norm()))
                .map_or(0, |(i, _)| i),
        })
        .collect())
}

/// The eigenvalues of a square matrix, robustly: every state whose column (it feeds nobody) or
/// row (nobody feeds it) has no off-diagonal entry is split off exactly first (the matrix is
/// block triangular after a permutation, so its diagonal entry is an eigenvalue and the rest
/// are the eigenvalues of the matrix without it); what is left is balanced and goes to a
/// bounded Schur decomposition. nalgebra's unbounded one does not end on some matrices with
/// such decoupled states (positions, unused actuators, lags nothing reads).
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<C64>, PolesError> {
    let mut rest = a.clone();
    let mut out = Vec::new();
    loop {
        let n = rest.nrows();
        let decoupled = (0..n).find(|&k| {
            (0..n).all(|i| i == k || rest[(i, k)] == 0.0)
                || (0..n).all(|j| j == k || rest[(k, j)] == 0.0)
        });
        let Some(k) = decoupled else { break };
        out.push(C64::new(rest[(k, k)], 0.0));
        rest = rest.remove_row(k).remove_column(k);
    }
    if rest.nrows() > 0 {
        nalgebra::linalg::balancing::balance_parlett_reinsch(&mut rest);
        let schur = nalgebra::linalg::Schur::try_new(rest, f64::EPSILON, MAX_SCHUR_SWEEPS)
            .ok_or(PolesError::NoConvergence)?;
        out.extend(schur.complex_eigenvalues().iter());
    }
    Ok(out)
}

/// The eigenvector of `a` for its eigenvalue λ (unit norm), by inverse iteration on (A − λ̃I)
/// in complex arithmetic, λ̃ = λ(1 + 1e-10) + 1e-12(1 + i) so that the matrix is invertible.
pub fn eigenvector(a: &DMatrix<f64>, lambda: C64) -> DVector<C64> {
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
    v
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
