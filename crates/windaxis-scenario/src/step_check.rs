//! The fixed RK4 step checked against the dynamics before a run (docs/scenario-format.md,
//! `[simulation]`, "Step size"): at the trim, the poles of the linearised rigid body (its modes)
//! and of the first-order actuators (−1/τ) must lie, multiplied by the step h, inside the
//! stability region of classical RK4, |1 + z + z²/2 + z³/6 + z⁴/24| ≤ 1 (on the negative real
//! axis: |λh| ≤ 2.785). Outside it the numerical solution grows where the flight decays: the run
//! is refused, naming the largest stable step. Inside it but with |λh| > 1 for the fastest pole
//! (fewer than one step per time constant: a per-step error of 2 % or more in that mode) a
//! warning is given.

use nalgebra::Complex;
use windaxis_analysis::system_poles::{PolesError, system_poles};
use windaxis_core::dynamics::Dynamics;
use windaxis_core::state::StateVector;

use crate::scenario::Feedback;

type C64 = Complex<f64>;

/// Where the RK4 stability region meets the negative real axis: the real root of
/// 1 + z + z²/2 + z³/6 + z⁴/24 = −1 (Hairer & Wanner, Solving ODEs II, §IV.2, Fig. 2.1: −2.785).
pub const RK4_REAL_AXIS_LIMIT: f64 = 2.785_293_563_405_282;

/// Above this |λh| for the fastest pole a stable run is reported as inaccurate.
pub const ACCURACY_LIMIT: f64 = 1.0;

/// |R(z)| of classical RK4: the factor by which one step multiplies the mode e^{λt}, z = λh.
pub fn rk4_amplification(z: C64) -> f64 {
    let one = C64::new(1.0, 0.0);
    (one + z * (one + z * (one / 2.0 + z * (one / 6.0 + z / 24.0)))).norm()
}

/// The largest step h for which λh' is in the RK4 stability region for every h' ≤ h, for a
/// decaying pole (Re λ < 0); `f64::INFINITY` for a pole that does not decay (a growing or
/// neutral mode grows or stays in any integrator: there is nothing to lose).
pub fn largest_stable_step(lambda: C64) -> f64 {
    let magnitude = lambda.norm();
    if lambda.re >= 0.0 || magnitude == 0.0 {
        return f64::INFINITY;
    }
    // The region's boundary is within |z| ≤ 2.83 (2√2 on the imaginary axis): scan |z| up to 3,
    // then bisect the first crossing.
    let direction = lambda / magnitude;
    let unstable = |r: f64| rk4_amplification(direction * r) > 1.0 + 1e-12;
    let steps = 3000;
    let mut lo = 0.0;
    let mut hi = None;
    for i in 1..=steps {
        let r = 3.0 * f64::from(i) / f64::from(steps);
        if unstable(r) {
            hi = Some(r);
            break;
        }
        lo = r;
    }
    let Some(mut hi) = hi else {
        return 3.0 / magnitude;
    };
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if unstable(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    lo / magnitude
}

/// The poles of a whole flown system ([`system_poles`]) at its initial state, over its first
/// `used` states, each with the name of the state that dominates it: the rigid body's by name,
/// extra state k (after the rigid body) by `extra(k)`, judged with extra state k scaled by
/// `extra_scale(k, speed)` (its size per second of flight at `speed`, m/s, for a position-like
/// state; 1 for an angle or a rate).
pub fn dominated_poles<const N: usize, D: Dynamics<N>>(
    d: &D,
    x0: &StateVector<N>,
    used: usize,
    extra: impl Fn(usize) -> String,
    extra_scale: impl Fn(usize, f64) -> f64,
) -> Result<Vec<(C64, String)>, PolesError> {
    const RIGID: [&str; 13] = [
        "position x",
        "position y",
        "position z",
        "u",
        "v",
        "w",
        "attitude q0",
        "attitude q1",
        "attitude q2",
        "attitude q3",
        "p",
        "q",
        "r",
    ];
    // Characteristic sizes: a second of flight for positions and δu/V for velocities (both
    // angle-like), half an angle for quaternion components, rad/s and extra states as they are.
    let speed = x0.fixed_rows::<3>(3).norm().max(1.0);
    let scales: Vec<f64> = (0..used)
        .map(|i| match i {
            0..=5 => speed,
            6..=9 => 0.5,
            10..=12 => 1.0,
            k => extra_scale(k - 13, speed),
        })
        .collect();
    let poles = system_poles(d, 0.0, x0, &scales)?;
    Ok(poles
        .into_iter()
        .map(|p| {
            let state = RIGID
                .get(p.dominant_state)
                .map_or_else(|| extra(p.dominant_state - RIGID.len()), |n| n.to_string());
            (p.lambda, state)
        })
        .collect())
}

/// [`dominated_poles`], each pole named `what (mostly <state>)`.
pub fn flown_system_poles<const N: usize, D: Dynamics<N>>(
    d: &D,
    x0: &StateVector<N>,
    used: usize,
    what: &str,
    extra: impl Fn(usize) -> String,
) -> Result<Vec<Pole>, PolesError> {
    Ok(dominated_poles(d, x0, used, extra, |_, _| 1.0)?
        .into_iter()
        .map(|(lambda, state)| Pole {
            name: format!("{what} (mostly {state})"),
            lambda,
        })
        .collect())
}

/// The `k`-th state of a feedback law: that of the `k`-th block with a state, in file order
/// (the order `BlockDiagram::compile` numbers them).
pub fn feedback_state_name(feedback: &Feedback, k: usize) -> String {
    feedback
        .blocks
        .iter()
        .zip(&feedback.names)
        .filter(|(b, _)| b.kind.has_state())
        .nth(k)
        .map_or_else(
            || format!("feedback state {k}"),
            |(_, name)| format!("the state of feedback block `{name}`"),
        )
}

/// A pole of the flown system: what it is, and λ (1/s).
#[derive(Debug, Clone, PartialEq)]
pub struct Pole {
    pub name: String,
    pub lambda: C64,
}

/// The verdict on a step.
#[derive(Debug, Clone, PartialEq)]
pub enum StepVerdict {
    Fine,
    /// Stable but coarse: the message says why.
    Coarse(String),
    /// Outside RK4's stability region: the message names the pole and the largest stable step.
    Unstable {
        message: String,
        largest_stable_step_s: f64,
    },
}

fn describe(p: &Pole) -> String {
    let tau = -1.0 / p.lambda.re;
    if p.lambda.im.abs() > 0.0 {
        format!(
            "{} (λ = {:.4} ± {:.4}i 1/s, time constant {:.4} s)",
            p.name,
            p.lambda.re,
            p.lambda.im.abs(),
            tau
        )
    } else {
        format!(
            "{} (λ = {:.4} 1/s, time constant {:.4} s)",
            p.name, p.lambda.re, tau
        )
    }
}

/// Checks `step_s` against `poles`.
pub fn check_step(step_s: f64, poles: &[Pole]) -> StepVerdict {
    let limiting = poles
        .iter()
        .map(|p| (p, largest_stable_step(p.lambda)))
        .min_by(|a, b| a.1.total_cmp(&b.1));
    let Some((pole, h_max)) = limiting else {
        return StepVerdict::Fine;
    };
    if step_s > h_max {
        return StepVerdict::Unstable {
            message: format!(
                "[simulation] step_s = {step_s} s is beyond the stability limit of RK4 for the {}: |λh| = {:.3} (on the real axis RK4 is stable up to {RK4_REAL_AXIS_LIMIT:.3}); the largest stable step is {h_max:.4} s, and a step below {:.4} s keeps that mode accurate",
                describe(pole),
                (pole.lambda * step_s).norm(),
                ACCURACY_LIMIT / pole.lambda.norm()
            ),
            largest_stable_step_s: h_max,
        };
    }
    let fastest = poles
        .iter()
        .filter(|p| p.lambda.re < 0.0)
        .max_by(|a, b| a.lambda.norm().total_cmp(&b.lambda.norm()));
    match fastest {
        Some(p) if (p.lambda * step_s).norm() > ACCURACY_LIMIT => StepVerdict::Coarse(format!(
            "[simulation] step_s = {step_s} s is coarse for the {}: |λh| = {:.3} > {ACCURACY_LIMIT} (stable up to {h_max:.4} s; accurate below {:.4} s)",
            describe(p),
            (p.lambda * step_s).norm(),
            ACCURACY_LIMIT / p.lambda.norm()
        )),
        _ => StepVerdict::Fine,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On the negative real axis the limit is the real root of R(z) = −1, 2.785293563…
    /// (Hairer & Wanner II, §IV.2), and on the imaginary axis 2√2 (|R(iy)|² = 1 − y⁶/72 + y⁸/576
    /// equals 1 at y² = 8), both independent closed forms of the region.
    #[test]
    fn the_limits_on_the_axes() {
        let real = largest_stable_step(C64::new(-1.0, 0.0));
        assert!((real - RK4_REAL_AXIS_LIMIT).abs() < 1e-9, "{real}");
        let z = C64::new(-RK4_REAL_AXIS_LIMIT, 0.0);
        assert!((rk4_amplification(z) - 1.0).abs() < 1e-12);
        // A pole a hair off the imaginary axis: the limit tends to 2√2 from below.
        let near_imaginary = largest_stable_step(C64::new(-1e-9, 10.0));
        assert!(
            (near_imaginary * 10.0 - 8f64.sqrt()).abs() < 1e-4,
            "{}",
            near_imaginary * 10.0
        );
        assert_eq!(largest_stable_step(C64::new(0.5, 0.0)), f64::INFINITY);
    }

    #[test]
    fn a_step_beyond_the_limit_is_refused_and_a_coarse_one_warned() {
        // An actuator with τ = 0.05 s: λ = −20 1/s, largest stable step 2.785/20 = 0.139 s.
        let poles = [Pole {
            name: "elevator actuator".into(),
            lambda: C64::new(-20.0, 0.0),
        }];
        match check_step(1.0, &poles) {
            StepVerdict::Unstable {
                largest_stable_step_s,
                message,
            } => {
                assert!((largest_stable_step_s - RK4_REAL_AXIS_LIMIT / 20.0).abs() < 1e-9);
                assert!(message.contains("elevator actuator"), "{message}");
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(check_step(0.1, &poles), StepVerdict::Coarse(_)));
        assert_eq!(check_step(0.01, &poles), StepVerdict::Fine);
    }
}
