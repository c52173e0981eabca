//! AIAA S-119 (DAVE-ML 2.0) reader compiled into a fast evaluator.
//!
//! A DAVE-ML file (`<DAVEfunc>`) is parsed once, every reference is resolved to an index, the
//! variables are sorted so that each is computed after everything it depends on, and the
//! calculations and table look-ups are compiled to a flat program over a `Vec<f64>` of variable
//! slots. [`Model::evaluate`] runs that program: no strings, no hashing, no allocation. Tables
//! over the same breakpoints and input share one breakpoint search per evaluation, and each
//! search starts from the interval the workspace found last time.
//!
//! ```no_run
//! use windaxis_daveml::Model;
//! let aero = Model::from_file("F16_aero.dml".as_ref())?;
//! let alpha = aero.slot_by_name("angleOfAttack").expect("S-119 standard name");
//! let cz = aero.slot_by_name("aeroBodyForceCoefficient_Z").expect("S-119 standard name");
//! let mut ws = aero.workspace();          // once
//! ws.set(alpha, 5.0);                     // in the file's units: degrees here
//! aero.evaluate(&mut ws)?;                // every step
//! println!("CZ = {}", ws.get(cz));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Matching inputs and outputs
//!
//! A [`Model`] is one file. `varID`s are local to a file (F16_aero.dml calls the elevator `el`,
//! another file may call it `DE`); the S-119 standard `name` attribute
//! (`elevatorDeflection`, `angleOfAttack`, `bodyAngularRate_Roll`, ...) is what connects files
//! and simulators. Look slots up with [`Model::slot_by_name`] (standard name) or
//! [`Model::slot_by_var_id`]; check cases are matched the same way (`signalName` by name
//! first, then by varID).
//!
//! # Units
//!
//! **Slots hold values in the file's own units** (`VariableInfo::units`: `deg`, `ft_s`,
//! `slugft2`, ...). Nothing is converted inside the evaluator; convert at the boundary with
//! [`units::to_si`].
//!
//! # Semantics chosen where S-119 leaves room (see also the crate README)
//!
//! - A variable with no calculation and no function is *free*: it keeps whatever value the
//!   workspace holds (its `initialValue`, or 0 when it has none). [`Model::inputs`] lists all free
//!   variables, whether marked `isInput` or not (constants such as `referenceWingArea` are free
//!   too: the simulator may override them).
//! - `minValue`/`maxValue` limit the final value of a variable — computed *or* free — as S-119
//!   requires ("a limiter downstream of any calculation, input signal, or initial value"). For a
//!   free variable the limited value is written back into its slot by `evaluate`.
//! - A variable with both an `initialValue` and a calculation starts at the initial value and is
//!   overwritten by `evaluate`.
//! - Function look-ups: the independentVarRef `min`/`max` attributes clamp the input;
//!   `extrapolate="neither"` (the default) holds the end value of the table, `min`/`max`/`both`
//!   extrapolate linearly on that side. `interpolate`: `linear` (default), `discrete` (nearest,
//!   mid-point rounds up), `floor` (value of the breakpoint at or below the input), `ceiling`
//!   (at or above). S-119's prose describes floor/ceiling both ways in different places; the
//!   mathematical meaning is used here. Splines are rejected as unsupported.
//! - Ungridded tables: see the crate README (piecewise-linear in 1-D, moving least squares in
//!   N-D; S-119 leaves the method to the implementer).

// `DavemlError` carries file, line, column, element, id and reason so that every message is
// self-explanatory; it is returned once per load, never from the evaluation loop, so its size
// does not matter.
#![allow(clippy::result_large_err)]

mod compile;
pub mod error;
mod eval;
mod expr;
mod interp;
mod parse;
mod ranges;
pub mod units;
pub mod vehicle;

use std::collections::HashMap;
use std::path::Path;

pub use error::{DavemlError, EvalError, IdKind, Location};
pub use ranges::HeldInput;

use compile::Compiled;
use eval::Fault;
use interp::{GriddedFn, Located, Locator, UngriddedFn};

/// What the file says about one variable (`variableDef`). The index of a variable in
/// [`Model::variables`] is its slot.
#[derive(Debug, Clone, PartialEq)]
pub struct VariableInfo {
    /// `varID`: unique within the file, local to it.
    pub var_id: String,
    /// `name`: the S-119 standard name when `is_std_aiaa`, otherwise a free-form name.
    pub name: String,
    /// `units` exactly as written in the file (see [`units::to_si`]).
    pub units: String,
    /// Marked `isInput`.
    pub is_input: bool,
    /// Marked `isOutput`.
    pub is_output: bool,
    /// Marked `isStdAIAA` (the `name` is an S-119 standard name).
    pub is_std_aiaa: bool,
    /// `initialValue`, if given.
    pub initial_value: Option<f64>,
    /// Marked `isControl`.
    pub is_control: bool,
    /// Marked `isDisturbance`.
    pub is_disturbance: bool,
    /// Marked `isState`.
    pub is_state: bool,
    /// Marked `isStateDeriv`.
    pub is_state_deriv: bool,
    /// Computed by a calculation or a function (so not an input slot).
    pub is_computed: bool,
    /// `minValue` (a limiter applied by `evaluate`).
    pub min_value: Option<f64>,
    /// `maxValue` (a limiter applied by `evaluate`).
    pub max_value: Option<f64>,
    /// `sign` convention as written (e.g. `"trailing edge down"`, `"+RWD"`), if given.
    pub sign: Option<String>,
    /// `description` text, white space collapsed.
    pub description: String,
}

/// One signal of a check case (`checkInputs`, `internalValues` or `checkOutputs`).
#[derive(Debug, Clone, PartialEq)]
pub struct CheckSignal {
    /// The `signalName` (S-119 name) or `varID`/`signalID` as written.
    pub signal: String,
    /// Whether `signal` is a `signalName` (else a varID).
    pub by_name: bool,
    /// `signalUnits`, if given.
    pub units: Option<String>,
    /// `signalValue`.
    pub value: f64,
    /// `tol` (absolute), given for check outputs.
    pub tolerance: Option<f64>,
    /// The slot the signal resolved to, if any.
    pub slot: Option<usize>,
}

/// A `checkData` `staticShot`: inputs, the expected outputs with tolerances, and optionally
/// expected internal values.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckCase {
    /// `name` attribute.
    pub name: String,
    /// `checkInputs`.
    pub inputs: Vec<CheckSignal>,
    /// `internalValues` (no tolerances in S-119).
    pub internal_values: Vec<CheckSignal>,
    /// `checkOutputs`.
    pub outputs: Vec<CheckSignal>,
}

/// One compared signal of a check case run.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckComparison {
    /// Signal name or varID as written.
    pub signal: String,
    /// Expected value (converted to the variable's units if the signal gave other units).
    pub expected: f64,
    /// Evaluated value.
    pub actual: f64,
    /// Absolute tolerance in the variable's units (None for internal values).
    pub tolerance: Option<f64>,
}

impl CheckComparison {
    /// |actual − expected|.
    pub fn abs_error(&self) -> f64 {
        (self.actual - self.expected).abs()
    }

    /// Within tolerance (always true when there is no tolerance).
    pub fn passed(&self) -> bool {
        self.tolerance.is_none_or(|t| self.abs_error() <= t)
    }
}

/// The result of [`Model::run_check_case`].
#[derive(Debug, Clone, PartialEq)]
pub struct CheckOutcome {
    /// The static shot's name.
    pub name: String,
    /// One comparison per resolved `checkOutputs` signal.
    pub outputs: Vec<CheckComparison>,
    /// One comparison per resolved `internalValues` signal.
    pub internal_values: Vec<CheckComparison>,
    /// Signals that could not be resolved or converted.
    pub problems: Vec<String>,
}

impl CheckOutcome {
    /// No problems and every output within tolerance.
    pub fn passed(&self) -> bool {
        self.problems.is_empty() && self.outputs.iter().all(CheckComparison::passed)
    }
}

/// A compiled DAVE-ML file: immutable, `Send + Sync`, shareable across threads; each thread
/// evaluates into its own [`Workspace`].
#[derive(Debug, Clone)]
pub struct Model {
    source: String,
    header_name: Option<String>,
    vars: Vec<VariableInfo>,
    by_id: HashMap<String, usize>,
    by_name: HashMap<String, usize>,
    initial: Vec<f64>,
    program: Compiled,
    locators: Vec<Locator>,
    /// Breakpoints of all locators.
    bps: Vec<f64>,
    gridded: Vec<GriddedFn>,
    /// The data of every gridded table, one after the other.
    tables: Vec<f64>,
    ungridded: Vec<UngriddedFn>,
    checks: Vec<CheckCase>,
    warnings: Vec<String>,
}

/// The slot vector of one model (one value per variable, in the file's units) plus scratch
/// space. Create it with [`Model::workspace`] and reuse it across evaluations (table look-ups
/// start their search where the previous evaluation found the input).
#[derive(Debug, Clone)]
pub struct Workspace {
    /// The register file: the variables (`vars` of them), then the program's constants
    /// (reloaded by every evaluation), then its temporaries.
    regs: Vec<f64>,
    vars: usize,
    /// One per locator: the last interval found and its fraction.
    locs: Vec<Located>,
}

impl Workspace {
    /// Set a slot (an input, before [`Model::evaluate`]).
    ///
    /// # Panics
    /// If `slot` is not a slot of the model that created this workspace (a programming error;
    /// slots come from [`Model::slot_by_name`] and friends).
    pub fn set(&mut self, slot: usize, v: f64) {
        self.values_mut()[slot] = v;
    }

    /// Read a slot.
    ///
    /// # Panics
    /// If `slot` is not a slot of the model that created this workspace.
    pub fn get(&self, slot: usize) -> f64 {
        self.values()[slot]
    }

    /// All slots, indexed like [`Model::variables`].
    pub fn values(&self) -> &[f64] {
        &self.regs[..self.vars]
    }

    /// All slots, mutable.
    pub fn values_mut(&mut self) -> &mut [f64] {
        &mut self.regs[..self.vars]
    }
}

/// The largest DAVE-ML file read (the NESC F-16 aerodynamics is 175 kB): a mistaken or hostile
/// input (`/dev/zero`, a multi-gigabyte log) is refused instead of read until memory runs out.
pub const MAX_FILE_BYTES: u64 = 64 * 1024 * 1024;

impl Model {
    /// Read, parse and compile a DAVE-ML file. Errors name the path.
    pub fn from_file(path: &Path) -> Result<Model, DavemlError> {
        use std::io::Read;
        let name = path.display().to_string();
        let io = |source| DavemlError::Io {
            file: name.clone(),
            source,
        };
        let mut text = String::new();
        std::fs::File::open(path)
            .and_then(|f| f.take(MAX_FILE_BYTES + 1).read_to_string(&mut text))
            .map_err(io)?;
        if text.len() as u64 > MAX_FILE_BYTES {
            return Err(io(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!(
                    "larger than {} MiB, the limit for DAVE-ML files",
                    MAX_FILE_BYTES >> 20
                ),
            )));
        }
        Model::from_str(&text, &name)
    }

    /// Parse and compile DAVE-ML text; `source_name` is used in error messages.
    pub fn from_str(xml: &str, source_name: &str) -> Result<Model, DavemlError> {
        let opts = roxmltree::ParsingOptions {
            allow_dtd: true,
            // Bounded work on hostile input; the largest NESC file has ~20 000 nodes.
            nodes_limit: 10_000_000,
            ..roxmltree::ParsingOptions::default()
        };
        let doc = roxmltree::Document::parse_with_options(xml, opts).map_err(|source| {
            DavemlError::Xml {
                file: source_name.to_string(),
                source,
            }
        })?;
        let ctx = parse::Ctx::new(source_name, &doc);
        let raw = parse::parse_document(&ctx)?;
        compile::compile(source_name, raw)
    }

    /// The source name (path or the name given to [`Model::from_str`]).
    pub fn source_name(&self) -> &str {
        &self.source
    }

    /// The `fileHeader` `name`, if any.
    pub fn header_name(&self) -> Option<&str> {
        self.header_name.as_deref()
    }

    /// Every variable in document order; the index is the slot.
    pub fn variables(&self) -> &[VariableInfo] {
        &self.vars
    }

    /// Input slots: the free variables (no calculation, not the output of a function), whether
    /// or not they are marked `isInput` — see [`VariableInfo::is_input`] to tell them apart.
    pub fn inputs(&self) -> impl Iterator<Item = (usize, &VariableInfo)> {
        self.vars.iter().enumerate().filter(|(_, v)| !v.is_computed)
    }

    /// Variables marked `isOutput`.
    pub fn outputs(&self) -> impl Iterator<Item = (usize, &VariableInfo)> {
        self.vars.iter().enumerate().filter(|(_, v)| v.is_output)
    }

    /// Slot of the variable with this `varID` (local to the file).
    pub fn slot_by_var_id(&self, var_id: &str) -> Option<usize> {
        self.by_id.get(var_id).copied()
    }

    /// Slot of the variable with this `name` (the S-119 standard name for `isStdAIAA`
    /// variables). If several variables share a name, the first in the file wins and
    /// [`Model::warnings`] says so.
    pub fn slot_by_name(&self, name: &str) -> Option<usize> {
        self.by_name.get(name).copied()
    }

    /// Slot by S-119 `name` first, then by `varID` — the rule [`Model::run_check_case`] uses.
    ///
    /// Needed for files that put the standard name in the varID: twostage_aero.dml has
    /// `varID="totalCoefficientOfLift" name="liftCoefficient"` (marked `isStdAIAA`).
    pub fn slot(&self, name_or_var_id: &str) -> Option<usize> {
        self.slot_by_name(name_or_var_id)
            .or_else(|| self.slot_by_var_id(name_or_var_id))
    }

    /// A fresh workspace with every slot at its initial value (0 where none is given).
    pub fn workspace(&self) -> Workspace {
        let p = &self.program;
        let mut regs = Vec::with_capacity(self.initial.len() + p.consts.len() + p.temps);
        regs.extend_from_slice(&self.initial);
        regs.extend_from_slice(&p.consts);
        regs.resize(regs.capacity(), 0.0);
        Workspace {
            regs,
            vars: self.initial.len(),
            locs: vec![Located::default(); self.locators.len()],
        }
    }

    /// Put every slot of `ws` back to its initial value.
    pub fn reset(&self, ws: &mut Workspace) {
        if self.fits(ws) {
            ws.values_mut().copy_from_slice(&self.initial);
        } else {
            *ws = self.workspace();
        }
    }

    /// Whether `ws` has this model's shape (slots, constants, temporaries, locators).
    fn fits(&self, ws: &Workspace) -> bool {
        let p = &self.program;
        ws.vars == self.initial.len()
            && ws.regs.len() == ws.vars + p.consts.len() + p.temps
            && ws.locs.len() == self.locators.len()
    }

    /// Evaluate the model: with the inputs already set in `ws`, compute every computed slot in
    /// dependency order and apply every `minValue`/`maxValue` limit.
    ///
    /// Allocation-free. Fails with [`EvalError::NonFinite`] naming the varID of the first
    /// variable that comes out NaN or infinite (the workspace then holds the values computed
    /// before it).
    pub fn evaluate(&self, ws: &mut Workspace) -> Result<(), EvalError> {
        let n = self.initial.len();
        let p = &self.program;
        if !self.fits(ws) {
            return Err(EvalError::WorkspaceMismatch {
                file: self.source.clone(),
                expected: n,
                found: ws.vars,
            });
        }
        // Constants live in the workspace so that every operand is one register read; reloading
        // them makes a workspace of another model with the same sizes harmless.
        ws.regs[n..n + p.consts.len()].copy_from_slice(&p.consts);
        let program = eval::Program {
            ins: &p.ins,
            vars: n,
            locators: &self.locators,
            bps: &self.bps,
            gridded: &self.gridded,
            tables: &self.tables,
            ungridded: &self.ungridded,
        };
        eval::run(&program, &mut ws.regs, &mut ws.locs).map_err(|f| match f {
            Fault::NonFinite { var, value } => EvalError::NonFinite {
                file: self.source.clone(),
                var_id: self.vars[var].var_id.clone(),
                value,
            },
            Fault::NoBranch { var } => EvalError::NoPiecewiseBranch {
                file: self.source.clone(),
                var_id: self.vars[var].var_id.clone(),
            },
        })
    }

    /// The parsed `checkData` static shots.
    pub fn check_cases(&self) -> &[CheckCase] {
        &self.checks
    }

    /// Run one check case in a fresh workspace: set its inputs (converting units when the
    /// signal's units differ from the variable's), evaluate, and compare outputs and internal
    /// values.
    pub fn run_check_case(&self, case: &CheckCase) -> Result<CheckOutcome, EvalError> {
        let mut ws = self.workspace();
        let mut problems = Vec::new();
        for s in &case.inputs {
            match s.slot {
                Some(slot) => match self.to_var_units(s, slot, s.value) {
                    Ok((v, _)) => ws.set(slot, v),
                    Err(p) => problems.push(p.to_string()),
                },
                None => problems.push(format!("check input {:?} matches no variable", s.signal)),
            }
        }
        self.evaluate(&mut ws)?;
        let mut compare = |signals: &[CheckSignal], what: &str| {
            let mut out = Vec::new();
            for s in signals {
                let Some(slot) = s.slot else {
                    problems.push(format!("{what} {:?} matches no variable", s.signal));
                    continue;
                };
                match self.to_var_units(s, slot, s.value) {
                    Ok((expected, k)) => out.push(CheckComparison {
                        signal: s.signal.clone(),
                        expected,
                        actual: ws.get(slot),
                        tolerance: s.tolerance.map(|t| t * k),
                    }),
                    Err(p) => problems.push(p.to_string()),
                }
            }
            out
        };
        let outputs = compare(&case.outputs, "check output");
        let internal_values = compare(&case.internal_values, "internal value");
        Ok(CheckOutcome {
            name: case.name.clone(),
            outputs,
            internal_values,
            problems,
        })
    }

    /// Convert a check signal value to the variable's units; also returns the scale factor.
    fn to_var_units(
        &self,
        s: &CheckSignal,
        slot: usize,
        v: f64,
    ) -> Result<(f64, f64), UnconvertibleUnits> {
        let var_units = &self.vars[slot].units;
        let Some(su) = s.units.as_deref() else {
            return Ok((v, 1.0));
        };
        if su == var_units {
            return Ok((v, 1.0));
        }
        match (units::to_si(su), units::to_si(var_units)) {
            (Some((ks, os)), Some((kv, ov))) => Ok((((v * ks + os) - ov) / kv, ks / kv)),
            _ => Err(UnconvertibleUnits {
                signal: s.signal.clone(),
                signal_units: su.to_owned(),
                variable_units: var_units.clone(),
            }),
        }
    }

    /// Non-fatal findings while loading (constant expressions where numbers were expected,
    /// duplicate names, ...).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }
}

/// A check-case signal whose units the variable's cannot be converted from (a problem of the
/// check case, reported in its outcome).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "signal {signal:?} is in {signal_units:?} but the variable is in {variable_units:?}, and the units cannot be converted"
)]
struct UnconvertibleUnits {
    signal: String,
    signal_units: String,
    variable_units: String,
}

#[cfg(test)]
mod send_sync {
    fn assert_send_sync<T: Send + Sync>() {}
    #[test]
    fn model_is_send_and_sync() {
        assert_send_sync::<super::Model>();
        assert_send_sync::<super::Workspace>();
    }
}
