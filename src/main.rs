//! The `windaxis` command-line program: parses arguments and calls the crates. Exit codes:
//! 0 success, 2 bad input, 1 a run that failed.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

mod check_case_cmd;
mod daveml_modes_cmd;
mod interrupt;
mod modes_cmd;
mod modes_plot;
mod modes_sweep;
mod modes_sweep_cmd;
mod outputs;
mod recover_cmd;
mod scenario_cmd;
mod sweep_cmd;
mod vehicle;

use vehicle::{ModelSelection, ModelSet, parse_selection, parse_set};

#[derive(Parser)]
#[command(
    name = "windaxis",
    version,
    about = "Nonlinear 6-DOF flight simulator with the corrected (body-minus-wind / flow-curvature) rate-derivative model"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Fly a scenario (each of its models) and write an MCAP log (and optionally a CSV).
    #[command(
        after_help = "Examples:\n  windaxis run scenarios/dutch_roll_rudder_doublet.toml -o out/dr.mcap\n  windaxis run scenarios/spiral_release.toml --csv out/spiral.csv"
    )]
    Run {
        /// Scenario file: an aircraft scenario or a DAVE-ML vehicle scenario (docs/scenario-format.md).
        scenario: PathBuf,
        /// MCAP output (default: the scenario's [output] mcap, else out/<scenario>.mcap).
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Also write the logged samples as CSV (one row per sample and model; a DAVE-ML scenario:
        /// the NESC columns). Default: the scenario's [output] csv, else no CSV.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Model sets to fly instead of the scenario's `[models] run`: corrected, legacy,
        /// common-practice, both (corrected,common-practice), all, or a comma-separated list.
        #[arg(long, value_parser = parse_selection, value_name = "SETS")]
        model: Option<ModelSelection>,
    },
    /// Fly two model sets side by side (default: corrected and common-practice) and print their
    /// differences, each fitted mode beside the linear model's root.
    #[command(
        after_help = "Examples:\n  windaxis compare scenarios/dutch_roll_rudder_doublet.toml\n  windaxis compare scenarios/steady_turn_entry.toml -o out/turn.mcap --json"
    )]
    Compare {
        /// Aircraft scenario file (docs/scenario-format.md).
        scenario: PathBuf,
        /// MCAP output with both runs (default: the scenario's [output] mcap, else
        /// out/<scenario>.mcap).
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Print the comparison as JSON (schema windaxis.compare.v2, documented in the README).
        #[arg(long)]
        json: bool,
        /// The two model sets to compare, A,B (differences are A − B): any two of corrected,
        /// legacy, common-practice; default corrected,common-practice ("both").
        #[arg(long, value_parser = parse_selection, value_name = "A,B")]
        models: Option<ModelSelection>,
    },
    /// Fly a DAVE-ML vehicle scenario (a NESC check case), write its MCAP and NESC-format CSV,
    /// and compare with reference trajectories; exits 1 when a variable is outside tolerance.
    #[command(
        after_help = "Examples:\n  windaxis check-case scenarios/nesc/atmos_01_dropped_sphere.toml\n  windaxis check-case scenarios/nesc/atmos_04_dropped_sphere_round_nonrotating.toml --json\n  windaxis check-case my_case.toml --reference Atmos_01_sim_04.csv --reference Atmos_01_sim_05.csv"
    )]
    CheckCase {
        /// DAVE-ML vehicle scenario file (e.g. scenarios/nesc/*.toml; docs/scenario-format.md).
        scenario: PathBuf,
        /// Reference CSV (NESC format); repeatable. Default: the scenario's [check] references.
        #[arg(long = "reference")]
        references: Vec<PathBuf>,
        /// MCAP output (default: the scenario's [output] mcap, else out/<scenario>.mcap).
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// NESC-format CSV output (default: [output] csv, else out/<scenario>.csv).
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Print the comparison as JSON (schema windaxis.check_case.v1).
        #[arg(long)]
        json: bool,
    },
    /// Parse and check a scenario (including its trims) without running it.
    #[command(
        after_help = "Example:\n  windaxis validate scenarios/short_period_elevator_doublet.toml"
    )]
    Validate {
        /// Scenario file: an aircraft scenario or a DAVE-ML vehicle scenario.
        scenario: PathBuf,
    },
    /// Trim an aircraft for straight flight or a steady coordinated turn, or a DAVE-ML vehicle
    /// for its scenario's wings-level condition.
    #[command(
        after_help = "Examples:\n  windaxis trim scenarios/aircraft/navion.toml --airspeed-mps 53.6 --altitude-m 0\n  windaxis trim scenarios/aircraft/gtm_t2.toml --airspeed-mps 45 --altitude-m 0 --bank-deg 30 --model common-practice --json\n  windaxis trim scenarios/steady_turn_entry.toml\n  windaxis trim scenarios/nesc/atmos_11_trim_check_subsonic_f16.toml --airspeed-mps 200 --json"
    )]
    Trim {
        /// An aircraft file, an aircraft scenario (its aircraft, overrides, wind and trim
        /// condition) or a DAVE-ML vehicle scenario (its [initial] trim and [trim] table).
        aircraft: PathBuf,
        /// True airspeed, m/s. Default: the scenario's trim condition, else the aircraft file's
        /// [reference_condition].
        #[arg(long)]
        airspeed_mps: Option<f64>,
        /// Altitude above mean sea level, m (default as for --airspeed-mps).
        #[arg(long)]
        altitude_m: Option<f64>,
        /// Bank angle of a steady coordinated turn.
        #[arg(long, conflicts_with = "turn_rate_dps")]
        bank_deg: Option<f64>,
        /// Turn rate of a steady coordinated turn (about the vertical).
        #[arg(long)]
        turn_rate_dps: Option<f64>,
        /// Flight-path angle relative to the air mass, degrees (positive climbing); as in `modes`
        /// and the files' `flight_path_deg` (--gamma-deg, the old spelling, still works).
        #[arg(
            long = "flight-path-deg",
            alias = "gamma-deg",
            value_name = "FLIGHT_PATH_DEG"
        )]
        gamma_deg: Option<f64>,
        /// Model set: corrected (the split model), legacy (the exact Bryan model, α̇/β̇ terms
        /// included), common-practice (forced-oscillation values on body rates, no α̇/β̇ terms).
        /// Default: a scenario's first `[models] run` set (with its overrides), else corrected.
        #[arg(long, value_parser = parse_set)]
        model: Option<ModelSet>,
        /// Print the result as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Write an aircraft file's data as another model set (corrected, legacy, common-practice).
    #[command(
        after_help = "Examples:\n  windaxis convert scenarios/aircraft/navion.toml --to legacy -o /tmp/navion_legacy.toml\n  windaxis convert scenarios/aircraft/gtm_t2.toml --to common-practice -o /tmp/gtm_cp.toml"
    )]
    Convert {
        /// Aircraft file to convert (TOML, docs/scenario-format.md).
        aircraft: PathBuf,
        /// corrected, legacy (the exact Bryan equivalent) or common-practice.
        #[arg(long, value_parser = parse_set)]
        to: ModelSet,
        /// Only with --to corrected from a legacy file: exact (default) or common-practice (each
        /// legacy value fills both the "1" and the "2" slot, α̇/β̇ terms dropped).
        #[arg(long, value_enum)]
        mapping: Option<MappingChoice>,
        /// The converted aircraft file to write (its header lists the assumptions made).
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Trim, linearise and analyse the modes; compare them with the paper's literal and the
    /// traditional approximations (docs/modes.md).
    #[command(
        after_help = "Examples:\n  windaxis modes scenarios/aircraft/navion.toml\n  windaxis modes scenarios/dutch_roll_rudder_doublet.toml --model both\n  windaxis modes scenarios/aircraft/boeing747_cruise.toml --model both --json\n  windaxis modes scenarios/aircraft/gtm_t2.toml --bank-deg 30 --flight-path-deg 3\n  windaxis modes scenarios/aircraft/navion.toml --sweep initial.airspeed_mps=35:70:8 --csv out/navion.csv --plot-dir out/navion\n  windaxis modes scenarios/aircraft/navion.toml --sweep aero.Cn.r2_per_rad=-0.3:0:4 --sweep initial.altitude_m=0:3000:3"
    )]
    Modes {
        /// An aircraft file, or a scenario (its aircraft, model overrides, wind
        /// and trim condition, its turn and climb included), or a DAVE-ML vehicle scenario
        /// (the poles of the flown vehicle at its initial state).
        aircraft: PathBuf,
        /// True airspeed, m/s. Default: the aircraft file's [reference_condition] (the
        /// scenario's trim condition).
        #[arg(long)]
        airspeed_mps: Option<f64>,
        /// Altitude above mean sea level, m (default as for --airspeed-mps).
        #[arg(long)]
        altitude_m: Option<f64>,
        /// Linearise about a steady coordinated turn at this bank angle (default: the scenario's, else 0).
        #[arg(long)]
        bank_deg: Option<f64>,
        /// Linearise about a steady climb (> 0) or descent at this air-relative flight-path angle.
        #[arg(long)]
        flight_path_deg: Option<f64>,
        /// PATH=MIN:MAX:N (repeatable: cartesian product, first varies slowest): the modes and
        /// approximations over a range, in parallel (field paths of `windaxis sweep`).
        #[arg(long = "sweep", value_name = "PATH=MIN:MAX:N")]
        sweeps: Vec<String>,
        /// With --sweep: also write the table as CSV.
        #[arg(long, requires = "sweeps")]
        csv: Option<PathBuf>,
        /// With --sweep: write the plots (PNG and SVG) of exact vs approximate mode parameters here.
        #[arg(long, requires = "sweeps")]
        plot_dir: Option<PathBuf>,
        /// Model sets: corrected, legacy, common-practice, both (corrected,common-practice),
        /// all, or a comma-separated list.
        #[arg(long, value_parser = parse_selection, default_value = "both", value_name = "SETS")]
        model: ModelSelection,
        /// Print JSON (schema windaxis.modes.v1, docs/modes.md).
        #[arg(long)]
        json: bool,
        /// Also write the A and B matrices as CSV (<model>_A.csv, <model>_B.csv) into this directory.
        #[arg(long)]
        csv_dir: Option<PathBuf>,
    },
    /// Fly a campaign of a scenario: sweep field paths over ranges (cartesian product) and/or
    /// draw fields for Monte Carlo samples, trim and fly every model at each run, and write one
    /// row of metrics per run and model (CSV, row by row; --resume continues an interrupted
    /// campaign). Failed runs (no trim, diverged) are rows with success = false, not errors.
    #[command(
        after_help = "Field paths: initial.airspeed_mps, initial.altitude_m, initial.flight_path_deg, initial.bank_deg,\n  initial.turn_rate_dps, initial.heading_deg, simulation.duration_s, wind.velocity_ned_mps.0|1|2,\n  aero.<coefficient>.<term key>, mass.mass_kg, geometry.span_m (docs/scenario-format.md, \"Sweeps\").\n\nExamples:\n  windaxis sweep scenarios/dutch_roll_rudder_doublet.toml --sweep initial.airspeed_mps=40:60:5 -o out/speed.csv\n  windaxis sweep scenarios/dutch_roll_rudder_doublet.toml --sweep aero.Cn.r1_per_rad=-0.5:-0.1:5 \\\n      --sweep initial.altitude_m=0:3000:4 --metric beta_deg:peak --metric r_dps:rms -o out/cnr.csv\n  windaxis sweep scenarios/dutch_roll_rudder_doublet.toml --sweep initial.airspeed_mps=40:60:20 --shard 2/4 -o out/part2.csv\n  windaxis sweep scenarios/dutch_roll_rudder_doublet.toml --monte-carlo 500 --seed 42 \\\n      --vary aero.Cn.r2_per_rad=normal:-0.38,0.05 --vary initial.airspeed_mps=uniform:45,55 \\\n      --metric dutch_roll:damping_ratio -o out/mc.csv\n  (interrupted? the same command with --resume)"
    )]
    Sweep(sweep_cmd::SweepArgs),
    /// Complete an MCAP a killed run left unfinished (FILE.mcap.tmp without its summary):
    /// rewrite every whole record as a complete, indexed FILE.mcap.
    #[command(
        after_help = "Example (after kill -9, a power cut or the OOM killer):\n  windaxis recover out/dr.mcap.tmp            # writes out/dr.mcap\n  windaxis recover out/dr.mcap.tmp -o /tmp/dr.mcap"
    )]
    Recover {
        /// The unfinished MCAP (normally FILE.mcap.tmp).
        input: PathBuf,
        /// The complete MCAP (default: the input without its `.tmp`).
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
    /// Merge the result tables of a sharded sweep into the table of the whole campaign.
    #[command(
        after_help = "Example (a Slurm job array of 8 shards, then):\n  windaxis merge -o out/sweep.csv out/sweep_shard_*.csv"
    )]
    Merge {
        /// The shard tables (any order).
        #[arg(required = true)]
        tables: Vec<PathBuf>,
        /// The merged table of the whole campaign (CSV).
        #[arg(short, long)]
        output: PathBuf,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum MappingChoice {
    /// The legacy set flies identically (α̇/β̇ terms carry the difference of the "1" and "2"
    /// derivatives).
    Exact,
    /// What a conventional simulator is given: yaw columns the oscillatory "1" values, roll
    /// columns the "2" values, pitch columns the "1" values, no α̇/β̇ terms.
    CommonPractice,
}

/// A failure and its exit code.
pub struct Failure {
    pub code: u8,
    pub message: String,
}

impl Failure {
    /// The input is at fault (exit 2): `message` is what is wrong with it, or its error.
    pub fn input(message: impl std::fmt::Display) -> Self {
        Failure {
            code: 2,
            message: message.to_string(),
        }
    }
    /// The computation failed (exit 1).
    pub fn run(message: impl std::fmt::Display) -> Self {
        Failure {
            code: 1,
            message: message.to_string(),
        }
    }
    /// A library error: exit 2 when the input is at fault, 1 when the computation failed.
    pub fn of(error: impl std::fmt::Display, bad_input: bool) -> Self {
        if bad_input {
            Failure::input(error)
        } else {
            Failure::run(error)
        }
    }
}

fn main() -> ExitCode {
    outputs::quiet_on_closed_stdout();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run {
            scenario,
            output,
            csv,
            model,
        } => scenario_cmd::run(&scenario, output, csv, model),
        Command::Compare {
            scenario,
            output,
            json,
            models,
        } => scenario_cmd::compare_cmd(&scenario, output, json, models),
        Command::CheckCase {
            scenario,
            references,
            output,
            csv,
            json,
        } => check_case_cmd::check_case(&scenario, references, output, csv, json),
        Command::Validate { scenario } => scenario_cmd::validate(&scenario),
        Command::Trim {
            aircraft,
            airspeed_mps,
            altitude_m,
            bank_deg,
            turn_rate_dps,
            gamma_deg,
            model,
            json,
        } => {
            let change = modes_cmd::TrimChange {
                airspeed_mps,
                altitude_m,
                bank_deg,
                turn_rate_dps,
                flight_path_deg: gamma_deg,
            };
            if scenario_cmd::is_daveml(&aircraft) {
                check_case_cmd::trim(&aircraft, &change, model.is_some(), json)
            } else {
                trim(&aircraft, &change, model, json)
            }
        }
        Command::Convert {
            aircraft,
            to,
            mapping,
            output,
        } => convert(&aircraft, to, mapping, &output),
        Command::Modes {
            aircraft,
            airspeed_mps,
            altitude_m,
            bank_deg,
            flight_path_deg,
            sweeps,
            csv,
            plot_dir,
            model,
            json,
            csv_dir,
        } => {
            let condition = modes_cmd::TrimChange {
                airspeed_mps,
                altitude_m,
                bank_deg,
                turn_rate_dps: None,
                flight_path_deg,
            };
            if !sweeps.is_empty() && (json || csv_dir.is_some()) {
                Err(Failure::input(
                    "--json and --csv-dir describe one condition; with --sweep use --csv and --plot-dir",
                ))
            } else if scenario_cmd::is_daveml(&aircraft) {
                daveml_modes_cmd::run(&aircraft, &condition, &sweeps, csv_dir.as_deref(), json)
            } else if sweeps.is_empty() {
                modes_cmd::run(&aircraft, &condition, &model, json, csv_dir.as_deref())
            } else {
                modes_sweep_cmd::run(
                    &aircraft,
                    &condition,
                    &model,
                    &sweeps,
                    csv.as_deref(),
                    plot_dir.as_deref(),
                )
            }
        }
        Command::Sweep(args) => sweep_cmd::run(&args),
        Command::Merge { tables, output } => sweep_cmd::merge(&tables, &output),
        Command::Recover { input, output } => recover_cmd::recover(&input, output),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}

/// `windaxis trim` of an aircraft file or aircraft scenario, with `model` or else the
/// scenario's first model set (its overrides included), else the corrected set.
fn trim(
    path: &Path,
    change: &modes_cmd::TrimChange,
    model: Option<ModelSet>,
    json: bool,
) -> Result<(), Failure> {
    let (vehicle, target) = modes_cmd::vehicle_and_target(path, model, change)?;
    let point = vehicle.trim(&target)?;
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&vehicle::trim_json(&vehicle, &point))
                .expect("JSON of numbers")
        );
    } else {
        vehicle::print_trim(&vehicle, &point);
    }
    Ok(())
}

fn convert(
    aircraft: &Path,
    to: ModelSet,
    mapping: Option<MappingChoice>,
    output: &Path,
) -> Result<(), Failure> {
    use windaxis_aero::convert::{Mapping, to_corrected, to_legacy};
    use windaxis_aero::data::ModelKind;
    outputs::Plan::new()
        .input("the aircraft file to convert", aircraft)
        .output("-o", output, outputs::Kind::File)
        .check()?;
    let mut spec =
        windaxis_scenario::load_aircraft(aircraft).map_err(|e| Failure::input(e.to_string()))?;
    let mapping = match (to, mapping) {
        (_, None | Some(MappingChoice::Exact)) => Mapping::Exact,
        (ModelSet::Corrected, Some(MappingChoice::CommonPractice)) => Mapping::CommonPractice,
        (_, Some(MappingChoice::CommonPractice)) => {
            return Err(Failure::input(
                "--mapping common-practice applies to --to corrected only; the common-practice set is --to common-practice",
            ));
        }
    };
    let conversion = match (to, spec.aero.kind) {
        (ModelSet::Corrected, _) => to_corrected(&spec.aero, mapping),
        (ModelSet::Legacy, _) => to_legacy(&spec.aero, Mapping::Exact),
        (ModelSet::CommonPractice, ModelKind::Corrected) => {
            to_legacy(&spec.aero, Mapping::CommonPractice)
        }
        (ModelSet::CommonPractice, ModelKind::Legacy) => {
            let split = to_corrected(&spec.aero, Mapping::Exact);
            let mut c = to_legacy(&split.data, Mapping::CommonPractice);
            c.assumptions.splice(0..0, split.assumptions);
            c
        }
    };
    spec.aero = conversion.data;
    let header = format!(
        "Converted by `windaxis convert` from {} to the {} model set.\nAssumptions:\n{}",
        aircraft.display(),
        to.name(),
        conversion
            .assumptions
            .iter()
            .map(|a| format!("- {a}"))
            .collect::<Vec<_>>()
            .join("\n")
    );
    let text = windaxis_scenario::write_aircraft(&spec, &header);
    // Check what we write reads back.
    windaxis_scenario::parse_aircraft(&text, &output.display().to_string()).map_err(|e| {
        Failure::run(format!(
            "internal error: the converted file does not read back: {e}"
        ))
    })?;
    windaxis_scenario::file_write::write_atomically(output, &text)
        .map_err(|e| Failure::run(e.to_string()))?;
    println!("wrote {}", output.display());
    for a in &conversion.assumptions {
        println!("assumed: {a}");
    }
    Ok(())
}
