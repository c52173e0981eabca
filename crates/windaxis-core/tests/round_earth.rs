//! Round and rotating Earth models (issue: NESC part 1, item 1) against closed forms,
//! conservation laws, finite differences and the NESC reference data.

use std::ops::ControlFlow;

use nalgebra::{Matrix3, Vector3};
use windaxis_core::atmosphere::ConstantAtmosphere;
use windaxis_core::attitude::{EulerAngles, euler_from_matrix};
use windaxis_core::dynamics::Dynamics;
use windaxis_core::earth::geodetic::Geodetic;
use windaxis_core::earth::{EarthModel, RatesRelativeTo, RoundEarth};
use windaxis_core::integrate::{FixedStep, run_fixed_step};
use windaxis_core::mass::{InertiaComponents, MassProperties};
use windaxis_core::record::Evaluation;
use windaxis_core::simple_loads::{LinearDamping, NoLoads};
use windaxis_core::state::{RigidBodyState, StateVector};
use windaxis_core::vehicle::{AircraftDynamics, ConstantControls, Environment};
use windaxis_core::wind::WindField;

const FT: f64 = 0.3048;

fn mass() -> MassProperties {
    MassProperties::new(
        10.0,
        InertiaComponents {
            ixx_kg_m2: 1.0,
            iyy_kg_m2: 2.0,
            izz_kg_m2: 2.5,
            ixz_kg_m2: 0.1,
            ..Default::default()
        },
    )
    .unwrap()
}

fn environment(earth: RoundEarth) -> Environment<RoundEarth, ConstantAtmosphere> {
    Environment {
        earth,
        atmosphere: ConstantAtmosphere::sea_level_with_density(1.225),
        wind: WindField::Calm,
    }
}

fn potential(e: &RoundEarth, r: &Vector3<f64>) -> f64 {
    // U = μ/r [1 − J2 (a/r)² P2(z/r)], P2(s) = (3s² − 1)/2 (gravitation = ∇U).
    let rn = r.norm();
    let s = r.z / rn;
    let a = e.ellipsoid.equatorial_radius_m;
    e.gravitational_parameter_m3ps2 / rn * (1.0 - e.j2 * (a / rn).powi(2) * (1.5 * s * s - 0.5))
}

#[test]
fn j2_gravitation_is_the_gradient_of_its_potential() {
    let e = RoundEarth::WGS84;
    for r in [
        Vector3::new(6.4e6, 1.0e5, 2.0e5),
        Vector3::new(3.0e6, -4.0e6, 3.9e6),
        Vector3::new(1.0, 2.0, 6.36e6),
    ] {
        let d = 1.0;
        let fd = Vector3::from_fn(|i, _| {
            let mut a = r;
            let mut b = r;
            a[i] += d;
            b[i] -= d;
            (potential(&e, &a) - potential(&e, &b)) / (2.0 * d)
        });
        let g = e.gravitation(&r);
        assert!((fd - g).norm() < 1e-7 * g.norm(), "{fd} vs {g}");
    }
}

/// NESC check case 9, SIM 04, t = 0 (lat 0, lon 0, h 0): localGravity_ft_s2 = 32.1988102141
/// (`../shared/nesc/data/Atmos_09_EastwardCannonball/Atmos_09_sim_04.csv`).
#[test]
fn gravitation_at_the_equator_matches_nesc() {
    let e = RoundEarth::WGS84;
    let r = e.ellipsoid.ecef_from_geodetic(&Geodetic::default());
    let g_ftps2 = e.gravitation(&r).norm() / FT;
    assert!((g_ftps2 - 32.198_810_214_1).abs() < 1e-9, "{g_ftps2}");
}

fn run<D: Dynamics<13, Held = ()>>(
    d: &D,
    x0: &StateVector<13>,
    h: f64,
    t: f64,
) -> Vec<StateVector<13>> {
    let grid = FixedStep::new(0.0, h, t).unwrap();
    let mut states = Vec::new();
    run_fixed_step::<_, 13, (), _>(d, &grid, x0, 1, |_, _, x, _, _| {
        states.push(*x);
        ControlFlow::Continue(())
    })
    .unwrap();
    states
}

/// A J2 field is static in inertial space and symmetric about z: orbital energy
/// ½v² − U and the z component of angular momentum are conserved (RK4 at 1 s: ~1e-12).
#[test]
fn j2_orbit_conserves_energy_and_polar_angular_momentum() {
    let e = RoundEarth::WGS84;
    let d = AircraftDynamics::new(
        environment(e),
        NoLoads { mass: mass() },
        ConstantControls(()),
    );
    let r0: Vector3<f64> = Vector3::new(6.778e6, 0.0, 0.0);
    let v_circ: f64 = (e.gravitational_parameter_m3ps2 / r0.norm()).sqrt();
    let rigid = RigidBodyState {
        position_m: r0,
        velocity_mps: Vector3::new(0.0, v_circ * 0.7, v_circ * 0.72),
        attitude: nalgebra::Quaternion::identity(),
        angular_rate_rps: Vector3::new(0.01, 0.02, 0.0),
    };
    let energy = |x: &StateVector<13>| {
        let s = RigidBodyState::from_vector(x);
        0.5 * s.velocity_mps.norm_squared() - potential(&e, &s.position_m)
    };
    let lz = |x: &StateVector<13>| {
        let s = RigidBodyState::from_vector(x);
        s.position_m.cross(&s.velocity_mps).z
    };
    let x0 = rigid.to_vector();
    let states = run(&d, &x0, 1.0, 6000.0);
    let (e0, l0) = (energy(&x0), lz(&x0));
    for x in &states {
        assert!(((energy(x) - e0) / e0).abs() < 1e-10);
        assert!(((lz(x) - l0) / l0).abs() < 1e-10);
    }
}

/// Kepler: a circular orbit about a point mass closes after T = 2π √(r³/μ).
#[test]
fn circular_orbit_closes_after_the_kepler_period() {
    let e = RoundEarth::sphere(6_371_000.0, 3.986_004_418e14, 0.0);
    let d = AircraftDynamics::new(
        environment(e),
        NoLoads { mass: mass() },
        ConstantControls(()),
    );
    let r = 7.0e6;
    let v = (e.gravitational_parameter_m3ps2 / r).sqrt();
    let period = std::f64::consts::TAU * (r.powi(3) / e.gravitational_parameter_m3ps2).sqrt();
    let x0 = RigidBodyState {
        position_m: Vector3::new(r, 0.0, 0.0),
        velocity_mps: Vector3::new(0.0, v, 0.0),
        attitude: nalgebra::Quaternion::identity(),
        angular_rate_rps: Vector3::zeros(),
    }
    .to_vector::<13>();
    // Integrate to the nearest whole step before T, then the remainder with one step.
    let h = 0.5;
    let steps = (period / h).floor();
    let mut x = *run(&d, &x0, h, steps * h).last().unwrap();
    let rest = period - steps * h;
    let (mut record, mut scratch) = (
        Dynamics::<13>::new_record(&d),
        Dynamics::<13>::new_record(&d),
    );
    x = windaxis_core::integrate::rk4_step(&d, steps * h, rest, &x, &mut record, &mut scratch)
        .unwrap();
    let closing = (RigidBodyState::from_vector(&x).position_m - Vector3::new(r, 0.0, 0.0)).norm();
    assert!(closing < 1e-3, "closing error {closing} m");
}

fn nav_at(e: &RoundEarth, t: f64, x: &StateVector<13>) -> windaxis_core::earth::Navigation {
    e.navigation(t, &RigidBodyState::from_vector(x))
}

/// Initial conditions given geodetically come back out of the navigation equations, at the
/// pole, across the date line and after the Earth has turned.
#[test]
fn geodetic_initial_state_round_trips_through_navigation() {
    let e = RoundEarth::WGS84;
    let cases = [
        (36.019_166_67, -75.674_444_44, 3052.0, 1000.0),
        (89.999_9, 179.999_9, 10_000.0, 0.0),
        (-45.0, -179.999_9, 100.0, 86_400.0),
    ];
    for (lat, lon, h, t) in cases {
        let g = Geodetic {
            latitude_rad: f64::to_radians(lat),
            longitude_rad: f64::to_radians(lon),
            altitude_m: h,
        };
        let v_ned = Vector3::new(120.0, -35.0, 4.0);
        let euler = EulerAngles {
            roll_rad: 0.3,
            pitch_rad: -0.2,
            yaw_rad: 2.5,
        };
        let rates = Vector3::new(0.1, -0.02, 0.03);
        let rigid = e.initial_state(t, &g, &v_ned, &euler, &rates, RatesRelativeTo::Earth);
        let nav = e.navigation(t, &rigid);
        assert!((nav.latitude_rad - g.latitude_rad).abs() < 1e-13, "{lat}");
        assert!((nav.longitude_rad - g.longitude_rad).abs() < 1e-12, "{lon}");
        assert!((nav.altitude_m - h).abs() < 1e-6);
        assert!((nav.velocity_ned_mps - v_ned).norm() < 1e-9);
        assert!((nav.omega_body_wrt_earth_rps - rates).norm() < 1e-15);
        let back = euler_from_matrix(&nav.body_from_ned.transpose());
        assert!((back.roll_rad - euler.roll_rad).abs() < 1e-12);
        assert!((back.pitch_rad - euler.pitch_rad).abs() < 1e-12);
        assert!((back.yaw_rad - euler.yaw_rad).abs() < 1e-12);
        // Relative to local NED: the navigation gives the same rates back relative to NED.
        let ned = e.initial_state(t, &g, &v_ned, &euler, &rates, RatesRelativeTo::Ned);
        assert!((e.navigation(t, &ned).omega_body_wrt_ned_rps - rates).norm() < 1e-15);
        // Relative to inertial space: Earth's rate added (NESC case 1's "p = −ω_E" trap).
        let inertial = e.initial_state(t, &g, &v_ned, &euler, &rates, RatesRelativeTo::Inertial);
        let nav = e.navigation(t, &inertial);
        assert!((inertial.angular_rate_rps - rates).norm() == 0.0);
        assert!(
            (nav.omega_body_wrt_earth_rps
                + nav.body_from_ned
                    * Vector3::new(
                        e.rotation_rate_rps * g.latitude_rad.cos(),
                        0.0,
                        -e.rotation_rate_rps * g.latitude_rad.sin()
                    )
                - rates)
                .norm()
                < 1e-15
        );
    }
}

/// The exact α̇/β̇ need d/dt of the Earth-relative body velocity (= f + bias) and the rate of
/// the body relative to local NED; both against central differences of the navigation
/// outputs along a trajectory with a specific force acting.
#[test]
fn earth_relative_acceleration_and_ned_rates_match_finite_differences() {
    let e = RoundEarth::WGS84;
    let loads = LinearDamping {
        mass: mass(),
        thrust_n: 400.0,
        velocity_damping_per_s: 0.05,
        rate_damping_per_s: 0.2,
    };
    let d = AircraftDynamics::new(environment(e), loads, ConstantControls(()));
    let g = Geodetic {
        latitude_rad: 0.9,
        longitude_rad: 3.0,
        altitude_m: 5000.0,
    };
    let euler = EulerAngles {
        roll_rad: 0.4,
        pitch_rad: 0.1,
        yaw_rad: -2.0,
    };
    let rigid = e.initial_state(
        0.0,
        &g,
        &Vector3::new(200.0, 150.0, -20.0),
        &euler,
        &Vector3::new(0.2, -0.1, 0.3),
        RatesRelativeTo::Earth,
    );
    let h = 1e-3;
    let states = run(&d, &rigid.to_vector(), h, 10.0);
    for i in [100usize, 5000, 9000] {
        let t = i as f64 * h;
        let (before, at, after) = (&states[i - 1], &states[i], &states[i + 1]);
        let nav = nav_at(&e, t, at);
        let rigid = RigidBodyState::from_vector(at);
        let mut record = Dynamics::<13>::new_record(&d);
        d.derivatives(t, at, &(), &mut record, Evaluation::Sample)
            .unwrap();
        let f = record.force_body_n / mass().mass_kg();
        let analytic = f + e.earth_relative_acceleration_bias(&rigid, &nav);
        let fd = (nav_at(&e, t + h, after).velocity_earth_body_mps
            - nav_at(&e, t - h, before).velocity_earth_body_mps)
            / (2.0 * h);
        assert!(
            (fd - analytic).norm() < 1e-5 * analytic.norm(),
            "{fd} vs {analytic}"
        );
        // Ċ_bn = −[ω_b/n ×] C_bn.
        let c_dot: Matrix3<f64> = (nav_at(&e, t + h, after).body_from_ned
            - nav_at(&e, t - h, before).body_from_ned)
            / (2.0 * h);
        let w = nav.omega_body_wrt_ned_rps;
        let expected = -w.cross_matrix() * nav.body_from_ned;
        assert!((c_dot - expected).norm() < 1e-6, "{c_dot} vs {expected}");
    }
}
