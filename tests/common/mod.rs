//! Helpers shared by the end-to-end tests.
#![allow(dead_code)]

use std::ffi::OsString;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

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

/// The Python of the viewer venv (WINDAXIS_VIEWER_PYTHON). Under CI=true it must be set; else a
/// missing one skips the viewer checks with a message on the real stderr (not captured).
pub fn viewer_python(what: &str) -> Option<OsString> {
    match std::env::var_os("WINDAXIS_VIEWER_PYTHON") {
        Some(p) if !p.is_empty() => Some(p),
        _ => {
            assert!(
                std::env::var("CI").as_deref() != Ok("true"),
                "CI=true but WINDAXIS_VIEWER_PYTHON is unset: .ci/run installs the viewer venv"
            );
            let _ = writeln!(
                std::io::stderr(),
                "\n==========\nSKIPPED: {what} need WINDAXIS_VIEWER_PYTHON (a venv with tools/requirements-viewers.txt)\n==========\n"
            );
            None
        }
    }
}

/// The NESC data directory (`$WINDAXIS_NESC_DIR`, else ../shared/nesc beside the repository),
/// or None, skipping loudly, outside CI.
pub fn nesc_dir() -> Option<PathBuf> {
    let dir = match std::env::var_os("WINDAXIS_NESC_DIR") {
        Some(d) if !d.is_empty() => PathBuf::from(d),
        _ => root().join("../shared/nesc"),
    };
    if dir.join("data").is_dir() {
        return Some(dir);
    }
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "CI=true but the NESC data is not at {} (set WINDAXIS_NESC_DIR)",
        dir.display()
    );
    let _ = writeln!(
        std::io::stderr(),
        "\n==========\nSKIPPED: NESC check cases need the NESC data ({} not found; set WINDAXIS_NESC_DIR)\n==========\n",
        dir.display()
    );
    None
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
