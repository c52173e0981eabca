//! A validated scenario, in SI: what `windaxis run`/`compare` fly. Parsed from a scenario file
//! by [`crate::scenario_file`] (docs/scenario-format.md, "Scenario files").

use std::path::{Path, PathBuf};

use windaxis_aero::actuator::Channel;
use windaxis_aero::aircraft::ControlLimits;
use windaxis_aero::data::ForceAxes;
use windaxis_aero::data::Variable;
use windaxis_aero::model::Controls;
use windaxis_core::earth::Earth;
use windaxis_core::integrate::adaptive::AdaptiveSettings;
use windaxis_core::wind::WindField;

use crate::AircraftSpec;
pub use crate::initial::Initial;
use crate::outputs::Output;
use crate::signals::Signal;

/// The default log start time: 2000-01-01T12:00:00Z (the J2000 epoch in UTC), ns since 1970.
pub const DEFAULT_START_TIME_UNIX_NS: u64 = 946_728_000_000_000_000;

/// Which aerodynamic model set a run flies (corrected, legacy, common-practice): the one enum
/// of windaxis-aero every command uses.
pub use windaxis_aero::model_set::ModelSet;

/// The kind of vehicle a scenario flies: an aircraft file (with its force axes), or a set of
/// DAVE-ML files, whose signals are those of the rigid body, the air and the wind only and whose
/// controls are its variables.
#[derive(Debug, Clone, Copy)]
pub(crate) enum VehicleKind {
    AircraftFile(ForceAxes),
    Daveml,
}

/// A derivative replaced by a constant (per rad, SI) in one model.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The field path as written, e.g. `aero.Cn.r2_per_rad`.
    pub field: String,
    pub coefficient: usize,
    pub variable: Variable,
    pub value: f64,
}

/// One model to run.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelRun {
    pub model: ModelSet,
    pub overrides: Vec<Override>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Integrator {
    Rk4 { step_s: f64 },
    Adaptive(AdaptiveSettings),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    pub duration_s: f64,
    pub integrator: Integrator,
    pub start_time_unix_ns: u64,
}

/// What a scripted input drives: an aircraft file's control channel or a DAVE-ML vehicle's
/// variable (by its S-119 `name` or `file:varID`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum InputTarget {
    Channel(Channel),
    Variable(String),
}

/// `[[inputs]]`: one time signal per target, every entry on it summed.
#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    pub target: InputTarget,
    pub signal: Signal,
}

/// Scripted inputs per control channel (added to the initial controls).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ChannelInputs {
    pub elevator: Signal,
    pub aileron: Signal,
    pub rudder: Signal,
    pub flap: Signal,
    pub throttle: Signal,
}

impl ChannelInputs {
    /// The signals of `inputs` on channels (variables are a DAVE-ML vehicle's, not channels).
    pub fn from_inputs(inputs: &[Input]) -> ChannelInputs {
        let mut out = ChannelInputs::default();
        for input in inputs {
            if let InputTarget::Channel(channel) = input.target {
                let slot = match channel {
                    Channel::Elevator => &mut out.elevator,
                    Channel::Aileron => &mut out.aileron,
                    Channel::Rudder => &mut out.rudder,
                    Channel::Flap => &mut out.flap,
                    Channel::Throttle => &mut out.throttle,
                };
                *slot = input.signal.clone();
            }
        }
        out
    }

    /// Controls = base + every channel's signal at t.
    #[inline]
    pub fn at(&self, base: &Controls, t: f64) -> Controls {
        Controls {
            elevator_rad: base.elevator_rad + self.elevator.value(t),
            aileron_rad: base.aileron_rad + self.aileron.value(t),
            rudder_rad: base.rudder_rad + self.rudder.value(t),
            flap_rad: base.flap_rad + self.flap.value(t),
            throttle: base.throttle + self.throttle.value(t),
        }
    }

    /// Every channel's breakpoints, sorted, without duplicates.
    pub fn breakpoints_s(&self) -> Vec<f64> {
        let mut v: Vec<f64> = [
            &self.elevator,
            &self.aileron,
            &self.rudder,
            &self.flap,
            &self.throttle,
        ]
        .iter()
        .flat_map(|s| s.breakpoints_s())
        .collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    }
}

/// The scenario's `[[feedback]]` blocks, validated and compiled (empty without feedback).
#[derive(Debug, Clone, PartialEq)]
pub struct Feedback {
    /// Block names in file order; block `i` is logged as `feedback.<names[i]>`.
    pub names: Vec<String>,
    pub blocks: Vec<windaxis_core::feedback::Block>,
    pub diagram: windaxis_core::feedback::BlockDiagram,
}

impl Feedback {
    /// No blocks.
    pub fn none() -> Feedback {
        Feedback {
            names: Vec::new(),
            blocks: Vec::new(),
            diagram: windaxis_core::feedback::BlockDiagram::compile(&[])
                .expect("an empty diagram compiles"),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.blocks.is_empty()
    }
}

/// A stop condition on a named signal.
#[derive(Debug, Clone, PartialEq)]
pub struct SignalLimit {
    pub signal: Output,
    pub name: String,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Stop {
    pub ground_contact: bool,
    pub limits: Vec<SignalLimit>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct OutputSettings {
    pub mcap: Option<PathBuf>,
    pub csv: Option<PathBuf>,
    pub log_rate_hz: f64,
    pub reference_latitude_deg: f64,
    pub reference_longitude_deg: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fit {
    DampedSinusoid,
    Exponential,
    None,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    pub signal: Output,
    pub signal_name: String,
    pub window_s: (f64, f64),
    pub fit: Fit,
}

/// A validated scenario of any vehicle kind: what it flies (`vehicle`: an
/// [`AircraftSetup`], or a [`crate::daveml_scenario::DavemlSetup`]) and everything every
/// scenario has, once. `Scenario` alone is an aircraft scenario (the default parameter); a DAVE-ML
/// one is [`crate::daveml_scenario::DavemlScenario`].
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario<V = AircraftSetup> {
    pub name: String,
    pub description: Option<String>,
    /// The scenario file and its text (attached to logs).
    pub path: PathBuf,
    pub text: String,
    pub vehicle: V,
    pub initial: Initial,
    /// `[earth]`: the Earth model flown over (default: flat, standard gravity).
    pub earth: Earth,
    pub wind: WindField,
    pub simulation: Simulation,
    /// `[[feedback]]` blocks, added to the pilot's inputs (an aircraft file's channels) or
    /// driving variables (a DAVE-ML vehicle's).
    pub feedback: Feedback,
    /// `[stop]`: ground contact and limits on signals the vehicle has.
    pub stop: Stop,
    pub output: OutputSettings,
}

impl<V> Scenario<V> {
    /// `out/<the scenario file's stem>.<extension>`: where a command writes what neither the
    /// command line nor `[output]` names.
    pub fn default_output(&self, extension: &str) -> PathBuf {
        let stem = self
            .path
            .file_stem()
            .map_or("run".into(), |n| n.to_string_lossy().into_owned());
        PathBuf::from("out").join(format!("{stem}.{extension}"))
    }
}

/// What every kind of vehicle a scenario flies says of itself.
pub trait VehicleSetup {
    /// The files the vehicle is read from (besides the scenario file), each with what it is.
    fn files(&self) -> Vec<(&'static str, &Path)>;
}

impl VehicleSetup for AircraftSetup {
    fn files(&self) -> Vec<(&'static str, &Path)> {
        vec![("the scenario's aircraft file", &self.aircraft_path)]
    }
}

/// What an aircraft scenario flies: the aircraft file, its model sets, the scripted inputs on
/// its channels, its control limits and actuators, and the fit `compare` makes.
#[derive(Debug, Clone, PartialEq)]
pub struct AircraftSetup {
    pub aircraft_path: PathBuf,
    pub aircraft_text: String,
    pub aircraft: AircraftSpec,
    pub models: Vec<ModelRun>,
    pub inputs: ChannelInputs,
    /// The aircraft's limits with the scenario's overrides applied.
    pub control_limits: ControlLimits,
    pub actuator_time_constant_s: f64,
    pub analysis: Analysis,
}
