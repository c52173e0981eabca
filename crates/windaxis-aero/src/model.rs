//! Aerodynamic models: the [`AeroModel`] trait and the derivative model that implements it for
//! both the corrected (split) and the legacy (Bryan) rate terms.

use nalgebra::Vector3;
use windaxis_core::airdata::AirData;
use windaxis_core::error::ModelError;
use windaxis_core::vehicle::RateDotDependence;

use crate::data::{AeroData, DataError, ForceAxes, MomentAxes, NORMAL, Variable};
use crate::derivative::{Derivative, Shape};

/// Control positions as applied to the airframe (after limits): surfaces in rad, throttle 0…1.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Controls {
    pub elevator_rad: f64,
    pub aileron_rad: f64,
    pub rudder_rad: f64,
    pub flap_rad: f64,
    pub throttle: f64,
}

/// Everything an aerodynamic model may read.
#[derive(Debug, Clone, Copy)]
pub struct AeroInput<'a> {
    pub air: &'a AirData,
    /// Body rates relative to the air mass, body axes, rad/s.
    pub omega_air_body_rps: Vector3<f64>,
    /// The (α̇, β̇) this evaluation is at.
    pub alpha_dot_rps: f64,
    pub beta_dot_rps: f64,
    pub controls: &'a Controls,
}

/// The six coefficients [C_D|C_X, C_Y, C_L|C_Z, C_l, C_m, C_n] (in the model's declared
/// axes) split into their static part and two rate parts, with the partial derivatives of the
/// rate parts in (α̇, β̇) so a record can be moved to the solved (α̇, β̇) exactly.
///
/// Corrected model: `rate_1` = "1" (dynamic) terms, `rate_2` = "2" (flow-curvature) terms.
/// Legacy model: `rate_1` = body-rate terms, `rate_2` = α̇/β̇ terms.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CoefficientBreakdown {
    pub total: [f64; 6],
    pub static_part: [f64; 6],
    pub rate_1: [f64; 6],
    pub rate_2: [f64; 6],
    /// ∂rate_1/∂(α̇, β̇) and ∂rate_2/∂(α̇, β̇), per rad/s.
    pub rate_1_partials: [[f64; 2]; 6],
    pub rate_2_partials: [[f64; 2]; 6],
}

impl CoefficientBreakdown {
    /// ∂total/∂α̇ and ∂total/∂β̇.
    pub fn total_partials(&self) -> ([f64; 6], [f64; 6]) {
        let mut a = [0.0; 6];
        let mut b = [0.0; 6];
        for i in 0..6 {
            a[i] = self.rate_1_partials[i][0] + self.rate_2_partials[i][0];
            b[i] = self.rate_1_partials[i][1] + self.rate_2_partials[i][1];
        }
        (a, b)
    }

    /// Moves the breakdown by (Δα̇, Δβ̇) along its partials (exact for affine models).
    pub fn shift(&mut self, d_alpha_dot: f64, d_beta_dot: f64) {
        for i in 0..6 {
            let d1 =
                self.rate_1_partials[i][0] * d_alpha_dot + self.rate_1_partials[i][1] * d_beta_dot;
            let d2 =
                self.rate_2_partials[i][0] * d_alpha_dot + self.rate_2_partials[i][1] * d_beta_dot;
            self.rate_1[i] += d1;
            self.rate_2[i] += d2;
            self.total[i] += d1 + d2;
        }
    }
}

/// An aerodynamic model: coefficients from air data, rates and controls. Adding one never
/// touches the integrator: the aircraft turns coefficients into loads.
pub trait AeroModel: Send + Sync {
    fn force_axes(&self) -> ForceAxes;
    fn moment_axes(&self) -> MomentAxes;
    fn rate_dot_dependence(&self) -> RateDotDependence;
    fn coefficients(
        &self,
        input: &AeroInput<'_>,
        out: &mut CoefficientBreakdown,
    ) -> Result<(), ModelError>;
}

/// A derivative in the form cheapest to evaluate.
#[derive(Debug, Clone)]
enum Fast {
    Constant(f64),
    Table(Shape),
    General(Derivative),
}

impl Fast {
    fn new(d: &Derivative) -> Fast {
        if let Some(c) = d.as_constant() {
            return Fast::Constant(c);
        }
        match d.parts.as_slice() {
            [p] if p.sin_alpha_power == 0 && p.cos_alpha_power == 0 => Fast::Table(p.shape.clone()),
            _ => Fast::General(d.clone()),
        }
    }

    #[inline]
    fn at(&self, alpha_rad: f64, sin_alpha: f64, cos_alpha: f64) -> f64 {
        match self {
            Fast::Constant(c) => *c,
            Fast::Table(t) => t.at(alpha_rad),
            Fast::General(d) => d.at(alpha_rad, sin_alpha, cos_alpha),
        }
    }
}

/// One term of the compiled model: coefficient slot, variable slot and derivative.
#[derive(Debug, Clone)]
struct Entry<D> {
    coefficient: usize,
    variable: usize,
    derivative: D,
}

/// The terms of one part of the coefficients ("static", "1"/body-rate, "2"/α̇β̇), constant
/// derivatives apart from α-dependent ones so the common case is a plain multiply-add.
#[derive(Debug, Clone, Default)]
struct PartTerms {
    constant: Vec<Entry<f64>>,
    varying: Vec<Entry<Fast>>,
}

impl PartTerms {
    fn push(&mut self, coefficient: usize, variable: usize, d: &Derivative) {
        match Fast::new(d) {
            Fast::Constant(c) => self.constant.push(Entry {
                coefficient,
                variable,
                derivative: c,
            }),
            derivative => self.varying.push(Entry {
                coefficient,
                variable,
                derivative,
            }),
        }
    }

    /// Σ derivative × variable into `value[i]`, and Σ derivative × ∂variable into `partials[i]`
    /// when `partials` is given.
    #[inline(always)]
    fn accumulate(
        &self,
        vars: &[[f64; 3]; VARIABLES],
        alpha: (f64, f64, f64),
        value: &mut [f64; 6],
        mut partials: Option<&mut [[f64; 2]; 6]>,
    ) {
        let mut add = |i: usize, v: usize, d: f64| {
            value[i] += d * vars[v][0];
            if let Some(p) = partials.as_deref_mut() {
                p[i][0] += d * vars[v][1];
                p[i][1] += d * vars[v][2];
            }
        };
        for e in &self.constant {
            add(e.coefficient, e.variable, e.derivative);
        }
        for e in &self.varying {
            add(
                e.coefficient,
                e.variable,
                e.derivative.at(alpha.0, alpha.1, alpha.2),
            );
        }
    }
}

/// Reference lengths for non-dimensional rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceLengths {
    pub span_m: f64,
    pub mean_chord_m: f64,
}

const VARIABLES: usize = Variable::ALL.len();

/// The derivative model (corrected or legacy), compiled from [`AeroData`] into sparse lists of
/// terms per part over a table of variable values computed once per evaluation.
#[derive(Debug, Clone)]
pub struct DerivativeModel {
    data: AeroData,
    lengths: ReferenceLengths,
    /// Static terms except `lift2`, the `lift2` terms (they need the static lift), and the two
    /// rate parts.
    static_terms: PartTerms,
    lift2_terms: PartTerms,
    rate_terms: [PartTerms; 2],
    dependence: RateDotDependence,
}

impl DerivativeModel {
    pub fn new(data: AeroData, lengths: ReferenceLengths) -> Result<Self, DataError> {
        data.validate()?;
        let mut static_terms = PartTerms::default();
        let mut lift2_terms = PartTerms::default();
        let mut rate_terms = [PartTerms::default(), PartTerms::default()];
        let mut any_rate_dot = false;
        for (i, coefficient_terms) in data.coefficients.iter().enumerate() {
            for t in coefficient_terms {
                if t.derivative.is_zero() {
                    continue;
                }
                // Every corrected term and the legacy α̇/β̇ terms depend on α̇ or β̇.
                any_rate_dot |= t.variable.is_rate()
                    && !matches!(t.variable, Variable::P | Variable::Q | Variable::R);
                let v = t.variable.slot();
                match (t.variable, t.variable.rate_group()) {
                    (Variable::Lift2, _) => lift2_terms.push(i, v, &t.derivative),
                    (_, None) => static_terms.push(i, v, &t.derivative),
                    (_, Some(g)) => rate_terms[usize::from(g) - 1].push(i, v, &t.derivative),
                }
            }
        }
        Ok(Self {
            data,
            lengths,
            static_terms,
            lift2_terms,
            rate_terms,
            dependence: if any_rate_dot {
                RateDotDependence::Affine
            } else {
                RateDotDependence::Independent
            },
        })
    }

    pub fn data(&self) -> &AeroData {
        &self.data
    }

    pub fn lengths(&self) -> &ReferenceLengths {
        &self.lengths
    }

    /// Every variable's value at the input's (α̇, β̇) and its partials in α̇ and β̇ (zero for
    /// the static variables): `[value, ∂/∂α̇, ∂/∂β̇]` per variable slot.
    #[inline(always)]
    fn variables(&self, input: &AeroInput<'_>) -> [[f64; 3]; VARIABLES] {
        let air = input.air;
        let c = input.controls;
        let kb = self.lengths.span_m / (2.0 * air.airspeed_mps);
        let kc = self.lengths.mean_chord_m / (2.0 * air.airspeed_mps);
        let w = &input.omega_air_body_rps;
        let (sa, ca) = (air.sin_alpha, air.cos_alpha);
        // Roll and yaw rates of the air-relative rotation in the declared axes, and the β̇
        // coefficients of ω_b − ω_w there (physics.md §3).
        let (p, r, p1_beta, r1_beta) = match self.data.moment_axes {
            MomentAxes::Stability => (ca * w.x + sa * w.z, -sa * w.x + ca * w.z, 0.0, -1.0),
            MomentAxes::Body => (w.x, w.z, sa, -ca),
        };
        let q = w.y;
        let (ad, bd) = (input.alpha_dot_rps, input.beta_dot_rps);
        let rate = |value: f64, per_alpha_dot: f64, per_beta_dot: f64| {
            [
                value + per_alpha_dot * ad + per_beta_dot * bd,
                per_alpha_dot,
                per_beta_dot,
            ]
        };
        let plain = |v: f64| [v, 0.0, 0.0];
        let (alpha, beta) = (air.alpha_rad, air.beta_rad);
        // Every variable by name, at its slot (`Variable::ALL`'s order).
        let mut vars = [[0.0; 3]; VARIABLES];
        vars[Variable::One.slot()] = plain(1.0);
        vars[Variable::Alpha.slot()] = plain(alpha);
        vars[Variable::Alpha2.slot()] = plain(alpha * alpha);
        vars[Variable::Beta.slot()] = plain(beta);
        vars[Variable::Beta2.slot()] = plain(beta * beta);
        vars[Variable::Elevator.slot()] = plain(c.elevator_rad);
        vars[Variable::Aileron.slot()] = plain(c.aileron_rad);
        vars[Variable::Rudder.slot()] = plain(c.rudder_rad);
        vars[Variable::Flap.slot()] = plain(c.flap_rad);
        vars[Variable::Throttle.slot()] = plain(c.throttle);
        vars[Variable::Lift2.slot()] = plain(0.0); // filled from the static lift
        vars[Variable::P1.slot()] = rate(0.0, 0.0, p1_beta * kb);
        vars[Variable::Q1.slot()] = rate(0.0, kc, 0.0);
        vars[Variable::R1.slot()] = rate(0.0, 0.0, r1_beta * kb);
        vars[Variable::P2.slot()] = rate(p * kb, 0.0, -p1_beta * kb);
        vars[Variable::Q2.slot()] = rate(q * kc, -kc, 0.0);
        vars[Variable::R2.slot()] = rate(r * kb, 0.0, -r1_beta * kb);
        vars[Variable::P.slot()] = plain(p * kb);
        vars[Variable::Q.slot()] = plain(q * kc);
        vars[Variable::R.slot()] = plain(r * kb);
        vars[Variable::AlphaDot.slot()] = rate(0.0, kc, 0.0);
        vars[Variable::BetaDot.slot()] = rate(0.0, 0.0, kb);
        vars
    }
}

impl AeroModel for DerivativeModel {
    fn force_axes(&self) -> ForceAxes {
        self.data.force_axes
    }
    fn moment_axes(&self) -> MomentAxes {
        self.data.moment_axes
    }
    fn rate_dot_dependence(&self) -> RateDotDependence {
        self.dependence
    }

    #[inline(always)]
    fn coefficients(
        &self,
        input: &AeroInput<'_>,
        out: &mut CoefficientBreakdown,
    ) -> Result<(), ModelError> {
        let air = input.air;
        if air.singular {
            return Err(ModelError::SingularAirData {
                airspeed_mps: air.airspeed_mps,
                uw2: air.velocity_air_body_mps.x.powi(2) + air.velocity_air_body_mps.z.powi(2),
            });
        }
        let alpha = (air.alpha_rad, air.sin_alpha, air.cos_alpha);
        let mut vars = self.variables(input);
        *out = CoefficientBreakdown::default();
        self.static_terms
            .accumulate(&vars, alpha, &mut out.static_part, None);
        // C_D's lift2 term multiplies the square of the static lift.
        let lift = out.static_part[NORMAL];
        vars[Variable::Lift2.slot()][0] = lift * lift;
        self.lift2_terms
            .accumulate(&vars, alpha, &mut out.static_part, None);
        self.rate_terms[0].accumulate(
            &vars,
            alpha,
            &mut out.rate_1,
            Some(&mut out.rate_1_partials),
        );
        self.rate_terms[1].accumulate(
            &vars,
            alpha,
            &mut out.rate_2,
            Some(&mut out.rate_2_partials),
        );
        for i in 0..6 {
            out.total[i] = out.static_part[i] + out.rate_1[i] + out.rate_2[i];
        }
        Ok(())
    }
}
