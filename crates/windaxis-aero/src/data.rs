//! An aerodynamic data set as published: every term with its derivative, source and provenance.
//! Files are read into this (by windaxis-scenario); models are compiled from it; conversions
//! map one data set to another.

use crate::derivative::Derivative;

/// The rate-derivative model of a data set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelKind {
    /// Paper Eq. 58 split: "1" terms on ω_b − ω_w, "2" terms on ω_w.
    Corrected,
    /// Bryan: p, q, r plus optional α̇, β̇ terms.
    Legacy,
}

/// The axes of the force coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ForceAxes {
    /// C_D, C_Y, C_L: lift and drag relative to the projection of v_air on the body x–z plane.
    LiftDrag,
    /// C_X, C_Y, C_Z along the body axes.
    Body,
}

/// The axes of C_l, C_n and of the roll and yaw rate terms.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MomentAxes {
    /// Stability axes at the instantaneous α.
    Stability,
    Body,
}

/// Index of a coefficient in the six-slot arrays: [C_D|C_X, C_Y, C_L|C_Z, C_l, C_m, C_n].
pub const AXIAL: usize = 0;
pub const SIDE: usize = 1;
pub const NORMAL: usize = 2;
pub const ROLL: usize = 3;
pub const PITCH: usize = 4;
pub const YAW: usize = 5;

/// The conventional name of coefficient slot `i` for the given force axes.
pub fn coefficient_name(i: usize, force_axes: ForceAxes) -> &'static str {
    match (i, force_axes) {
        (AXIAL, ForceAxes::LiftDrag) => "CD",
        (AXIAL, ForceAxes::Body) => "CX",
        (SIDE, _) => "CY",
        (NORMAL, ForceAxes::LiftDrag) => "CL",
        (NORMAL, ForceAxes::Body) => "CZ",
        (ROLL, _) => "Cl",
        (PITCH, _) => "Cm",
        _ => "Cn",
    }
}

/// What a term multiplies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Variable {
    One,
    Alpha,
    Alpha2,
    Beta,
    Beta2,
    Elevator,
    Aileron,
    Rudder,
    Flap,
    Throttle,
    /// C_L,static² (C_D of lift/drag models only).
    Lift2,
    /// Corrected: (ω_b − ω_w) components, non-dimensional.
    P1,
    Q1,
    R1,
    /// Corrected: ω_w components, non-dimensional.
    P2,
    Q2,
    R2,
    /// Legacy: body (or stability) rates, non-dimensional.
    P,
    Q,
    R,
    /// Legacy: α̇ c̄/2V and β̇ b/2V.
    AlphaDot,
    BetaDot,
}

// `Variable::slot` is the declaration order: `ALL` must list every variable in that order.
const _: () = {
    let mut i = 0;
    while i < Variable::ALL.len() {
        assert!(Variable::ALL[i] as usize == i);
        i += 1;
    }
};

impl Variable {
    pub const ALL: [Variable; 22] = [
        Variable::One,
        Variable::Alpha,
        Variable::Alpha2,
        Variable::Beta,
        Variable::Beta2,
        Variable::Elevator,
        Variable::Aileron,
        Variable::Rudder,
        Variable::Flap,
        Variable::Throttle,
        Variable::Lift2,
        Variable::P1,
        Variable::Q1,
        Variable::R1,
        Variable::P2,
        Variable::Q2,
        Variable::R2,
        Variable::P,
        Variable::Q,
        Variable::R,
        Variable::AlphaDot,
        Variable::BetaDot,
    ];

    /// The variable's place in [`Variable::ALL`] (its declaration order): where a table of
    /// every variable's value keeps it.
    pub const fn slot(self) -> usize {
        self as usize
    }

    /// The file key stem (without unit suffix).
    pub fn stem(self) -> &'static str {
        match self {
            Variable::One => "zero",
            Variable::Alpha => "alpha",
            Variable::Alpha2 => "alpha2",
            Variable::Beta => "beta",
            Variable::Beta2 => "beta2",
            Variable::Elevator => "elevator",
            Variable::Aileron => "aileron",
            Variable::Rudder => "rudder",
            Variable::Flap => "flap",
            Variable::Throttle => "throttle",
            Variable::Lift2 => "lift2",
            Variable::P1 => "p1",
            Variable::Q1 => "q1",
            Variable::R1 => "r1",
            Variable::P2 => "p2",
            Variable::Q2 => "q2",
            Variable::R2 => "r2",
            Variable::P => "p",
            Variable::Q => "q",
            Variable::R => "r",
            Variable::AlphaDot => "alphadot",
            Variable::BetaDot => "betadot",
        }
    }

    pub fn is_rate(self) -> bool {
        self.rate_group().is_some()
    }

    /// Which rate part a variable contributes to: 1 = "1" (corrected) or body-rate (legacy)
    /// terms; 2 = "2" (corrected) or α̇/β̇ (legacy) terms.
    pub const fn rate_group(self) -> Option<u8> {
        match self {
            Variable::P1 | Variable::Q1 | Variable::R1 => Some(1),
            Variable::P2 | Variable::Q2 | Variable::R2 => Some(2),
            Variable::P | Variable::Q | Variable::R => Some(1),
            Variable::AlphaDot | Variable::BetaDot => Some(2),
            _ => None,
        }
    }

    /// The model a rate variable belongs to (None for static variables, valid in both).
    pub fn model(self) -> Option<ModelKind> {
        match self {
            Variable::P1
            | Variable::Q1
            | Variable::R1
            | Variable::P2
            | Variable::Q2
            | Variable::R2 => Some(ModelKind::Corrected),
            Variable::P | Variable::Q | Variable::R | Variable::AlphaDot | Variable::BetaDot => {
                Some(ModelKind::Legacy)
            }
            _ => None,
        }
    }
}

/// Where a number comes from (physics.md §4, aircraft-data.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Provenance {
    Static,
    Oscillatory,
    Rotary,
    Steady,
    CurvedFlow,
    Combined,
    Estimated,
    Derived,
}

impl Provenance {
    pub const ALL: [(Provenance, &'static str); 8] = [
        (Provenance::Static, "static"),
        (Provenance::Oscillatory, "oscillatory"),
        (Provenance::Rotary, "rotary"),
        (Provenance::Steady, "steady"),
        (Provenance::CurvedFlow, "curved_flow"),
        (Provenance::Combined, "combined"),
        (Provenance::Estimated, "estimated"),
        (Provenance::Derived, "derived"),
    ];

    pub fn name(self) -> &'static str {
        Provenance::ALL.iter().find(|(p, _)| *p == self).unwrap().1
    }

    pub fn from_name(s: &str) -> Option<Provenance> {
        Provenance::ALL
            .iter()
            .find(|(_, n)| *n == s)
            .map(|(p, _)| *p)
    }

    /// Estimated and derived numbers must say how they were obtained.
    pub fn needs_method(self) -> bool {
        matches!(self, Provenance::Estimated | Provenance::Derived)
    }
}

/// One term of a coefficient.
#[derive(Debug, Clone, PartialEq)]
pub struct Term {
    pub variable: Variable,
    /// Per rad (per rad² for α², β²), per unit non-dimensional rate, per unit throttle.
    pub derivative: Derivative,
    pub provenance: Provenance,
    pub source: String,
    pub method: Option<String>,
    pub note: Option<String>,
    /// What the number rests on: the inputs of an estimate, its uncertainty range, and whether
    /// the data can determine it at all (empty for measured and published numbers).
    pub evidence: Evidence,
}

/// The evidence behind a term's number beyond its provenance and method (docs/scenario-format.md,
/// "inputs", "uncertainty", "unidentifiable").
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Evidence {
    /// Named inputs of the estimate or derivation, as the method uses them (no unit conversion),
    /// in name order.
    pub inputs: Vec<(String, f64)>,
    /// The range the derivative may lie in, as offsets `(low, high)` from it, per rad like the
    /// derivative (`low ≤ 0 ≤ high`): the value lies in `[d + low, d + high]`.
    pub uncertainty: Option<(f64, f64)>,
    /// The data cannot determine this derivative (e.g. a stability-axis C_p1, whose rate
    /// ω_b − ω_w is identically zero there): its value is a placeholder.
    pub unidentifiable: bool,
}

/// An aerodynamic data set.
#[derive(Debug, Clone, PartialEq)]
pub struct AeroData {
    pub kind: ModelKind,
    pub force_axes: ForceAxes,
    pub moment_axes: MomentAxes,
    /// Terms of [C_D|C_X, C_Y, C_L|C_Z, C_l, C_m, C_n].
    pub coefficients: [Vec<Term>; 6],
    pub note: Option<String>,
}

/// Why a data set is inconsistent.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DataError {
    #[error("{coefficient}.{term}: a {model} model cannot have this rate term")]
    WrongModel {
        coefficient: &'static str,
        term: &'static str,
        model: &'static str,
    },
    #[error("lift2 is only valid in CD of a lift_drag model")]
    Lift2,
    #[error("{coefficient}.{term} appears twice")]
    Duplicate {
        coefficient: &'static str,
        term: &'static str,
    },
}

impl AeroData {
    pub fn term(&self, coefficient: usize, variable: Variable) -> Option<&Term> {
        self.coefficients[coefficient]
            .iter()
            .find(|t| t.variable == variable)
    }

    /// The derivative of a term (zero when absent).
    pub fn derivative(&self, coefficient: usize, variable: Variable) -> Derivative {
        self.term(coefficient, variable)
            .map(|t| t.derivative.clone())
            .unwrap_or_else(Derivative::zero)
    }

    /// Sets a term to a constant derivative (replacing it, or adding it when absent), tagged
    /// `derived` with `method` and the citation key `source`: what scenario overrides and sweeps do.
    pub fn set_constant(
        &mut self,
        coefficient: usize,
        variable: Variable,
        value: f64,
        source: &str,
        method: String,
    ) {
        let term = Term {
            variable,
            derivative: crate::derivative::Derivative::constant(value),
            provenance: Provenance::Derived,
            source: source.to_string(),
            method: Some(method),
            note: None,
            evidence: Evidence::default(),
        };
        let terms = &mut self.coefficients[coefficient];
        match terms.iter_mut().find(|t| t.variable == variable) {
            Some(t) => *t = term,
            None => terms.push(term),
        }
    }

    pub fn validate(&self) -> Result<(), DataError> {
        let model = match self.kind {
            ModelKind::Corrected => "corrected",
            ModelKind::Legacy => "legacy",
        };
        for (i, terms) in self.coefficients.iter().enumerate() {
            let coefficient = coefficient_name(i, self.force_axes);
            for (k, t) in terms.iter().enumerate() {
                if let Some(m) = t.variable.model()
                    && m != self.kind
                {
                    return Err(DataError::WrongModel {
                        coefficient,
                        term: t.variable.stem(),
                        model,
                    });
                }
                if t.variable == Variable::Lift2
                    && !(i == AXIAL && self.force_axes == ForceAxes::LiftDrag)
                {
                    return Err(DataError::Lift2);
                }
                if terms[..k].iter().any(|o| o.variable == t.variable) {
                    return Err(DataError::Duplicate {
                        coefficient,
                        term: t.variable.stem(),
                    });
                }
            }
        }
        Ok(())
    }
}

/// A rate derivative that rests on an estimate with a stated range (provenance `estimated` and
/// an `uncertainty`): what a comparison of model sets should name when their difference comes
/// from a split the data could not measure.
#[derive(Debug, Clone, PartialEq)]
pub struct EstimatedRateTerm {
    /// `Cn.r1`: the coefficient and the file key stem.
    pub name: String,
    /// The value when the derivative is constant.
    pub value: Option<f64>,
    /// The range `[value + low, value + high]` as offsets, per rad.
    pub uncertainty: (f64, f64),
}

impl AeroData {
    /// The rate terms whose numbers are estimates with a stated range, in coefficient order.
    pub fn estimated_rate_terms(&self) -> Vec<EstimatedRateTerm> {
        let mut out = Vec::new();
        for (i, terms) in self.coefficients.iter().enumerate() {
            for t in terms {
                if let (true, Provenance::Estimated, Some(range)) =
                    (t.variable.is_rate(), t.provenance, t.evidence.uncertainty)
                {
                    out.push(EstimatedRateTerm {
                        name: format!(
                            "{}.{}",
                            coefficient_name(i, self.force_axes),
                            t.variable.stem()
                        ),
                        value: t.derivative.as_constant(),
                        uncertainty: range,
                    });
                }
            }
        }
        out
    }
}
