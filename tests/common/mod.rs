//! Helpers shared by the end-to-end tests.
#![allow(dead_code)]

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The JSON a successful command printed; a failed command fails the test with its stderr.
pub fn json_stdout(out: &std::process::Output) -> serde_json::Value {
    serde_json::from_str(&success_stdout(out)).unwrap()
}

/// The standard output of a command that must have succeeded (its stderr otherwise).
pub fn success_stdout(out: &std::process::Output) -> String {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// A round-Earth scenario's text without its `[initial] latitude_deg`/`longitude_deg` lines, for
/// flying it over the flat Earth (which has no geodetic position: the keys are errors there).
pub fn without_geodetic_position(text: &str) -> String {
    text.lines()
        .filter(|l| !l.starts_with("latitude_deg") && !l.starts_with("longitude_deg"))
        .map(|l| format!("{l}\n"))
        .collect()
}

/// The `windaxis` binary under test.
pub fn windaxis() -> Command {
    Command::new(env!("CARGO_BIN_EXE_windaxis"))
}

pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

pub fn aircraft(file: &str) -> PathBuf {
    root().join("scenarios/aircraft").join(file)
}

/// A path in this test group's scratch directory (created).
pub fn scratch(group: &str, name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(group);
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// The Python of the viewer venv (WINDAXIS_VIEWER_PYTHON; tools/test.sh sets it up). Always
/// `Some`: unset, the test fails naming the setup step that did not happen (nothing is skipped).
pub fn viewer_python(what: &str) -> Option<OsString> {
    match std::env::var_os("WINDAXIS_VIEWER_PYTHON") {
        Some(p) if !p.is_empty() => Some(p),
        _ => panic!("{what}: {}", viewer_setup_missing()),
    }
}

/// Why WINDAXIS_VIEWER_PYTHON is unset: tools/test.sh's own message when its venv step failed
/// (WINDAXIS_VIEWER_SETUP_ERROR, e.g. "pip could not install …"), else how to set it up.
pub fn viewer_setup_missing() -> String {
    match std::env::var("WINDAXIS_VIEWER_SETUP_ERROR") {
        Ok(e) if !e.is_empty() => format!("the viewer venv could not be set up: {e}"),
        _ => "WINDAXIS_VIEWER_PYTHON is unset: run the tests with tools/test.sh, which creates \
              the venv target/viewer-venv from tools/requirements-viewers.txt and sets it"
            .to_string(),
    }
}

/// The NESC data directory: `$WINDAXIS_NESC_DIR` (a full external set), else the repository's
/// copy, data/nesc (data/nesc/PROVENANCE.md). Always `Some`: a directory without `data/` fails the
/// test, naming it (nothing is skipped).
pub fn nesc_dir() -> Option<PathBuf> {
    let dir = match std::env::var_os("WINDAXIS_NESC_DIR") {
        Some(d) if !d.is_empty() => PathBuf::from(d),
        _ => root().join("data/nesc"),
    };
    assert!(
        dir.join("data").is_dir(),
        "the NESC data is not at {} (WINDAXIS_NESC_DIR names a directory with models/ and data/; \
         unset, the repository's data/nesc is used)",
        dir.display()
    );
    Some(dir)
}

/// A NESC-format CSV written by `windaxis run --csv`: column names and rows (every cell finite).
pub struct CaseTable {
    pub names: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

/// Flies the DAVE-ML scenario `scenario` with `windaxis run` (NESC data from `nesc`), writing
/// `<group>/<name>.{mcap,csv}` in the scratch directory, and reads the CSV.
pub fn run_case(nesc: &Path, scenario: &Path, group: &str, name: &str) -> CaseTable {
    let csv = scratch(group, &format!("{name}.csv"));
    let out = windaxis()
        .current_dir(root())
        .env("WINDAXIS_NESC_DIR", nesc)
        .arg("run")
        .arg(scenario)
        .arg("-o")
        .arg(scratch(group, &format!("{name}.mcap")))
        .arg("--csv")
        .arg(&csv)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{name}: exit {:?}\n{}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let names: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|line| {
            names
                .iter()
                .zip(line.split(','))
                .map(|(column, cell)| {
                    let v: f64 = cell
                        .parse()
                        .unwrap_or_else(|_| panic!("{name}: {column} = {cell:?}"));
                    assert!(v.is_finite(), "{name}: {column} = {v}");
                    v
                })
                .collect()
        })
        .collect();
    CaseTable { names, rows }
}
