//! Modes of the shipped aircraft: the linear model against nonlinear simulations (Dutch-roll
//! period and damping from a rudder doublet, roll time constant from an aileron pulse), mode
//! identification, and physics.md §5's stated Navion approximation errors.

use std::ops::ControlFlow;
use std::path::PathBuf;

use nalgebra::{DMatrix, DVector};

use windaxis_aero::aircraft::Aircraft;
use windaxis_aero::model::{Controls, DerivativeModel};
use windaxis_analysis::approximations::{Approximations, approximations};
use windaxis_analysis::fit;
use windaxis_analysis::linearize::{LinearModel, linearize};
use windaxis_analysis::modes::{Mode, ModeKind, find, modes};
use windaxis_analysis::trim::{TrimPoint, TrimTarget, Turn, trim};
use windaxis_core::atmosphere::UsStandard1976;
use windaxis_core::earth::FlatEarth;
use windaxis_core::integrate::{FixedStep, run_fixed_step};
use windaxis_core::vehicle::{AircraftDynamics, Environment, ScheduleFn};
use windaxis_core::wind::WindField;
use windaxis_scenario::scenario::ModelSet;

struct Case {
    aircraft: Aircraft<DerivativeModel>,
    environment: Environment<FlatEarth, UsStandard1976>,
    trim: TrimPoint,
    linear: LinearModel,
    modes: Vec<Mode>,
    approx: Approximations,
}

fn case(file: &str, model: ModelSet) -> Case {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/aircraft")
        .join(file);
    let mut spec = windaxis_scenario::load_aircraft(&path).unwrap();
    let (data, _) = windaxis_scenario::run::model_data(&spec.aero, model, &[]);
    spec.aero = data;
    let reference = spec.reference_condition.clone().unwrap();
    let aircraft = spec.build().unwrap();
    let environment = Environment {
        earth: FlatEarth::default(),
        atmosphere: UsStandard1976,
        wind: WindField::Calm,
    };
    let target = TrimTarget {
        airspeed_mps: reference.airspeed_mps,
        altitude_m: reference.altitude_m,
        flight_path_rad: 0.0,
        heading_rad: 0.0,
        turn: Turn::Straight,
    };
    let trim = trim(&aircraft, &environment, &target).unwrap();
    let linear = linearize(&aircraft, &environment, &trim).unwrap();
    let modes = modes(&linear);
    let approx = approximations(&aircraft, &environment, &trim).unwrap();
    Case {
        aircraft,
        environment,
        trim,
        linear,
        modes,
        approx,
    }
}

/// Flies `case` from its trim with `input(t)` added to the trim controls (RK4, h = 0.005 s)
/// and returns (t, β, p) samples from `from_s` to `to_s`.
fn fly(
    c: &Case,
    input: fn(f64) -> (f64, f64),
    breakpoints: Vec<f64>,
    from_s: f64,
    to_s: f64,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let trim_controls = c.trim.controls;
    let schedule = ScheduleFn {
        function: move |t: f64| {
            let (aileron, rudder) = input(t);
            Controls {
                aileron_rad: trim_controls.aileron_rad + aileron,
                rudder_rad: trim_controls.rudder_rad + rudder,
                ..trim_controls
            }
        },
        breakpoints_s: breakpoints,
    };
    let dynamics = AircraftDynamics::new(c.environment.clone(), c.aircraft.clone(), schedule);
    let grid = FixedStep::new(0.0, 0.005, to_s).unwrap();
    let (mut t, mut beta, mut p) = (Vec::new(), Vec::new(), Vec::new());
    run_fixed_step::<_, 13, (), _>(
        &dynamics,
        &grid,
        &c.trim.state,
        1,
        |_, time, x, record, _| {
            if time >= from_s - 1e-9 {
                t.push(time);
                beta.push(record.air.beta_rad);
                p.push(x[10]);
            }
            ControlFlow::Continue(())
        },
    )
    .unwrap();
    (t, beta, p)
}

fn doublet(t: f64) -> (f64, f64) {
    // Rudder doublet, 1° for 0.5 s each way.
    let d = 1f64.to_radians();
    let r = if t < 0.5 {
        d
    } else if t < 1.0 {
        -d
    } else {
        0.0
    };
    (0.0, r)
}

fn pulse(t: f64) -> (f64, f64) {
    // Aileron pulse, 1° for 0.2 s.
    (if t < 0.2 { 1f64.to_radians() } else { 0.0 }, 0.0)
}

/// Dutch-roll period and damping from a simulated rudder doublet (nonlinear model, RK4) against
/// the eigenvalues of the linear model: within 2 % on the period, 0.01 on ζ (brief of the
/// "Linear analysis" issue).
#[test]
fn dutch_roll_from_a_rudder_doublet_matches_the_linear_model() {
    for file in ["navion.toml", "cessna172.toml"] {
        let c = case(file, ModelSet::Corrected);
        let dr = find(&c.modes, ModeKind::DutchRoll).expect("Dutch roll identified");
        let (t, beta, _) = fly(&c, doublet, vec![0.5, 1.0], 1.5, 12.0);
        let fitted = fit::damped_sinusoid(&t, &beta).unwrap();
        let period = dr.period_s.unwrap();
        println!(
            "{file}: Dutch roll period {:.4} s (fit {:.4} s), ζ {:.4} (fit {:.4}), R² {:.6}",
            period, fitted.period_s, dr.damping_ratio, fitted.damping_ratio, fitted.r_squared
        );
        assert!((fitted.period_s / period - 1.0).abs() < 0.02);
        assert!((fitted.damping_ratio - dr.damping_ratio).abs() < 0.01);
    }
}

/// Residual of y ≈ c + e^(−στ)(a cos ωτ + b sin ωτ) + d e^(λτ) (linear least squares in
/// c, a, b, d for fixed σ, ω, λ; τ = t − t₀).
fn roll_residual(t: &[f64], y: &[f64], sigma: f64, omega: f64, lambda: f64) -> f64 {
    let t0 = t[0];
    let basis = DMatrix::from_fn(t.len(), 4, |i, j| {
        let tau = t[i] - t0;
        match j {
            0 => 1.0,
            1 => (-sigma * tau).exp() * (omega * tau).cos(),
            2 => (-sigma * tau).exp() * (omega * tau).sin(),
            _ => (lambda * tau).exp(),
        }
    });
    let yv = DVector::from_column_slice(y);
    let coef = basis.clone().svd(true, true).solve(&yv, 1e-14).unwrap();
    (basis * coef - yv).norm_squared()
}

/// Roll time constant from a simulated aileron pulse (nonlinear model, RK4) against the linear
/// model's roll root, within 2 %. The pulse also excites the Dutch roll, which is in p: its σ, ω
/// are fitted first (`fit::damped_sinusoid`) on p after the roll mode has died out (t > 1.5 s,
/// e^(−8.4·1.3) ≈ 2e-5), then the roll rate λ is found (golden section) with that oscillation,
/// an offset and the exponential fitted together over the first 3 s; `fit::exponential` alone
/// on p is reported for comparison (it absorbs part of the Dutch roll: about +8 % on the Navion).
#[test]
fn roll_time_constant_from_an_aileron_pulse_matches_the_linear_model() {
    for file in ["navion.toml", "cessna172.toml"] {
        let c = case(file, ModelSet::Corrected);
        let roll = find(&c.modes, ModeKind::Roll).expect("roll identified");
        let tau = roll.time_constant_s;
        let (t, _, p) = fly(&c, pulse, vec![0.2], 0.2, 10.0);
        let late = t.iter().position(|&x| x >= 1.5).unwrap();
        let dr = fit::damped_sinusoid(&t[late..], &p[late..]).unwrap();
        let early = t.iter().position(|&x| x >= 3.0).unwrap();
        let (tw, pw) = (&t[..early], &p[..early]);
        let (sigma, omega) = (dr.decay_rate_per_s, dr.angular_frequency_rps);
        let f = |l: f64| roll_residual(tw, pw, sigma, omega, l);
        let (mut lo, mut hi) = (-40.0f64, -1.0f64);
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..80 {
            let x1 = hi - g * (hi - lo);
            let x2 = lo + g * (hi - lo);
            if f(x1) < f(x2) {
                hi = x2;
            } else {
                lo = x1;
            }
        }
        let fitted_tau = -2.0 / (lo + hi);
        let n_short = t.iter().position(|&x| x >= 0.2 + 3.0 * tau).unwrap();
        let simple = fit::exponential(&t[..n_short], &p[..n_short]).unwrap();
        println!(
            "{file}: roll τ {:.4} s (fit with the Dutch roll {:.4} s; plain exponential {:.4} s)",
            tau, fitted_tau, simple.time_constant_s
        );
        assert!((fitted_tau / tau - 1.0).abs() < 0.02);
    }
}

/// physics.md §5: "keep N_p2: without it the Navion's ω² is 11 % low"; the damping forms
/// "numerically worse on the Navion: 18 % vs 9 %" (consistent form vs the paper's form), both
/// relative to the exact 2ζω of the linear model.
#[test]
fn navion_literal_approximation_errors_are_those_of_physics_md() {
    let c = case("navion.toml", ModelSet::Corrected);
    let dr = find(&c.modes, ModeKind::DutchRoll).unwrap();
    let l = &c.approx.literal;
    let w2 = dr.natural_frequency_rps.powi(2);
    let two_zw = -2.0 * dr.eigenvalue.re;
    let e_w2 = 100.0 * (l.dutch_roll_omega2 / w2 - 1.0);
    let e_w2_paper = 100.0 * (l.dutch_roll_omega2_without_np2 / w2 - 1.0);
    let e_consistent = 100.0 * (l.dutch_roll_2zw_consistent / two_zw - 1.0);
    let e_paper = 100.0 * (l.dutch_roll_2zw_paper / two_zw - 1.0);
    println!(
        "Navion ω²: with N_p2 {e_w2:+.2} %, without {e_w2_paper:+.2} %; 2ζω: consistent {e_consistent:+.2} %, paper {e_paper:+.2} %"
    );
    assert!(e_w2.abs() < 2.0);
    assert!((e_w2_paper + 11.0).abs() < 2.0);
    assert!((e_consistent - 18.0).abs() < 2.0);
    assert!((e_paper - 9.0).abs() < 2.0);
    assert!(l.valid);
}

/// Identification by eigenvector content: all five classical modes on the light aircraft; the
/// 747 cruise's lateral oscillation is flagged coupled and its approximations invalid
/// (physics.md §5: "the 747 cruise breaks it").
#[test]
fn modes_are_identified_by_content() {
    for file in ["navion.toml", "cessna172.toml"] {
        for model in [ModelSet::Corrected, ModelSet::CommonPractice] {
            let c = case(file, model);
            for kind in [
                ModeKind::ShortPeriod,
                ModeKind::Phugoid,
                ModeKind::Roll,
                ModeKind::DutchRoll,
                ModeKind::Spiral,
            ] {
                assert!(
                    find(&c.modes, kind).is_some(),
                    "{file} {model:?}: no {kind:?}"
                );
            }
        }
    }
    let c = case("boeing747_cruise.toml", ModelSet::Corrected);
    assert!(find(&c.modes, ModeKind::DutchRoll).is_none());
    assert!(c.modes.iter().any(|m| m.kind == ModeKind::Coupled));
    assert!(!c.approx.literal.valid);
    // The 12 → 10 state linear model is at a trim: ẋ₀ ≈ 0.
    assert!(c.linear.xdot0.amax() < 1e-8);
    // The corrected and the common-practice legacy model differ where physics.md §4 says.
    let n = case("navion.toml", ModelSet::Corrected);
    let l = case("navion.toml", ModelSet::CommonPractice);
    let sp = |c: &Case| {
        find(&c.modes, ModeKind::ShortPeriod)
            .unwrap()
            .natural_frequency_rps
    };
    assert!(
        sp(&l) > sp(&n) * 1.05,
        "common practice puts C_mq1 on q: stiffer short period"
    );
}

/// The Navion's `legacy` set has the source's own short period (Nelson's Bryan model with C_mα̇
/// and C_mq separate): it matches the classical short-period approximation built here from the
/// source's published data, and `corrected` is the same aircraft; the `common-practice` set
/// (C_mq + C_mα̇ on q, no α̇ term) is stiffer.
///
/// Reference: R. C. Nelson, *Flight Stability and Automatic Control*, 2nd ed., App. B (Navion
/// data of Teper 1969): W = 2750 lb, S = 184 ft², c̄ = 5.7 ft, I_y = 3000 slug·ft², U₀ = 176 ft/s
/// at sea level (ρ = 0.002378 slug/ft³), C_Lα = 4.44, C_D0 = 0.05, C_mα = −0.683,
/// C_mα̇ = −4.36, C_mq = −9.96, and the classical two-state short-period approximation of the
/// Bryan model (Nelson ch. 4), λ² − (M_q + M_α̇ + Z_α/U₀) λ + (Z_α M_q/U₀ − M_α) = 0 with
/// Z_α = −q̄S(C_Lα + C_D0)/m: evaluated here, ω_n = 3.60 rad/s, ζ = 0.69 (issue 15 quotes the
/// source model's 3.61 rad/s; the common-practice set gave 3.85).
#[test]
fn navion_legacy_set_has_the_source_short_period() {
    let (w_lb, s_ft2, c_ft, iy, u0, rho) = (2750.0, 184.0, 5.7, 3000.0, 176.0, 0.002378);
    let (cla, cd0, cma, cmad, cmq) = (4.44, 0.05, -0.683, -4.36, -9.96);
    let qs = 0.5 * rho * u0 * u0 * s_ft2;
    let mass = w_lb / 32.174;
    let z_alpha = -qs * (cla + cd0) / mass;
    let m_alpha = qs * c_ft * cma / iy;
    let m_alphadot = qs * c_ft * cmad * c_ft / (2.0 * u0) / iy;
    let m_q = qs * c_ft * cmq * c_ft / (2.0 * u0) / iy;
    // (ω_n, ζ) of λ² + a λ + b.
    let root = |a: f64, b: f64| (b.sqrt(), a / (2.0 * b.sqrt()));
    let source = root(
        -(m_q + m_alphadot + z_alpha / u0),
        z_alpha * m_q / u0 - m_alpha,
    );
    // Common practice: C_mq + C_mα̇ on q, no α̇ term.
    let common = root(
        -(m_q + m_alphadot + z_alpha / u0),
        z_alpha * (m_q + m_alphadot) / u0 - m_alpha,
    );
    assert!(
        (source.0 - 3.61).abs() < 0.02,
        "the source's ω_n: {source:?}"
    );
    assert!((source.1 - 0.69).abs() < 0.01, "the source's ζ: {source:?}");
    let sp = |model: ModelSet| {
        let c = case("navion.toml", model);
        let m = find(&c.modes, ModeKind::ShortPeriod).unwrap().clone();
        (m.natural_frequency_rps, m.damping_ratio, c)
    };
    let (w_legacy, z_legacy, legacy) = sp(ModelSet::Legacy);
    let (w_corrected, z_corrected, corrected) = sp(ModelSet::Corrected);
    let (w_common, z_common, _) = sp(ModelSet::CommonPractice);
    // The full linear model against the two-state approximation: within 1 %.
    assert!(
        (w_legacy / source.0 - 1.0).abs() < 0.01,
        "legacy ω_n {w_legacy} vs the source's {}",
        source.0
    );
    assert!((z_legacy - source.1).abs() < 0.01, "legacy ζ {z_legacy}");
    assert!(
        (w_common / common.0 - 1.0).abs() < 0.01,
        "common-practice ω_n {w_common} vs {}",
        common.0
    );
    assert!(w_common > 1.05 * w_legacy && z_common < z_legacy - 0.03);
    // The values VALIDATION.md ("Model sets") quotes.
    assert_eq!(format!("{w_legacy:.3} {z_legacy:.4}"), "3.607 0.6955");
    assert_eq!(format!("{w_common:.3} {z_common:.4}"), "3.854 0.6509");
    // Legacy (exact Bryan) and corrected are the same aircraft: the same A to round-off.
    assert!((w_corrected / w_legacy - 1.0).abs() < 1e-9 && (z_corrected - z_legacy).abs() < 1e-9);
    let scale = corrected.linear.a.amax();
    assert!((corrected.linear.a - legacy.linear.a).amax() < 1e-9 * scale);
}

/// The poles of any `Dynamics` (`system_poles`: the Jacobian of all 13 rigid-body states with
/// the attitude as a quaternion, what `windaxis modes` shows for a DAVE-ML vehicle) are the
/// eigenvalues of the ten-state linearisation in Euler angles (`linearize`, the aircraft's
/// `modes`): a change of state variables at an equilibrium is a similarity. Left out: the
/// near-zero poles of the states one model carries and the other drops (north, east, the
/// quaternion's norm) or that barely move (heading, altitude), |λ| < 0.005 rad/s.
#[test]
fn the_poles_of_the_full_dynamics_are_the_modes_of_the_linearisation() {
    use windaxis_analysis::system_poles::system_poles;
    use windaxis_core::state::StateVector;
    use windaxis_core::vehicle::ConstantControls;
    for file in [
        "navion.toml",
        "boeing747_cruise.toml",
        "gtm_t2.toml",
        "cessna172.toml",
    ] {
        let c = case(file, ModelSet::Corrected);
        let dynamics = AircraftDynamics::new(
            c.environment.clone(),
            c.aircraft.clone(),
            ConstantControls(c.trim.controls),
        );
        let x0: StateVector<13> = c.trim.state;
        let v = x0.fixed_rows::<3>(3).norm();
        let scales: Vec<f64> = (0..13).map(|i| if i < 6 { v } else { 1.0 }).collect();
        let poles = system_poles(&dynamics, 0.0, &x0, &scales).unwrap();
        for m in c.modes.iter().filter(|m| m.eigenvalue.norm() >= 0.005) {
            let nearest = poles
                .iter()
                .map(|p| (p.lambda - m.eigenvalue).norm())
                .fold(f64::INFINITY, f64::min);
            // Both are central differences (steps 1e-6 relative); they agree to ~1e-10 of |λ|.
            assert!(
                nearest <= 1e-7 * m.eigenvalue.norm(),
                "{file}: {:?} {} not among the full poles (nearest {nearest:e})",
                m.kind,
                m.eigenvalue
            );
        }
    }
}
