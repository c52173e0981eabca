//! Scenario files whose vehicle is a set of DAVE-ML files (docs/scenario-format.md, "DAVE-ML
//! vehicle scenarios"): the NESC check cases and anything written like them. They share
//! `[initial]`, `[[inputs]]`, `[earth]`, `[wind]`, `[simulation]`, `[[feedback]]`, `[stop]` and
//! `[output]` with aircraft scenarios (the same parsers) and add `[vehicle]`, `[trim]` and
//! `[check]`.

use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::Spanned;
use windaxis_core::wind::WindField;
use windaxis_daveml::vehicle::Constant;

use crate::earth_file::{EarthRaw, validate_earth};
use crate::error::{At, Context, FileError, Num, Str, name_of, rounded};
use crate::feedback_file::{BlockRaw, Targets, validate_feedback};
use crate::initial::Initial;
use crate::initial_file::{InitialRaw, validate_initial};
use crate::inputs_file::{InputRaw, validate_inputs};
use crate::scenario::{Input, Scenario, VehicleKind, VehicleSetup};
use crate::scenario_file::{
    OutputRaw, SCENARIO_SCHEMA_VERSION, SimulationRaw, StopRaw, validate_output,
    validate_simulation, validate_stop,
};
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

/// `[trim]` of a trimmed DAVE-ML start: what the trim adjusts and zeroes. The condition itself
/// (airspeed, heading, flight-path angle, position) is the scenario's [`Initial::Trim`].
#[derive(Debug, Clone, PartialEq)]
pub struct AdjustedTrim {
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
pub type DavemlScenario = Scenario<DavemlSetup>;

/// What a DAVE-ML vehicle scenario flies: the files and what the scenario sets, drives, trims,
/// logs and checks of them.
#[derive(Debug, Clone)]
pub struct DavemlSetup {
    pub vehicle_files: Vec<PathBuf>,
    pub constants: Vec<Constant>,
    /// DAVE-ML variables written as extra CSV columns (`[vehicle] log`).
    pub logged: Vec<String>,
    /// `[[inputs]]`: signals on DAVE-ML variables, one per variable (components summed).
    pub inputs: Vec<Input>,
    /// `[vehicle.feed_start_s]`: simulator-fed variables fed only from a time on, s.
    pub feed_start_s: Vec<(String, f64)>,
    /// `[trim]`: with `[initial] mode = "trim"` (and only then).
    pub trim: Option<AdjustedTrim>,
    pub check: CheckSpec,
    /// Feedback block channel c drives `feedback_variables[c]`.
    pub feedback_variables: Vec<String>,
    /// Where the file names DAVE-ML variables, for errors found when the files are wired.
    pub sites: VariableSites,
}

impl VehicleSetup for DavemlSetup {
    fn files(&self) -> Vec<(&'static str, &Path)> {
        self.vehicle_files
            .iter()
            .map(|f| ("one of its DAVE-ML files", f.as_path()))
            .collect()
    }
}

/// Which key of a scenario names a DAVE-ML variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VariableRole {
    /// A `[vehicle.set]` key.
    Set,
    /// An `[[inputs]]` `variable`.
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
    let initial = validate_initial(&top, &raw.initial, VehicleKind::Daveml, &earth)?;
    let trim = validate_adjusted_trim(&top, &raw.trim, &raw.initial, &initial, &mut sites)?;
    let wind = match &raw.wind {
        // The mean wind only: turbulence and gusts need an aircraft's trim and span.
        Some(w) => validate_wind(&top, w, &WindContext::default())?,
        None => WindField::Calm,
    };
    let (simulation, grid) = validate_simulation(&top, &raw.simulation)?;
    if let Some(moved) = &raw.vehicle.get_ref().inputs {
        return Err(top.child("vehicle", raw.vehicle.span()).err(
            "inputs",
            moved.span(),
            "`[[vehicle.inputs]]` is now the top-level `[[inputs]]` every scenario has, with the same keys (`variable`, `kind`, `amplitude`, ...): rename the tables (docs/scenario-format.md, [[inputs]])",
        ));
    }
    let inputs = validate_inputs(&top, &raw.inputs, VehicleKind::Daveml, grid.as_ref())?;
    for (i, entry) in raw.inputs.iter().flatten().enumerate() {
        if let Some(v) = &entry.get_ref().variable {
            let at = top.child(&format!("inputs[{i}]"), entry.span());
            sites.add(
                VariableRole::Input,
                v.get_ref(),
                at.err("variable", v.span(), ""),
            );
        }
    }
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
    let stop = validate_stop(&top, &raw.stop, VehicleKind::Daveml)?;
    let output = validate_output(&top, &raw.output, dir, &simulation)?;
    let check = validate_check(&top, &raw.check, dir)?;
    Ok(Scenario {
        name: raw.name.into_inner(),
        description: raw.description,
        path: path.to_path_buf(),
        text: text.to_owned(),
        vehicle: DavemlSetup {
            vehicle_files,
            constants,
            logged,
            inputs,
            feed_start_s,
            trim,
            check,
            feedback_variables,
            sites,
        },
        earth,
        initial,
        wind,
        simulation,
        feedback,
        stop,
        output,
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
    inputs: Option<Vec<Spanned<InputRaw>>>,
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
    /// Moved to the top-level `[[inputs]]`: kept to say so.
    inputs: Option<Spanned<toml::Value>>,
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

/// `[trim]`: required with `[initial] mode = "trim"`, refused without it.
fn validate_adjusted_trim(
    top: &At<'_>,
    raw: &Option<Spanned<TrimRaw>>,
    initial_raw: &Spanned<InitialRaw>,
    initial: &Initial,
    sites: &mut VariableSites,
) -> Result<Option<AdjustedTrim>, FileError> {
    let trimmed = matches!(initial, Initial::Trim { .. });
    let trim = match (raw, trimmed) {
        (None, false) => return Ok(None),
        (Some(t), false) => {
            return Err(top.err(
                "trim",
                t.span(),
                "[trim] applies to [initial] mode = \"trim\" only",
            ));
        }
        (None, true) => {
            return Err(top.child("initial", initial_raw.span()).err_here(
                "mode = \"trim\" needs a [trim] table naming the DAVE-ML variables to adjust (`adjust = [...]`)",
            ));
        }
        (Some(t), true) => t,
    };
    let tat = top.child("trim", trim.span());
    let r = trim.get_ref();
    if r.adjust.get_ref().is_empty() {
        return Err(tat.err(
            "adjust",
            r.adjust.span(),
            "name at least one DAVE-ML variable to adjust",
        ));
    }
    for (i, a) in r.adjust.get_ref().iter().enumerate() {
        let site = tat.err(&format!("adjust[{i}]"), a.span(), "");
        sites.add(VariableRole::Adjust, a.get_ref(), site);
    }
    if let Some(mode) = &initial_raw.get_ref().mode {
        let at = top.child("initial", initial_raw.span());
        sites.trim_condition = Some(at.err("mode", mode.span(), ""));
    }
    let residuals = match &r.zero {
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
    Ok(Some(AdjustedTrim {
        adjust: r
            .adjust
            .get_ref()
            .iter()
            .map(|a| a.get_ref().clone())
            .collect(),
        residuals,
        keep_adjusted: r.keep_adjusted.as_ref().is_none_or(|k| *k.get_ref()),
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
