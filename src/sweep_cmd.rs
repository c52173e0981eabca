//! `windaxis sweep`: a campaign (grid sweeps, Monte Carlo) of a scenario into a results table
//! (CSV) written row by row as runs finish, so an interrupted campaign resumes (`--resume`);
//! and `windaxis merge` of shard tables.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use windaxis_scenario::campaign::{
    Campaign, CampaignIdentity, CampaignSpec, RunOptions, RunResult, ShardTable, check_merge, file,
    identity_path, merge_tables,
};
use windaxis_scenario::file_write::write_atomically;

use crate::Failure;
use crate::outputs::{Kind, Plan};
use crate::scenario_cmd::load;

/// The arguments of `windaxis sweep` (docs/scenario-format.md, "Sweeps").
#[derive(clap::Args)]
pub struct SweepArgs {
    /// Aircraft scenario file flown at every run (docs/scenario-format.md).
    scenario: PathBuf,
    /// PATH=MIN:MAX:N: N values from MIN to MAX (N = 1: MIN); repeat for a cartesian product
    /// (the first sweep varies slowest).
    #[arg(long = "sweep", value_name = "PATH=MIN:MAX:N")]
    sweeps: Vec<String>,
    /// N Monte Carlo samples at every grid point (needs --seed and at least one --vary).
    #[arg(long, value_name = "N")]
    monte_carlo: Option<usize>,
    /// The campaign seed (0 … 2^64 − 1): sample k draws from xoshiro256** seeded through
    /// SplitMix64 from (seed, k).
    #[arg(long, value_name = "S")]
    seed: Option<u64>,
    /// PATH=normal:MEAN,SD[,MIN,MAX] (truncated to [MIN, MAX]; an empty bound is none) or
    /// PATH=uniform:MIN,MAX: a field drawn per Monte Carlo sample; repeatable.
    #[arg(long = "vary", value_name = "PATH=DIST")]
    vary: Vec<String>,
    /// A sweep file (TOML: [[sweep]], [monte_carlo] with [[monte_carlo.vary]], metrics); the
    /// command-line sweeps and varied fields are added after the file's.
    #[arg(long, value_name = "FILE")]
    sweep_file: Option<PathBuf>,
    /// SIGNAL:peak|rms|final (peak |x − x(0)|, RMS of x − x(0), final x) or MODE:QUANTITY
    /// (e.g. dutch_roll:damping_ratio, at the run's trim); repeatable.
    /// Default: the sweep file's, else beta_deg:peak and roll_deg:final.
    #[arg(long = "metric", value_name = "METRIC")]
    metrics: Vec<String>,
    /// K/N: fly only the runs with index % N == K − 1 (K from 1).
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Write one MCAP per run and model: DIR/run_<index, 6 digits>_<model>.mcap.
    #[arg(long, value_name = "DIR")]
    mcap_dir: Option<PathBuf>,
    /// Continue an interrupted campaign: keep the finished runs of the results table, fly the
    /// others.
    #[arg(long)]
    resume: bool,
    /// Report progress on stderr even when it is not a terminal (a line every 10 s).
    #[arg(long)]
    progress: bool,
    /// Results table (default out/<scenario>_sweep.csv).
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Model sets to fly instead of the scenario's `[models] run`: corrected, legacy,
    /// common-practice, both (corrected,common-practice), all, or a comma-separated list.
    #[arg(long, value_parser = crate::vehicle::parse_selection, value_name = "SETS")]
    model: Option<crate::vehicle::ModelSelection>,
}

/// The campaign of the arguments: the sweep file's entries, then the command line's.
fn campaign(a: &SweepArgs, s: &windaxis_scenario::Scenario) -> Result<Campaign, Failure> {
    let file = match &a.sweep_file {
        Some(p) => file::load(p, s).map_err(Failure::input)?,
        None => file::SweepFile::default(),
    };
    CampaignSpec {
        file,
        sweeps: &a.sweeps,
        vary: &a.vary,
        metrics: &a.metrics,
        monte_carlo_runs: a.monte_carlo,
        seed: a.seed,
        shard: a.shard.as_deref(),
    }
    .build(s)
    .map_err(Failure::input)
}

/// Progress on stderr: a bar with ETA on a terminal, lines every 10 s with `--progress`
/// elsewhere, nothing otherwise.
enum Progress {
    Bar(indicatif::ProgressBar),
    Lines {
        start: Instant,
        last: Mutex<Instant>,
        total: usize,
        done: AtomicUsize,
    },
    Off,
}

impl Progress {
    fn new(total: usize, forced: bool) -> Progress {
        if std::io::stderr().is_terminal() {
            let bar = indicatif::ProgressBar::new(total as u64);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "[{bar:40}] {pos}/{len} runs, {elapsed} elapsed, eta {eta}",
                )
                .expect("static template")
                .progress_chars("=> "),
            );
            Progress::Bar(bar)
        } else if forced {
            Progress::Lines {
                start: Instant::now(),
                last: Mutex::new(Instant::now()),
                total,
                done: AtomicUsize::new(0),
            }
        } else {
            Progress::Off
        }
    }

    fn tick(&self) {
        match self {
            Progress::Bar(b) => b.inc(1),
            Progress::Lines {
                start,
                last,
                total,
                done,
            } => {
                let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                let mut last = last.lock().expect("no panics under the lock");
                if last.elapsed() >= Duration::from_secs(10) || n == *total {
                    *last = Instant::now();
                    let elapsed = start.elapsed().as_secs_f64();
                    let eta = elapsed / n as f64 * (total - n) as f64;
                    eprintln!("progress: {n}/{total} runs, {elapsed:.0} s elapsed, eta {eta:.0} s");
                }
            }
            Progress::Off => {}
        }
    }

    fn finish(&self) {
        if let Progress::Bar(b) = self {
            b.finish_and_clear();
        }
    }
}

/// The table to append to: a fresh one (header only), or with `--resume` the finished runs of
/// an existing one (partial runs dropped). Returns the open file and the finished run indices.
fn open_table(
    c: &Campaign,
    s: &windaxis_scenario::Scenario,
    output: &Path,
    resume: bool,
) -> Result<(std::fs::File, std::collections::BTreeSet<usize>), Failure> {
    let io = |what: &str, e: std::io::Error| {
        Failure::input(format!("{}: cannot {what}: {e}", output.display()))
    };
    let mut done = std::collections::BTreeSet::new();
    let mut table = c.header();
    if resume {
        match std::fs::read_to_string(output) {
            Ok(text) => {
                let models: Vec<&str> = s.vehicle.models.iter().map(|m| m.model.name()).collect();
                let f = c
                    .finished_runs(&text, &models, &output.display().to_string())
                    .map_err(Failure::input)?;
                eprintln!(
                    "resuming {}: {} runs already finished{}",
                    output.display(),
                    f.runs.len(),
                    if f.dropped_rows > 0 {
                        format!(
                            ", {} rows of unfinished runs dropped (flown again)",
                            f.dropped_rows
                        )
                    } else {
                        String::new()
                    }
                );
                done = f.runs;
                table = f.table;
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                eprintln!("{}: no table to resume; starting", output.display());
            }
            Err(e) => return Err(io("read the table to resume", e)),
        }
    }
    write_atomically(output, &table).map_err(|e| Failure::input(e.to_string()))?;
    let f = std::fs::OpenOptions::new()
        .append(true)
        .open(output)
        .map_err(|e| io("open the table for appending", e))?;
    Ok((f, done))
}

pub fn run(a: &SweepArgs) -> Result<(), Failure> {
    let mut s = load(&a.scenario)?;
    if let Some(sel) = &a.model {
        crate::scenario_cmd::select_models(&mut s, &sel.0);
    }
    let c = campaign(a, &s)?;
    let output = a.output.clone().unwrap_or_else(|| {
        let stem = s
            .path
            .file_stem()
            .map_or("sweep".into(), |n| n.to_string_lossy().into_owned());
        PathBuf::from("out").join(format!("{stem}_sweep.csv"))
    });
    let identity_file = identity_path(&output);
    let mut plan = Plan::new();
    plan.scenario(&s)
        .output("the results table", &output, Kind::File)
        .output("the table's campaign identity", &identity_file, Kind::File);
    if let Some(f) = &a.sweep_file {
        plan.input("the sweep file", f);
    }
    if let Some(dir) = &a.mcap_dir {
        plan.output(
            "--mcap-dir",
            dir,
            Kind::Dir {
                writes: windaxis_scenario::campaign::writes_run_log,
            },
        );
    }
    plan.check()?;
    let identity = CampaignIdentity::of(&c, &s);
    if a.resume
        && let Ok(text) = std::fs::read_to_string(&identity_file)
    {
        let old = CampaignIdentity::parse(&text, &identity_file.display().to_string())
            .map_err(Failure::input)?;
        if let Some(why) = identity
            .difference(&old)
            .or_else(|| (identity.shard != old.shard).then(|| format!("shard {}", old.shard)))
        {
            return Err(Failure::input(format!(
                "{}: --resume: not a table of this campaign: {why}",
                output.display()
            )));
        }
    }
    write_atomically(
        &identity_file,
        &identity.to_text(&output.display().to_string()),
    )
    .map_err(|e| Failure::run(e.to_string()))?;
    let (table, done) = open_table(&c, &s, &output, a.resume)?;
    let todo: Vec<usize> = c
        .indices()
        .into_iter()
        .filter(|i| !done.contains(i))
        .collect();

    let interrupt = crate::interrupt::interrupt_flag();
    let options = RunOptions {
        mcap_dir: a.mcap_dir.clone(),
        interrupt: interrupt.clone(),
    };
    let progress = Progress::new(todo.len(), a.progress);
    let stats = Mutex::new((table, 0usize, 0usize, None::<String>)); // file, rows, failed, error
    let start = Instant::now();
    c.run_each(&s, &todo, &options, &|r: RunResult| {
        let text = c.rows(&r);
        let mut st = stats.lock().expect("no panics under the lock");
        // One write per run, so a cut-short table only ever ends in a torn last run.
        if let Err(e) = st.0.write_all(text.as_bytes()).and_then(|_| st.0.flush()) {
            st.3.get_or_insert(format!("{}: cannot append a run: {e}", output.display()));
            interrupt.store(true, Ordering::SeqCst);
        }
        st.1 += r.models.len();
        st.2 += r.models.iter().filter(|m| !m.success).count();
        drop(st);
        progress.tick();
    });
    progress.finish();
    let (table, rows, failures, error) = stats.into_inner().expect("no panics under the lock");
    drop(table);
    if let Some(e) = error {
        return Err(Failure::run(format!("writing the results table: {e}")));
    }
    let shard_note = c.shard.map_or(String::new(), |sh| {
        format!(" (shard {}/{} of {})", sh.k, sh.n, c.run_count())
    });
    let flown = rows / s.vehicle.models.len().max(1);
    let summary = format!(
        "{flown} runs flown{shard_note}, {} already finished, {rows} model runs, {failures} failed, {:.2} s wall",
        done.len(),
        start.elapsed().as_secs_f64(),
    );
    if interrupt.load(Ordering::SeqCst) {
        eprintln!("{summary}");
        return Err(Failure {
            code: 130,
            message: format!(
                "interrupted: {} of {} runs are finished and saved in {}; to resume, run the same command with --resume",
                done.len() + flown,
                done.len() + todo.len(),
                output.display()
            ),
        });
    }
    // The final table: rows sorted by run, as an uninterrupted single-thread run writes them.
    let text = std::fs::read_to_string(&output)
        .map_err(|e| Failure::run(format!("{}: cannot read it back: {e}", output.display())))?;
    let sorted = merge_tables(&[(output.display().to_string(), text)]).map_err(Failure::run)?;
    write_atomically(&output, &sorted).map_err(|e| Failure::run(e.to_string()))?;
    eprintln!("{summary}; wrote {}", output.display());
    Ok(())
}

/// `windaxis merge`: shard tables → the whole campaign's table, after checking that they are
/// the shards of one campaign, each once and complete (their `.campaign.toml` identities).
pub fn merge(tables: &[PathBuf], output: &Path) -> Result<(), Failure> {
    let output_identity = identity_path(output);
    let mut plan = Plan::new();
    for t in tables {
        plan.input("a shard table", t)
            .input("a shard table's campaign identity", &identity_path(t));
    }
    plan.output("-o", output, Kind::File)
        .output(
            "the merged table's campaign identity",
            &output_identity,
            Kind::File,
        )
        .check()?;
    let read = |p: &Path| {
        std::fs::read_to_string(p)
            .map_err(|e| Failure::input(format!("{}: cannot read: {e}", p.display())))
    };
    let mut texts = Vec::new();
    let mut identities = Vec::new();
    for p in tables {
        texts.push((p.display().to_string(), read(p)?));
        let id_file = identity_path(p);
        let id_text = std::fs::read_to_string(&id_file).map_err(|e| {
            Failure::input(format!(
                "{}: cannot read the campaign identity of {} ({e}): `windaxis sweep` writes it next to each table; without it the shards cannot be checked",
                id_file.display(),
                p.display()
            ))
        })?;
        identities.push(
            CampaignIdentity::parse(&id_text, &id_file.display().to_string())
                .map_err(Failure::input)?,
        );
    }
    let shards: Vec<ShardTable> = texts
        .iter()
        .zip(&identities)
        .map(|((name, text), identity)| ShardTable {
            name,
            identity,
            text,
        })
        .collect();
    let merged_identity = check_merge(&shards).map_err(Failure::input)?;
    let merged = merge_tables(&texts).map_err(Failure::input)?;
    write_atomically(output, &merged).map_err(|e| Failure::run(e.to_string()))?;
    write_atomically(
        &output_identity,
        &merged_identity.to_text(&output.display().to_string()),
    )
    .map_err(|e| Failure::run(e.to_string()))?;
    eprintln!(
        "merged {} shard tables of {} runs into {}",
        tables.len(),
        merged_identity.runs,
        output.display()
    );
    Ok(())
}
