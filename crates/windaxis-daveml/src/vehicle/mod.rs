//! A vehicle made of DAVE-ML files: the loads and mass properties of a set of S-119 models
//! (aero, propulsion, inertia, …), wired to the simulator by standard variable names.
//!
//! Wiring, decided once at load:
//! - a free variable of file k whose `name` is an output of an earlier file is fed from it
//!   (files are evaluated in the order given: a control law before the aero model it drives);
//!   a file that outputs no loads or mass properties, reads no output of such a file and feeds
//!   a later file is a control law: it runs as a [`DavemlLaw`] on the core controller seam
//!   ([`windaxis_core::feedback::Controlled`], the mechanism scenario block diagrams use), its
//!   outputs commanding the inputs of the files it feeds;
//! - otherwise, if its `name` is a simulator signal ([`SimSignal`], matched ignoring case so
//!   `altitudeMSL` is `altitudeMsl`), it is fed from the flight condition, converted from SI
//!   to the variable's units;
//! - otherwise it keeps its `initialValue` or a constant the scenario sets
//!   ([`VehicleSpec::constants`], by `name` or `file:varID`).
//!
//! Loads read from the files' outputs (first file wins per name): body force coefficients
//! `aeroBodyForceCoefficient_X/Y/Z`, or `totalCoefficientOfLift`/`totalCoefficientOfDrag`
//! (wind axes: drag along −v_air, lift along −z of the stability axes) with
//! `aeroBodyForceCoefficient_Y`; moment coefficients `aeroBodyMomentCoefficient_Roll/Pitch/Yaw`
//! (scaled by `referenceWingArea`, `referenceWingSpan`, `referenceWingChord`); dimensional
//! `thrustBodyForce_X/Y/Z` and `thrustBodyMoment_Roll/Pitch/Yaw`. Moments are about the moment
//! reference centre and moved to the CG with `bodyPositionOfCmWrtMrc_X/Y/Z` (body axes, the CG
//! relative to the MRC): M_cg = M_mrc − d × F.
//!
//! Mass properties (`totalMass`, `bodyMomentOfInertia_*`, `bodyProductOfInertia_*`) are the
//! outputs of the files evaluated once at load, with the constants applied.

use nalgebra::Vector3;
use windaxis_core::error::{MassError, ModelError};
use windaxis_core::feedback::{Controlled, ControlledDetail, FeedbackError, MAX_CHANNELS};
use windaxis_core::mass::{InertiaComponents, MassProperties};
use windaxis_core::vehicle::{
    FlightCondition, LinearizedLoads, LoadModel, Loads, RateDotDependence,
};

use crate::{HeldInput, Model, VariableInfo, Workspace};
use chain::{Chain, Driven, Feed, Source, Tap};

mod chain;
mod law;
mod signals;

pub use law::{DavemlLaw, LawWorkspaces};
pub use signals::{EXTRA_STATES, LATERAL_DEVIATION_STATE, SEA_LEVEL_DENSITY_KG_M3, SimSignal};

/// A DAVE-ML variable set to a constant by the scenario, in the variable's own units.
#[derive(Debug, Clone, PartialEq)]
pub struct Constant {
    /// S-119 `name`, or `file:varID` (file = the file name without directories, with or
    /// without `.dml`).
    pub variable: String,
    pub value: f64,
}

/// What a vehicle is made of.
#[derive(Debug, Clone, Default)]
pub struct VehicleSpec {
    pub models: Vec<Model>,
    pub constants: Vec<Constant>,
    /// Variables driven by the scenario's time signals (`name` or `file:varID`), in the order
    /// of [`DrivenInputs`]: each is its fed or constant value plus the signal.
    pub driven: Vec<String>,
    /// The true course of the line `lateralDeviationError` is measured from (the line passes
    /// through the initial position), rad.
    pub course_rad: f64,
    /// Variables fed by a simulator signal (`name` or `file:varID`) that are fed only from a
    /// time on, s: before it they keep their initial or constant value, and an integrated
    /// signal (`lateralDeviationError`) is held at 0 and integrated from then on.
    pub feed_start_s: Vec<(String, f64)>,
}

/// At most this many DAVE-ML variables are driven by time signals.
pub const MAX_DRIVEN_INPUTS: usize = 16;

/// The vehicle's held inputs: the values of the time signals driving DAVE-ML variables (in the
/// variables' own units, in the order of [`VehicleSpec::driven`]) and the control law's
/// commands (SI, one per input a law output feeds; added by the controller seam).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DrivenInputs {
    pub signals: [f64; MAX_DRIVEN_INPUTS],
    pub commands: [f64; MAX_CHANNELS],
    /// The time these inputs were sampled at, s (the fixed-step RK4 samples once per step and
    /// holds them through its stages): what the feed starts of [`VehicleSpec::feed_start_s`]
    /// switch on, so that they switch exactly as a step input does.
    pub time_s: f64,
}

/// Why a DAVE-ML vehicle cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VehicleError {
    #[error("`{0}` names no free variable of the vehicle's files")]
    UnknownConstant(String),
    #[error("at most {MAX_DRIVEN_INPUTS} DAVE-ML variables can be driven by signals, got {0}")]
    TooManyDriven(usize),
    #[error("constant `{variable}` is computed by {file}, it cannot be set")]
    ComputedConstant { variable: String, file: String },
    #[error("`{0}` names no free variable of the vehicle's files, so no signal can drive it")]
    UnknownDriven(String),
    #[error("`{variable}` is computed by {file}: a signal can drive only a free variable")]
    ComputedDriven { variable: String, file: String },
    #[error(
        "{file}: variable `{var_id}` ({name}) has units `{units}` that cannot be converted to SI"
    )]
    Units {
        file: String,
        var_id: String,
        name: String,
        units: String,
    },
    #[error("{file}: evaluating the model at load failed: {reason}")]
    Evaluation { file: String, reason: String },
    #[error("no file gives `totalMass`")]
    NoMass,
    #[error("mass properties: {0}")]
    Mass(#[from] MassError),
    #[error("aerodynamic coefficients given, but no file gives `{0}`")]
    MissingReference(&'static str),
    #[error("the control law files command {0} variables: at most {MAX_CHANNELS} are supported")]
    TooManyCommands(usize),
    #[error("control law: {0}")]
    Feedback(#[from] FeedbackError),
    #[error("`{0}` names no free variable of the vehicle's files, so its feed cannot start later")]
    UnknownFeedStart(String),
    #[error(
        "`{0}` is not fed by a simulator signal (see the signal table), so its feed cannot start later"
    )]
    UnfedFeedStart(String),
}

const XYZ: [&str; 3] = ["X", "Y", "Z"];
const LMN: [&str; 3] = ["Roll", "Pitch", "Yaw"];
/// S-119 names (and, below, name prefixes) of the outputs the vehicle reads as loads or mass
/// properties.
const LOAD_NAMES: [&str; 9] = [
    "totalCoefficientOfLift",
    "totalCoefficientOfDrag",
    "referenceWingArea",
    "referenceWingSpan",
    "referenceWingChord",
    "totalMass",
    "bodyProductOfInertia_XY",
    "bodyProductOfInertia_ZX",
    "bodyProductOfInertia_YZ",
];
const LOAD_PREFIXES: [&str; 6] = [
    "aeroBodyForceCoefficient_",
    "aeroBodyMomentCoefficient_",
    "thrustBodyForce_",
    "thrustBodyMoment_",
    "bodyMomentOfInertia_",
    "bodyPositionOfCmWrtMrc_",
];

/// Whether the vehicle reads output `name` as a load or mass property.
fn is_load_name(name: &str) -> bool {
    LOAD_NAMES.iter().any(|n| n.eq_ignore_ascii_case(name))
        || LOAD_PREFIXES.iter().any(|p| {
            name.get(..p.len())
                .is_some_and(|head| head.eq_ignore_ascii_case(p))
        })
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct ForceTaps {
    body: [Option<Tap>; 3],
    lift: Option<Tap>,
    drag: Option<Tap>,
    moment: [Option<Tap>; 3],
    thrust: [Option<Tap>; 3],
    thrust_moment: [Option<Tap>; 3],
    area: Option<Tap>,
    span: Option<Tap>,
    chord: Option<Tap>,
}

/// The airframe: the files that give loads and mass properties (aero, propulsion, inertia),
/// whatever commands its inputs.
#[derive(Debug, Clone)]
pub struct DavemlPlant {
    chain: Chain,
    course_rad: f64,
    /// From when the lateral deviation is integrated (held at 0 before), s.
    lateral_deviation_start_s: f64,
    taps: ForceTaps,
    mass: MassProperties,
    cg_wrt_mrc_m: Vector3<f64>,
}

/// The loads split by source, for output (aero forces are what the NESC tables list).
#[derive(Debug, Clone, Default)]
pub struct VehicleDetail {
    workspaces: Vec<Workspace>,
    pub aero_force_body_n: Vector3<f64>,
    /// Aerodynamic moment about the CG.
    pub aero_moment_body_nm: Vector3<f64>,
    pub thrust_force_body_n: Vector3<f64>,
}

impl VehicleDetail {
    /// The airframe files' workspaces of the last evaluation (the vehicle's files that are not
    /// a control law, in order).
    pub fn workspaces(&self) -> &[Workspace] {
        &self.workspaces
    }
}

/// Which part of the vehicle a file went to, and its index there.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Part {
    Law(usize),
    Plant(usize),
}

/// The vehicle: the airframe with the control law in the loop, through the controller seam.
#[derive(Debug, Clone)]
pub struct DavemlVehicle {
    closed: Controlled<DavemlPlant, DavemlLaw>,
    /// Where each file of [`VehicleSpec::models`] went, in the scenario's order.
    parts: Vec<Part>,
}

/// A record's detail: the airframe's, the law's commands and workspaces.
pub type DavemlDetail = ControlledDetail<VehicleDetail, LawWorkspaces>;

/// A free variable of the vehicle: the file (index in [`VehicleSpec::models`]) and the slot.
pub type VariableRef = (usize, usize);

fn stem(source_name: &str) -> &str {
    let base = source_name
        .rsplit(['/', '\\'])
        .next()
        .unwrap_or(source_name);
    base.strip_suffix(".dml").unwrap_or(base)
}

/// Files that form the control law: each outputs no load or mass name, reads no output of a
/// non-law file, and feeds a later file. `set[k]` lists file k's constant slots.
fn law_files(models: &[Model], set: &[Vec<usize>]) -> Vec<bool> {
    let mut law = vec![false; models.len()];
    for k in 0..models.len() {
        let outputs_loads = models[k].outputs().any(|(_, v)| is_load_name(&v.name));
        let reads_airframe = models[k].inputs().any(|(slot, v)| {
            !set[k].contains(&slot)
                && output_of(&models[..k], &v.name).is_some_and(|(m, _)| !law[m])
        });
        let feeds_later = (k + 1..models.len()).any(|j| {
            models[j].inputs().any(|(slot, v)| {
                !set[j].contains(&slot)
                    && output_of(&models[..j], &v.name).is_some_and(|(m, _)| m == k)
            })
        });
        law[k] = !outputs_loads && !reads_airframe && feeds_later;
    }
    law
}

impl DavemlVehicle {
    pub fn new(spec: VehicleSpec) -> Result<Self, VehicleError> {
        let models = spec.models;
        let mut initial: Vec<Workspace> = models.iter().map(Model::workspace).collect();
        let mut set: Vec<Vec<usize>> = vec![Vec::new(); models.len()];
        for c in &spec.constants {
            let (model, slot) = find_variable(&models, &c.variable)
                .ok_or_else(|| VehicleError::UnknownConstant(c.variable.clone()))?;
            if models[model].variables()[slot].is_computed {
                return Err(VehicleError::ComputedConstant {
                    variable: c.variable.clone(),
                    file: models[model].source_name().to_string(),
                });
            }
            initial[model].set(slot, c.value);
            set[model].push(slot);
        }
        let at_load = evaluated_at_load(&models, &initial)?;
        let mass = mass_properties(&models, &at_load)?;

        let is_law = law_files(&models, &set);
        let parts: Vec<Part> = (0..models.len())
            .map(|k| {
                let before = is_law[..k].iter().filter(|&&l| l == is_law[k]).count();
                if is_law[k] {
                    Part::Law(before)
                } else {
                    Part::Plant(before)
                }
            })
            .collect();
        let pick = |law: bool| -> (Vec<Model>, Vec<Workspace>, Vec<(usize, usize)>) {
            let mut part = (Vec::new(), Vec::new(), Vec::new());
            for k in (0..models.len()).filter(|&k| is_law[k] == law) {
                let local = part.0.len();
                part.0.push(models[k].clone());
                part.1.push(initial[k].clone());
                part.2.extend(set[k].iter().map(|&slot| (local, slot)));
            }
            part
        };
        let (law_models, law_initial, law_held) = pick(true);
        let (plant_models, plant_initial, plant_held) = pick(false);

        // Feeds of each part; a law output read by the airframe becomes a command channel.
        let mut commands: Vec<Tap> = Vec::new();
        let mut law_feeds = Vec::new();
        let mut plant_feeds = Vec::new();
        for (k, model) in models.iter().enumerate() {
            for (slot, var) in model.inputs() {
                if set[k].contains(&slot) {
                    continue;
                }
                let source = match output_of(&models[..k], &var.name) {
                    Some((m, s)) => match (parts[m], parts[k]) {
                        (Part::Law(lm), Part::Law(_)) => {
                            Source::Output(Tap::new(&law_models, lm, s)?)
                        }
                        (Part::Plant(pm), Part::Plant(_)) => {
                            Source::Output(Tap::new(&plant_models, pm, s)?)
                        }
                        (Part::Law(lm), Part::Plant(_)) => {
                            let tap = Tap::new(&law_models, lm, s)?;
                            let c = commands.iter().position(|t| *t == tap).unwrap_or_else(|| {
                                commands.push(tap);
                                commands.len() - 1
                            });
                            Source::Command(c)
                        }
                        (Part::Plant(_), Part::Law(_)) => {
                            unreachable!("law_files: a law file reads no airframe output")
                        }
                    },
                    None => match SimSignal::by_name(&var.name) {
                        Some(signal) => Source::Simulator(signal),
                        None => continue,
                    },
                };
                match parts[k] {
                    Part::Law(l) => law_feeds.push(Feed::new(&law_models, l, slot, source)?),
                    Part::Plant(p) => plant_feeds.push(Feed::new(&plant_models, p, slot, source)?),
                }
            }
        }
        if commands.len() > MAX_CHANNELS {
            return Err(VehicleError::TooManyCommands(commands.len()));
        }
        let mut lateral_deviation_start_s = f64::NEG_INFINITY;
        let mut deviation_fed_late = false;
        for (name, start_s) in &spec.feed_start_s {
            let (model, slot) = find_variable(&models, name)
                .ok_or_else(|| VehicleError::UnknownFeedStart(name.clone()))?;
            let (local, feeds) = match parts[model] {
                Part::Law(l) => (l, &mut law_feeds),
                Part::Plant(p) => (p, &mut plant_feeds),
            };
            let feed = feeds
                .iter_mut()
                .find(|f| f.model == local && f.slot == slot)
                .filter(|f| matches!(f.source, Source::Simulator(_)))
                .ok_or_else(|| VehicleError::UnfedFeedStart(name.clone()))?;
            feed.start_s = *start_s;
            if feed.source == Source::Simulator(SimSignal::LateralDeviation) {
                // Several late feeds of the deviation: it is integrated from the earliest.
                lateral_deviation_start_s = if deviation_fed_late {
                    lateral_deviation_start_s.min(*start_s)
                } else {
                    *start_s
                };
                deviation_fed_late = true;
            }
        }

        if spec.driven.len() > MAX_DRIVEN_INPUTS {
            return Err(VehicleError::TooManyDriven(spec.driven.len()));
        }
        let (mut law_driven, mut plant_driven) = (Vec::new(), Vec::new());
        for (signal, name) in spec.driven.iter().enumerate() {
            let (model, slot) = find_variable(&models, name)
                .ok_or_else(|| VehicleError::UnknownDriven(name.clone()))?;
            if models[model].variables()[slot].is_computed {
                return Err(VehicleError::ComputedDriven {
                    variable: name.clone(),
                    file: models[model].source_name().to_string(),
                });
            }
            let (local, feeds, driven) = match parts[model] {
                Part::Law(l) => (l, &law_feeds, &mut law_driven),
                Part::Plant(p) => (p, &plant_feeds, &mut plant_driven),
            };
            let fed = feeds.iter().any(|f| f.model == local && f.slot == slot);
            driven.push(Driven {
                signal,
                model: local,
                slot,
                base: (!fed).then(|| initial[model].get(slot)),
            });
        }

        let plant_chain = Chain::new(
            plant_models,
            plant_initial,
            plant_held,
            plant_feeds,
            plant_driven,
        );
        let taps = force_taps(&plant_chain)?;
        let cg_wrt_mrc_m = cg_wrt_mrc_m(&models, &at_load)?;
        let plant = DavemlPlant {
            chain: plant_chain,
            course_rad: spec.course_rad,
            lateral_deviation_start_s,
            taps,
            mass,
            cg_wrt_mrc_m,
        };
        let law = DavemlLaw::new(
            Chain::new(law_models, law_initial, law_held, law_feeds, law_driven),
            commands,
        );
        let actuated = vec![false; law.commands.len()];
        let closed = Controlled::new(plant, law, EXTRA_STATES, add_command, &actuated)?;
        Ok(DavemlVehicle { closed, parts })
    }

    fn chain(&self, part: Part) -> (&Chain, usize) {
        match part {
            Part::Law(l) => (&self.closed.controller.chain, l),
            Part::Plant(p) => (&self.closed.inner.chain, p),
        }
    }

    /// The file at `index` of [`VehicleSpec::models`].
    pub fn model(&self, index: usize) -> &Model {
        let (chain, local) = self.chain(self.parts[index]);
        &chain.models[local]
    }

    /// Whether file `index` runs as the control law.
    pub fn is_law(&self, index: usize) -> bool {
        matches!(self.parts[index], Part::Law(_))
    }

    /// A free variable by `name` or `file:varID` (for [`Self::set_constant`]).
    pub fn free_variable(&self, variable: &str) -> Option<VariableRef> {
        let files: Vec<&Model> = (0..self.parts.len()).map(|k| self.model(k)).collect();
        find_variable_in(&files, variable).filter(|&(m, s)| !files[m].variables()[s].is_computed)
    }

    /// Any variable (free or computed) by `name` or `file:varID`: what a log can read.
    pub fn any_variable(&self, variable: &str) -> Option<VariableRef> {
        let files: Vec<&Model> = (0..self.parts.len()).map(|k| self.model(k)).collect();
        find_variable_in(&files, variable)
    }

    /// A variable's value (its own units) as of the evaluation that filled `detail`.
    pub fn value(&self, detail: &DavemlDetail, (model, slot): VariableRef) -> f64 {
        let (workspaces, local) = match self.parts[model] {
            Part::Law(l) => (detail.scratch.workspaces(), l),
            Part::Plant(p) => (detail.inner.workspaces(), p),
        };
        // A record not evaluated yet has no workspaces.
        workspaces.get(local).map_or(f64::NAN, |w| w.get(slot))
    }

    /// Every file's table inputs that the evaluation which filled `detail` found where the
    /// file holds its tables ([`Model::held_inputs`]), in the scenario's file order.
    pub fn held_inputs(&self, detail: &DavemlDetail) -> Vec<(VariableRef, HeldInput)> {
        (0..self.parts.len())
            .flat_map(|model| {
                let workspace = match self.parts[model] {
                    Part::Law(l) => detail.scratch.workspaces().get(l),
                    Part::Plant(p) => detail.inner.workspaces().get(p),
                };
                workspace
                    .map(|ws| self.model(model).held_inputs(ws))
                    .unwrap_or_default()
                    .into_iter()
                    .map(move |h| ((model, h.slot), h))
            })
            .collect()
    }

    /// What the file says about a variable.
    pub fn variable(&self, (model, slot): VariableRef) -> &VariableInfo {
        &self.model(model).variables()[slot]
    }

    /// Holds a free variable at a new constant value (in its own units): what trim adjusts.
    /// Records made before keep their workspaces until their detail is recreated.
    pub fn set_constant(&mut self, (model, slot): VariableRef, value: f64) {
        match self.parts[model] {
            Part::Law(l) => self.closed.controller.chain.set_constant(l, slot, value),
            Part::Plant(p) => self.closed.inner.chain.set_constant(p, slot, value),
        }
    }

    /// The current constant value of a free variable.
    pub fn constant(&self, (model, slot): VariableRef) -> f64 {
        let (chain, local) = self.chain(self.parts[model]);
        chain.constant(local, slot)
    }

    /// CG position relative to the moment reference centre, body axes, m.
    pub fn cg_wrt_mrc_m(&self) -> Vector3<f64> {
        self.closed.inner.cg_wrt_mrc_m
    }

    /// Free variables that are marked `isInput` but neither fed nor set by the scenario or the
    /// trim (they keep their initial value): `(file, varID, name)`, for the run's report. A
    /// law's commands count as feeds.
    pub fn unfed_inputs(&self) -> Vec<(String, String, String)> {
        self.closed
            .controller
            .chain
            .unfed_inputs()
            .chain(self.closed.inner.chain.unfed_inputs())
            .collect()
    }
}

fn add_command(inputs: &mut DrivenInputs, channel: usize, value: f64) {
    inputs.commands[channel] += value;
}

/// Each file evaluated once at its initial values and constants (nothing fed): what the mass
/// properties are read from.
fn evaluated_at_load(
    models: &[Model],
    initial: &[Workspace],
) -> Result<Vec<Workspace>, VehicleError> {
    let mut ws = initial.to_vec();
    for (model, w) in models.iter().zip(ws.iter_mut()) {
        model.evaluate(w).map_err(|e| VehicleError::Evaluation {
            file: model.source_name().to_string(),
            reason: e.to_string(),
        })?;
    }
    Ok(ws)
}

/// An output by S-119 name, read from the files evaluated at load, in SI.
fn read_at_load(
    models: &[Model],
    ws: &[Workspace],
    name: &str,
) -> Result<Option<f64>, VehicleError> {
    match output_of(models, name) {
        Some((m, s)) => Ok(Some(Tap::new(models, m, s)?.read(ws))),
        None => Ok(None),
    }
}

fn mass_properties(models: &[Model], ws: &[Workspace]) -> Result<MassProperties, VehicleError> {
    let read = |name: &str| read_at_load(models, ws, name);
    let mass_kg = read("totalMass")?.ok_or(VehicleError::NoMass)?;
    let component = |name: &str| -> Result<f64, VehicleError> { Ok(read(name)?.unwrap_or(0.0)) };
    let inertia = InertiaComponents {
        ixx_kg_m2: component("bodyMomentOfInertia_Roll")?,
        iyy_kg_m2: component("bodyMomentOfInertia_Pitch")?,
        izz_kg_m2: component("bodyMomentOfInertia_Yaw")?,
        // S-119 products of inertia are ∫xy dm etc., the sign convention of
        // `InertiaComponents` (the tensor carries −Ixy).
        ixy_kg_m2: component("bodyProductOfInertia_XY")?,
        ixz_kg_m2: component("bodyProductOfInertia_ZX")?,
        iyz_kg_m2: component("bodyProductOfInertia_YZ")?,
    };
    Ok(MassProperties::new(mass_kg, inertia)?)
}

/// `bodyPositionOfCmWrtMrc_X/Y/Z` at load, m (absent = 0).
fn cg_wrt_mrc_m(models: &[Model], ws: &[Workspace]) -> Result<Vector3<f64>, VehicleError> {
    let mut d = Vector3::zeros();
    for (v, axis) in d.iter_mut().zip(XYZ) {
        *v = read_at_load(models, ws, &format!("bodyPositionOfCmWrtMrc_{axis}"))?.unwrap_or(0.0);
    }
    Ok(d)
}

/// The airframe's load outputs, and a check that the reference lengths coefficients need are
/// there.
fn force_taps(chain: &Chain) -> Result<ForceTaps, VehicleError> {
    let models = &chain.models;
    let tap = |name: &str| -> Result<Option<Tap>, VehicleError> {
        output_of(models, name)
            .map(|(m, s)| Tap::new(models, m, s))
            .transpose()
    };
    let axes = |prefix: &str, names: [&str; 3]| -> Result<[Option<Tap>; 3], VehicleError> {
        Ok([
            tap(&format!("{prefix}{}", names[0]))?,
            tap(&format!("{prefix}{}", names[1]))?,
            tap(&format!("{prefix}{}", names[2]))?,
        ])
    };
    let taps = ForceTaps {
        body: axes("aeroBodyForceCoefficient_", XYZ)?,
        lift: tap("totalCoefficientOfLift")?,
        drag: tap("totalCoefficientOfDrag")?,
        moment: axes("aeroBodyMomentCoefficient_", LMN)?,
        thrust: axes("thrustBodyForce_", XYZ)?,
        thrust_moment: axes("thrustBodyMoment_", LMN)?,
        area: tap("referenceWingArea")?,
        span: tap("referenceWingSpan")?,
        chord: tap("referenceWingChord")?,
    };
    // A coefficient needs its reference quantity unless it is a constant 0 (the cannonball
    // lists Cl, Cm, Cn = 0 and no span or chord).
    let needed = |tap: &Option<Tap>| {
        tap.is_some_and(|t| {
            models[t.model].variables()[t.slot].is_computed
                || chain.constant(t.model, t.slot) != 0.0
        })
    };
    let requirements = [
        (
            taps.body
                .iter()
                .chain(&taps.moment)
                .chain([&taps.lift, &taps.drag])
                .any(needed),
            taps.area,
            "referenceWingArea",
        ),
        (needed(&taps.moment[1]), taps.chord, "referenceWingChord"),
        (
            needed(&taps.moment[0]) || needed(&taps.moment[2]),
            taps.span,
            "referenceWingSpan",
        ),
    ];
    for (required, reference, name) in requirements {
        if required && reference.is_none() {
            return Err(VehicleError::MissingReference(name));
        }
    }
    Ok(taps)
}

/// (file, slot) of a variable by `name` or by `file:varID`. By name, the first file where it is
/// a free variable wins (a law's output `rudderDeflection` and the aero file's input of that name:
/// the input), else the first file that has it.
fn find_variable(models: &[Model], variable: &str) -> Option<(usize, usize)> {
    find_variable_in(&models.iter().collect::<Vec<_>>(), variable)
}

fn find_variable_in(models: &[&Model], variable: &str) -> Option<(usize, usize)> {
    if let Some((file, var_id)) = variable.split_once(':') {
        let file = file.strip_suffix(".dml").unwrap_or(file);
        return models.iter().enumerate().find_map(|(k, m)| {
            (stem(m.source_name()) == file)
                .then(|| m.slot_by_var_id(var_id))
                .flatten()
                .map(|s| (k, s))
        });
    }
    let named = || {
        models
            .iter()
            .enumerate()
            .filter_map(|(k, m)| m.slot_by_name(variable).map(|s| (k, s)))
    };
    named()
        .find(|&(k, s)| !models[k].variables()[s].is_computed)
        .or_else(|| named().next())
}

/// The first file (in order) whose `isOutput` variable has this `name` (ignoring case).
fn output_of(models: &[Model], name: &str) -> Option<(usize, usize)> {
    models.iter().enumerate().find_map(|(k, m)| {
        m.outputs()
            .find(|(_, v)| v.name.eq_ignore_ascii_case(name))
            .map(|(s, _)| (k, s))
    })
}

#[inline]
fn read3(taps: &[Option<Tap>; 3], ws: &[Workspace]) -> Vector3<f64> {
    Vector3::from_fn(|i, _| taps[i].map_or(0.0, |t| t.read(ws)))
}

impl LoadModel for DavemlPlant {
    type Controls = DrivenInputs;
    type Detail = VehicleDetail;

    fn mass(&self) -> &MassProperties {
        &self.mass
    }

    fn rate_dot_dependence(&self) -> RateDotDependence {
        // No α̇/β̇ signal is offered to the files (`SimSignal`), so the loads cannot depend on them.
        RateDotDependence::Independent
    }

    fn loads(
        &self,
        flight: &FlightCondition<'_>,
        inputs: &DrivenInputs,
        detail: &mut VehicleDetail,
    ) -> Result<LinearizedLoads, ModelError> {
        if detail.workspaces.len() != self.chain.models.len() {
            detail.workspaces = self.chain.workspaces();
        }
        let ws = &mut detail.workspaces[..];
        self.chain.evaluate(flight, inputs, ws)?;
        let t = &self.taps;
        let air = flight.air;
        let qs = air.dynamic_pressure_pa * t.area.map_or(0.0, |a| a.read(ws));
        let (sa, ca, sb, cb) = (air.sin_alpha, air.cos_alpha, air.sin_beta, air.cos_beta);
        let mut coefficient = read3(&t.body, ws);
        if t.lift.is_some() || t.drag.is_some() {
            let lift = t.lift.map_or(0.0, |x| x.read(ws));
            let drag = t.drag.map_or(0.0, |x| x.read(ws));
            // −D x_w − L z_s, x_w = (cα cβ, sβ, sα cβ), z_s = (−sα, 0, cα).
            coefficient += Vector3::new(
                -drag * ca * cb + lift * sa,
                -drag * sb,
                -drag * sa * cb - lift * ca,
            );
        }
        let aero_force = coefficient * qs;
        let lengths = Vector3::new(
            t.span.map_or(0.0, |x| x.read(ws)),
            t.chord.map_or(0.0, |x| x.read(ws)),
            t.span.map_or(0.0, |x| x.read(ws)),
        );
        let aero_moment_mrc = read3(&t.moment, ws).component_mul(&lengths) * qs;
        let thrust = read3(&t.thrust, ws);
        let thrust_moment_mrc = read3(&t.thrust_moment, ws);
        let d = self.cg_wrt_mrc_m;
        let aero_moment = aero_moment_mrc - d.cross(&aero_force);
        detail.aero_force_body_n = aero_force;
        detail.aero_moment_body_nm = aero_moment;
        detail.thrust_force_body_n = thrust;
        Ok(LinearizedLoads {
            value: Loads {
                force_body_n: aero_force + thrust,
                moment_body_nm: aero_moment + thrust_moment_mrc - d.cross(&thrust),
            },
            ..LinearizedLoads::default()
        })
    }

    /// The lateral deviation is integrated from the ground velocity: its rate is the velocity
    /// component to the right of the course, in local NED (a line of constant course, as a
    /// course-holding autopilot flies it, not the great circle). Before its feed starts
    /// ([`VehicleSpec::feed_start_s`]) it is held at 0.
    fn extra_state_derivatives(
        &self,
        flight: &FlightCondition<'_>,
        inputs: &DrivenInputs,
        _detail: &VehicleDetail,
        out: &mut [f64],
    ) {
        if inputs.time_s < self.lateral_deviation_start_s {
            out[LATERAL_DEVIATION_STATE] = 0.0;
            return;
        }
        let v = flight.navigation.velocity_ned_mps;
        let (s, c) = self.course_rad.sin_cos();
        out[LATERAL_DEVIATION_STATE] = -s * v.x + c * v.y;
    }
}

/// The airframe with its law in the loop (delegates to the controller seam).
impl LoadModel for DavemlVehicle {
    type Controls = DrivenInputs;
    type Detail = DavemlDetail;

    fn mass(&self) -> &MassProperties {
        self.closed.mass()
    }

    fn rate_dot_dependence(&self) -> RateDotDependence {
        self.closed.rate_dot_dependence()
    }

    fn uses_air_angles(&self) -> bool {
        self.closed.uses_air_angles()
    }

    #[inline]
    fn loads(
        &self,
        flight: &FlightCondition<'_>,
        inputs: &DrivenInputs,
        detail: &mut DavemlDetail,
    ) -> Result<LinearizedLoads, ModelError> {
        self.closed.loads(flight, inputs, detail)
    }

    #[inline]
    fn finish_detail(
        &self,
        flight: &FlightCondition<'_>,
        loads: &Loads,
        inputs: &DrivenInputs,
        detail: &mut DavemlDetail,
    ) -> Result<(), ModelError> {
        self.closed.finish_detail(flight, loads, inputs, detail)
    }

    #[inline]
    fn extra_state_derivatives(
        &self,
        flight: &FlightCondition<'_>,
        inputs: &DrivenInputs,
        detail: &DavemlDetail,
        out: &mut [f64],
    ) {
        self.closed
            .extra_state_derivatives(flight, inputs, detail, out)
    }
}
