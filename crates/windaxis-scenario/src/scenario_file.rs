//! Scenario files (docs/scenario-format.md, "Scenario files"): the TOML schema, its validation
//! against the aircraft it flies, and conversion to a [`Scenario`] in SI.
//!
//! Every table denies unknown keys; every problem is a [`FileError`] at the offending key
//! (`FILE:LINE:COLUMN: FIELD: REASON`). Errors of the aircraft file pass through unchanged (they
//! name the aircraft file).

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::Spanned;
use windaxis_aero::aircraft::{ChannelLimits, ControlLimits};
use windaxis_aero::data::{AXIAL, ForceAxes, ModelKind, Variable, coefficient_name};
use windaxis_aero::model_set::SET_NAMES;
use windaxis_core::integrate::adaptive::{AdaptiveError, AdaptiveSettings};
use windaxis_core::integrate::fixed::{FixedStep, GridError};
use windaxis_core::wind::WindField;

use crate::aircraft_file::{TERM_KEYS, force_axes_name, parse_aircraft};
use crate::earth_file::{EarthRaw, validate_earth};
use crate::error::{
    At, Context, FileError, Num, NumArray, Str, join, key_span, name_of, optional, rounded,
    span_of, spelling_list, suggestions,
};
use crate::initial_file::validate_initial;
use crate::inputs_file::validate_inputs;
use crate::outputs::Output;
use crate::scenario::{
    AircraftSetup, Analysis, ChannelInputs, DEFAULT_START_TIME_UNIX_NS, Fit, Integrator, ModelRun,
    ModelSet, OutputSettings, Override, Scenario, SignalLimit, Simulation, Stop, VehicleKind,
};
use crate::units::{DEG_PER_RAD, RAD_PER_DEG};
use crate::wind_file::WindContext;
use crate::wind_file::WindRaw;

/// The scenario-file schema version this crate reads.
pub const SCENARIO_SCHEMA_VERSION: i64 = 1;
/// Default RK4 step, s.
pub const DEFAULT_STEP_S: f64 = 0.01;
/// Default relative and absolute tolerances of the adaptive integrator.
pub const DEFAULT_TOLERANCE: f64 = 1e-9;
/// Default log rate, Hz.
pub const DEFAULT_LOG_RATE_HZ: f64 = 50.0;
/// Default actuator time constant τ, s.
pub const DEFAULT_ACTUATOR_TIME_CONSTANT_S: f64 = 0.05;
/// Default map position of the flat-Earth origin, deg.
pub const DEFAULT_REFERENCE_LATITUDE_DEG: f64 = 37.4;
pub const DEFAULT_REFERENCE_LONGITUDE_DEG: f64 = -122.1;
/// Default `[analysis]` signal.
pub const DEFAULT_ANALYSIS_SIGNAL: &str = "beta_deg";
pub use crate::initial_file::MAX_TRIM_BANK_DEG;

/// Reads and validates a scenario file and the aircraft file it names. Errors name `path` (or
/// the aircraft file, for problems inside it).
pub fn load_scenario(path: &Path) -> Result<Scenario, FileError> {
    parse_scenario(&crate::error::read_text(path)?, path)
}

/// Parses and validates the text of a scenario file. `path` is the file's name in errors, and
/// its directory is the one the relative `aircraft` and output paths are resolved against; the
/// aircraft file is read from disk.
pub fn parse_scenario(text: &str, path: &Path) -> Result<Scenario, FileError> {
    let file = path.display().to_string();
    let ctx = Context { file: &file, text };
    let raw: ScenarioRaw = toml::from_str(text).map_err(|e| ctx.toml_error(&e))?;
    raw.validate(ctx, path)
}

// ---------------------------------------------------------------------------------------------
// The schema as serde reads it.

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioRaw {
    schema_version: Spanned<i64>,
    name: Str,
    description: Option<String>,
    aircraft: Str,
    models: Option<Spanned<ModelsRaw>>,
    earth: Option<Spanned<EarthRaw>>,
    initial: Spanned<crate::initial_file::InitialRaw>,
    wind: Option<Spanned<WindRaw>>,
    simulation: Spanned<SimulationRaw>,
    inputs: Option<Vec<Spanned<crate::inputs_file::InputRaw>>>,
    controls: Option<Spanned<ControlsRaw>>,
    feedback: Option<Vec<Spanned<crate::feedback_file::BlockRaw>>>,
    stop: Option<Spanned<StopRaw>>,
    output: Option<Spanned<OutputRaw>>,
    analysis: Option<Spanned<AnalysisRaw>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelsRaw {
    run: Option<Spanned<Vec<Str>>>,
    /// Removed (the model sets are named in `run`): kept to say so.
    legacy_mapping: Option<Str>,
    corrected: Option<Spanned<ModelRaw>>,
    legacy: Option<Spanned<ModelRaw>>,
    #[serde(rename = "common-practice")]
    common_practice: Option<Spanned<ModelRaw>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelRaw {
    overrides: Option<Spanned<toml::Table>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SimulationRaw {
    duration_s: Num,
    integrator: Option<Str>,
    step_s: Option<Num>,
    relative_tolerance: Option<Num>,
    absolute_tolerance: Option<Num>,
    /// A string or a TOML offset date-time.
    start_time: Option<Spanned<toml::Value>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ControlsRaw {
    actuator_time_constant_s: Option<Num>,
    elevator: Option<Spanned<SurfaceRaw>>,
    aileron: Option<Spanned<SurfaceRaw>>,
    rudder: Option<Spanned<SurfaceRaw>>,
    flap: Option<Spanned<SurfaceRaw>>,
    throttle: Option<Spanned<ThrottleRaw>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SurfaceRaw {
    min_deg: Option<Num>,
    max_deg: Option<Num>,
    rate_max_dps: Option<Num>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ThrottleRaw {
    min: Option<Num>,
    max: Option<Num>,
    rate_max_per_s: Option<Num>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct StopRaw {
    ground_contact: Option<bool>,
    limits: Option<Vec<Spanned<LimitRaw>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LimitRaw {
    signal: Str,
    min: Option<Num>,
    max: Option<Num>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct OutputRaw {
    mcap: Option<Str>,
    csv: Option<Str>,
    log_rate_hz: Option<Num>,
    reference_latitude_deg: Option<Num>,
    reference_longitude_deg: Option<Num>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AnalysisRaw {
    signal: Option<Str>,
    window_s: Option<NumArray>,
    fit: Option<Str>,
}

// ---------------------------------------------------------------------------------------------
// Validation.

impl ScenarioRaw {
    fn validate(self, ctx: Context<'_>, path: &Path) -> Result<Scenario, FileError> {
        let top = At::new(ctx, "", 0..0);
        top.check_header(
            &self.schema_version,
            SCENARIO_SCHEMA_VERSION,
            "scenario",
            &self.name,
        )?;
        let dir = path.parent().unwrap_or(Path::new(""));

        // The aircraft: its own errors pass through; an unreadable file is this file's error.
        if self.aircraft.get_ref().trim().is_empty() {
            return Err(top.err(
                "aircraft",
                self.aircraft.span(),
                "the aircraft path must not be empty",
            ));
        }
        let aircraft_path = dir.join(self.aircraft.get_ref());
        let aircraft_text = crate::error::read_limited(&aircraft_path).map_err(|e| {
            top.err(
                "aircraft",
                self.aircraft.span(),
                format!(
                    "cannot read the aircraft file {} (relative paths are resolved against the scenario file's directory): {e}",
                    aircraft_path.display()
                ),
            )
        })?;
        let aircraft = parse_aircraft(&aircraft_text, &aircraft_path.display().to_string())?;
        let force_axes = aircraft.aero.force_axes;

        let models = validate_models(&top, &self.models, force_axes)?;
        let earth = validate_earth(&top, &self.earth)?;
        let initial = validate_initial(
            &top,
            &self.initial,
            VehicleKind::AircraftFile(force_axes),
            &earth,
        )?;
        let (simulation, grid) = validate_simulation(&top, &self.simulation)?;
        let wind = match &self.wind {
            Some(w) => crate::wind_file::validate_wind(
                &top,
                w,
                &WindContext::of(&initial, &simulation, aircraft.geometry.span_m),
            )?,
            None => WindField::Calm,
        };
        let inputs = ChannelInputs::from_inputs(&validate_inputs(
            &top,
            &self.inputs,
            VehicleKind::AircraftFile(force_axes),
            grid.as_ref(),
        )?);
        let (control_limits, actuator_time_constant_s) =
            validate_controls(&top, &self.controls, &aircraft.control_limits)?;
        let feedback = crate::feedback_file::validate_feedback(
            &top,
            &self.feedback,
            &mut crate::feedback_file::Targets::Channels(&control_limits),
        )?;
        let stop = validate_stop(&top, &self.stop, VehicleKind::AircraftFile(force_axes))?;
        let output = validate_output(&top, &self.output, dir, &simulation)?;
        let analysis = validate_analysis(&top, &self.analysis, force_axes, &simulation)?;

        Ok(Scenario {
            name: self.name.into_inner(),
            description: self.description,
            path: path.to_path_buf(),
            text: ctx.text.to_owned(),
            vehicle: AircraftSetup {
                aircraft_path,
                aircraft_text,
                aircraft,
                models,
                inputs,
                control_limits,
                actuator_time_constant_s,
                analysis,
            },
            initial,
            earth,
            wind,
            simulation,
            feedback,
            stop,
            output,
        })
    }
}

// --- [models] ---------------------------------------------------------------------------------

// (model sets: windaxis_aero::model_set)

fn validate_models(
    top: &At<'_>,
    raw: &Option<Spanned<ModelsRaw>>,
    force_axes: ForceAxes,
) -> Result<Vec<ModelRun>, FileError> {
    let default_run = ModelSet::DEFAULT_PAIR;
    let Some(raw) = raw else {
        return Ok(default_run
            .iter()
            .map(|&model| ModelRun {
                model,
                overrides: Vec::new(),
            })
            .collect());
    };
    let at = top.child("models", raw.span());
    let r = raw.get_ref();
    if let Some(m) = &r.legacy_mapping {
        let instead = match m.get_ref().as_str() {
            "exact" => "\"legacy\" (the exact Bryan model, what legacy_mapping = \"exact\" flew)",
            _ => {
                "\"common-practice\" (what \"legacy\" with the default legacy_mapping = \"common_practice\" flew)"
            }
        };
        return Err(at.err(
            "legacy_mapping",
            m.span(),
            format!(
                "`legacy_mapping` was removed: name the model sets in `run` (\"corrected\", \"legacy\", \"common-practice\"); here write {instead}. Note that \"legacy\" now means the exact Bryan model"
            ),
        ));
    }
    let run: Vec<ModelSet> = match &r.run {
        None => default_run.to_vec(),
        Some(list) => {
            if list.get_ref().is_empty() {
                return Err(at.err(
                    "run",
                    list.span(),
                    format!("`run` needs at least one model set ({SET_NAMES})"),
                ));
            }
            let mut run = Vec::new();
            for (i, name) in list.get_ref().iter().enumerate() {
                let key = format!("run[{i}]");
                let model = ModelSet::parse(name.get_ref())
                    .map_err(|e| at.err(&key, name.span(), e.to_string()))?;
                if run.contains(&model) {
                    return Err(at.err(
                        &key,
                        name.span(),
                        format!(
                            "\"{}\" is listed twice; each model set runs once",
                            name.get_ref()
                        ),
                    ));
                }
                run.push(model);
            }
            run
        }
    };
    let mut overrides: BTreeMap<&str, Vec<Override>> = BTreeMap::new();
    for (model, table) in [
        (ModelSet::Corrected, &r.corrected),
        (ModelSet::Legacy, &r.legacy),
        (ModelSet::CommonPractice, &r.common_practice),
    ] {
        let Some(table) = table else { continue };
        let model_at = at.child(model.name(), table.span());
        if !run.contains(&model) {
            return Err(model_at.err_here(format!(
                "[models.{0}] is given but `run` does not include \"{0}\"",
                model.name()
            )));
        }
        if let Some(o) = &table.get_ref().overrides {
            let list =
                validate_overrides(&model_at.child("overrides", o.span()), o, model, force_axes)?;
            overrides.insert(model.name(), list);
        }
    }
    Ok(run
        .into_iter()
        .map(|model| ModelRun {
            model,
            overrides: overrides.remove(model.name()).unwrap_or_default(),
        })
        .collect())
}

/// Flattens a table of overrides into (path relative to the table, value).
fn flatten<'t>(table: &'t toml::Table, prefix: &str, out: &mut Vec<(String, &'t toml::Value)>) {
    for (k, v) in table {
        let path = join(prefix, k);
        match v {
            toml::Value::Table(t) => flatten(t, &path, out),
            other => out.push((path, other)),
        }
    }
}

fn validate_overrides(
    at: &At<'_>,
    table: &Spanned<toml::Table>,
    model: ModelSet,
    force_axes: ForceAxes,
) -> Result<Vec<Override>, FileError> {
    let mut entries = Vec::new();
    flatten(table.get_ref(), "", &mut entries);
    // In file order (the table itself is sorted by key).
    let mut located: Vec<(String, &toml::Value, Range<usize>)> = entries
        .into_iter()
        .map(|(p, v)| {
            let span =
                key_span(at.ctx.text, &join(&at.path, &p)).unwrap_or_else(|| at.span.clone());
            (p, v, span)
        })
        .collect();
    located.sort_by_key(|(_, _, s)| s.start);
    let kind = model.data_kind();
    let coefficients: Vec<&str> = (0..6).map(|i| coefficient_name(i, force_axes)).collect();
    let mut out: Vec<Override> = Vec::new();
    for (field, value, span) in located {
        let err = |reason: String| at.err(&field, span.clone(), reason);
        let written = match value {
            toml::Value::Float(x) => *x,
            toml::Value::Integer(i) => *i as f64,
            other => {
                return Err(err(format!(
                    "an override is a number (the new derivative, in the unit of its term key), got a {}",
                    other.type_str()
                )));
            }
        };
        let segments: Vec<&str> = field.split('.').collect();
        let [aero, coefficient, term] = segments.as_slice() else {
            return Err(err(format!(
                "an override is `aero.<coefficient>.<term key>` (e.g. `aero.Cn.r2_per_rad`), got `{field}`"
            )));
        };
        if *aero != "aero" {
            return Err(err(format!(
                "an override is `aero.<coefficient>.<term key>` (e.g. `aero.Cn.r2_per_rad`), got `{field}`"
            )));
        }
        let Some(slot) = coefficients.iter().position(|c| c == coefficient) else {
            return Err(err(format!(
                "`{coefficient}` is not a coefficient of this aircraft (force_axes = \"{}\": {})",
                force_axes_name(force_axes),
                spelling_list(&coefficients)
            )));
        };
        let Some(&(key, variable, unit)) = TERM_KEYS.iter().find(|(k, _, _)| k == term) else {
            let all: Vec<&str> = TERM_KEYS
                .iter()
                .filter(|(_, v, _)| v.model().is_none_or(|m| m == kind))
                .map(|(k, _, _)| *k)
                .collect();
            let similar = suggestions(term, &all);
            let hint = if similar.is_empty() {
                format!(
                    "term keys of the {} model: {}",
                    model.name(),
                    spelling_list(&all)
                )
            } else {
                format!("did you mean {}?", spelling_list(&similar))
            };
            return Err(err(format!("unknown term key `{term}`; {hint}")));
        };
        if let Some(m) = variable.model()
            && m != kind
        {
            let own: Vec<&str> = TERM_KEYS
                .iter()
                .filter(|(_, v, _)| v.model() == Some(kind))
                .map(|(k, _, _)| *k)
                .collect();
            let other = match m {
                ModelKind::Corrected => "split (corrected)",
                ModelKind::Legacy => "Bryan (legacy, common-practice)",
            };
            return Err(err(format!(
                "`{key}` is a rate term of the {other} model; [models.{0}.overrides] applies to the {0} set, whose rate terms are {1}",
                model.name(),
                spelling_list(&own)
            )));
        }
        if variable == Variable::Lift2 && !(slot == AXIAL && force_axes == ForceAxes::LiftDrag) {
            return Err(err(
                "`lift2` (induced drag K·C_L,static²) is only valid in CD of a force_axes = \"lift_drag\" aircraft"
                    .to_owned(),
            ));
        }
        if !written.is_finite() {
            return Err(err(format!("{written} is not a finite number")));
        }
        let value = written * unit.to_si_factor();
        if !value.is_finite() {
            return Err(err(format!(
                "{written:?} is out of range after conversion to SI"
            )));
        }
        if let Some(first) = out
            .iter()
            .find(|o| o.coefficient == slot && o.variable == variable)
        {
            return Err(err(format!(
                "`{}` and `{field}` override the same term; give one",
                first.field
            )));
        }
        out.push(Override {
            field,
            coefficient: slot,
            variable,
            value,
        });
    }
    Ok(out)
}

// --- [wind] -----------------------------------------------------------------------------------

// --- [simulation] -----------------------------------------------------------------------------

pub(crate) fn validate_simulation(
    top: &At<'_>,
    raw: &Spanned<SimulationRaw>,
) -> Result<(Simulation, Option<FixedStep>), FileError> {
    let at = top.child("simulation", raw.span());
    let r = raw.get_ref();
    let duration_s = at.positive_num("duration_s", &r.duration_s, "the duration")?;
    let adaptive = match &r.integrator {
        Some(i) => name_of(&[(false, "rk4"), (true, "adaptive")], i, &at, "integrator")?,
        None => false,
    };
    let (integrator, grid) = if adaptive {
        if let Some(s) = &r.step_s {
            return Err(at.err(
                "step_s",
                s.span(),
                "`step_s` is the step of integrator = \"rk4\"; the adaptive integrator chooses its own steps (it takes `relative_tolerance` and `absolute_tolerance`)",
            ));
        }
        let rtol = optional(
            &at,
            "relative_tolerance",
            &r.relative_tolerance,
            1.0,
            DEFAULT_TOLERANCE,
        )?;
        let atol = optional(
            &at,
            "absolute_tolerance",
            &r.absolute_tolerance,
            1.0,
            DEFAULT_TOLERANCE,
        )?;
        let settings = AdaptiveSettings::new(rtol, atol, 0.0).map_err(|e| {
            let (key, n) = match e {
                AdaptiveError::AbsoluteTolerance(_) => {
                    ("absolute_tolerance", &r.absolute_tolerance)
                }
                _ => ("relative_tolerance", &r.relative_tolerance),
            };
            let span = n.as_ref().map_or(at.span.clone(), |n| n.span());
            at.err(key, span, e.to_string())
        })?;
        (Integrator::Adaptive(settings), None)
    } else {
        at.refuse_given(&[
            ("relative_tolerance", span_of(&r.relative_tolerance)),
            ("absolute_tolerance", span_of(&r.absolute_tolerance)),
        ], |key| format!("`{key}` applies to integrator = \"adaptive\" only; this run is integrator = \"rk4\" (fixed step `step_s`)"))?;
        let step_s = match &r.step_s {
            Some(n) => at.positive_num("step_s", n, "the step")?,
            None => DEFAULT_STEP_S,
        };
        let step_span = r.step_s.as_ref().map_or(at.span.clone(), |n| n.span());
        let grid = FixedStep::new(0.0, step_s, duration_s).map_err(|e| match e {
            GridError::DurationOffGrid {
                nearest_below_s,
                nearest_above_s,
                ..
            } => at.err(
                "duration_s",
                r.duration_s.span(),
                format!(
                    "duration {} s is not a whole number of {} s steps (integrator = \"rk4\"); nearest valid durations: {} s and {} s",
                    rounded(duration_s),
                    rounded(step_s),
                    rounded(nearest_below_s),
                    rounded(nearest_above_s)
                ),
            ),
            GridError::Duration(_) => at.err("duration_s", r.duration_s.span(), e.to_string()),
            other => at.err("step_s", step_span.clone(), other.to_string()),
        })?;
        (Integrator::Rk4 { step_s }, Some(grid))
    };
    let start_time_unix_ns = match &r.start_time {
        None => DEFAULT_START_TIME_UNIX_NS,
        Some(v) => {
            let text = match v.get_ref() {
                toml::Value::String(s) => s.clone(),
                toml::Value::Datetime(d) => d.to_string(),
                other => {
                    return Err(at.err(
                        "start_time",
                        v.span(),
                        format!(
                            "expected an RFC 3339 UTC time such as \"2000-01-01T12:00:00Z\", got a {}",
                            other.type_str()
                        ),
                    ));
                }
            };
            parse_utc_time_ns(&text)
                .map_err(|reason| at.err("start_time", v.span(), format!("`{text}`: {reason}")))?
        }
    };
    Ok((
        Simulation {
            duration_s,
            integrator,
            start_time_unix_ns,
        },
        grid,
    ))
}

/// Why a `start_time` is not an RFC 3339 UTC time (the reason, for the error at its key).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct UtcTimeError(pub String);

/// Parses an RFC 3339 UTC time `YYYY-MM-DDTHH:MM:SS[.fraction]Z` (upper-case `T` and `Z`; at
/// most 9 fractional digits) into nanoseconds since 1970-01-01T00:00:00Z, proleptic Gregorian
/// calendar, no leap seconds (Unix time). Other offsets, invalid dates, leap seconds (`:60`) and
/// times outside 1970 … 2554 (the range of u64 nanoseconds) are errors.
pub fn parse_utc_time_ns(text: &str) -> Result<u64, UtcTimeError> {
    const FORMAT: &str =
        "expected YYYY-MM-DDTHH:MM:SS[.fraction]Z (RFC 3339 in UTC), e.g. 2000-01-01T12:00:00Z";
    let b = text.as_bytes();
    let digits = |r: Range<usize>| -> Option<i64> {
        let s = b.get(r)?;
        s.iter()
            .all(u8::is_ascii_digit)
            .then(|| s.iter().fold(0i64, |n, d| n * 10 + i64::from(d - b'0')))
    };
    let separators = [(4, b'-'), (7, b'-'), (10, b'T'), (13, b':'), (16, b':')];
    if b.len() < 19 || separators.iter().any(|&(i, c)| b[i] != c) {
        return Err(UtcTimeError(FORMAT.to_owned()));
    }
    let field = |r: Range<usize>| digits(r).ok_or_else(|| UtcTimeError(FORMAT.to_owned()));
    let (year, month, day) = (field(0..4)?, field(5..7)?, field(8..10)?);
    let (hour, minute, second) = (field(11..13)?, field(14..16)?, field(17..19)?);
    let mut i = 19;
    let mut nanos = 0i64;
    if b.get(i) == Some(&b'.') {
        i += 1;
        let start = i;
        while b.get(i).is_some_and(u8::is_ascii_digit) {
            i += 1;
        }
        let n = i - start;
        if n == 0 {
            return Err(UtcTimeError(format!(
                "a `.` must be followed by digits; {FORMAT}"
            )));
        }
        if n > 9 {
            return Err(UtcTimeError(format!(
                "at most 9 fractional digits (nanoseconds), got {n}"
            )));
        }
        nanos = digits(start..i).ok_or_else(|| UtcTimeError(FORMAT.to_owned()))?
            * 10i64.pow((9 - n) as u32);
    }
    // Everything before `i` is ASCII, so this slice is on a character boundary.
    match &text[i..] {
        "Z" => {}
        "" => {
            return Err(UtcTimeError(
                "no time zone: end the time with `Z` (UTC)".to_owned(),
            ));
        }
        offset if offset.starts_with(['+', '-']) => {
            return Err(UtcTimeError(format!(
                "only UTC (`Z`) is accepted, not the offset `{offset}`: convert the time to UTC"
            )));
        }
        _ => return Err(UtcTimeError(FORMAT.to_owned())),
    }
    if !(1..=12).contains(&month) {
        return Err(UtcTimeError(format!("month {month:02} does not exist")));
    }
    let leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
    let month_days = [
        31,
        if leap { 29 } else { 28 },
        31,
        30,
        31,
        30,
        31,
        31,
        30,
        31,
        30,
        31,
    ];
    if !(1..=month_days[(month - 1) as usize]).contains(&day) {
        return Err(UtcTimeError(format!(
            "{year:04}-{month:02} has no day {day:02}{}",
            if month == 2 && day == 29 {
                format!(" ({year} is not a leap year)")
            } else {
                String::new()
            }
        )));
    }
    if hour > 23 || minute > 59 {
        return Err(UtcTimeError(format!(
            "{hour:02}:{minute:02} is not a time of day"
        )));
    }
    if second == 60 {
        return Err(UtcTimeError(
            "a leap second (:60) has no Unix time; use :59 or the next minute".to_owned(),
        ));
    }
    if second > 59 {
        return Err(UtcTimeError(format!("second {second} does not exist")));
    }
    if year < 1970 {
        return Err(UtcTimeError("times before 1970-01-01T00:00:00Z are not representable (Unix time in unsigned nanoseconds)".to_owned()));
    }
    let seconds = days_from_civil(year, month, day) * 86_400 + hour * 3600 + minute * 60 + second;
    let ns = i128::from(seconds) * 1_000_000_000 + i128::from(nanos);
    u64::try_from(ns).map_err(|_| {
        UtcTimeError("after 2554-07-21T23:34:33.709551615Z: not representable in unsigned 64-bit nanoseconds"
            .to_owned())
    })
}

/// Days from 1970-01-01 to the given proleptic Gregorian date (H. Hinnant, "chrono-Compatible
/// Low-Level Date Algorithms", days_from_civil).
fn days_from_civil(year: i64, month: i64, day: i64) -> i64 {
    let y = if month <= 2 { year - 1 } else { year };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (month + 9) % 12;
    let doy = (153 * mp + 2) / 5 + day - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

// --- [controls] -------------------------------------------------------------------------------

/// Merges one channel's overrides (given in the file's unit, × `factor` to SI) into `limits`.
fn merge_channel(
    at: &At<'_>,
    keys: [&'static str; 3],
    (min, max, rate): (&Option<Num>, &Option<Num>, &Option<Num>),
    factor: f64,
    range: Option<(f64, f64)>,
    limits: &mut ChannelLimits,
) -> Result<(), FileError> {
    let mut merged = *limits;
    for (key, n, slot) in [
        (keys[0], min, &mut merged.min),
        (keys[1], max, &mut merged.max),
    ] {
        if let Some(n) = n {
            let v = at.finite(key, n)?;
            if let Some((a, b)) = range
                && !(a..=b).contains(&v)
            {
                return Err(at.err(key, n.span(), format!("must be within {a}…{b}, got {v}")));
            }
            *slot = v * factor;
        }
    }
    if merged.max < merged.min {
        let in_file = |x: f64| if factor == 1.0 { x } else { x * DEG_PER_RAD };
        // Blame the key given here (the max if both are).
        let (key, span) = match (min, max) {
            (_, Some(m)) => (keys[1], m.span()),
            (Some(m), None) => (keys[0], m.span()),
            (None, None) => (keys[1], at.span.clone()),
        };
        let origin = |given: &Option<Num>| {
            if given.is_some() {
                ""
            } else {
                " (the aircraft file's)"
            }
        };
        return Err(at.err(
            key,
            span,
            format!(
                "the limits are inverted: {} = {}{} is below {} = {}{}",
                keys[1],
                rounded(in_file(merged.max)),
                origin(max),
                keys[0],
                rounded(in_file(merged.min)),
                origin(min)
            ),
        ));
    }
    if let Some(n) = rate {
        merged.rate_max_per_s = Some(at.positive_num(keys[2], n, "the rate limit")? * factor);
    }
    *limits = merged;
    Ok(())
}

fn validate_controls(
    top: &At<'_>,
    raw: &Option<Spanned<ControlsRaw>>,
    aircraft: &ControlLimits,
) -> Result<(ControlLimits, f64), FileError> {
    let mut limits = *aircraft;
    let Some(raw) = raw else {
        return Ok((limits, DEFAULT_ACTUATOR_TIME_CONSTANT_S));
    };
    let at = top.child("controls", raw.span());
    let r = raw.get_ref();
    let tau = match &r.actuator_time_constant_s {
        Some(n) => at.positive_num("actuator_time_constant_s", n, "the actuator time constant")?,
        None => DEFAULT_ACTUATOR_TIME_CONSTANT_S,
    };
    for (name, s, l) in [
        ("elevator", &r.elevator, &mut limits.elevator),
        ("aileron", &r.aileron, &mut limits.aileron),
        ("rudder", &r.rudder, &mut limits.rudder),
        ("flap", &r.flap, &mut limits.flap),
    ] {
        let Some(s) = s else { continue };
        let c = s.get_ref();
        merge_channel(
            &at.child(name, s.span()),
            ["min_deg", "max_deg", "rate_max_dps"],
            (&c.min_deg, &c.max_deg, &c.rate_max_dps),
            RAD_PER_DEG,
            None,
            l,
        )?;
    }
    if let Some(t) = &r.throttle {
        let c = t.get_ref();
        merge_channel(
            &at.child("throttle", t.span()),
            ["min", "max", "rate_max_per_s"],
            (&c.min, &c.max, &c.rate_max_per_s),
            1.0,
            Some((0.0, 1.0)),
            &mut limits.throttle,
        )?;
    }
    Ok((limits, tau))
}

// --- [stop], [output], [analysis] -------------------------------------------------------------

fn signal(at: &At<'_>, key: &str, name: &Str, force_axes: ForceAxes) -> Result<Output, FileError> {
    Output::from_name(name.get_ref(), force_axes).ok_or_else(|| {
        at.err(
            key,
            name.span(),
            format!(
                "unknown signal \"{}\"; signal names (force_axes = \"{}\"): {}",
                name.get_ref(),
                force_axes_name(force_axes),
                Output::names(force_axes)
            ),
        )
    })
}

fn vehicle_signal(
    at: &At<'_>,
    key: &str,
    name: &Str,
    of: VehicleKind,
) -> Result<Output, FileError> {
    match of {
        VehicleKind::AircraftFile(force_axes) => signal(at, key, name, force_axes),
        VehicleKind::Daveml => Output::from_name(name.get_ref(), ForceAxes::Body)
            .filter(|o| !o.needs_aircraft())
            .ok_or_else(|| {
                at.err(
                    key,
                    name.span(),
                    format!(
                        "unknown signal \"{}\" for a DAVE-ML vehicle; its signal names: {}",
                        name.get_ref(),
                        Output::flight_names()
                    ),
                )
            }),
    }
}

/// `[stop]`: ground contact (on unless `ground_contact = false`) and the signal limits.
pub(crate) fn validate_stop(
    top: &At<'_>,
    raw: &Option<Spanned<StopRaw>>,
    of: VehicleKind,
) -> Result<Stop, FileError> {
    let Some(raw) = raw else {
        return Ok(Stop {
            ground_contact: true,
            limits: Vec::new(),
        });
    };
    let at = top.child("stop", raw.span());
    let r = raw.get_ref();
    let mut limits = Vec::new();
    for (i, l) in r.limits.iter().flatten().enumerate() {
        let at = at.child(&format!("limits[{i}]"), l.span());
        let q = l.get_ref();
        let output = vehicle_signal(&at, "signal", &q.signal, of)?;
        let min = q.min.as_ref().map(|n| at.finite("min", n)).transpose()?;
        let max = q.max.as_ref().map(|n| at.finite("max", n)).transpose()?;
        match (min, max, &q.max) {
            (None, None, _) => {
                return Err(at.err_here(
                    "a stop limit needs `min` and/or `max` (the range the signal must stay in)",
                ));
            }
            (Some(lo), Some(hi), Some(n)) if hi <= lo => {
                return Err(at.err(
                    "max",
                    n.span(),
                    format!("max ({hi}) must be above min ({lo})"),
                ));
            }
            _ => {}
        }
        limits.push(SignalLimit {
            signal: output,
            name: q.signal.get_ref().clone(),
            min,
            max,
        });
    }
    Ok(Stop {
        ground_contact: r.ground_contact.unwrap_or(true),
        limits,
    })
}

pub(crate) fn validate_output(
    top: &At<'_>,
    raw: &Option<Spanned<OutputRaw>>,
    dir: &Path,
    simulation: &Simulation,
) -> Result<OutputSettings, FileError> {
    let mut out = OutputSettings {
        mcap: None,
        csv: None,
        log_rate_hz: DEFAULT_LOG_RATE_HZ,
        reference_latitude_deg: DEFAULT_REFERENCE_LATITUDE_DEG,
        reference_longitude_deg: DEFAULT_REFERENCE_LONGITUDE_DEG,
    };
    let Some(raw) = raw else {
        return Ok(out);
    };
    let at = top.child("output", raw.span());
    let r = raw.get_ref();
    let path = |key: &str, p: &Option<Str>| -> Result<Option<PathBuf>, FileError> {
        match p {
            Some(s) if s.get_ref().trim().is_empty() => {
                Err(at.err(key, s.span(), "the path must not be empty"))
            }
            Some(s) => Ok(Some(dir.join(s.get_ref()))),
            None => Ok(None),
        }
    };
    out.mcap = path("mcap", &r.mcap)?;
    out.csv = path("csv", &r.csv)?;
    if let Some(n) = &r.log_rate_hz {
        out.log_rate_hz = at.positive_num("log_rate_hz", n, "the log rate")?;
        if let Integrator::Rk4 { step_s } = simulation.integrator
            && (1.0 / (out.log_rate_hz * step_s)).round() < 1.0
        {
            return Err(at.err(
                "log_rate_hz",
                n.span(),
                format!(
                    "{} Hz with step_s = {step_s}: one sample every round(1/(rate·step)) = 0 steps; at most one sample per step (up to {} Hz)",
                    out.log_rate_hz,
                    rounded(1.0 / step_s)
                ),
            ));
        }
    }
    for (key, n, limit, slot) in [
        (
            "reference_latitude_deg",
            &r.reference_latitude_deg,
            90.0,
            &mut out.reference_latitude_deg,
        ),
        (
            "reference_longitude_deg",
            &r.reference_longitude_deg,
            180.0,
            &mut out.reference_longitude_deg,
        ),
    ] {
        if let Some(n) = n {
            let v = at.finite(key, n)?;
            if v.abs() > limit {
                return Err(at.err(
                    key,
                    n.span(),
                    format!("must be within −{limit}…{limit} degrees, got {v}"),
                ));
            }
            *slot = v;
        }
    }
    Ok(out)
}

const FITS: [(Fit, &str); 3] = [
    (Fit::DampedSinusoid, "damped_sinusoid"),
    (Fit::Exponential, "exponential"),
    (Fit::None, "none"),
];

fn validate_analysis(
    top: &At<'_>,
    raw: &Option<Spanned<AnalysisRaw>>,
    force_axes: ForceAxes,
    simulation: &Simulation,
) -> Result<Analysis, FileError> {
    let duration = simulation.duration_s;
    let mut analysis = Analysis {
        // `beta_deg`.
        signal: Output::Beta,
        signal_name: DEFAULT_ANALYSIS_SIGNAL.to_owned(),
        window_s: (0.0, duration),
        fit: Fit::DampedSinusoid,
    };
    let Some(raw) = raw else {
        return Ok(analysis);
    };
    let at = top.child("analysis", raw.span());
    let r = raw.get_ref();
    if let Some(s) = &r.signal {
        analysis.signal = signal(&at, "signal", s, force_axes)?;
        analysis.signal_name = s.get_ref().clone();
    }
    if let Some(w) = &r.window_s {
        let v = at.finite_array("window_s", w)?;
        let [start, end] = v.as_slice() else {
            return Err(at.err(
                "window_s",
                w.span(),
                format!("needs 2 numbers [start, end] (s), got {}", v.len()),
            ));
        };
        let (start, end) = (*start, *end);
        if !(0.0 <= start && start < end && end <= duration) {
            return Err(at.err(
                "window_s",
                w.span(),
                format!(
                    "the window [{start}, {end}] s must be increasing and inside the run [0, {duration}] s"
                ),
            ));
        }
        analysis.window_s = (start, end);
    }
    if let Some(f) = &r.fit {
        analysis.fit = name_of(&FITS, f, &at, "fit")?;
    }
    Ok(analysis)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Days since 1970 counted year by year and month by month (independent of
    /// [`days_from_civil`]).
    fn days_by_counting(year: i64, month: i64, day: i64) -> i64 {
        let leap = |y: i64| (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
        let mut days = 0;
        for y in 1970..year {
            days += if leap(y) { 366 } else { 365 };
        }
        let lengths = [
            31,
            if leap(year) { 29 } else { 28 },
            31,
            30,
            31,
            30,
            31,
            31,
            30,
            31,
            30,
            31,
        ];
        days += lengths[..(month - 1) as usize].iter().sum::<i64>();
        days + day - 1
    }

    #[test]
    fn days_from_civil_matches_counting() {
        for year in [1970, 1971, 1972, 1999, 2000, 2001, 2100, 2400, 2554] {
            for month in 1..=12 {
                for day in [1, 28] {
                    assert_eq!(
                        days_from_civil(year, month, day),
                        days_by_counting(year, month, day),
                        "{year}-{month}-{day}"
                    );
                }
            }
        }
    }
}
