//! A vehicle made of DAVE-ML files: the loads and mass properties of a set of S-119 models
//! (aero, propulsion, inertia, …), wired to the simulator by standard variable names.
//!
//! Wiring, decided once at load:
//! - a free variable of file k whose `name` is an output of an earlier file is fed from it
//!   (files are evaluated in the order given: a control law before the aero model it drives);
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
use windaxis_core::attitude::{EulerAngles, euler_from_matrix};
use windaxis_core::error::{MassError, ModelError};
use windaxis_core::mass::{InertiaComponents, MassProperties};
use windaxis_core::vehicle::{
    FlightCondition, LinearizedLoads, LoadModel, Loads, RateDotDependence,
};

use crate::{Model, Workspace, units};

/// Signals the simulator provides to DAVE-ML inputs, by S-119 standard name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SimSignal {
    TrueAirspeed,
    AngleOfAttack,
    AngleOfSideslip,
    BodyRateRoll,
    BodyRatePitch,
    BodyRateYaw,
    Mach,
    DynamicPressure,
    AltitudeMsl,
    SpeedOfSound,
    AirDensity,
    AmbientPressure,
    AmbientTemperature,
    EquivalentAirspeed,
    EulerRoll,
    EulerPitch,
    EulerYaw,
    Latitude,
    Longitude,
    LateralDeviation,
}

/// Sea-level density of the equivalent airspeed, kg/m³ (US 1976).
pub const SEA_LEVEL_DENSITY_KG_M3: f64 = 1.225;

impl SimSignal {
    /// S-119 standard names, with the SI unit the value is produced in.
    pub const ALL: [(SimSignal, &'static str, &'static str); 20] = [
        (SimSignal::TrueAirspeed, "trueAirspeed", "m_s"),
        (SimSignal::AngleOfAttack, "angleOfAttack", "rad"),
        (SimSignal::AngleOfSideslip, "angleOfSideslip", "rad"),
        (SimSignal::BodyRateRoll, "bodyAngularRate_Roll", "rad_s"),
        (SimSignal::BodyRatePitch, "bodyAngularRate_Pitch", "rad_s"),
        (SimSignal::BodyRateYaw, "bodyAngularRate_Yaw", "rad_s"),
        (SimSignal::Mach, "mach", "nd"),
        (SimSignal::DynamicPressure, "dynamicPressure", "Pa"),
        (SimSignal::AltitudeMsl, "altitudeMsl", "m"),
        (SimSignal::SpeedOfSound, "speedOfSound", "m_s"),
        (SimSignal::AirDensity, "airDensity", "kg_m3"),
        (SimSignal::AmbientPressure, "ambientPressure", "Pa"),
        (SimSignal::AmbientTemperature, "ambientTemperature", "K"),
        (SimSignal::EquivalentAirspeed, "equivalentAirspeed", "m_s"),
        (SimSignal::EulerRoll, "eulerAngle_Roll", "rad"),
        (SimSignal::EulerPitch, "eulerAngle_Pitch", "rad"),
        (SimSignal::EulerYaw, "eulerAngle_Yaw", "rad"),
        (SimSignal::Latitude, "geLatitude", "rad"),
        (SimSignal::Longitude, "geLongitude", "rad"),
        (SimSignal::LateralDeviation, "lateralDeviationError", "m"),
    ];

    pub fn by_name(name: &str) -> Option<SimSignal> {
        Self::ALL
            .iter()
            .find(|(_, n, _)| n.eq_ignore_ascii_case(name))
            .map(|(s, _, _)| *s)
    }

    /// The signal's value; `euler` holds this evaluation's Euler angles when a feed reads them.
    #[inline]
    fn value(self, f: &FlightCondition<'_>, euler: &EulerAngles) -> f64 {
        let a = f.air;
        match self {
            SimSignal::TrueAirspeed => a.airspeed_mps,
            SimSignal::AngleOfAttack => a.alpha_rad,
            SimSignal::AngleOfSideslip => a.beta_rad,
            SimSignal::BodyRateRoll => f.omega_air_body_rps.x,
            SimSignal::BodyRatePitch => f.omega_air_body_rps.y,
            SimSignal::BodyRateYaw => f.omega_air_body_rps.z,
            SimSignal::Mach => a.mach,
            SimSignal::DynamicPressure => a.dynamic_pressure_pa,
            SimSignal::AltitudeMsl => f.navigation.altitude_m,
            SimSignal::SpeedOfSound => a.speed_of_sound_mps,
            SimSignal::AirDensity => a.density_kg_m3,
            SimSignal::AmbientPressure => a.pressure_pa,
            SimSignal::AmbientTemperature => a.temperature_k,
            SimSignal::EquivalentAirspeed => {
                a.airspeed_mps * (a.density_kg_m3 / SEA_LEVEL_DENSITY_KG_M3).sqrt()
            }
            SimSignal::EulerRoll => euler.roll_rad,
            SimSignal::EulerPitch => euler.pitch_rad,
            SimSignal::EulerYaw => euler.yaw_rad,
            SimSignal::Latitude => f.navigation.latitude_rad,
            SimSignal::Longitude => f.navigation.longitude_rad,
            SimSignal::LateralDeviation => f.extra_states[LATERAL_DEVIATION_STATE],
        }
    }
}

/// Extra states of a DAVE-ML vehicle (after the 13 rigid-body states).
pub const EXTRA_STATES: usize = 1;
/// The extra state holding the lateral deviation from the course line, m.
pub const LATERAL_DEVIATION_STATE: usize = 0;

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
}

/// At most this many DAVE-ML variables are driven by time signals.
pub const MAX_DRIVEN_INPUTS: usize = 16;

/// The values of the time signals driving DAVE-ML variables (the vehicle's held inputs), in the
/// variables' own units, in the order of [`VehicleSpec::driven`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DrivenInputs(pub [f64; MAX_DRIVEN_INPUTS]);

/// Why a DAVE-ML vehicle cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VehicleError {
    #[error("`{0}` names no free variable of the vehicle's files")]
    UnknownConstant(String),
    #[error("at most {MAX_DRIVEN_INPUTS} DAVE-ML variables can be driven by signals, got {0}")]
    TooManyDriven(usize),
    #[error("constant `{variable}` is computed by {file}, it cannot be set")]
    ComputedConstant { variable: String, file: String },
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
}

/// One value in SI read from a workspace slot: si = raw · scale + offset.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Tap {
    model: usize,
    slot: usize,
    scale: f64,
    offset: f64,
}

impl Tap {
    #[inline]
    fn read(&self, ws: &[Workspace]) -> f64 {
        ws[self.model].get(self.slot) * self.scale + self.offset
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Source {
    Simulator(SimSignal),
    /// An output of an earlier file, copied raw with a unit change.
    Output(Tap),
}

/// A variable driven by a time signal: `base` is its constant value (None: fed each
/// evaluation, the signal added to the fed value).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Driven {
    model: usize,
    slot: usize,
    base: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Feed {
    model: usize,
    slot: usize,
    source: Source,
    /// raw = si · to_raw_scale + to_raw_offset
    to_raw_scale: f64,
    to_raw_offset: f64,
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

/// The vehicle, compiled: evaluation order, feeds and taps are slot indices.
#[derive(Debug, Clone)]
pub struct DavemlVehicle {
    models: Vec<Model>,
    feeds: Vec<Feed>,
    /// Whether a feed reads Euler angles (computed once per evaluation then).
    reads_euler: bool,
    driven: Vec<Driven>,
    course_rad: f64,
    taps: ForceTaps,
    mass: MassProperties,
    cg_wrt_mrc_m: Vector3<f64>,
    initial: Vec<Workspace>,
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
    /// The DAVE-ML workspaces of the last evaluation (one per file, in the vehicle's order).
    pub fn workspaces(&self) -> &[Workspace] {
        &self.workspaces
    }
}

fn stem(source_name: &str) -> &str {
    let base = source_name
        .rsplit(['/', '\\'])
        .next()
        .unwrap_or(source_name);
    base.strip_suffix(".dml").unwrap_or(base)
}

fn si_factors(model: &Model, slot: usize) -> Result<(f64, f64), VehicleError> {
    let v = &model.variables()[slot];
    units::to_si(&v.units).ok_or_else(|| VehicleError::Units {
        file: model.source_name().to_string(),
        var_id: v.var_id.clone(),
        name: v.name.clone(),
        units: v.units.clone(),
    })
}

impl DavemlVehicle {
    pub fn new(spec: VehicleSpec) -> Result<Self, VehicleError> {
        let models = spec.models;
        let mut initial: Vec<Workspace> = models.iter().map(Model::workspace).collect();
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
        }
        let constant_slots: Vec<(usize, usize)> = spec
            .constants
            .iter()
            .filter_map(|c| find_variable(&models, &c.variable))
            .collect();

        let mut feeds = Vec::new();
        for (k, model) in models.iter().enumerate() {
            for (slot, var) in model.inputs() {
                if constant_slots.contains(&(k, slot)) {
                    continue;
                }
                let source = match output_of(&models[..k], &var.name) {
                    Some((m, s)) => {
                        let (scale, offset) = si_factors(&models[m], s)?;
                        Source::Output(Tap {
                            model: m,
                            slot: s,
                            scale,
                            offset,
                        })
                    }
                    None => match SimSignal::by_name(&var.name) {
                        Some(signal) => Source::Simulator(signal),
                        None => continue,
                    },
                };
                let (scale, offset) = si_factors(model, slot)?;
                feeds.push(Feed {
                    model: k,
                    slot,
                    source,
                    to_raw_scale: 1.0 / scale,
                    to_raw_offset: -offset / scale,
                });
            }
        }

        let tap = |name: &str| -> Result<Option<Tap>, VehicleError> {
            match output_of(&models, name) {
                Some((model, slot)) => {
                    let (scale, offset) = si_factors(&models[model], slot)?;
                    Ok(Some(Tap {
                        model,
                        slot,
                        scale,
                        offset,
                    }))
                }
                None => Ok(None),
            }
        };
        let axes = |prefix: &str, names: [&str; 3]| -> Result<[Option<Tap>; 3], VehicleError> {
            Ok([
                tap(&format!("{prefix}{}", names[0]))?,
                tap(&format!("{prefix}{}", names[1]))?,
                tap(&format!("{prefix}{}", names[2]))?,
            ])
        };
        let xyz = ["X", "Y", "Z"];
        let lmn = ["Roll", "Pitch", "Yaw"];
        let taps = ForceTaps {
            body: axes("aeroBodyForceCoefficient_", xyz)?,
            lift: tap("totalCoefficientOfLift")?,
            drag: tap("totalCoefficientOfDrag")?,
            moment: axes("aeroBodyMomentCoefficient_", lmn)?,
            thrust: axes("thrustBodyForce_", xyz)?,
            thrust_moment: axes("thrustBodyMoment_", lmn)?,
            area: tap("referenceWingArea")?,
            span: tap("referenceWingSpan")?,
            chord: tap("referenceWingChord")?,
        };
        // A coefficient needs its reference quantity unless it is a constant 0 (the
        // cannonball lists Cl, Cm, Cn = 0 and no span or chord).
        let needed = |tap: &Option<Tap>| {
            tap.is_some_and(|t| {
                models[t.model].variables()[t.slot].is_computed
                    || initial[t.model].get(t.slot) != 0.0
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

        // Mass properties: the files evaluated once with their constants.
        let mut ws = initial.clone();
        for (model, w) in models.iter().zip(ws.iter_mut()) {
            model.evaluate(w).map_err(|e| VehicleError::Evaluation {
                file: model.source_name().to_string(),
                reason: e.to_string(),
            })?;
        }
        let read = |name: &str| -> Result<Option<f64>, VehicleError> {
            Ok(tap(name)?.map(|t| t.read(&ws)))
        };
        let mass_kg = read("totalMass")?.ok_or(VehicleError::NoMass)?;
        let component =
            |name: &str| -> Result<f64, VehicleError> { Ok(read(name)?.unwrap_or(0.0)) };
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
        let mass = MassProperties::new(mass_kg, inertia)?;
        let cg_wrt_mrc_m = Vector3::new(
            component("bodyPositionOfCmWrtMrc_X")?,
            component("bodyPositionOfCmWrtMrc_Y")?,
            component("bodyPositionOfCmWrtMrc_Z")?,
        );
        if spec.driven.len() > MAX_DRIVEN_INPUTS {
            return Err(VehicleError::TooManyDriven(spec.driven.len()));
        }
        let mut driven = Vec::new();
        for name in &spec.driven {
            let (model, slot) = find_variable(&models, name)
                .ok_or_else(|| VehicleError::UnknownConstant(name.clone()))?;
            if models[model].variables()[slot].is_computed {
                return Err(VehicleError::ComputedConstant {
                    variable: name.clone(),
                    file: models[model].source_name().to_string(),
                });
            }
            let fed = feeds.iter().any(|f| f.model == model && f.slot == slot);
            driven.push(Driven {
                model,
                slot,
                base: (!fed).then(|| initial[model].get(slot)),
            });
        }
        let reads_euler = feeds.iter().any(|f| {
            matches!(
                f.source,
                Source::Simulator(
                    SimSignal::EulerRoll | SimSignal::EulerPitch | SimSignal::EulerYaw
                )
            )
        });
        Ok(DavemlVehicle {
            models,
            feeds,
            reads_euler,
            driven,
            course_rad: spec.course_rad,
            taps,
            mass,
            cg_wrt_mrc_m,
            initial,
        })
    }

    pub fn models(&self) -> &[Model] {
        &self.models
    }

    /// Slot of a free variable by `name` or `file:varID` (for [`Self::set_constant`]).
    pub fn free_variable(&self, variable: &str) -> Option<(usize, usize)> {
        find_variable(&self.models, variable)
            .filter(|&(m, s)| !self.models[m].variables()[s].is_computed)
    }

    /// Holds a free variable at a new constant value (in its own units): what trim adjusts.
    /// Records made before keep their workspaces until [`VehicleDetail`] is recreated.
    pub fn set_constant(&mut self, (model, slot): (usize, usize), value: f64) {
        self.initial[model].set(slot, value);
        for d in &mut self.driven {
            if d.model == model && d.slot == slot && d.base.is_some() {
                d.base = Some(value);
            }
        }
    }

    /// The current constant value of a free variable.
    pub fn constant(&self, (model, slot): (usize, usize)) -> f64 {
        self.initial[model].get(slot)
    }

    /// CG position relative to the moment reference centre, body axes, m.
    pub fn cg_wrt_mrc_m(&self) -> Vector3<f64> {
        self.cg_wrt_mrc_m
    }

    /// Free variables that are marked `isInput` but fed by nothing (they keep their initial
    /// value): `(file, varID, name)`, for the run's report.
    pub fn unfed_inputs(&self) -> Vec<(String, String, String)> {
        let mut out = Vec::new();
        for (k, model) in self.models.iter().enumerate() {
            for (slot, var) in model.inputs() {
                if var.is_input && !self.feeds.iter().any(|f| f.model == k && f.slot == slot) {
                    out.push((
                        model.source_name().to_string(),
                        var.var_id.clone(),
                        var.name.clone(),
                    ));
                }
            }
        }
        out
    }

    #[inline]
    fn evaluate_files(
        &self,
        flight: &FlightCondition<'_>,
        inputs: &DrivenInputs,
        ws: &mut [Workspace],
    ) -> Result<(), ModelError> {
        // Once per evaluation, however many files read the angles.
        let euler = if self.reads_euler {
            euler_from_matrix(&flight.navigation.body_from_ned.transpose())
        } else {
            EulerAngles::default()
        };
        let mut feed = 0;
        for (k, model) in self.models.iter().enumerate() {
            while feed < self.feeds.len() && self.feeds[feed].model == k {
                let f = &self.feeds[feed];
                let si = match f.source {
                    Source::Simulator(signal) => signal.value(flight, &euler),
                    Source::Output(tap) => tap.read(ws),
                };
                ws[k].set(f.slot, si * f.to_raw_scale + f.to_raw_offset);
                feed += 1;
            }
            for (d, value) in self.driven.iter().zip(inputs.0) {
                if d.model == k {
                    let base = d.base.unwrap_or_else(|| ws[k].get(d.slot));
                    ws[k].set(d.slot, base + value);
                }
            }
            model
                .evaluate(&mut ws[k])
                .map_err(|e| ModelError::Model(e.to_string()))?;
        }
        Ok(())
    }
}

/// (file, slot) of a variable by `name` (case-sensitive first, then ignoring case) or by
/// `file:varID`.
fn find_variable(models: &[Model], variable: &str) -> Option<(usize, usize)> {
    if let Some((file, var_id)) = variable.split_once(':') {
        let file = file.strip_suffix(".dml").unwrap_or(file);
        return models.iter().enumerate().find_map(|(k, m)| {
            (stem(m.source_name()) == file)
                .then(|| m.slot_by_var_id(var_id))
                .flatten()
                .map(|s| (k, s))
        });
    }
    models
        .iter()
        .enumerate()
        .find_map(|(k, m)| m.slot_by_name(variable).map(|s| (k, s)))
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

impl LoadModel for DavemlVehicle {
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
        if detail.workspaces.len() != self.models.len() {
            detail.workspaces = self.initial.clone();
        }
        let ws = &mut detail.workspaces[..];
        self.evaluate_files(flight, inputs, ws)?;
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
    /// course-holding autopilot flies it, not the great circle).
    fn extra_state_derivatives(
        &self,
        flight: &FlightCondition<'_>,
        _inputs: &DrivenInputs,
        _detail: &VehicleDetail,
        out: &mut [f64],
    ) {
        let v = flight.navigation.velocity_ned_mps;
        let (s, c) = self.course_rad.sin_cos();
        out[LATERAL_DEVIATION_STATE] = -s * v.x + c * v.y;
    }
}
