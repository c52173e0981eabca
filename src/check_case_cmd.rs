//! `windaxis check-case`: fly a DAVE-ML vehicle scenario (a NESC check case), write its MCAP and
//! NESC-format CSV, and compare with reference trajectories.

use std::path::{Path, PathBuf};

use windaxis_log::{EventLevel, LogSettings, McapLog, ModelKind, RunInfo};
use windaxis_scenario::check_case::{
    PreparedCase, case_table, initial_air_data_text, prepare_case,
};
use windaxis_scenario::daveml_scenario::{DavemlScenario, load_daveml_scenario};
use windaxis_scenario::daveml_trim::TrimResult;
use windaxis_scenario::nesc::{self, CaseReport, Floors, Reference, Table};
use windaxis_scenario::run::StopReason;

use serde_json::json;

use crate::Failure;
use crate::outputs::{Kind, Plan, create_parent};
use windaxis_scenario::field_path::TrimChange;

pub fn load(path: &Path) -> Result<DavemlScenario, Failure> {
    load_daveml_scenario(path).map_err(|e| Failure::input(e.to_string()))
}

/// Options of aircraft files only, refused (exit 2) for a DAVE-ML vehicle scenario: `given`
/// pairs each option with whether it was given.
pub fn refuse_aircraft_options(path: &Path, given: &[(&str, bool)]) -> Result<(), Failure> {
    match given.iter().find(|(_, set)| *set) {
        Some((option, _)) => Err(Failure::input(format!(
            "{}: {option} is for aircraft files and scenarios; a DAVE-ML vehicle is one model, trimmed wings level at its [initial] condition (which --airspeed-mps, --altitude-m and --flight-path-deg change)",
            path.display()
        ))),
        None => Ok(()),
    }
}

/// The scenario at `path` with `change` applied to its trim condition, prepared (trimmed): a
/// failure says when the condition is not the file's.
pub fn retrimmed(
    path: &Path,
    change: &TrimChange,
) -> Result<(DavemlScenario, PreparedCase), Failure> {
    let s = load(path)?;
    let s = change
        .applied_to(&s)
        .map_err(|e| Failure::input(format!("{}: {e}", path.display())))?;
    let case = prepared(&s).map_err(|mut f| {
        if !change.is_empty() {
            f.message
                .push_str(" (at the trim condition as changed on the command line)");
        }
        f
    })?;
    Ok((s, case))
}

/// A `[check]` reference found nowhere does not stop the commands that do not compare.
fn note_missing_reference(s: &DavemlScenario) {
    if let Some(e) = &s.vehicle.check.missing_reference {
        eprintln!("note: {e} (only `check-case` needs the references)");
    }
}

/// Flies the case into an MCAP; returns its NESC table. A failed run still leaves a complete
/// MCAP (and the returned table) up to the failure.
pub fn fly(
    s: &DavemlScenario,
    case: &PreparedCase,
    mcap: &Path,
) -> Result<(Table, StopReason), Failure> {
    create_parent(mcap)?;
    let io = |e: windaxis_log::LogError| Failure::input(format!("{}: {e}", mcap.display()));
    let mut log = McapLog::create(
        mcap,
        LogSettings {
            start_time_unix_ns: s.simulation.start_time_unix_ns,
            scene_every: 10,
        },
    )
    .map_err(io)?;
    log.attach(
        &s.path
            .file_name()
            .map_or("scenario.toml".into(), |n| n.to_string_lossy().into_owned()),
        "application/toml",
        s.text.as_bytes(),
    )
    .map_err(io)?;
    for f in &s.vehicle.vehicle_files {
        let bytes = std::fs::read(f)
            .map_err(|e| Failure::input(format!("{}: cannot read: {e}", f.display())))?;
        let name = f
            .file_name()
            .map_or("vehicle.dml".into(), |n| n.to_string_lossy().into_owned());
        log.attach(&name, "application/xml", &bytes).map_err(io)?;
    }
    let run = log.add_run(RunInfo {
        name: "daveml".into(),
        // The DAVE-ML tables are functions of body rates: the legacy meaning of the rate parts.
        model: ModelKind::Legacy,
        coefficient_names: ["CX", "CY", "CZ", "Cl", "Cm", "Cn"].map(String::from),
        description: format!("DAVE-ML vehicle: {}", file_list(s)),
    });
    let interrupt = crate::interrupt::interrupt_flag();
    let blocks = &s.feedback.names;
    let (table, end) = case_table(s, case, &interrupt, &mut |sample, record| {
        log.log_state(run, sample)?;
        if !blocks.is_empty() {
            let values = &record.detail.controller.values[..blocks.len()];
            log.log_feedback(run, record.time_s, blocks, values)?;
        }
        Ok(())
    });
    // The end of the run as an event, as the aircraft runs log it (an interruption included).
    let level = match &end.reason {
        StopReason::Completed => EventLevel::Info,
        StopReason::Event(_) | StopReason::Interrupted => EventLevel::Warning,
        StopReason::Failed(_) => EventLevel::Error,
    };
    log.log_event(
        end.final_time_s,
        level,
        &format!("daveml: {} at t = {:.3} s", end.reason, end.final_time_s),
    )
    .map_err(io)?;
    log.finish().map_err(io)?;
    Ok((table, end.reason))
}

fn file_list(s: &DavemlScenario) -> String {
    s.vehicle
        .vehicle_files
        .iter()
        .map(|f| f.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

fn write_table(table: &Table, path: &Path) -> Result<(), Failure> {
    create_parent(path)?;
    let file = std::fs::File::create(path)
        .map_err(|e| Failure::input(format!("{}: cannot create: {e}", path.display())))?;
    nesc::write_csv(table, std::io::BufWriter::new(file))
        .map_err(|e| Failure::run(format!("{}: cannot write: {e}", path.display())))
}

/// The case ready to fly, its step warning printed.
pub(crate) fn prepared(s: &DavemlScenario) -> Result<PreparedCase, Failure> {
    let case = prepare_case(s).map_err(|e| Failure::input(e.to_string()))?;
    if let Some(w) = &case.step_warning {
        eprintln!("warning: {}: {w}", s.path.display());
    }
    Ok(case)
}

/// `windaxis validate` of a DAVE-ML vehicle scenario: files loaded and wired, trim solved.
pub fn validate(path: &Path) -> Result<(), Failure> {
    let s = load(path)?;
    note_missing_reference(&s);
    let case = prepared(&s)?;
    println!(
        "{}: valid — DAVE-ML vehicle of {} file(s), {} s, {} reference(s)",
        s.path.display(),
        s.vehicle.vehicle_files.len(),
        s.simulation.duration_s,
        s.vehicle.check.references.len()
    );
    if let Some(t) = &case.trim {
        println!("  {}", trim_text(t));
    }
    println!(
        "  {}",
        initial_air_data_text(&case).map_err(|e| Failure::input(e.to_string()))?
    );
    Ok(())
}

/// `windaxis trim` of a DAVE-ML vehicle scenario: its trim (with `change`), printed or as JSON.
pub fn trim(
    path: &Path,
    change: &TrimChange,
    model_given: bool,
    json_out: bool,
) -> Result<(), Failure> {
    refuse_aircraft_options(
        path,
        &[
            ("--model", model_given),
            ("--bank-deg", change.bank_deg.is_some()),
            ("--turn-rate-dps", change.turn_rate_dps.is_some()),
        ],
    )?;
    let (s, case) = retrimmed(path, change)?;
    let Some(t) = &case.trim else {
        return Err(Failure::input(format!(
            "{}: [initial] is an explicit state: nothing to trim (a DAVE-ML trim is [initial] mode = \"trim\" with a [trim] table)",
            path.display()
        )));
    };
    if json_out {
        let adjusted: Vec<serde_json::Value> = t
            .adjusted
            .iter()
            .map(|(name, value, units)| json!({"variable": name, "value": value, "units": units}))
            .collect();
        let out = json!({
            "scenario": s.name,
            "alpha_deg": t.alpha_rad.to_degrees(),
            "adjusted": adjusted,
            "residuals": crate::vehicle::residuals_json(&t.residual),
            "iterations": t.iterations,
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&out).expect("JSON of numbers")
        );
    } else {
        println!("{}: {}", s.name, trim_text(t));
        println!(
            "  {}",
            initial_air_data_text(&case).map_err(|e| Failure::input(e.to_string()))?
        );
    }
    Ok(())
}

/// `windaxis run` of a DAVE-ML vehicle scenario: MCAP and (if asked) the NESC CSV.
pub fn run(path: &Path, mcap: Option<PathBuf>, csv: Option<PathBuf>) -> Result<(), Failure> {
    let s = load(path)?;
    note_missing_reference(&s);
    let mcap = mcap
        .or(s.output.mcap.clone())
        .unwrap_or_else(|| s.default_output("mcap"));
    let csv = csv.or(s.output.csv.clone());
    check_outputs(&s, &[], &mcap, csv.as_deref())?;
    let case = prepared(&s)?;
    let (table, reason) = fly(&s, &case, &mcap)?;
    if let Some(csv) = csv {
        write_table(&table, &csv)?;
        println!("wrote {}", csv.display());
    }
    println!(
        "wrote {} ({} samples): {reason}",
        mcap.display(),
        table.len()
    );
    match reason {
        StopReason::Failed(e) => Err(Failure::run(format!("{}: {e}", s.path.display()))),
        StopReason::Interrupted => Err(Failure::run(format!(
            "interrupted; the log {} is complete up to the interruption",
            mcap.display()
        ))),
        _ => Ok(()),
    }
}

/// The exit code of a `check-case` that flew the case but compared nothing (no references).
pub const NOT_COMPARED_EXIT: u8 = 3;

/// The outputs checked against the scenario, its DAVE-ML files and the references
/// (crate::outputs) before the case is flown.
fn check_outputs(
    s: &DavemlScenario,
    references: &[PathBuf],
    mcap: &Path,
    csv: Option<&Path>,
) -> Result<(), Failure> {
    let mut plan = Plan::new();
    plan.scenario(s);
    for r in references {
        plan.input("a reference", r);
    }
    plan.output("the MCAP log", mcap, Kind::File);
    if let Some(c) = csv {
        plan.output("the CSV", c, Kind::FileInPlace);
    }
    plan.check()
}

pub fn check_case(
    path: &Path,
    references: Vec<PathBuf>,
    mcap: Option<PathBuf>,
    csv: Option<PathBuf>,
    as_json: bool,
) -> Result<(), Failure> {
    let s = load(path)?;
    let reference_paths = if references.is_empty() {
        if let Some(e) = &s.vehicle.check.missing_reference {
            return Err(Failure::input(e.to_string()));
        }
        s.vehicle.check.references.clone()
    } else {
        references
    };
    let refs = reference_paths
        .iter()
        .map(|p| Reference::read(p).map_err(|e| Failure::input(e.to_string())))
        .collect::<Result<Vec<_>, _>>()?;
    let mcap = mcap
        .or(s.output.mcap.clone())
        .unwrap_or_else(|| s.default_output("mcap"));
    let csv = csv
        .or(s.output.csv.clone())
        .unwrap_or_else(|| s.default_output("csv"));
    check_outputs(&s, &reference_paths, &mcap, Some(&csv))?;
    let case = prepared(&s)?;
    if let Some(t) = &case.trim {
        eprintln!("{}", trim_text(t));
    }
    eprintln!(
        "{}",
        initial_air_data_text(&case).map_err(|e| Failure::input(e.to_string()))?
    );
    for (file, var_id, name) in case.dynamics.load_model.inner.unfed_inputs() {
        eprintln!(
            "note: {file}: input `{var_id}` ({name}) is neither fed, set nor driven; it keeps its initial value"
        );
    }
    let (table, reason) = fly(&s, &case, &mcap)?;
    write_table(&table, &csv)?;
    if reason == StopReason::Interrupted {
        return Err(Failure::run(format!(
            "interrupted; {} and {} are complete up to the interruption",
            mcap.display(),
            csv.display()
        )));
    }
    if let StopReason::Failed(e) = &reason {
        return Err(Failure::run(format!(
            "{}: the run failed at t = {} s: {e} (MCAP {} and CSV {} hold the run up to there)",
            s.path.display(),
            table.time_s.last().copied().unwrap_or(0.0),
            mcap.display(),
            csv.display()
        )));
    }
    if refs.is_empty() {
        // Nothing compared is its own outcome (exit 3), never a pass.
        let reason = "no references given (--reference or [check] references)";
        if as_json {
            let mut value = report_header(&s, &mcap, &csv, "not compared");
            value["reason"] = reason.into();
            println!(
                "{}",
                serde_json::to_string_pretty(&value).expect("JSON of strings")
            );
        } else {
            println!("wrote {} and {}; {reason}", mcap.display(), csv.display());
            println!("NOT COMPARED");
        }
        return Err(Failure {
            code: NOT_COMPARED_EXIT,
            message: format!("{}: nothing compared: {reason}", s.path.display()),
        });
    }
    let floors = Floors {
        overrides: s.vehicle.check.floors.iter().cloned().collect(),
        spread_margin: s.vehicle.check.spread_margin,
    };
    let mut report =
        nesc::compare(&table, &refs, &floors).map_err(|e| Failure::run(e.to_string()))?;
    if !s.vehicle.check.variables.is_empty() {
        report
            .variables
            .retain(|v| s.vehicle.check.variables.contains(&v.name));
    }
    if !report.passed() {
        crate::outputs::CLOSED_STDOUT_EXIT.store(1, std::sync::atomic::Ordering::SeqCst);
    }
    print_report(&s, &report, &mcap, &csv, as_json);
    if report.passed() {
        Ok(())
    } else {
        Err(Failure::run(format!(
            "{}: outside tolerance: {}",
            s.path.display(),
            report
                .variables
                .iter()
                .filter(|v| v.verdict == nesc::Verdict::Fail)
                .map(|v| v.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )))
    }
}

/// The fields every `check-case --json` document starts with; `passed` is true for "pass" only.
fn report_header(s: &DavemlScenario, mcap: &Path, csv: &Path, verdict: &str) -> serde_json::Value {
    serde_json::json!({
        "schema": "windaxis.check_case.v1",
        "scenario": s.path.display().to_string(),
        "name": s.name,
        "mcap": mcap.display().to_string(),
        "csv": csv.display().to_string(),
        "verdict": verdict,
        "passed": verdict == "pass",
    })
}

fn print_report(s: &DavemlScenario, report: &CaseReport, mcap: &Path, csv: &Path, as_json: bool) {
    if as_json {
        let verdict = if report.passed() { "pass" } else { "fail" };
        let mut value = report_header(s, mcap, csv, verdict);
        value["report"] = serde_json::to_value(report).expect("JSON of numbers");
        println!(
            "{}",
            serde_json::to_string_pretty(&value).expect("JSON of numbers")
        );
    } else {
        println!("{} — {}", s.name, s.description.as_deref().unwrap_or(""));
        println!("wrote {} and {}", mcap.display(), csv.display());
        print!("{}", report.to_text());
        println!("{}", if report.passed() { "PASS" } else { "FAIL" });
    }
}

fn trim_text(t: &TrimResult) -> String {
    let adjusted: Vec<String> = t
        .adjusted
        .iter()
        .map(|(n, v, u)| format!("{n} = {v:.10} {u}"))
        .collect();
    format!(
        "trim ({} iterations): alpha = pitch - flight path = {:.10} deg, {}; residual u', v', w' = {:.2e}, {:.2e}, {:.2e} m/s2, p', q', r' = {:.2e}, {:.2e}, {:.2e} rad/s2",
        t.iterations,
        t.alpha_rad.to_degrees(),
        adjusted.join(", "),
        t.residual[0],
        t.residual[1],
        t.residual[2],
        t.residual[3],
        t.residual[4],
        t.residual[5]
    )
}
