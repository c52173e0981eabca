//! The compiled block diagram against closed forms: step and sinusoidal (frequency) responses
//! of the dynamic blocks, the static blocks, and the load-time checks (algebraic loops, direct
//! derivative dependence).
//!
//! Each block reads the body yaw rate r (the input u(t)); its state is integrated here by RK4
//! with h = 1 ms, whose error (O(h⁴) on these smooth responses) is far below the tolerances.

use nalgebra::Vector3;
use windaxis_core::airdata::AirData;
use windaxis_core::feedback::{
    Block, BlockDiagram, BlockKind, Controller, ControllerOutput, DiagramError, Input, Signal,
    SignalSource,
};
use windaxis_core::record::Record;
use windaxis_core::vehicle::FlightCondition;

/// The diagram evaluated with r = `u` and states `states`.
fn evaluate(d: &BlockDiagram, u: f64, states: &[f64]) -> ControllerOutput {
    let record = Record::<()>::default();
    let air = AirData::default();
    let flight = FlightCondition {
        time_s: 0.0,
        air: &air,
        navigation: &record.navigation,
        omega_air_body_rps: Vector3::new(0.0, 0.0, u),
        alpha_dot_rps: 0.0,
        beta_dot_rps: 0.0,
        omega_wind_body_rps: Vector3::zeros(),
        extra_states: &[],
    };
    let source = SignalSource {
        flight: &flight,
        load_factor_body: Vector3::zeros(),
    };
    let mut out = ControllerOutput::default();
    Controller::<()>::evaluate(d, &source, &(), states, &mut (), &mut out).unwrap();
    out
}

/// Simulates one single-block diagram with input u(t) from rest; returns (t, y) samples.
fn simulate(kind: BlockKind, u: impl Fn(f64) -> f64, t_end: f64) -> Vec<(f64, f64)> {
    let d = BlockDiagram::compile(&[Block {
        kind,
        inputs: vec![(Input::Signal(Signal::R), 1.0)],
        channel: Some(2),
    }])
    .unwrap();
    let n = d.state_count();
    let h = 1e-3;
    let mut x = vec![0.0; n];
    let mut out = Vec::new();
    let steps = (t_end / h).round() as usize;
    let deriv = |t: f64, x: &[f64]| evaluate(&d, u(t), x).state_derivatives[..n].to_vec();
    for i in 0..=steps {
        let t = i as f64 * h;
        out.push((t, evaluate(&d, u(t), &x).channels[2]));
        let k1 = deriv(t, &x);
        let x2: Vec<f64> = x.iter().zip(&k1).map(|(a, k)| a + 0.5 * h * k).collect();
        let k2 = deriv(t + 0.5 * h, &x2);
        let x3: Vec<f64> = x.iter().zip(&k2).map(|(a, k)| a + 0.5 * h * k).collect();
        let k3 = deriv(t + 0.5 * h, &x3);
        let x4: Vec<f64> = x.iter().zip(&k3).map(|(a, k)| a + h * k).collect();
        let k4 = deriv(t + h, &x4);
        for j in 0..n {
            x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
    }
    out
}

fn max_error(samples: &[(f64, f64)], from_s: f64, exact: impl Fn(f64) -> f64) -> f64 {
    samples
        .iter()
        .filter(|(t, _)| *t >= from_s)
        .map(|(t, y)| (y - exact(*t)).abs())
        .fold(0.0, f64::max)
}

const TAU: f64 = 0.4;

#[test]
fn lag_step_and_frequency_response_match_closed_form() {
    let lag = BlockKind::Lag {
        gain: 2.5,
        time_constant_s: TAU,
    };
    // Step: y = k (1 − e^{−t/τ}).
    let step = simulate(lag, |_| 1.0, 3.0);
    let e = max_error(&step, 0.0, |t| 2.5 * (1.0 - (-t / TAU).exp()));
    assert!(e < 1e-9, "lag step error {e}");
    // Sine u = sin ωt: steady state |G| sin(ωt + ∠G), G = k/(1 + iωτ): |G| = k/√(1+(ωτ)²),
    // ∠G = −atan(ωτ); the transient decays as e^{−t/τ} (e^{−25} by t = 10 s).
    let w = 3.0;
    let sine = simulate(lag, |t| (w * t).sin(), 14.0);
    let gain = 2.5 / (1.0 + (w * TAU).powi(2)).sqrt();
    let phase = -(w * TAU).atan();
    let e = max_error(&sine, 10.0, |t| gain * (w * t + phase).sin());
    assert!(e < 1e-8, "lag frequency-response error {e}");
}

#[test]
fn washout_step_and_frequency_response_match_closed_form() {
    let washout = BlockKind::Washout {
        time_constant_s: TAU,
    };
    // Step: y = e^{−t/τ}.
    let step = simulate(washout, |_| 1.0, 3.0);
    let e = max_error(&step, 0.0, |t| (-t / TAU).exp());
    assert!(e < 1e-9, "washout step error {e}");
    // G = iωτ/(1 + iωτ): |G| = ωτ/√(1+(ωτ)²), ∠G = π/2 − atan(ωτ).
    for w in [0.5, 2.5, 10.0] {
        let sine = simulate(washout, |t| (w * t).sin(), 14.0);
        let gain = w * TAU / (1.0 + (w * TAU).powi(2)).sqrt();
        let phase = std::f64::consts::FRAC_PI_2 - (w * TAU).atan();
        let e = max_error(&sine, 10.0, |t| gain * (w * t + phase).sin());
        assert!(e < 1e-8, "washout frequency response at ω = {w}: error {e}");
    }
}

#[test]
fn integrator_and_rate_limit_match_closed_form() {
    // k/s of a step: y = k t.
    let ramp = simulate(BlockKind::Integrator { gain: -0.7 }, |_| 1.0, 2.0);
    assert!(max_error(&ramp, 0.0, |t| -0.7 * t) < 1e-12);
    // Rate limit R = 0.5/s of a unit step: y = R t while (1 − y)/τ > R, i.e. until
    // y = 1 − Rτ; then the first-order approach 1 − Rτ e^{−(t − t₁)/τ}.
    let (r, tau) = (0.5, 0.01);
    let limited = simulate(
        BlockKind::RateLimit {
            rate_max_per_s: r,
            time_constant_s: tau,
        },
        |_| 1.0,
        3.0,
    );
    let t1 = (1.0 - r * tau) / r;
    let exact = |t: f64| {
        if t <= t1 {
            r * t
        } else {
            1.0 - r * tau * (-(t - t1) / tau).exp()
        }
    };
    // The switch between the two regimes falls inside an RK4 step: a local error of the order
    // of the step's share of the kink, not the smooth-solution error.
    let e = max_error(&limited, 0.0, exact);
    assert!(e < 1e-5, "rate-limit error {e}");
}

#[test]
fn static_blocks_chain_in_any_order() {
    // Blocks listed downstream-first: saturation(sum(2·r, −gain(r))) with r = 3 → clamp(3, ±1.5).
    let d = BlockDiagram::compile(&[
        Block {
            kind: BlockKind::Saturation {
                min: -1.5,
                max: 1.5,
            },
            inputs: vec![(Input::Block(1), 1.0)],
            channel: Some(0),
        },
        Block {
            kind: BlockKind::Sum,
            inputs: vec![(Input::Signal(Signal::R), 2.0), (Input::Block(2), -1.0)],
            channel: None,
        },
        Block {
            kind: BlockKind::Gain { gain: 1.0 },
            inputs: vec![(Input::Signal(Signal::R), 1.0)],
            channel: None,
        },
    ])
    .unwrap();
    let out = evaluate(&d, 3.0, &[]);
    assert_eq!(out.values[..3], [1.5, 3.0, 3.0]);
    assert_eq!(out.channels[0], 1.5);
    let out = evaluate(&d, -0.5, &[]);
    assert_eq!(out.channels[0], -0.5);
}

#[test]
fn loops_need_a_strictly_proper_block() {
    let feedback_loop = |kind: BlockKind| {
        BlockDiagram::compile(&[
            Block {
                kind: BlockKind::Sum,
                inputs: vec![(Input::Signal(Signal::R), 1.0), (Input::Block(1), -1.0)],
                channel: Some(2),
            },
            Block {
                kind,
                inputs: vec![(Input::Block(0), 1.0)],
                channel: None,
            },
        ])
    };
    for kind in [
        BlockKind::Gain { gain: 0.5 },
        BlockKind::Washout {
            time_constant_s: 1.0,
        },
    ] {
        assert_eq!(
            feedback_loop(kind),
            Err(DiagramError::AlgebraicLoop { blocks: vec![0, 1] }),
            "{kind:?}"
        );
    }
    // Through a lag the loop is a dynamic system: u = r − x, ẋ = (u − x)/τ.
    let d = feedback_loop(BlockKind::Lag {
        gain: 1.0,
        time_constant_s: 1.0,
    })
    .unwrap();
    let out = evaluate(&d, 1.0, &[0.25]);
    assert_eq!(out.channels[2], 0.75);
    assert_eq!(out.state_derivatives[0], 0.5);
    // A block reading itself.
    assert!(matches!(
        BlockDiagram::compile(&[Block {
            kind: BlockKind::Gain { gain: 1.0 },
            inputs: vec![(Input::Block(0), 1.0)],
            channel: None,
        }]),
        Err(DiagramError::AlgebraicLoop { .. })
    ));
}

#[test]
fn derivative_dependence_is_tracked_through_feedthrough_only() {
    let d = BlockDiagram::compile(&[
        Block {
            kind: BlockKind::Washout {
                time_constant_s: 2.0,
            },
            inputs: vec![(Input::Signal(Signal::RMinusRW), 1.0)],
            channel: Some(2),
        },
        Block {
            kind: BlockKind::Lag {
                gain: 1.0,
                time_constant_s: 0.1,
            },
            inputs: vec![(Input::Signal(Signal::BetaDot), 1.0)],
            channel: Some(1),
        },
        Block {
            kind: BlockKind::Gain { gain: 1.0 },
            inputs: vec![(Input::Signal(Signal::R), 1.0)],
            channel: Some(0),
        },
    ])
    .unwrap();
    assert!(
        d.direct_derivative_dependence(2),
        "washout passes r − r_w through"
    );
    assert!(!d.direct_derivative_dependence(1), "a lag breaks the loop");
    assert!(
        !d.direct_derivative_dependence(0),
        "r does not depend on the derivatives"
    );
    assert_eq!(d.channels(), [2, 1, 0]);
}
