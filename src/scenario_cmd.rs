//! `windaxis run`, `compare` and `validate`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use serde_json::json;
use windaxis_scenario::FileError;
use windaxis_scenario::compare::{
    Comparison, FitCheck, LinearCheckError, LinearRange, ResponseFit, STEADY_DRIFT_SHARE, compare,
    series_for,
};
use windaxis_scenario::daveml_scenario::is_daveml_scenario;
use windaxis_scenario::run::{
    PrepareError, PreparedModel, RunEnd, Sink, StopReason, fly_all, prepare,
};
use windaxis_scenario::scenario::{ModelRun, ModelSet, Scenario};

use crate::vehicle::ModelSelection;
use windaxis_scenario::sinks::{CsvSink, Fanout, McapSink, run_settings};

use crate::Failure;
use crate::outputs::{Kind, Plan, create_parent};

pub fn load(path: &Path) -> Result<Scenario, Failure> {
    reject_daveml(path)?;
    windaxis_scenario::load_scenario(path).map_err(|e| Failure::input(e.to_string()))
}

/// Whether `path` is a DAVE-ML vehicle scenario (it has `[vehicle]`).
pub fn is_daveml(path: &Path) -> bool {
    windaxis_scenario::error::read_limited(path).is_ok_and(|t| is_daveml_scenario(&t))
}

/// Commands that need an aircraft file refuse a DAVE-ML vehicle scenario with the commands
/// that take it, instead of a parse error about its `[vehicle]` table.
pub fn reject_daveml(path: &Path) -> Result<(), Failure> {
    if is_daveml(path) {
        return Err(Failure::input(format!(
            "{}: a DAVE-ML vehicle scenario (it has [vehicle]): `windaxis check-case`, `run`, `validate` and `modes` take it; `compare` and `sweep` need an aircraft scenario (docs/scenario-format.md)",
            path.display()
        )));
    }
    Ok(())
}

/// `LINE:1: [table]` of the header of `[table]` in a scenario's text, for errors found after
/// parsing that belong to a whole table (a trim of the `[initial]` condition).
fn table_position(text: &str, table: &str) -> Option<String> {
    let header = format!("[{table}]");
    let line = text.lines().position(|l| l.trim() == header)?;
    Some(format!("{}:1: {header}", line + 1))
}

fn prepared(s: &Scenario) -> Result<Vec<PreparedModel>, Failure> {
    let models = prepare(s).map_err(|e| {
        let at = match e {
            PrepareError::Trim { .. } => table_position(&s.text, "initial"),
            PrepareError::Step { .. } => {
                let site = FileError::at_key(&s.path, &s.text, "simulation.step_s", e.to_string());
                return Failure::input(site.to_string());
            }
            PrepareError::Data { .. } => None,
        };
        match at {
            Some(at) => Failure::input(format!("{}:{at}: {e}", s.path.display())),
            None => Failure::input(format!("{}: {e}", s.path.display())),
        }
    })?;
    for m in &models {
        if let Some(w) = &m.step_warning {
            eprintln!(
                "warning: {}: {} model: {w}",
                s.path.display(),
                m.choice.name()
            );
        }
    }
    Ok(models)
}

/// A progress bar on stderr for runs that take more than about a second; silent when stderr is
/// not a terminal.
struct Progress {
    start: Instant,
    bar: Option<indicatif::ProgressBar>,
    enabled: bool,
    label: String,
}

impl Progress {
    fn new(label: String) -> Self {
        Progress {
            start: Instant::now(),
            bar: None,
            enabled: std::io::stderr().is_terminal(),
            label,
        }
    }

    fn update(&mut self, fraction: f64) {
        if !self.enabled {
            return;
        }
        if self.bar.is_none() && self.start.elapsed() > Duration::from_secs(1) {
            let bar = indicatif::ProgressBar::new(1000);
            bar.set_style(
                indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {percent}% eta {eta}")
                    .expect("static template")
                    .progress_chars("=> "),
            );
            bar.set_message(self.label.clone());
            self.bar = Some(bar);
        }
        if let Some(b) = &self.bar {
            b.set_position((fraction.clamp(0.0, 1.0) * 1000.0) as u64);
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// Flies every model into the sinks (in parallel, merged in time order); returns the run ends.
fn fly_models(
    s: &Scenario,
    models: &[PreparedModel],
    sink: &mut dyn Sink,
    interrupt: &AtomicBool,
) -> Result<Vec<RunEnd>, Failure> {
    let mut progress = Progress::new(s.name.clone());
    fly_all(s, models, sink, interrupt, &mut |f| progress.update(f))
        .map_err(|e| Failure::run(e.to_string()))
}

/// Runs the models into an MCAP (and optional CSV); returns the ends and the log path.
fn run_into_logs(
    s: &Scenario,
    models: &[PreparedModel],
    mcap: &Path,
    csv: Option<&Path>,
    extra: Option<&mut dyn Sink>,
) -> Result<Vec<RunEnd>, Failure> {
    let interrupt = crate::interrupt::interrupt_flag();
    if let Some(note) = run_settings(s).get("log_rate_note") {
        eprintln!("note: {note}");
    }
    create_parent(mcap)?;
    let mut log = McapSink::create(mcap, s, models)
        .map_err(|e| Failure::input(format!("{}: {e}", mcap.display())))?;
    let mut table = match csv {
        Some(p) => {
            create_parent(p)?;
            Some(CsvSink::create(p, models).map_err(|e| Failure::input(e.to_string()))?)
        }
        None => None,
    };
    let ends = {
        let mut sinks: Vec<&mut dyn Sink> = vec![&mut log];
        if let Some(t) = table.as_mut() {
            sinks.push(t);
        }
        if let Some(e) = extra {
            sinks.push(e);
        }
        fly_models(s, models, &mut Fanout(sinks), &interrupt)
    };
    // Finish the files whatever happened, so nothing already logged is lost.
    let written = log.finish().map_err(|e| Failure::run(e.to_string()))?;
    if let Some(t) = table {
        t.finish().map_err(|e| Failure::run(e.to_string()))?;
    }
    let ends = ends?;
    eprintln!("wrote {}", written.display());
    if ends.iter().any(|e| e.reason == StopReason::Interrupted) {
        return Err(Failure::run(format!(
            "interrupted; the log {} is complete up to the interruption",
            written.display()
        )));
    }
    Ok(ends)
}

fn print_ends(models: &[PreparedModel], ends: &[RunEnd]) {
    for (m, e) in models.iter().zip(ends) {
        println!(
            "{:>9}: {} at t = {:.3} s, {} samples logged — {}",
            m.choice.name(),
            e.reason,
            e.final_time_s,
            e.logged_samples,
            m.description
        );
    }
}

fn failed(ends: &[RunEnd]) -> Option<Failure> {
    ends.iter().find_map(|e| match &e.reason {
        StopReason::Failed(why) => Some(Failure::run(format!(
            "the run failed at t = {:.3} s: {why}",
            e.final_time_s
        ))),
        _ => None,
    })
}

/// Makes `s` fly `sets` (in that order), keeping each set's overrides from its `[models]`.
pub(crate) fn select_models(s: &mut Scenario, sets: &[ModelSet]) {
    s.vehicle.models = sets
        .iter()
        .map(|&model| ModelRun {
            model,
            overrides: s
                .vehicle
                .models
                .iter()
                .find(|r| r.model == model)
                .map(|r| r.overrides.clone())
                .unwrap_or_default(),
        })
        .collect();
}

pub fn run(
    path: &Path,
    mcap: Option<PathBuf>,
    csv: Option<PathBuf>,
    sets: Option<ModelSelection>,
) -> Result<(), Failure> {
    if is_daveml(path) {
        if sets.is_some() {
            return Err(Failure::input(format!(
                "{}: a DAVE-ML vehicle scenario flies its DAVE-ML model: --model does not apply",
                path.display()
            )));
        }
        return crate::check_case_cmd::run(path, mcap, csv);
    }
    let mut s = load(path)?;
    if let Some(sel) = &sets {
        select_models(&mut s, &sel.0);
    }
    let mcap = mcap
        .or(s.output.mcap.clone())
        .unwrap_or_else(|| s.default_output("mcap"));
    let csv = csv.or(s.output.csv.clone());
    let mut plan = Plan::new();
    plan.scenario(&s).output("the MCAP log", &mcap, Kind::File);
    if let Some(c) = &csv {
        plan.output("the CSV", c, Kind::File);
    }
    plan.check()?;
    let models = prepared(&s)?;
    let ends = run_into_logs(&s, &models, &mcap, csv.as_deref(), None)?;
    if failed(&ends).is_some() {
        crate::outputs::CLOSED_STDOUT_EXIT.store(1, Ordering::SeqCst);
    }
    print_ends(&models, &ends);
    failed(&ends).map_or(Ok(()), Err)
}

pub fn validate(path: &Path) -> Result<(), Failure> {
    if is_daveml(path) {
        return crate::check_case_cmd::validate(path);
    }
    let s = load(path)?;
    let models = prepared(&s)?;
    println!(
        "{}: valid — {} model(s), {} s, {} input breakpoints",
        s.path.display(),
        models.len(),
        s.simulation.duration_s,
        s.vehicle.inputs.breakpoints_s().len()
    );
    for m in &models {
        if let Some(t) = &m.trim {
            println!(
                "  {} trims: α {:.3}°, elevator {:.3}°, throttle {:.4}",
                m.choice.name(),
                t.alpha_rad.to_degrees(),
                t.controls.elevator_rad.to_degrees(),
                t.controls.throttle
            );
        }
    }
    Ok(())
}

pub fn compare_cmd(
    path: &Path,
    mcap: Option<PathBuf>,
    as_json: bool,
    sets: Option<ModelSelection>,
) -> Result<(), Failure> {
    let mut s = load(path)?;
    // compare flies two model sets (default corrected against common-practice: the pair the
    // paper's effect lies between), keeping any overrides of the scenario's [models].
    let pair = sets.map_or(ModelSet::DEFAULT_PAIR.to_vec(), |p| p.0);
    if pair.len() != 2 {
        return Err(Failure::input(format!(
            "--models takes two model sets A,B (differences are A − B), got {}",
            pair.len()
        )));
    }
    select_models(&mut s, &pair);
    let mcap = mcap
        .or(s.output.mcap.clone())
        .unwrap_or_else(|| s.default_output("mcap"));
    Plan::new()
        .scenario(&s)
        .output("the MCAP log", &mcap, Kind::File)
        .check()?;
    let models = prepared(&s)?;
    let mut series = series_for(&s);
    let ends = run_into_logs(&s, &models, &mcap, None, Some(&mut series))?;
    let axes = models[0].vehicle.aircraft.aero.data().force_axes;
    let c = compare(&s, &series, &ends, &models, axes);
    if failed(&ends).is_some() {
        crate::outputs::CLOSED_STDOUT_EXIT.store(1, Ordering::SeqCst);
    }
    if as_json {
        println!(
            "{}",
            serde_json::to_string_pretty(&comparison_json(&s, &mcap, &c)).expect("JSON of numbers")
        );
    } else {
        print_comparison(&s, &c);
        print_estimates(&s);
    }
    failed(&ends).map_or(Ok(()), Err)
}

fn fit_json(f: &ResponseFit, check: &Result<FitCheck, LinearCheckError>) -> serde_json::Value {
    let mut v = match f {
        ResponseFit::DampedSinusoid(d) => json!({
            "kind": "damped_sinusoid", "period_s": d.period_s, "damping_ratio": d.damping_ratio,
            "natural_frequency_rps": d.natural_frequency_rps, "decay_rate_per_s": d.decay_rate_per_s, "r_squared": d.r_squared,
        }),
        ResponseFit::Exponential(e) => json!({
            "kind": "exponential", "time_constant_s": e.time_constant_s, "rate_per_s": e.rate_per_s,
            "time_to_half_or_double_s": e.time_to_half_or_double_s, "r_squared": e.r_squared,
        }),
        ResponseFit::Failed(why) => json!({ "kind": "failed", "reason": why }),
        ResponseFit::Rejected(why) => json!({ "kind": "rejected", "reason": why }),
        ResponseFit::NotRequested => json!({ "kind": "none" }),
    };
    v["linear_root"] = match check {
        Ok(c) => json!({
            "mode": c.root.mode,
            "closed_loop": c.root.closed_loop,
            "eigenvalue": [c.root.eigenvalue_re, c.root.eigenvalue_im],
            "natural_frequency_rps": c.root.natural_frequency_rps,
            "damping_ratio": c.root.damping_ratio,
            "period_s": c.root.period_s,
            "time_constant_s": c.root.time_constant_s,
            "relative_differences": c.relative_differences.iter().map(|(q, d)| ((*q).to_string(), json!(d))).collect::<serde_json::Map<_, _>>(),
            "agrees": c.agrees(),
        }),
        Err(why) => json!({ "none": why.to_string() }),
    };
    v
}

fn linear_range_json(l: &LinearRange) -> serde_json::Value {
    match l {
        LinearRange::Checked(list) => json!({
            "checked": true,
            "signals": list.iter().map(|s| json!({
                "signal": s.signal, "relative_rms_difference": s.relative_rms_difference, "rms_excursion": s.rms_excursion,
            })).collect::<Vec<_>>(),
        }),
        LinearRange::NotDone(why) => json!({ "checked": false, "reason": why.to_string() }),
    }
}

/// The `compare --json` document (schema in README: keys are stable).
fn comparison_json(s: &Scenario, mcap: &Path, c: &Comparison) -> serde_json::Value {
    json!({
        "schema": "windaxis.compare.v2",
        "scenario": s.name,
        "mcap": mcap.display().to_string(),
        "models": s.vehicle.models.iter().map(|m| m.model.name()).collect::<Vec<_>>(),
        "analysis": { "signal": c.analysis_signal, "window_s": [c.window_s.0, c.window_s.1] },
        "runs": c.runs.iter().map(|r| json!({
            "model": r.model, "description": r.description, "stop": r.stop, "final_time_s": r.final_time_s,
            "peak_excursion": r.peak_excursion, "start_value": r.start_value, "end_value": r.end_value,
            "peak_abs_value": r.peak_abs_value, "fit": fit_json(&r.fit, &r.fit_check),
            "linear_range": linear_range_json(&r.linear_range),
            "rms": r.rms.iter().map(|(n, v)| (n.clone(), json!(v))).collect::<serde_json::Map<_, _>>(),
            "steady": r.steady.iter().map(|v| (v.signal.clone(), json!({
                "mean": v.mean, "drift": v.drift, "excursion": v.excursion, "steady": v.steady,
            }))).collect::<serde_json::Map<_, _>>(),
            "warnings": r.warnings,
        })).collect::<Vec<_>>(),
        "differences": c.differences.iter().map(|d| json!({
            "signal": d.signal, "peak_abs": d.peak_abs_difference, "time_of_peak_s": d.time_of_peak_s, "rms": d.rms_difference,
        })).collect::<Vec<_>>(),
        "estimated_rate_derivatives": s.vehicle.aircraft.aero.estimated_rate_terms().iter().map(|e| json!({
            "name": e.name, "value_per_rad": e.value, "range_per_rad": [e.value.map(|v| v + e.uncertainty.0), e.value.map(|v| v + e.uncertainty.1)],
        })).collect::<Vec<_>>(),
    })
}

/// The aircraft file's estimated rate derivatives, named under the comparison: where two sets
/// differ through a "1"/"2" split the data could not measure, the difference rests on these.
fn print_estimates(s: &Scenario) {
    let estimates = s.vehicle.aircraft.aero.estimated_rate_terms();
    if estimates.is_empty() {
        return;
    }
    println!(
        "\n  estimated rate derivatives in {} (where the sets differ through these splits, the difference shown rests on the estimate; method, inputs and sources in the file):",
        s.vehicle.aircraft_path.display()
    );
    for e in &estimates {
        match e.value {
            Some(v) => println!(
                "    {:<10} {v:+.4} /rad, range {:+.4} … {:+.4}",
                e.name,
                v + e.uncertainty.0,
                v + e.uncertainty.1
            ),
            None => println!(
                "    {:<10} (an α-table), range {:+.4} … {:+.4} about it",
                e.name, e.uncertainty.0, e.uncertainty.1
            ),
        }
    }
}

fn root_text(c: &Result<FitCheck, LinearCheckError>) -> String {
    match c {
        Ok(c) => {
            let r = &c.root;
            let shape = match r.period_s {
                Some(p) => format!(
                    "period {p:.3} s, damping ratio {:.4}, ω_n {:.4} rad/s",
                    r.damping_ratio, r.natural_frequency_rps
                ),
                None => format!("rate {:+.5} 1/s", r.eigenvalue_re),
            };
            let diffs: Vec<String> = c
                .relative_differences
                .iter()
                .map(|(q, d)| format!("{q} {:.1} %", 100.0 * d))
                .collect();
            format!(
                "linear {}{} root: {shape} (fit − linear: {})",
                r.mode,
                if r.closed_loop { " (closed-loop)" } else { "" },
                diffs.join(", ")
            )
        }
        Err(why) => format!("linear root: none ({why})"),
    }
}

fn print_comparison(s: &Scenario, c: &Comparison) {
    let names: Vec<&str> = s.vehicle.models.iter().map(|m| m.model.name()).collect();
    println!(
        "{} — {} (differences: {})",
        s.name,
        names.join(" vs "),
        names.join(" − ")
    );
    for r in &c.runs {
        // The description starts with the set's name (every output names it): print it once.
        let what = r
            .description
            .strip_prefix(&format!("{}: ", r.model))
            .unwrap_or(&r.description);
        println!("  {:>15}: {what}", r.model);
    }
    println!();
    println!(
        "  {:<18} {:>14} {:>10} {:>14}",
        "difference", "peak |Δ|", "at t s", "RMS Δ"
    );
    for d in &c.differences {
        println!(
            "  {:<18} {:>14.6} {:>10.2} {:>14.6}",
            d.signal, d.peak_abs_difference, d.time_of_peak_s, d.rms_difference
        );
    }
    println!();
    println!("  RMS in [{}, {}] s:", c.window_s.0, c.window_s.1);
    for r in &c.runs {
        let cells: Vec<String> = r.rms.iter().map(|(n, v)| format!("{n} {v:.6}")).collect();
        println!("  {:>15}: {}", r.model, cells.join(", "));
    }
    println!();
    println!(
        "  steady values (mean over [{}, {}] s; shown where the drift there is under {:.0} % of the excursion over the run):",
        c.window_s.1 - windaxis_scenario::compare::STEADY_FRACTION * (c.window_s.1 - c.window_s.0),
        c.window_s.1,
        100.0 * STEADY_DRIFT_SHARE
    );
    for r in &c.runs {
        let cells: Vec<String> = r
            .steady
            .iter()
            .map(|v| {
                if v.steady {
                    format!("{} {:.4}", v.signal, v.mean)
                } else {
                    format!(
                        "{} not steady (drift {:.4} over the last quarter, excursion {:.4})",
                        v.signal, v.drift, v.excursion
                    )
                }
            })
            .collect();
        println!("  {:>15}: {}", r.model, cells.join(", "));
    }
    println!();
    println!(
        "  response of {} in [{}, {}] s:",
        c.analysis_signal, c.window_s.0, c.window_s.1
    );
    for r in &c.runs {
        let fit = match &r.fit {
            ResponseFit::DampedSinusoid(d) => format!(
                "period {:.3} s, damping ratio {:.4}, ω_n {:.4} rad/s (fit R² {:.5})",
                d.period_s, d.damping_ratio, d.natural_frequency_rps, d.r_squared
            ),
            ResponseFit::Exponential(e) => {
                let kind = if e.rate_per_s < 0.0 { "half" } else { "double" };
                format!(
                    "rate {:+.5} 1/s, time constant {:.3} s, time to {kind} {:.3} s (fit R² {:.5})",
                    e.rate_per_s, e.time_constant_s, e.time_to_half_or_double_s, e.r_squared
                )
            }
            ResponseFit::Failed(why) => format!("no fit: {why}"),
            ResponseFit::Rejected(why) => format!("fit rejected: {why}"),
            ResponseFit::NotRequested => "no fit requested".into(),
        };
        println!(
            "  {:>15}: {:.4} → {:.4} (largest |value| in the run {:.4}, peak excursion in the window {:.4}); {fit}; {}",
            r.model, r.start_value, r.end_value, r.peak_abs_value, r.peak_excursion, r.stop
        );
        if !matches!(r.fit, ResponseFit::NotRequested) {
            println!("  {:>15}  {}", "", root_text(&r.fit_check));
        }
        match &r.linear_range {
            LinearRange::Checked(list) => {
                let cells: Vec<String> = list
                    .iter()
                    .map(|l| format!("{} {:.1} %", l.signal, 100.0 * l.relative_rms_difference))
                    .collect();
                println!(
                    "  {:>15}  linear model on the same deflections, RMS difference / RMS excursion: {}",
                    "",
                    cells.join(", ")
                );
            }
            LinearRange::NotDone(why) => {
                println!("  {:>15}  linear-range check: {why}", "");
            }
        }
    }
    for r in &c.runs {
        for w in &r.warnings {
            println!("  warning ({}): {w}", r.model);
        }
    }
}
