//! Sweep files (docs/scenario-format.md, "Sweeps"): a campaign's sweeps, Monte Carlo samples and
//! metrics in TOML, checked against the scenario, errors as `FILE:LINE:COL: FIELD: REASON`.

use std::path::Path;

use serde::Deserialize;
use toml::Spanned;

use super::{Distribution, Metric, ModeMetric, MonteCarlo, Sweep, Vary, parse_metric};
use crate::error::{At, Context, FileError, Num, Str};
use crate::field_path;
use crate::scenario::Scenario;

/// The sweep-file schema version this windaxis reads.
pub const SWEEP_SCHEMA_VERSION: i64 = 1;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFileRaw {
    schema_version: Spanned<i64>,
    metrics: Option<Vec<Str>>,
    sweep: Option<Vec<Spanned<SweepRaw>>>,
    monte_carlo: Option<Spanned<MonteCarloRaw>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepRaw {
    path: Str,
    min: Num,
    max: Num,
    points: Spanned<i64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MonteCarloRaw {
    runs: Spanned<i64>,
    seed: Spanned<i64>,
    vary: Vec<Spanned<VaryRaw>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct VaryRaw {
    path: Str,
    distribution: Str,
    mean: Option<Num>,
    sd: Option<Num>,
    min: Option<Num>,
    max: Option<Num>,
}

/// What a sweep file gives.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SweepFile {
    pub sweeps: Vec<Sweep>,
    pub monte_carlo: Option<MonteCarlo>,
    /// `None` when the file has no `metrics` key.
    pub metrics: Option<(Vec<Metric>, Vec<ModeMetric>)>,
}

/// Reads and checks a sweep file against the scenario.
pub fn load(path: &Path, s: &Scenario) -> Result<SweepFile, FileError> {
    let text = crate::error::read_text(path)?;
    let file = path.display().to_string();
    parse(&text, &file, s)
}

/// Parses and checks the text of a sweep file (`file` names it in errors).
pub fn parse(text: &str, file: &str, s: &Scenario) -> Result<SweepFile, FileError> {
    let ctx = Context { file, text };
    let raw: SweepFileRaw = toml::from_str(text).map_err(|e| ctx.toml_error(&e))?;
    let top = At::new(ctx, "", 0..0);
    if *raw.schema_version.get_ref() != SWEEP_SCHEMA_VERSION {
        return Err(top.err(
            "schema_version",
            raw.schema_version.span(),
            format!(
                "unsupported schema version {} (this windaxis reads sweep files of version {SWEEP_SCHEMA_VERSION})",
                raw.schema_version.get_ref()
            ),
        ));
    }
    let path_of = |at: &At<'_>, p: &Str| {
        field_path::parse(p.get_ref(), s).map_err(|e| at.err("path", p.span(), e.to_string()))
    };
    let mut out = SweepFile::default();
    for (i, sw) in raw.sweep.iter().flatten().enumerate() {
        let at = top.child(&format!("sweep[{i}]"), sw.span());
        let r = sw.get_ref();
        let path = path_of(&at, &r.path)?;
        let points = usize::try_from(*r.points.get_ref())
            .ok()
            .filter(|&n| n >= 1)
            .ok_or_else(|| at.err("points", r.points.span(), "must be an integer ≥ 1"))?;
        let (min, max) = (at.finite("min", &r.min)?, at.finite("max", &r.max)?);
        out.sweeps
            .push(Sweep::new(path, min, max, points, s).map_err(|e| at.err_here(e.to_string()))?);
    }
    if let Some(mc) = &raw.monte_carlo {
        let at = top.child("monte_carlo", mc.span());
        let r = mc.get_ref();
        let runs = usize::try_from(*r.runs.get_ref())
            .ok()
            .filter(|&n| n >= 1)
            .ok_or_else(|| at.err("runs", r.runs.span(), "must be an integer ≥ 1"))?;
        let seed = u64::try_from(*r.seed.get_ref())
            .map_err(|_| at.err("seed", r.seed.span(), "must be an integer ≥ 0"))?;
        if r.vary.is_empty() {
            return Err(at.err_here("`vary` is empty: give at least one [[monte_carlo.vary]]"));
        }
        let mut vary = Vec::new();
        for (i, v) in r.vary.iter().enumerate() {
            let at = at.child(&format!("vary[{i}]"), v.span());
            vary.push(vary_entry(&at, v.get_ref(), s, &path_of)?);
        }
        out.monte_carlo = Some(MonteCarlo { runs, seed, vary });
    }
    if let Some(specs) = &raw.metrics {
        let axes = s.vehicle.aircraft.aero.force_axes;
        let (mut signals, mut modes) = (Vec::new(), Vec::new());
        for (i, spec) in specs.iter().enumerate() {
            match parse_metric(spec.get_ref(), axes)
                .map_err(|e| top.err(&format!("metrics[{i}]"), spec.span(), e.to_string()))?
            {
                super::AnyMetric::Signal(m) => signals.push(m),
                super::AnyMetric::Mode(m) => modes.push(m),
            }
        }
        out.metrics = Some((signals, modes));
    }
    Ok(out)
}

fn vary_entry(
    at: &At<'_>,
    r: &VaryRaw,
    s: &Scenario,
    path_of: &dyn Fn(&At<'_>, &Str) -> Result<field_path::FieldPath, FileError>,
) -> Result<Vary, FileError> {
    let path = path_of(at, &r.path)?;
    let given = |key: &str, n: &Option<Num>| n.as_ref().map(|n| at.finite(key, n)).transpose();
    let forbid = |key: &str, n: &Option<Num>, why: &str| match n {
        Some(n) => Err(at.err(key, n.span(), why.to_string())),
        None => Ok(()),
    };
    let distribution = match r.distribution.get_ref().as_str() {
        "normal" => {
            let mean = given("mean", &r.mean)?.ok_or_else(|| at.missing("mean", &[]))?;
            let sd = given("sd", &r.sd)?.ok_or_else(|| at.missing("sd", &[]))?;
            let min = given("min", &r.min)?.unwrap_or(f64::NEG_INFINITY);
            let max = given("max", &r.max)?.unwrap_or(f64::INFINITY);
            Distribution::normal(mean, sd, min, max)
        }
        "uniform" => {
            let why = "a uniform distribution takes min and max only";
            forbid("mean", &r.mean, why)?;
            forbid("sd", &r.sd, why)?;
            let min = given("min", &r.min)?.ok_or_else(|| at.missing("min", &[]))?;
            let max = given("max", &r.max)?.ok_or_else(|| at.missing("max", &[]))?;
            Distribution::uniform(min, max)
        }
        other => {
            return Err(at.err(
                "distribution",
                r.distribution.span(),
                format!("unknown distribution `{other}`; accepted: `normal`, `uniform`"),
            ));
        }
    }
    .map_err(|e| at.err_here(e.to_string()))?;
    Vary::new(path, distribution, s).map_err(|e| at.err_here(e.to_string()))
}
