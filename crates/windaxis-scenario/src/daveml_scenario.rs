//! Scenario files whose vehicle is a set of DAVE-ML files (docs/scenario-format.md, "DAVE-ML
//! vehicle scenarios"): the NESC check cases and anything written like them. They share
//! `[simulation]`, `[wind]` and `[output]` with aircraft scenarios and add `[vehicle]`,
//! `[earth]`, a geodetic `[initial]` and `[check]`.

use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use serde::Deserialize;
use toml::Spanned;
use windaxis_core::attitude::EulerAngles;
use windaxis_core::earth::geodetic::Geodetic;
use windaxis_core::earth::{Earth, RatesRelativeTo};
use windaxis_core::wind::WindField;
use windaxis_daveml::vehicle::Constant;

use crate::earth_file::{EarthRaw, validate_earth};
use crate::error::{
    At, Context, FileError, Num, NumArray, Str, first_given, name_of, rounded, span_of,
};
use crate::feedback_file::{BlockRaw, Targets, validate_feedback};
use crate::input_kinds::{KindKeys, Target, add_component, validate_kind};
use crate::scenario::{Feedback, OutputSettings, Simulation, Stop};
use crate::scenario_file::{
    OutputRaw, SCENARIO_SCHEMA_VERSION, SignalsOf, SimulationRaw, StopRaw, validate_output,
    validate_simulation, validate_stop,
};
use crate::signals::Signal;
use crate::units::{FOOT_M, KNOT_MPS, RAD_PER_DEG};
use crate::wind_file::{WindContext, WindRaw, validate_wind};
use windaxis_core::integrate::fixed::{FixedStep, GridError};

/// The environment variable naming a directory of NESC data (`models/`, `data/`), e.g. a full
/// copy of the NESC distribution; when set it replaces the repository's copy.
pub const NESC_DIR_VARIABLE: &str = "WINDAXIS_NESC_DIR";
/// The repository's own copy of the NESC data the shipped scenarios and the tests use
/// (data/nesc/PROVENANCE.md).
pub const SHIPPED_NESC_DIR: &str = "data/nesc";

/// The directory of the NESC data for a scenario in `scenario_dir`: `$WINDAXIS_NESC_DIR` when set
/// (and not empty); else the repository's copy: the nearest `data/nesc` in `scenario_dir` or a
/// directory above it, else `data/nesc` in the working directory, if it exists.
pub fn nesc_dir(scenario_dir: &Path) -> Option<PathBuf> {
    if let Some(d) = std::env::var_os(NESC_DIR_VARIABLE).filter(|d| !d.is_empty()) {
        return Some(PathBuf::from(d));
    }
    let absolute = scenario_dir.canonicalize().ok();
    absolute
        .iter()
        .flat_map(|a| a.ancestors())
        .map(|a| a.join(SHIPPED_NESC_DIR))
        .chain(std::iter::once(PathBuf::from(SHIPPED_NESC_DIR)))
        .find(|d| d.is_dir())
}

/// Resolves a path written in a scenario: absolute as is; relative against the scenario's
/// directory, then against [`nesc_dir`]. Returns every candidate tried when none exists.
pub fn resolve_data_path(dir: &Path, written: &str) -> Result<PathBuf, Vec<PathBuf>> {
    let p = Path::new(written);
    if p.is_absolute() {
        return if p.exists() {
            Ok(p.to_path_buf())
        } else {
            Err(vec![p.to_path_buf()])
        };
    }
    let nesc = nesc_dir(dir).unwrap_or_else(|| PathBuf::from(SHIPPED_NESC_DIR));
    let tried = vec![dir.join(p), nesc.join(p)];
    match tried.iter().find(|c| c.exists()) {
        Some(found) => Ok(found.clone()),
        None => Err(tried),
    }
}

/// How the initial velocity is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InitialVelocity {
    /// Relative to the Earth, local NED components.
    Ned(Vector3<f64>),
    /// Relative to the Earth, body components.
    Body(Vector3<f64>),
}

/// A steady, wings-level trim: the state follows from the unknowns (α and the adjusted
/// variables) that zero the accelerations relative to local NED (docs/scenario-format.md).
#[derive(Debug, Clone, PartialEq)]
pub struct TrimCondition {
    pub position: Geodetic,
    /// True airspeed relative to the air mass.
    pub airspeed_mps: f64,
    pub heading_rad: f64,
    pub flight_path_rad: f64,
    /// DAVE-ML free variables the trim adjusts (`name` or `file:varID`).
    pub adjust: Vec<String>,
    pub residuals: TrimResiduals,
    /// Whether the flight keeps the adjusted values (`[trim] keep_adjusted`, default true);
    /// otherwise they return to their values before the trim and only the state is used.
    pub keep_adjusted: bool,
}

/// Which accelerations the trim zeroes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrimResiduals {
    /// u̇, ẇ, q̇.
    Longitudinal,
    /// u̇, v̇, ẇ, ṗ, q̇, ṙ.
    All,
}

/// How the run starts.
#[derive(Debug, Clone, PartialEq)]
pub enum CaseInitial {
    State(GeodeticInitial),
    Trim(TrimCondition),
}

/// A time signal added to a DAVE-ML variable (in its own units).
#[derive(Debug, Clone, PartialEq)]
pub struct DrivenInput {
    pub variable: String,
    pub signal: Signal,
}

#[derive(Debug, Clone, PartialEq)]
pub struct GeodeticInitial {
    pub position: Geodetic,
    pub velocity: InitialVelocity,
    /// Attitude relative to local NED.
    pub euler: EulerAngles,
    pub body_rates_rps: Vector3<f64>,
    pub rates_relative_to: RatesRelativeTo,
}

/// What `check-case` compares against.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CheckSpec {
    pub references: Vec<PathBuf>,
    /// The first reference found nowhere: an error for `check-case`, a note for the commands
    /// that do not compare.
    pub missing_reference: Option<FileError>,
    /// Floors (column units) replacing the default floors: tolerance = max(spread, floor).
    pub floors: Vec<(String, f64)>,
    /// Columns to compare (empty: every column ours and a reference have in common).
    pub variables: Vec<String>,
    /// tolerance = max((1 + spread_margin) · spread, floor).
    pub spread_margin: f64,
}

/// A validated DAVE-ML vehicle scenario, SI.
#[derive(Debug, Clone)]
pub struct DavemlScenario {
    pub name: String,
    pub description: Option<String>,
    pub path: PathBuf,
    pub text: String,
    pub vehicle_files: Vec<PathBuf>,
    pub constants: Vec<Constant>,
    /// DAVE-ML variables written as extra CSV columns (`[vehicle] log`).
    pub logged: Vec<String>,
    /// Signals on DAVE-ML variables, one per variable (components summed).
    pub inputs: Vec<DrivenInput>,
    /// `[vehicle.feed_start_s]`: simulator-fed variables fed only from a time on, s.
    pub feed_start_s: Vec<(String, f64)>,
    pub earth: Earth,
    pub initial: CaseInitial,
    pub wind: WindField,
    pub simulation: Simulation,
    /// `[stop]`: ground contact and limits on the signals every vehicle has.
    pub stop: Stop,
    pub output: OutputSettings,
    pub check: CheckSpec,
    /// `[[feedback]]` blocks; block channel c drives `feedback_variables[c]`.
    pub feedback: Feedback,
    pub feedback_variables: Vec<String>,
    /// Where the file names DAVE-ML variables, for errors found when the files are wired.
    pub sites: VariableSites,
}

/// Which key of a scenario names a DAVE-ML variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VariableRole {
    /// A `[vehicle.set]` key.
    Set,
    /// A `[[vehicle.inputs]]` `variable`.
    Input,
    /// A `[trim] adjust` entry.
    Adjust,
    /// A `[[feedback]]` block's `channel`.
    Feedback,
    /// A `[vehicle] log` entry.
    Log,
    /// A `[vehicle.feed_start_s]` key.
    FeedStart,
}

/// Where a scenario names DAVE-ML variables and asks for a trim: a name that turns out unknown or
/// computed once the files are wired, or a trim that fails, is reported at its key
/// (FILE:LINE:COL: FIELD: REASON).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VariableSites {
    variables: Vec<(VariableRole, String, FileError)>,
    /// `[initial] mode = "trim"`: where the trim condition is stated.
    trim_condition: Option<FileError>,
}

impl VariableSites {
    fn add(&mut self, role: VariableRole, name: &str, site: FileError) {
        self.variables.push((role, name.to_owned(), site));
    }

    /// The error `reason` at the scenario's trim condition (`initial.mode`).
    pub fn trim_error(&self, reason: impl Into<String>) -> Option<FileError> {
        self.trim_condition
            .as_ref()
            .map(|site| site.clone().with_reason(reason.into()))
    }

    /// The error `reason` at the first place `name` is named in `role`.
    pub fn error(
        &self,
        role: VariableRole,
        name: &str,
        reason: impl Into<String>,
    ) -> Option<FileError> {
        self.variables
            .iter()
            .find(|(r, n, _)| *r == role && n == name)
            .map(|(_, _, site)| site.clone().with_reason(reason.into()))
    }
}

/// Whether a scenario file's text is a DAVE-ML vehicle scenario (it has a `[vehicle]` table).
pub fn is_daveml_scenario(text: &str) -> bool {
    toml::from_str::<toml::Table>(text).is_ok_and(|t| t.contains_key("vehicle"))
}

pub fn load_daveml_scenario(path: &Path) -> Result<DavemlScenario, FileError> {
    parse_daveml_scenario(&crate::error::read_text(path)?, path)
}

pub fn parse_daveml_scenario(text: &str, path: &Path) -> Result<DavemlScenario, FileError> {
    let file = path.display().to_string();
    let ctx = Context { file: &file, text };
    let raw: Raw = toml::from_str(text).map_err(|e| ctx.toml_error(&e))?;
    let top = At::new(ctx, "", 0..0);
    top.check_header(
        &raw.schema_version,
        SCENARIO_SCHEMA_VERSION,
        "scenario",
        &raw.name,
    )?;
    let dir = path.parent().unwrap_or(Path::new(""));
    let mut sites = VariableSites::default();
    let (vehicle_files, constants) = validate_vehicle(&top, &raw.vehicle, dir, &mut sites)?;
    let mut logged = Vec::new();
    if let Some(log) = &raw.vehicle.get_ref().log {
        let vat = top.child("vehicle", raw.vehicle.span());
        for (i, name) in log.get_ref().iter().enumerate() {
            let site = vat.err(&format!("log[{i}]"), name.span(), "");
            if logged.contains(name.get_ref()) {
                return Err(site.with_reason(format!("`{}` is logged twice", name.get_ref())));
            }
            sites.add(VariableRole::Log, name.get_ref(), site);
            logged.push(name.get_ref().clone());
        }
    }
    let earth = validate_earth(&top, &raw.earth)?;
    let initial = validate_initial(&top, &raw.initial, &raw.trim, &mut sites)?;
    let wind = match &raw.wind {
        // The mean wind only: turbulence and gusts need an aircraft's trim and span.
        Some(w) => validate_wind(&top, w, &WindContext::default())?,
        None => WindField::Calm,
    };
    let (simulation, grid) = validate_simulation(&top, &raw.simulation)?;
    let inputs = validate_inputs(&top, &raw.vehicle, grid.as_ref(), &mut sites)?;
    let feed_start_s = validate_feed_starts(&top, &raw.vehicle, grid.as_ref(), &mut sites)?;
    let mut targets = Targets::Variables(Vec::new());
    let feedback = validate_feedback(&top, &raw.feedback, &mut targets)?;
    let feedback_variables = match targets {
        Targets::Variables(names) => names,
        Targets::Channels(_) => Vec::new(),
    };
    for (i, block) in raw.feedback.iter().flatten().enumerate() {
        if let Some(c) = block.get_ref().channel() {
            let at = top.child(&format!("feedback[{i}]"), block.span());
            sites.add(
                VariableRole::Feedback,
                c.get_ref(),
                at.err("channel", c.span(), ""),
            );
        }
    }
    let stop = validate_stop(&top, &raw.stop, SignalsOf::Daveml)?;
    let output = validate_output(&top, &raw.output, dir, &simulation)?;
    let check = validate_check(&top, &raw.check, dir)?;
    Ok(DavemlScenario {
        name: raw.name.into_inner(),
        description: raw.description,
        path: path.to_path_buf(),
        text: text.to_owned(),
        vehicle_files,
        constants,
        logged,
        inputs,
        feed_start_s,
        earth,
        initial,
        wind,
        simulation,
        stop,
        output,
        check,
        feedback,
        feedback_variables,
        sites,
    })
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    schema_version: Spanned<i64>,
    name: Str,
    description: Option<String>,
    vehicle: Spanned<VehicleRaw>,
    earth: Option<Spanned<EarthRaw>>,
    initial: Spanned<InitialRaw>,
    trim: Option<Spanned<TrimRaw>>,
    wind: Option<Spanned<WindRaw>>,
    simulation: Spanned<SimulationRaw>,
    stop: Option<Spanned<StopRaw>>,
    output: Option<Spanned<OutputRaw>>,
    check: Option<Spanned<CheckRaw>>,
    feedback: Option<Vec<Spanned<BlockRaw>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct VehicleRaw {
    daveml: Spanned<Vec<Str>>,
    log: Option<Spanned<Vec<Str>>>,
    set: Option<Spanned<std::collections::BTreeMap<String, Spanned<toml::Value>>>>,
    feed_start_s: Option<Spanned<std::collections::BTreeMap<String, Spanned<toml::Value>>>>,
    inputs: Option<Vec<Spanned<DrivenRaw>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DrivenRaw {
    variable: Option<Str>,
    kind: Option<Str>,
    start_s: Option<Num>,
    amplitude: Option<Num>,
    width_s: Option<Num>,
    unit_s: Option<Num>,
    duration_s: Option<Num>,
    frequency_hz: Option<Num>,
    phase_deg: Option<Num>,
    start_frequency_hz: Option<Num>,
    end_frequency_hz: Option<Num>,
    sweep: Option<Str>,
    switch: Option<Str>,
}

impl DrivenRaw {
    fn kind_keys(&self) -> KindKeys<'_> {
        KindKeys {
            kind: &self.kind,
            start_s: &self.start_s,
            width_s: &self.width_s,
            unit_s: &self.unit_s,
            duration_s: &self.duration_s,
            frequency_hz: &self.frequency_hz,
            phase_deg: &self.phase_deg,
            start_frequency_hz: &self.start_frequency_hz,
            end_frequency_hz: &self.end_frequency_hz,
            sweep: &self.sweep,
            switch: &self.switch,
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TrimRaw {
    adjust: Spanned<Vec<Str>>,
    zero: Option<Str>,
    keep_adjusted: Option<Spanned<bool>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct InitialRaw {
    mode: Option<Str>,
    airspeed_mps: Option<Num>,
    airspeed_fps: Option<Num>,
    airspeed_kt: Option<Num>,
    heading_deg: Option<Num>,
    flight_path_deg: Option<Num>,
    latitude_deg: Option<Num>,
    longitude_deg: Option<Num>,
    altitude_m: Option<Num>,
    altitude_ft: Option<Num>,
    velocity_ned_mps: Option<NumArray>,
    velocity_ned_fps: Option<NumArray>,
    velocity_body_mps: Option<NumArray>,
    velocity_body_fps: Option<NumArray>,
    euler_deg: Option<NumArray>,
    body_rates_dps: Option<NumArray>,
    body_rates_relative_to: Option<Str>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CheckRaw {
    references: Option<Spanned<Vec<Str>>>,
    variables: Option<Spanned<Vec<Str>>>,
    floor: Option<Spanned<toml::Table>>,
    spread_margin: Option<Num>,
}

fn validate_vehicle(
    top: &At<'_>,
    raw: &Spanned<VehicleRaw>,
    dir: &Path,
    sites: &mut VariableSites,
) -> Result<(Vec<PathBuf>, Vec<Constant>), FileError> {
    let at = top.child("vehicle", raw.span());
    let r = raw.get_ref();
    if r.daveml.get_ref().is_empty() {
        return Err(at.err("daveml", r.daveml.span(), "list at least one DAVE-ML file"));
    }
    let mut files = Vec::new();
    for (i, f) in r.daveml.get_ref().iter().enumerate() {
        let path = resolve_data_path(dir, f.get_ref()).map_err(|tried| {
            at.err(
                &format!("daveml[{i}]"),
                f.span(),
                format!(
                    "cannot find `{}` (tried {}; set {NESC_DIR_VARIABLE} to the directory holding the NESC models)",
                    f.get_ref(),
                    tried.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")
                ),
            )
        })?;
        files.push(path);
    }
    let mut constants = Vec::new();
    if let Some(set) = &r.set {
        let set_at = at.child("set", set.span());
        for (key, value) in set.get_ref() {
            let v = match value.get_ref() {
                toml::Value::Float(x) => *x,
                toml::Value::Integer(n) => *n as f64,
                other => {
                    return Err(set_at.err(
                        key,
                        value.span(),
                        format!(
                            "expected a number (in the variable's own units), got a {}",
                            other.type_str()
                        ),
                    ));
                }
            };
            if !v.is_finite() {
                return Err(set_at.err(key, value.span(), format!("{v} is not a finite number")));
            }
            sites.add(VariableRole::Set, key, set_at.err(key, value.span(), ""));
            constants.push(Constant {
                variable: key.clone(),
                value: v,
            });
        }
    }
    Ok((files, constants))
}

/// `[vehicle.feed_start_s]`: variable → time (s, ≥ 0; on the RK4 step grid).
fn validate_feed_starts(
    top: &At<'_>,
    vehicle: &Spanned<VehicleRaw>,
    grid: Option<&FixedStep>,
    sites: &mut VariableSites,
) -> Result<Vec<(String, f64)>, FileError> {
    let Some(table) = &vehicle.get_ref().feed_start_s else {
        return Ok(Vec::new());
    };
    let at = top
        .child("vehicle", vehicle.span())
        .child("feed_start_s", table.span());
    let mut starts = Vec::new();
    for (key, value) in table.get_ref() {
        let t = match value.get_ref() {
            toml::Value::Float(x) => *x,
            toml::Value::Integer(n) => *n as f64,
            other => {
                return Err(at.err(
                    key,
                    value.span(),
                    format!("expected a time in s, got a {}", other.type_str()),
                ));
            }
        };
        if !(t.is_finite() && t >= 0.0) {
            return Err(at.err(
                key,
                value.span(),
                format!("the feed start must be a finite time ≥ 0 s, got {t}"),
            ));
        }
        if let Some(grid) = grid
            && let Err(GridError::BreakpointOffGrid {
                step_s,
                nearest_below_s,
                nearest_above_s,
                ..
            }) = grid.check_breakpoints(&[t])
        {
            return Err(at.err(
                key,
                value.span(),
                format!(
                    "the feed of `{key}` starts at t = {} s, which is not on the {} s step grid of integrator = \"rk4\"; nearest valid times are {} s and {} s",
                    rounded(t),
                    rounded(step_s),
                    rounded(nearest_below_s),
                    rounded(nearest_above_s)
                ),
            ));
        }
        sites.add(VariableRole::FeedStart, key, at.err(key, value.span(), ""));
        starts.push((key.clone(), t));
    }
    Ok(starts)
}

const RATE_FRAMES: [(RatesRelativeTo, &str); 3] = [
    (RatesRelativeTo::Earth, "earth"),
    (RatesRelativeTo::Inertial, "inertial"),
    (RatesRelativeTo::Ned, "ned"),
];

fn validate_initial(
    top: &At<'_>,
    raw: &Spanned<InitialRaw>,
    trim: &Option<Spanned<TrimRaw>>,
    sites: &mut VariableSites,
) -> Result<CaseInitial, FileError> {
    let at = top.child("initial", raw.span());
    let r = raw.get_ref();
    let angle = |key: &'static str, n: &Option<Num>, limit: f64| -> Result<f64, FileError> {
        let Some(n) = n else { return Ok(0.0) };
        let v = at.finite(key, n)?;
        if v.abs() > limit {
            return Err(at.err(
                key,
                n.span(),
                format!("must be within −{limit}…{limit} degrees, got {v}"),
            ));
        }
        Ok(v * RAD_PER_DEG)
    };
    let latitude_rad = angle("latitude_deg", &r.latitude_deg, 90.0)?;
    let longitude_rad = angle("longitude_deg", &r.longitude_deg, 180.0)?;
    let altitude_m = at
        .required(&[
            ("altitude_m", &r.altitude_m, 1.0),
            ("altitude_ft", &r.altitude_ft, FOOT_M),
        ])?
        .value;
    let position = Geodetic {
        latitude_rad,
        longitude_rad,
        altitude_m,
    };
    let is_trim = match &r.mode {
        Some(m) => name_of(&[(false, "state"), (true, "trim")], m, &at, "mode")?,
        None => false,
    };
    let trim_keys = [
        ("airspeed_mps", span_of(&r.airspeed_mps)),
        ("airspeed_fps", span_of(&r.airspeed_fps)),
        ("airspeed_kt", span_of(&r.airspeed_kt)),
        ("heading_deg", span_of(&r.heading_deg)),
        ("flight_path_deg", span_of(&r.flight_path_deg)),
    ];
    if is_trim {
        let state_keys = [
            ("velocity_ned_mps", span_of(&r.velocity_ned_mps)),
            ("velocity_ned_fps", span_of(&r.velocity_ned_fps)),
            ("velocity_body_mps", span_of(&r.velocity_body_mps)),
            ("velocity_body_fps", span_of(&r.velocity_body_fps)),
            ("euler_deg", span_of(&r.euler_deg)),
            ("body_rates_dps", span_of(&r.body_rates_dps)),
            ("body_rates_relative_to", span_of(&r.body_rates_relative_to)),
        ];
        if let Some((key, span)) = first_given(&state_keys) {
            return Err(at.err(key, span, format!("`{key}` belongs to mode = \"state\"; a trim is steady and wings level, its state follows from `airspeed_*`, `heading_deg` and `flight_path_deg`")));
        }
        let airspeed = at.required(&[
            ("airspeed_mps", &r.airspeed_mps, 1.0),
            ("airspeed_fps", &r.airspeed_fps, FOOT_M),
            ("airspeed_kt", &r.airspeed_kt, KNOT_MPS),
        ])?;
        let airspeed_mps = at.positive(&airspeed, "the airspeed")?;
        let heading_rad = angle("heading_deg", &r.heading_deg, 360.0)?;
        let flight_path_rad = angle("flight_path_deg", &r.flight_path_deg, 89.0)?;
        let Some(trim) = trim else {
            return Err(at.err_here("mode = \"trim\" needs a [trim] table naming the DAVE-ML variables to adjust (`adjust = [...]`)"));
        };
        let adjust: Vec<String> = trim
            .get_ref()
            .adjust
            .get_ref()
            .iter()
            .map(|a| a.get_ref().clone())
            .collect();
        if adjust.is_empty() {
            return Err(top.child("trim", trim.span()).err(
                "adjust",
                trim.get_ref().adjust.span(),
                "name at least one DAVE-ML variable to adjust",
            ));
        }
        let tat = top.child("trim", trim.span());
        for (i, a) in trim.get_ref().adjust.get_ref().iter().enumerate() {
            let site = tat.err(&format!("adjust[{i}]"), a.span(), "");
            sites.add(VariableRole::Adjust, a.get_ref(), site);
        }
        if let Some(mode) = &r.mode {
            sites.trim_condition = Some(at.err("mode", mode.span(), ""));
        }
        let residuals = match &trim.get_ref().zero {
            Some(z) => name_of(
                &[
                    (TrimResiduals::Longitudinal, "longitudinal"),
                    (TrimResiduals::All, "all"),
                ],
                z,
                &tat,
                "zero",
            )?,
            None => TrimResiduals::Longitudinal,
        };
        return Ok(CaseInitial::Trim(TrimCondition {
            position,
            airspeed_mps,
            heading_rad,
            flight_path_rad,
            adjust,
            residuals,
            keep_adjusted: trim
                .get_ref()
                .keep_adjusted
                .as_ref()
                .is_none_or(|k| *k.get_ref()),
        }));
    }
    if let Some((key, span)) = first_given(&trim_keys) {
        return Err(at.err(key, span, format!("`{key}` belongs to mode = \"trim\"")));
    }
    if let Some(t) = trim {
        return Err(top.err(
            "trim",
            t.span(),
            "[trim] applies to [initial] mode = \"trim\" only",
        ));
    }
    let ned = at.vector3(
        &[
            ("velocity_ned_mps", &r.velocity_ned_mps, 1.0),
            ("velocity_ned_fps", &r.velocity_ned_fps, FOOT_M),
        ],
        "[north, east, down]",
    )?;
    let body = at.vector3(
        &[
            ("velocity_body_mps", &r.velocity_body_mps, 1.0),
            ("velocity_body_fps", &r.velocity_body_fps, FOOT_M),
        ],
        "[u, v, w]",
    )?;
    let velocity = match (ned, body) {
        (Some(_), Some((_, key, span))) => {
            return Err(at.err(
                key,
                span,
                "give the velocity once: in NED (`velocity_ned_*`) or in body axes (`velocity_body_*`)",
            ));
        }
        (Some((v, ..)), None) => InitialVelocity::Ned(v),
        (None, Some((v, ..))) => InitialVelocity::Body(v),
        (None, None) => InitialVelocity::Ned(Vector3::zeros()),
    };
    let euler = at.degrees3("euler_deg", &r.euler_deg, "[roll, pitch, yaw]")?;
    let body_rates_rps = at.degrees3("body_rates_dps", &r.body_rates_dps, "[p, q, r]")?;
    let rates_relative_to = match &r.body_rates_relative_to {
        Some(s) => name_of(&RATE_FRAMES, s, &at, "body_rates_relative_to")?,
        None => RatesRelativeTo::Earth,
    };
    Ok(CaseInitial::State(GeodeticInitial {
        position,
        velocity,
        euler: EulerAngles {
            roll_rad: euler.x,
            pitch_rad: euler.y,
            yaw_rad: euler.z,
        },
        body_rates_rps,
        rates_relative_to,
    }))
}

fn validate_check(
    top: &At<'_>,
    raw: &Option<Spanned<CheckRaw>>,
    dir: &Path,
) -> Result<CheckSpec, FileError> {
    let Some(raw) = raw else {
        return Ok(CheckSpec::default());
    };
    let at = top.child("check", raw.span());
    let r = raw.get_ref();
    let mut spec = CheckSpec::default();
    if let Some(refs) = &r.references {
        for (i, f) in refs.get_ref().iter().enumerate() {
            match resolve_data_path(dir, f.get_ref()) {
                Ok(path) => spec.references.push(path),
                Err(tried) => {
                    let missing = at.err(
                        &format!("references[{i}]"),
                        f.span(),
                        format!(
                            "cannot find `{}` (tried {}; set {NESC_DIR_VARIABLE} to the directory holding the NESC data)",
                            f.get_ref(),
                            tried.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")
                        ),
                    );
                    spec.missing_reference.get_or_insert(missing);
                }
            }
        }
    }
    if let Some(n) = &r.spread_margin {
        let v = at.finite("spread_margin", n)?;
        if !(0.0..=1.0).contains(&v) {
            return Err(at.err(
                "spread_margin",
                n.span(),
                format!("must be within 0…1 (a fraction of the spread), got {v}"),
            ));
        }
        spec.spread_margin = v;
    }
    if let Some(vars) = &r.variables {
        spec.variables = vars.get_ref().iter().map(|v| v.get_ref().clone()).collect();
    }
    if let Some(tol) = &r.floor {
        let tol_at = at.child("floor", tol.span());
        for (key, value) in tol.get_ref() {
            let v = match value {
                toml::Value::Float(x) => *x,
                toml::Value::Integer(n) => *n as f64,
                other => {
                    return Err(tol_at.err(
                        key,
                        tol.span(),
                        format!(
                            "expected a number (the column's units), got a {}",
                            other.type_str()
                        ),
                    ));
                }
            };
            if !(v.is_finite() && v >= 0.0) {
                return Err(tol_at.err(
                    key,
                    tol.span(),
                    format!("must be a finite number ≥ 0, got {v}"),
                ));
            }
            spec.floors.push((key.clone(), v));
        }
    }
    Ok(spec)
}

fn validate_inputs(
    top: &At<'_>,
    vehicle: &Spanned<VehicleRaw>,
    grid: Option<&FixedStep>,
    sites: &mut VariableSites,
) -> Result<Vec<DrivenInput>, FileError> {
    let mut out: Vec<DrivenInput> = Vec::new();
    let Some(entries) = &vehicle.get_ref().inputs else {
        return Ok(out);
    };
    let vat = top.child("vehicle", vehicle.span());
    for (i, e) in entries.iter().enumerate() {
        let at = vat.child(&format!("inputs[{i}]"), e.span());
        let r = e.get_ref();
        let Some(variable) = &r.variable else {
            return Err(at.missing("variable", &[]).with_reason(
                "missing field `variable` (the S-119 `name` or `file:varID` of a free variable)"
                    .to_owned(),
            ));
        };
        sites.add(
            VariableRole::Input,
            variable.get_ref(),
            at.err("variable", variable.span(), ""),
        );
        let variable = variable.get_ref().clone();
        // In the variable's own units, added to it as is: no conversion.
        let amplitude = || match &r.amplitude {
            Some(a) => at.finite("amplitude", a),
            None => Err(at.missing("amplitude", &[]).with_reason(format!(
                "missing field `amplitude`: an input on {variable} needs its amplitude"
            ))),
        };
        let target = Target {
            key: "variable",
            name: &variable,
            amplitude_key: "amplitude",
        };
        let component = validate_kind(&at, &r.kind_keys(), &target, amplitude, grid)?;
        let index = match out.iter().position(|d| d.variable == variable) {
            Some(k) => k,
            None => {
                out.push(DrivenInput {
                    variable: variable.clone(),
                    signal: Signal::default(),
                });
                out.len() - 1
            }
        };
        add_component(
            &at,
            &r.kind_keys(),
            &target,
            &mut out[index].signal,
            component,
        )?;
    }
    Ok(out)
}
