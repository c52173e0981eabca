//! An aircraft as a [`Dynamics`]: rigid body + Earth model + atmosphere + wind + a load model
//! (aerodynamics, propulsion, controllers), with the α̇/β̇ algebraic loop solved exactly.
//!
//! The loop (physics.md §3): the forces may depend on α̇ and β̇, and α̇, β̇ follow from the
//! translational accelerations, which depend on the forces. With v̇_air = F(α̇, β̇)/m + b and
//! (α̇, β̇) = G v̇_air, a load model that is affine in (α̇, β̇) gives the 2×2 linear system
//! `(I − G [∂F/∂α̇ ∂F/∂β̇]/m) (α̇, β̇) = G (F₀/m + b)`, solved in one evaluation; a nonlinear one
//! is solved by Newton iteration to 1e-12, and failure to converge is an error. Never lagged.

use nalgebra::{Matrix2, Vector2, Vector3};

use crate::STANDARD_GRAVITY_MPS2;
use crate::airdata::{AirData, body_minus_wind_rate};
use crate::atmosphere::Atmosphere;
use crate::dynamics::{Dynamics, check_finite_derivative, check_finite_state};
use crate::earth::{EarthModel, Navigation};
use crate::error::ModelError;
use crate::mass::MassProperties;
use crate::record::{Evaluation, Record};
use crate::state::{
    ANGULAR_RATE, EXTRA, POSITION, QUATERNION, RigidBodyState, StateVector, VELOCITY,
};
use crate::wind::WindField;

/// Convergence tolerance of the α̇/β̇ iteration for nonlinear models, rad/s (relative above 1).
pub const RATE_LOOP_TOLERANCE: f64 = 1e-12;
/// Iteration limit of the α̇/β̇ loop.
pub const RATE_LOOP_MAX_ITERATIONS: usize = 50;

/// How a load model's forces depend on α̇ and β̇.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RateDotDependence {
    /// Not at all: α̇, β̇ follow from the accelerations without a loop.
    Independent,
    /// Affinely (constant partials at fixed α, β, V, ω): a 2×2 solve, exact in one evaluation.
    Affine,
    /// Any other way: Newton iteration with the model's partials.
    Nonlinear,
}

/// Force and moment about the CG, body axes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Loads {
    pub force_body_n: Vector3<f64>,
    pub moment_body_nm: Vector3<f64>,
}

impl Loads {
    pub const ZERO: Loads = Loads {
        force_body_n: Vector3::new(0.0, 0.0, 0.0),
        moment_body_nm: Vector3::new(0.0, 0.0, 0.0),
    };

    #[inline]
    pub fn plus_scaled(&self, other: &Loads, k: f64) -> Loads {
        Loads {
            force_body_n: self.force_body_n + other.force_body_n * k,
            moment_body_nm: self.moment_body_nm + other.moment_body_nm * k,
        }
    }
}

/// Loads at one (α̇, β̇) with their partial derivatives there.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LinearizedLoads {
    pub value: Loads,
    pub per_alpha_dot: Loads,
    pub per_beta_dot: Loads,
}

/// Everything a load model may read at one evaluation.
#[derive(Debug, Clone, Copy)]
pub struct FlightCondition<'a> {
    pub time_s: f64,
    pub air: &'a AirData,
    pub navigation: &'a Navigation,
    /// Body rates relative to the air mass, body axes (ω_air of physics.md §2).
    pub omega_air_body_rps: Vector3<f64>,
    /// The (α̇, β̇) this evaluation is at.
    pub alpha_dot_rps: f64,
    pub beta_dot_rps: f64,
    /// ω_w = ω_air − (β̇ sin α, α̇, −β̇ cos α), body components, at this (α̇, β̇).
    pub omega_wind_body_rps: Vector3<f64>,
    /// The model's extra states (after the 13 rigid-body states).
    pub extra_states: &'a [f64],
}

/// Aerodynamics + propulsion (+ controllers) of one vehicle.
pub trait LoadModel: Send + Sync {
    /// The inputs held through a fixed step (pilot controls).
    type Controls: Copy + Send + Sync;
    /// The model's part of the record (coefficients and their parts, controls applied).
    type Detail: Clone + Default + Send;

    fn mass(&self) -> &MassProperties;
    fn rate_dot_dependence(&self) -> RateDotDependence;

    /// Whether the loads read α and β (the angles, not only the velocity vector). Models that
    /// do not are spared two inverse trigonometric calls at intermediate stages; sampled
    /// evaluations always have the angles.
    fn uses_air_angles(&self) -> bool {
        true
    }

    /// Loads at `flight` (its α̇, β̇) with their partials in α̇ and β̇; fills `detail` for this
    /// point.
    fn loads(
        &self,
        flight: &FlightCondition<'_>,
        controls: &Self::Controls,
        detail: &mut Self::Detail,
    ) -> Result<LinearizedLoads, ModelError>;

    /// For affine models: move `detail` from the (α̇, β̇) it was filled at by the given
    /// increments, exactly as a fresh evaluation there would.
    fn shift_detail(&self, _detail: &mut Self::Detail, _d_alpha_dot: f64, _d_beta_dot: f64) {}

    /// After the α̇/β̇ solve, at the final flight condition and loads: completes `detail`
    /// (a controller evaluates its law here, derivative-dependent signals included). Called at
    /// every evaluation, before [`LoadModel::extra_state_derivatives`].
    fn finish_detail(
        &self,
        _flight: &FlightCondition<'_>,
        _loads: &Loads,
        _controls: &Self::Controls,
        _detail: &mut Self::Detail,
    ) -> Result<(), ModelError> {
        Ok(())
    }

    /// Derivatives of the extra states (slots 13…), given the final flight condition.
    fn extra_state_derivatives(
        &self,
        _flight: &FlightCondition<'_>,
        _controls: &Self::Controls,
        _detail: &Self::Detail,
        _out: &mut [f64],
    ) {
    }
}

/// Pilot inputs as a function of time.
pub trait ControlSchedule<C>: Send + Sync {
    fn controls(&self, t_s: f64) -> C;
    fn breakpoints_s(&self) -> &[f64] {
        &[]
    }
}

/// The same controls at all times.
#[derive(Debug, Clone, Copy)]
pub struct ConstantControls<C>(pub C);

impl<C: Copy + Send + Sync> ControlSchedule<C> for ConstantControls<C> {
    fn controls(&self, _t_s: f64) -> C {
        self.0
    }
}

/// Pilot inputs from a function of time (breakpoints listed separately).
#[derive(Debug, Clone)]
pub struct ScheduleFn<F> {
    pub function: F,
    pub breakpoints_s: Vec<f64>,
}

impl<C, F: Fn(f64) -> C + Send + Sync> ControlSchedule<C> for ScheduleFn<F> {
    #[inline]
    fn controls(&self, t_s: f64) -> C {
        (self.function)(t_s)
    }
    fn breakpoints_s(&self) -> &[f64] {
        &self.breakpoints_s
    }
}

/// The environment an aircraft flies in.
#[derive(Debug, Clone)]
pub struct Environment<E, A> {
    pub earth: E,
    pub atmosphere: A,
    pub wind: WindField,
}

/// What one evaluation produced, for the state derivative.
struct Evaluated {
    rigid: RigidBodyState,
    navigation: Navigation,
    air: AirData,
    alpha_beta_dot: Vector2<f64>,
    omega_air: Vector3<f64>,
    omega_wind_body: Vector3<f64>,
    loads: Loads,
}

/// Rigid body + environment + load model + pilot inputs.
#[derive(Debug, Clone)]
pub struct AircraftDynamics<E, A, L, S> {
    pub environment: Environment<E, A>,
    pub load_model: L,
    pub schedule: S,
    /// Compute Euler angles at every evaluation (controllers need them), not only on samples.
    pub euler_every_evaluation: bool,
}

impl<E, A, L, S> AircraftDynamics<E, A, L, S>
where
    E: EarthModel,
    A: Atmosphere,
    L: LoadModel,
    S: ControlSchedule<L::Controls>,
{
    pub fn new(environment: Environment<E, A>, load_model: L, schedule: S) -> Self {
        Self {
            environment,
            load_model,
            schedule,
            euler_every_evaluation: false,
        }
    }

    /// One evaluation: everything up to the solved loads. The model's detail goes to
    /// `record.detail`; the rest of the record is filled unless `purpose` is
    /// [`Evaluation::Intermediate`].
    #[inline(always)]
    fn evaluate<const N: usize>(
        &self,
        t_s: f64,
        x: &StateVector<N>,
        controls: &L::Controls,
        record: &mut Record<L::Detail>,
        purpose: Evaluation,
    ) -> Result<Evaluated, ModelError> {
        // Intermediate states are x + h·k with finite x and k (derivatives are checked), so
        // only grid states need the check.
        if purpose != Evaluation::Intermediate {
            check_finite_state(x)?;
        }
        let env = &self.environment;
        let rigid = RigidBodyState::from_vector(x);
        let nav = env.earth.navigation(t_s, &rigid);
        let air_state = env.atmosphere.air(nav.altitude_m)?;
        let wind = env.wind.sample(t_s, &nav.position_ned_m, nav.altitude_m);
        let wind_body = nav.body_from_ned * wind.velocity_ned_mps;
        let velocity_air = nav.velocity_earth_body_mps - wind_body;
        let air = if purpose == Evaluation::Sample || self.load_model.uses_air_angles() {
            AirData::new(velocity_air, &air_state)
        } else {
            AirData::without_angles(velocity_air, &air_state)
        };
        // ω_air = ω_b/e − ω_g: the sensed air-mass rotation (gusts, shear) removed.
        let omega_air =
            nav.omega_body_wrt_earth_rps - wind.air_rotation_body_rps(&nav.body_from_ned);
        // d/dt v_air (body frame) = f + b + ω_b/n × (C_bn w) − C_bn ẇ (physics.md §3).
        let bias = env.earth.earth_relative_acceleration_bias(&rigid, &nav)
            + nav.omega_body_wrt_ned_rps.cross(&wind_body)
            - nav.body_from_ned * wind.rate_along_path(&nav.velocity_ned_mps);
        let rate_map = air.rate_map();
        let inv_mass = 1.0 / self.load_model.mass().mass_kg();
        let extra = &x.as_slice()[EXTRA.min(N)..];

        let flight_at = |ab: &Vector2<f64>| FlightCondition {
            time_s: t_s,
            air: &air,
            navigation: &nav,
            omega_air_body_rps: omega_air,
            alpha_dot_rps: ab.x,
            beta_dot_rps: ab.y,
            omega_wind_body_rps: omega_air - body_minus_wind_rate(&air, ab.x, ab.y),
            extra_states: extra,
        };
        // (α̇, β̇) that the linearisation of the loads about `ab` gives.
        let solve =
            |lin: &LinearizedLoads, ab: &Vector2<f64>| -> Result<Vector2<f64>, ModelError> {
                let mut jac = Matrix2::zeros();
                jac.set_column(0, &(rate_map * lin.per_alpha_dot.force_body_n * inv_mass));
                jac.set_column(1, &(rate_map * lin.per_beta_dot.force_body_n * inv_mass));
                let rhs = rate_map * ((lin.value.force_body_n * inv_mass) + bias) - jac * ab;
                let system = Matrix2::identity() - jac;
                let determinant = system.determinant();
                if determinant.abs() < 1e-9 || !determinant.is_finite() {
                    return Err(ModelError::RateLoopSingular { determinant });
                }
                Ok(Vector2::new(
                    (system[(1, 1)] * rhs.x - system[(0, 1)] * rhs.y) / determinant,
                    (system[(0, 0)] * rhs.y - system[(1, 0)] * rhs.x) / determinant,
                ))
            };

        let zero = Vector2::zeros();
        let detail = &mut record.detail;
        let (ab, loads) = match self.load_model.rate_dot_dependence() {
            RateDotDependence::Independent => {
                let lin = self.load_model.loads(&flight_at(&zero), controls, detail)?;
                (
                    rate_map * (lin.value.force_body_n * inv_mass + bias),
                    lin.value,
                )
            }
            RateDotDependence::Affine => {
                let lin = self.load_model.loads(&flight_at(&zero), controls, detail)?;
                let ab = solve(&lin, &zero)?;
                self.load_model.shift_detail(detail, ab.x, ab.y);
                let loads = lin
                    .value
                    .plus_scaled(&lin.per_alpha_dot, ab.x)
                    .plus_scaled(&lin.per_beta_dot, ab.y);
                (ab, loads)
            }
            RateDotDependence::Nonlinear => {
                let mut ab = zero;
                let mut iteration = 0;
                loop {
                    let lin = self.load_model.loads(&flight_at(&ab), controls, detail)?;
                    let next = solve(&lin, &ab)?;
                    let change = (next - ab).amax();
                    if change <= RATE_LOOP_TOLERANCE * ab.amax().max(1.0) {
                        // The record and loads are those of `ab`, within the tolerance of the fixed point.
                        break (ab, lin.value);
                    }
                    iteration += 1;
                    if iteration >= RATE_LOOP_MAX_ITERATIONS {
                        return Err(ModelError::RateLoopNotConverged {
                            iterations: iteration,
                            last_change: change,
                        });
                    }
                    ab = next;
                }
            }
        };

        let omega_wind_body = omega_air - body_minus_wind_rate(&air, ab.x, ab.y);
        if purpose != Evaluation::Intermediate {
            record.time_s = t_s;
            record.navigation = nav;
            if purpose == Evaluation::Sample || self.euler_every_evaluation {
                record.euler = nav.euler();
            }
            record.air = air;
            record.alpha_dot_rps = ab.x;
            record.beta_dot_rps = ab.y;
            record.omega_air_body_rps = omega_air;
            record.wind = wind;
            record.omega_wind_body_rps = omega_wind_body;
            record.omega_wind_wind_rps = air.body_to_wind() * omega_wind_body;
            record.force_body_n = loads.force_body_n;
            record.moment_body_nm = loads.moment_body_nm;
            record.load_factor_body = loads.force_body_n * (inv_mass / STANDARD_GRAVITY_MPS2);
        }
        Ok(Evaluated {
            rigid,
            navigation: nav,
            air,
            alpha_beta_dot: ab,
            omega_air,
            omega_wind_body,
            loads,
        })
    }
}

impl<E, A, L, S, const N: usize> Dynamics<N> for AircraftDynamics<E, A, L, S>
where
    E: EarthModel,
    A: Atmosphere,
    L: LoadModel,
    S: ControlSchedule<L::Controls>,
{
    type Held = L::Controls;
    type Record = Record<L::Detail>;

    #[inline]
    fn hold(&self, t_s: f64) -> L::Controls {
        self.schedule.controls(t_s)
    }

    fn breakpoints_s(&self) -> &[f64] {
        self.schedule.breakpoints_s()
    }

    fn new_record(&self) -> Self::Record {
        Record::default()
    }

    #[inline(always)]
    fn derivatives(
        &self,
        t_s: f64,
        x: &StateVector<N>,
        held: &L::Controls,
        record: &mut Self::Record,
        purpose: Evaluation,
    ) -> Result<StateVector<N>, ModelError> {
        let e = self.evaluate(t_s, x, held, record, purpose)?;
        let (rigid, loads, nav) = (&e.rigid, &e.loads, &e.navigation);
        let mass = self.load_model.mass();
        let specific_force = loads.force_body_n / mass.mass_kg();
        let translational = self
            .environment
            .earth
            .translational_rates(rigid, nav, &specific_force);
        let omega_dot = mass.angular_acceleration(&rigid.angular_rate_rps, &loads.moment_body_nm);
        let q_dot = crate::attitude::quaternion_rate(&rigid.attitude, &rigid.angular_rate_rps);

        let mut dx = StateVector::<N>::zeros();
        dx.fixed_rows_mut::<3>(POSITION)
            .copy_from(&translational.position);
        dx.fixed_rows_mut::<3>(VELOCITY)
            .copy_from(&translational.velocity);
        dx[QUATERNION] = q_dot.w;
        dx[QUATERNION + 1] = q_dot.i;
        dx[QUATERNION + 2] = q_dot.j;
        dx[QUATERNION + 3] = q_dot.k;
        dx.fixed_rows_mut::<3>(ANGULAR_RATE).copy_from(&omega_dot);
        let flight = FlightCondition {
            time_s: t_s,
            air: &e.air,
            navigation: nav,
            omega_air_body_rps: e.omega_air,
            alpha_dot_rps: e.alpha_beta_dot.x,
            beta_dot_rps: e.alpha_beta_dot.y,
            omega_wind_body_rps: e.omega_wind_body,
            extra_states: &x.as_slice()[EXTRA.min(N)..],
        };
        self.load_model
            .finish_detail(&flight, loads, held, &mut record.detail)?;
        if N > EXTRA {
            self.load_model.extra_state_derivatives(
                &flight,
                held,
                &record.detail,
                &mut dx.as_mut_slice()[EXTRA..],
            );
        }
        check_finite_derivative(&dx)?;
        Ok(dx)
    }
}
