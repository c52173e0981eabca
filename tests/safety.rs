//! Issue 17, "no way to lose a file": outputs never destroy inputs (checked before any work
//! starts), every signal ends cleanly, an MCAP left by a hard kill is recoverable, merges are
//! checked, closed stdout and impossible trims give the documented exit codes, and a step size
//! the dynamics cannot take is refused. Every test works on copies in its own scratch directory.

mod common;

use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use common::{root, windaxis};
use windaxis_log::verify::verify;

/// A fresh scratch directory for one test.
fn dir(name: &str) -> PathBuf {
    let d = common::scratch("safety", name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A copy of the Navion aircraft file and a short scenario on it in `d`; returns
/// (scenario, aircraft). `simulation` replaces the `[simulation]` table.
fn scenario_in(d: &Path, simulation: &str, extra: &str) -> (PathBuf, PathBuf) {
    let aircraft = d.join("navion.toml");
    std::fs::copy(root().join("scenarios/aircraft/navion.toml"), &aircraft).unwrap();
    let scenario = d.join("case.toml");
    std::fs::write(
        &scenario,
        format!(
            "schema_version = 1\nname = \"safety\"\naircraft = \"navion.toml\"\n[initial]\nairspeed_kt = 110.0\naltitude_ft = 5000.0\n[simulation]\n{simulation}\n[[inputs]]\nchannel = \"rudder\"\nkind = \"doublet\"\nstart_s = 1.0\nwidth_s = 1.0\namplitude_deg = 2.0\n[stop]\nground_contact = false\n{extra}"
        ),
    )
    .unwrap();
    (scenario, aircraft)
}

const SHORT: &str = "duration_s = 2.0\nstep_s = 0.01";

fn run(args: &[&std::ffi::OsStr]) -> Output {
    windaxis().args(args).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Each file with its text now, for `assert_refused`'s check that it is unchanged.
fn snapshot<const N: usize>(files: [&Path; N]) -> [(PathBuf, String); N] {
    files.map(|f| (f.to_path_buf(), std::fs::read_to_string(f).unwrap()))
}

/// Exit 2, the message names `path` and contains `reason`, and `unchanged` files kept their text.
fn assert_refused(o: &Output, path: &Path, reason: &str, unchanged: &[(&Path, &str)]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains(&path.display().to_string()) && err.contains(reason),
        "expected `{}` and `{reason}` in: {err}",
        path.display()
    );
    for (file, text) in unchanged {
        assert_eq!(
            &std::fs::read_to_string(file).unwrap(),
            text,
            "{} changed",
            file.display()
        );
    }
}

macro_rules! args {
    ($($a:expr),* $(,)?) => { &[$(std::ffi::OsStr::new($a)),*] };
}

#[test]
fn outputs_that_are_inputs_are_refused_before_anything_is_written() {
    let d = dir("inputs");
    let (scenario, aircraft) = scenario_in(&d, SHORT, "");
    let kept = snapshot([&scenario, &aircraft]);
    let keep = kept.each_ref().map(|(p, t)| (p.as_path(), t.as_str()));
    // run -o the scenario, --csv its aircraft file.
    let o = run(args!("run", &scenario, "-o", &scenario));
    assert_refused(&o, &scenario, "it is the scenario", &keep);
    let mcap = d.join("out.mcap");
    let o = run(args!("run", &scenario, "-o", &mcap, "--csv", &aircraft));
    assert_refused(&o, &aircraft, "it is the scenario's aircraft file", &keep);
    assert!(!mcap.exists(), "refused before the run: no MCAP");
    // Through a symbolic link and a relative spelling with `..`.
    let link = d.join("link.mcap");
    std::os::unix::fs::symlink(&aircraft, &link).unwrap();
    let o = run(args!("compare", &scenario, "-o", &link));
    assert_refused(&o, &link, "aircraft file", &keep);
    std::fs::create_dir_all(d.join("sub")).unwrap();
    let dotted = d.join("sub/../case.toml");
    let o = run(args!("run", &scenario, "-o", &dotted));
    assert_refused(&o, &dotted, "it is the scenario", &keep);
    // sweep -o the scenario; convert -o its input; modes --csv the aircraft file.
    let o = run(args!(
        "sweep",
        &scenario,
        "--sweep",
        "initial.airspeed_mps=50:60:2",
        "-o",
        &scenario
    ));
    assert_refused(&o, &scenario, "it is the scenario", &keep);
    let o = run(args!(
        "convert", &aircraft, "--to", "legacy", "-o", &aircraft
    ));
    assert_refused(&o, &aircraft, "the aircraft file to convert", &keep);
    let o = run(args!(
        "modes",
        &aircraft,
        "--sweep",
        "initial.airspeed_mps=50:60:2",
        "--csv",
        &aircraft
    ));
    assert_refused(&o, &aircraft, "an input of this command", &keep);
    // A sweep file is an input too.
    let sweep_file = d.join("grid.toml");
    let grid = "schema_version = 1\n[[sweep]]\npath = \"initial.airspeed_mps\"\nmin = 50.0\nmax = 60.0\npoints = 2\n";
    std::fs::write(&sweep_file, grid).unwrap();
    let o = run(args!(
        "sweep",
        &scenario,
        "--sweep-file",
        &sweep_file,
        "-o",
        &sweep_file
    ));
    assert_refused(
        &o,
        &sweep_file,
        "the sweep file",
        &[(sweep_file.as_path(), grid)],
    );
}

/// `--csv-dir`, `--plot-dir` and `--mcap-dir` write files of known names: each is checked like a
/// file output (never an input through a link or a hard link, never a directory, never another
/// output of the command).
#[test]
fn files_written_into_output_directories_are_checked_like_outputs() {
    let d = dir("inside");
    let (scenario, aircraft) = scenario_in(&d, SHORT, "");
    let kept = snapshot([&scenario, &aircraft]);
    let keep = kept.each_ref().map(|(p, t)| (p.as_path(), t.as_str()));
    let sub = |name: &str| {
        let p = d.join(name);
        std::fs::create_dir_all(&p).unwrap();
        p
    };
    // modes --csv-dir writes <model>_A.csv: here a symbolic link to the aircraft file.
    let csv_dir = sub("matrices");
    let link = csv_dir.join("corrected_A.csv");
    std::os::unix::fs::symlink(&aircraft, &link).unwrap();
    let o = run(args!("modes", &aircraft, "--csv-dir", &csv_dir));
    assert_refused(&o, &link, "it is the aircraft or scenario file", &keep);
    // modes --plot-dir writes <figure>[_k].svg: a hard link to the aircraft file, then a directory.
    let plots = sub("plots");
    let hard = plots.join("spiral_2.svg");
    std::fs::hard_link(&aircraft, &hard).unwrap();
    let sweep = [
        "--sweep",
        "initial.airspeed_mps=50:60:2",
        "--sweep",
        "initial.altitude_m=0:1000:2",
    ];
    let modes_plots = |extra: &[&std::ffi::OsStr]| {
        let mut a: Vec<&std::ffi::OsStr> = vec!["modes".as_ref(), aircraft.as_ref()];
        a.extend(sweep.iter().map(std::ffi::OsStr::new));
        a.extend(["--plot-dir".as_ref(), plots.as_os_str()]);
        a.extend(extra);
        run(&a)
    };
    assert_refused(&modes_plots(&[]), &hard, "an input of this command", &keep);
    std::fs::remove_file(&hard).unwrap();
    std::fs::create_dir(plots.join("roll.png")).unwrap();
    assert_refused(
        &modes_plots(&[]),
        &plots.join("roll.png"),
        "it is a directory",
        &keep,
    );
    std::fs::remove_dir(plots.join("roll.png")).unwrap();
    // --csv at a name --plot-dir writes.
    let clash = plots.join("phugoid_1.png");
    let o = modes_plots(args!("--csv", &clash));
    assert_refused(&o, &clash, "one could overwrite the other", &keep);
    assert_eq!(
        std::fs::read_dir(&plots).unwrap().count(),
        0,
        "nothing written"
    );
    // sweep --mcap-dir writes run_<index>_<model>.mcap through .tmp.
    let mcaps = sub("mcaps");
    let tmp_link = mcaps.join("run_000001_corrected.mcap.tmp");
    std::os::unix::fs::symlink(&scenario, &tmp_link).unwrap();
    let table = d.join("table.csv");
    let o = run(args!(
        "sweep",
        &scenario,
        "--sweep",
        "initial.airspeed_mps=50:60:2",
        "--mcap-dir",
        &mcaps,
        "-o",
        &table
    ));
    assert_refused(&o, &tmp_link, "it is the scenario", &keep);
    assert!(!table.exists(), "refused before the sweep");
    // With the directory clean the same sweep writes its logs: 2 points × 2 model sets (the
    // default pair, corrected and common-practice).
    std::fs::remove_file(&tmp_link).unwrap();
    let o = run(args!(
        "sweep",
        &scenario,
        "--sweep",
        "initial.airspeed_mps=50:60:2",
        "--mcap-dir",
        &mcaps,
        "-o",
        &table
    ));
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_dir(&mcaps).unwrap().count(), 4);
}

#[test]
fn two_outputs_at_one_path_and_directories_are_refused_at_once() {
    let d = dir("same");
    let (scenario, _) = scenario_in(&d, "duration_s = 600.0\nstep_s = 0.01", "");
    let out = d.join("out.mcap");
    let o = run(args!("run", &scenario, "-o", &out, "--csv", &out));
    assert_refused(&o, &out, "the same file as the MCAP log", &[]);
    // -o a directory: refused before the 600 s run is flown, no .tmp left.
    let start = Instant::now();
    let o = run(args!("run", &scenario, "-o", &d));
    assert_refused(&o, &d, "it is a directory", &[]);
    assert!(
        start.elapsed() < Duration::from_secs(20),
        "refused before the run"
    );
    let mut tmp = d.as_os_str().to_owned();
    tmp.push(".tmp");
    assert!(!Path::new(&tmp).exists());
    // The parent is a regular file.
    let o = run(args!("run", &scenario, "-o", &scenario.join("x.mcap")));
    assert_refused(&o, &scenario.join("x.mcap"), "not a directory", &[]);
}

#[test]
fn a_device_output_is_written_in_place_and_stays_a_device() {
    let d = dir("device");
    let (scenario, aircraft) = scenario_in(&d, SHORT, "");
    let null = Path::new("/dev/null");
    assert!(
        std::fs::metadata(null)
            .unwrap()
            .file_type()
            .is_char_device()
    );
    let o = run(args!(
        "run",
        &scenario,
        "-o",
        null,
        "--csv",
        &d.join("run.csv")
    ));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = run(args!("convert", &aircraft, "--to", "legacy", "-o", null));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let meta = std::fs::symlink_metadata(null).unwrap();
    assert!(
        meta.file_type().is_char_device(),
        "/dev/null is still a device"
    );
    assert!(!Path::new("/dev/null.tmp").exists());
}

#[test]
fn a_fifo_output_receives_a_complete_mcap() {
    let d = dir("fifo");
    let (scenario, _) = scenario_in(&d, SHORT, "");
    let fifo = d.join("log.mcap");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    // A reader on the other end (as `foxglove` or `cat > file` would be).
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(&fifo).unwrap())
    };
    let o = run(args!("run", &scenario, "-o", &fifo));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let bytes = reader.join().unwrap();
    let s = verify(&bytes).unwrap();
    assert!(s.channels["/corrected/state"].messages > 100);
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );
}

/// A long run to interrupt: 4000 s at h = 1 ms.
fn long_run(d: &Path) -> (std::process::Child, PathBuf) {
    let mcap = d.join("long.mcap");
    (long_run_into(d, &mcap), mcap)
}

/// The long run of [`long_run`] with its log at `log`.
fn long_run_into(d: &Path, log: &Path) -> std::process::Child {
    let (scenario, _) = scenario_in(d, "duration_s = 4000.0\nstep_s = 0.001", "");
    windaxis()
        .arg("run")
        .arg(&scenario)
        .arg("-o")
        .arg(log)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn tmp_of(p: &Path) -> PathBuf {
    let mut s = p.as_os_str().to_owned();
    s.push(".tmp");
    PathBuf::from(s)
}

/// Waits until `path` holds at least `bytes`.
fn wait_for_size(path: &Path, bytes: u64) {
    let start = Instant::now();
    while std::fs::metadata(path).map_or(0, |m| m.len()) < bytes {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "{} did not grow",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn wait(child: &mut std::process::Child) -> (Option<i32>, String) {
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the run must stop"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    let err = std::io::read_to_string(child.stderr.take().unwrap()).unwrap();
    (status.code(), err)
}

fn signal(child: &std::process::Child, name: &str) {
    let status = Command::new("kill")
        .args([&format!("-{name}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
}

/// SIGTERM (Slurm, `timeout`, systemd) and SIGHUP end a run as Ctrl-C does: a complete,
/// indexed MCAP at the final path with the "interrupted" event, exit 1.
#[test]
fn sigterm_and_sighup_finish_the_log() {
    for name in ["TERM", "HUP"] {
        let d = dir(&format!("sig{name}"));
        let (mut child, mcap) = long_run(&d);
        wait_for_size(&tmp_of(&mcap), 300_000);
        signal(&child, name);
        let (code, err) = wait(&mut child);
        assert_eq!(code, Some(1), "SIG{name}: {err}");
        assert!(err.contains("interrupted"), "{err}");
        assert!(!tmp_of(&mcap).exists(), "renamed to the final path");
        let s = verify(&std::fs::read(&mcap).unwrap()).unwrap();
        assert!(s.channels["/corrected/state"].messages > 100);
        // The run's start and its end ("interrupted at t = …", a warning) are events.
        assert!(
            s.channels["/events"].messages >= 2,
            "{:?}",
            s.channels["/events"]
        );
    }
}

/// A run that cannot finish its files after the first signal (its log is a FIFO whose reader has
/// stopped reading, so every write blocks) stays stuck on that write; the second signal ends it
/// at once with 130, the documented escape.
#[test]
fn a_second_signal_aborts_a_run_stuck_finishing_its_files() {
    use std::io::Read;
    let d = dir("second_signal");
    let fifo = d.join("log.mcap");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let mut child = long_run_into(&d, &fifo);
    // Read the start of the log, then hold the FIFO open without reading: the pipe fills.
    let mut reader = std::fs::File::open(&fifo).unwrap();
    let mut head = vec![0u8; 64 * 1024];
    reader.read_exact(&mut head).unwrap();
    assert!(head.starts_with(b"\x89MCAP0\r\n"), "an MCAP flows");
    signal(&child, "TERM");
    std::thread::sleep(Duration::from_millis(500));
    assert!(
        child.try_wait().unwrap().is_none(),
        "one signal cannot end a run blocked on its log"
    );
    signal(&child, "TERM");
    let (code, err) = wait(&mut child);
    assert_eq!(code, Some(130), "{err}");
    assert!(err.contains("second signal: aborting at once"), "{err}");
    drop(reader);
}

/// `kill -9` leaves a `.tmp` without summary that `verify` rejects; `windaxis recover` makes a
/// complete, indexed MCAP of it with the messages of its whole chunks.
#[test]
fn recover_completes_the_tmp_of_a_hard_kill() {
    let d = dir("kill9");
    let (mut child, mcap) = long_run(&d);
    let tmp = tmp_of(&mcap);
    // Several 1 MiB chunks (zstd: a chunk of the Navion's messages is ~100–200 kB on disk).
    wait_for_size(&tmp, 600_000);
    signal(&child, "KILL");
    let _ = child.wait();
    let bytes = std::fs::read(&tmp).unwrap();
    assert!(verify(&bytes).is_err(), "a hard kill leaves no summary");
    let o = run(args!("recover", &tmp));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(&format!("wrote {}", mcap.display())),
        "{}",
        stderr(&o)
    );
    let s = verify(&std::fs::read(&mcap).unwrap()).unwrap();
    let state = &s.channels["/corrected/state"];
    assert!(state.messages > 100 && state.times_consistent, "{state:?}");
    // The scenario and aircraft files attached at the start survive.
    assert!(s.attachments.len() >= 2, "{:?}", s.attachments);
    // The input is left as it was; recovering a complete file keeps every message.
    assert_eq!(std::fs::read(&tmp).unwrap(), bytes);
    let again = d.join("again.mcap");
    let o = run(args!("recover", &mcap, "-o", &again));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("already complete"), "{}", stderr(&o));
    let t = verify(&std::fs::read(&again).unwrap()).unwrap();
    assert_eq!(t.channels["/corrected/state"].messages, state.messages);
    // Not an MCAP: bad input.
    let o = run(args!(
        "recover",
        &d.join("case.toml"),
        "-o",
        &d.join("x.mcap")
    ));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

/// A sweep stopped by SIGTERM keeps its finished rows (exit 130) and `--resume` finishes it.
#[test]
fn sigterm_stops_a_sweep_with_its_rows_kept() {
    let d = dir("sweep_term");
    let (scenario, _) = scenario_in(&d, "duration_s = 3.0\nstep_s = 0.01", "");
    let table = d.join("t.csv");
    let args = ["--sweep", "initial.airspeed_mps=50:60:400"];
    let mut child = windaxis()
        .arg("sweep")
        .arg(&scenario)
        .args(args)
        .arg("-o")
        .arg(&table)
        .env("RAYON_NUM_THREADS", "1")
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while std::fs::read_to_string(&table).map_or(0, |t| t.lines().count()) < 5 {
        assert!(start.elapsed().as_secs() < 60, "no rows appeared");
        std::thread::sleep(Duration::from_millis(10));
    }
    signal(&child, "TERM");
    let (code, err) = wait(&mut child);
    assert_eq!(code, Some(130), "{err}");
    assert!(err.contains("--resume"), "{err}");
    let rows = std::fs::read_to_string(&table).unwrap().lines().count() - 1;
    assert!((4..800).contains(&rows), "{rows} rows");
}

/// Four shards of one campaign, and the wrong merges of issue 17.
#[test]
fn merge_refuses_shards_of_other_campaigns_missing_duplicated_or_overwritten() {
    let d = dir("merge");
    let (scenario, _) = scenario_in(&d, "duration_s = 1.0\nstep_s = 0.01", "");
    let shard = |name: &str, range: &str, k_n: &str| {
        let out = d.join(name);
        let o = run(args!(
            "sweep", &scenario, "--sweep", range, "--shard", k_n, "-o", &out
        ));
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        out
    };
    let range = "initial.airspeed_mps=50:60:4";
    let a = shard("a.csv", range, "1/2");
    let b = shard("b.csv", range, "2/2");
    let merged = d.join("merged.csv");
    let o = run(args!("merge", "-o", &merged, &b, &a));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(&merged).unwrap().lines().count(),
        1 + 4 * 2
    );
    let a_text = std::fs::read_to_string(&a).unwrap();
    // Another range.
    let other = shard("other.csv", "initial.airspeed_mps=50:58:4", "2/2");
    let o = run(args!("merge", "-o", &merged, &a, &other));
    assert_refused(&o, &other, "another sweep / Monte Carlo definition", &[]);
    // Another shard count.
    let third = shard("third.csv", range, "2/3");
    let o = run(args!("merge", "-o", &merged, &a, &third));
    assert_refused(&o, &third, "another shard count (3 vs 2)", &[]);
    // A missing shard, a duplicated one.
    let o = run(args!("merge", "-o", &merged, &a));
    assert_refused(&o, Path::new("shard 2/2"), "is missing", &[]);
    let o = run(args!("merge", "-o", &merged, &a, &a, &b));
    assert_refused(&o, Path::new("shard 1/2"), "given twice", &[]);
    // The output is one of the inputs.
    let o = run(args!("merge", "-o", &a, &a, &b));
    assert_refused(
        &o,
        &a,
        "it is a shard table",
        &[(a.as_path(), a_text.as_str())],
    );
    // Another scenario content (a changed input amplitude).
    let changed = d.join("changed.toml");
    std::fs::write(
        &changed,
        std::fs::read_to_string(&scenario)
            .unwrap()
            .replace("amplitude_deg = 2.0", "amplitude_deg = 3.0"),
    )
    .unwrap();
    let other_scenario = d.join("changed.csv");
    let o = run(args!(
        "sweep",
        &changed,
        "--sweep",
        range,
        "--shard",
        "2/2",
        "-o",
        &other_scenario
    ));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = run(args!("merge", "-o", &merged, &a, &other_scenario));
    assert_refused(
        &o,
        &other_scenario,
        "another scenario or aircraft file content",
        &[],
    );
    // An incomplete shard (a cut-short table).
    let cut = d.join("cut.csv");
    let text = std::fs::read_to_string(&b).unwrap();
    let keep: Vec<&str> = text.lines().take(3).collect();
    std::fs::write(&cut, keep.join("\n") + "\n").unwrap();
    std::fs::copy(
        d.join("b.csv.campaign.toml"),
        d.join("cut.csv.campaign.toml"),
    )
    .unwrap();
    let o = run(args!("merge", "-o", &merged, &a, &cut));
    assert_refused(&o, &cut, "is incomplete", &[]);
}

/// `windaxis trim` of an impossible trim exits 2 (as inside a scenario).
#[test]
fn an_impossible_trim_exits_2_in_trim_too() {
    let navion = root().join("scenarios/aircraft/navion.toml");
    for (speed, altitude) in [("5", "0"), ("50", "100000"), ("50", "-10000")] {
        let o = run(args!(
            "trim",
            &navion,
            &format!("--airspeed-mps={speed}"),
            &format!("--altitude-m={altitude}")
        ));
        assert_eq!(
            o.status.code(),
            Some(2),
            "{speed} m/s at {altitude} m: {}",
            stderr(&o)
        );
        assert!(stderr(&o).contains("no trim"), "{}", stderr(&o));
    }
    // 5 m/s: below stall, said with the file's own α range ([limits] −5 … 12 deg), not the
    // solver's ±80° search bound in radians.
    let o = run(args!("trim", &navion, "--airspeed-mps=5", "--altitude-m=0"));
    let err = stderr(&o);
    assert!(
        err.contains("below stall") && err.contains("α -5.00° … 12.00°"),
        "{err}"
    );
    // Inside a scenario the same trim is refused at its [initial] table (line 4).
    let d = dir("trim");
    let (scenario, _) = scenario_in(&d, SHORT, "");
    let slow = d.join("slow.toml");
    std::fs::write(
        &slow,
        std::fs::read_to_string(&scenario)
            .unwrap()
            .replace("airspeed_kt = 110.0", "airspeed_kt = 10.0"),
    )
    .unwrap();
    let o = run(args!("run", &slow, "-o", &d.join("x.mcap")));
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("slow.toml:4:1: [initial]") && err.contains("below stall"),
        "{err}"
    );
}

/// A DAVE-ML trim that fails is refused at the scenario's `[initial] mode = "trim"` (line 21,
/// column 8 of the shipped NESC case 11) in both ways it can fail: no balance (the F-16 with
/// only its elevator adjusted cannot cancel u̇), and a balance only where the files hold their
/// tables (at 30 ft/s it "hovers" at α 88.7°, beyond F16_aero.dml's α breakpoints −10 … 45 deg
/// and with the elevator beyond its −24 … 24 deg).
/// Runs windaxis with `args[0]`, the scenario written from `text` into `file`, `args[1..]`.
type Runner = Box<dyn Fn(&str, String, &[&str]) -> Output>;

/// NESC case 11 (the unaugmented F-16) as shipped, and a runner of windaxis on a variant of it
/// written into the scratch directory `name`: `(text, run(file name, text, args))`.
#[allow(clippy::type_complexity)]
fn case_11_variants(name: &str) -> Option<(String, Runner)> {
    let nesc = common::nesc_dir()?;
    let d = dir(name);
    let case = std::fs::read_to_string(
        root().join("scenarios/nesc/atmos_11_trim_check_subsonic_f16.toml"),
    )
    .unwrap();
    let run = move |file: &str, text: String, args: &[&str]| {
        let scenario = d.join(file);
        std::fs::write(&scenario, text).unwrap();
        windaxis()
            .env("WINDAXIS_NESC_DIR", &nesc)
            .arg(args[0])
            .arg(&scenario)
            .args(&args[1..])
            .current_dir(&d)
            .output()
            .unwrap()
    };
    Some((case, Box::new(run)))
}

#[test]
fn a_daveml_trim_failure_is_reported_at_its_condition() {
    let Some((case, run)) = case_11_variants("daveml_trim") else {
        return;
    };
    assert_eq!(case.lines().nth(20), Some("mode = \"trim\""), "line 21");
    let fly = |name: &str, text: String| {
        let o = run(name, text, &["run", "-o", "x.mcap"]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        stderr(&o)
    };
    let err = fly(
        "elevator_only.toml",
        case.replace(
            "adjust = [\"elevatorDeflection\", \"powerLeverAngle\"]",
            "adjust = [\"elevatorDeflection\"]",
        ),
    );
    assert!(
        err.contains("elevator_only.toml:21:8: initial.mode: no trim: the residual stalled"),
        "{err}"
    );
    let err = fly(
        "slow.toml",
        case.replace("airspeed_fps = 565.685424949238", "airspeed_fps = 30.0"),
    );
    for expected in [
        "slow.toml:21:8: initial.mode: no trim within the vehicle's data",
        "angleOfAttack = 88.7",
        "outside -10 … 45 deg",
        "elevatorDeflection = -40.6",
        "outside -24 … 24 deg",
    ] {
        assert!(err.contains(expected), "`{expected}` in {err}");
    }
}

/// A reader that closes stdout early (`| head -1`) ends the program quietly with exit 0.
#[test]
fn a_closed_stdout_ends_quietly() {
    let navion = root().join("scenarios/aircraft/navion.toml");
    let mut child = windaxis()
        .arg("modes")
        .arg(&navion)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader is gone before anything is printed
    let (code, err) = wait(&mut child);
    assert_eq!(code, Some(0), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

/// A 1 s RK4 step cannot follow the Navion's 0.05 s actuators (λh = −20) nor its roll mode:
/// refused with the largest stable step, 2.785·τ = 0.139 s for the actuators; 0.1 s
/// (λh = −2) is stable but coarse: a warning.
#[test]
fn a_step_beyond_rk4_stability_is_refused_with_the_largest_stable_step() {
    let d = dir("step");
    let (scenario, _) = scenario_in(&d, "duration_s = 10.0\nstep_s = 1.0", "");
    let o = run(args!("run", &scenario, "-o", &d.join("x.mcap")));
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("largest stable step is"), "{err}");
    assert!(err.contains("step_s = 1 s"), "{err}");
    // At the key: line 9 of the scenario (`step_s = 1.0` under `[simulation]` on line 7).
    assert!(err.contains("case.toml:9:1: simulation.step_s"), "{err}");
    // Stable but coarse: a warning, and the run goes on.
    let (coarse, _) = scenario_in(&d, "duration_s = 2.0\nstep_s = 0.1", "");
    let o = run(args!("run", &coarse, "-o", &d.join("y.mcap")));
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(
        err.contains("warning:") && err.contains("is coarse"),
        "{err}"
    );
    // A feedback-law state is a pole too: a lag of τ = 1 ms (λ = −1000 1/s, so the largest
    // stable step is 2.785/1000 s by the RK4 closed form of step_check.rs) refuses h = 0.01 s,
    // which the aircraft alone takes.
    let lag = "[[feedback]]\nname = \"fast\"\nkind = \"lag\"\ninput = \"q_dps\"\ntime_constant_s = 0.001\n";
    let (fast, _) = scenario_in(&d, SHORT, lag);
    let o = run(args!("run", &fast, "-o", &d.join("z.mcap")));
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("closed-loop pole")
            && err.contains("mostly the state of feedback block `fast`"),
        "{err}"
    );
    assert!(err.contains("largest stable step is 0.0028 s"), "{err}");
}

/// A DAVE-ML vehicle's step is checked against the poles of everything it flies too: the
/// unaugmented NESC F-16 of case 11 has a lightly damped lateral oscillation (λ ≈ −0.39 ± 3.29i
/// 1/s, roll-rate dominated) that RK4 cannot take at h = 1 s (|λh| = 3.3) and resolves coarsely
/// at 0.4 s (|λh| = 1.3); the shipped 0.005 s passes silently (the NESC scenarios' own runs).
#[test]
fn a_daveml_vehicle_step_is_checked_against_its_poles() {
    let Some((case, run)) = case_11_variants("daveml_step") else {
        return;
    };
    assert_eq!(case.lines().nth(33), Some("step_s = 0.005"), "line 34");
    let validate = |step: &str| {
        let text = case
            .replace("step_s = 0.005", &format!("step_s = {step}"))
            .replace("log_rate_hz = 100.0", "log_rate_hz = 0.5");
        run("case.toml", text, &["validate"])
    };
    let o = validate("1.0");
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("case.toml:34:1: simulation.step_s")
            && err.contains("(mostly p)")
            && err.contains("largest stable step is 0.89"),
        "{err}"
    );
    let o = validate("0.4");
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(
        err.contains("warning:") && err.contains("is coarse"),
        "{err}"
    );
    let o = validate("0.005");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stderr(&o).contains("warning:"), "{}", stderr(&o));
}

/// A DAVE-ML scenario's files are inputs too: `run -o` or `check-case --csv` naming one of them
/// is refused and the file kept.
#[test]
fn a_daveml_file_of_the_scenario_is_never_an_output() {
    let Some(nesc) = common::nesc_dir() else {
        return;
    };
    let d = dir("daveml");
    std::fs::create_dir_all(d.join("models")).unwrap();
    for f in ["cannonball_aero.dml", "cannonball_inertia.dml"] {
        std::fs::copy(nesc.join("models").join(f), d.join("models").join(f)).unwrap();
    }
    let scenario = d.join("case.toml");
    std::fs::copy(
        root().join("scenarios/nesc/atmos_01_dropped_sphere.toml"),
        &scenario,
    )
    .unwrap();
    let aero = d.join("models/cannonball_aero.dml");
    let text = std::fs::read_to_string(&aero).unwrap();
    let o = run(args!("run", &scenario, "-o", &aero));
    assert_refused(
        &o,
        &aero,
        "one of its DAVE-ML files",
        &[(aero.as_path(), text.as_str())],
    );
    let o = windaxis()
        .env("WINDAXIS_NESC_DIR", &nesc)
        .args(args!(
            "check-case",
            &scenario,
            "-o",
            &d.join("x.mcap"),
            "--csv",
            &aero
        ))
        .output()
        .unwrap();
    assert_refused(
        &o,
        &aero,
        "one of its DAVE-ML files",
        &[(aero.as_path(), text.as_str())],
    );
}

/// A full disk: `/dev/full` (a device, so written in place and never replaced) fails every
/// write with ENOSPC. The error names the path and the operation, exits 1, and the device stays.
#[test]
fn a_full_disk_names_the_path_and_what_failed() {
    let full = Path::new("/dev/full");
    assert!(
        std::fs::metadata(full)
            .unwrap()
            .file_type()
            .is_char_device()
    );
    let d = dir("full");
    let (scenario, aircraft) = scenario_in(&d, SHORT, "");
    let o = run(args!("run", &scenario, "-o", full));
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("/dev/full") && err.contains("No space left on device"),
        "{err}"
    );
    let o = run(args!("convert", &aircraft, "--to", "legacy", "-o", full));
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("/dev/full: cannot write") && err.contains("No space left"),
        "{err}"
    );
    assert!(
        std::fs::symlink_metadata(full)
            .unwrap()
            .file_type()
            .is_char_device()
    );
    assert!(!Path::new("/dev/full.tmp").exists());
}

/// A hostile input: `/dev/zero` as a scenario is refused after 16 MiB (the limit of scenario,
/// aircraft and sweep files), not read until memory runs out.
#[test]
fn an_endless_input_is_refused_at_the_size_limit() {
    let start = Instant::now();
    let o = run(args!("validate", "/dev/zero"));
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("/dev/zero") && err.contains("larger than 16 MiB"),
        "{err}"
    );
    assert!(start.elapsed() < Duration::from_secs(60));
}
