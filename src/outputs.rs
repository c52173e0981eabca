//! Every command's outputs, checked before any work starts (docs: README "Outputs"): an output
//! is never one of the command's inputs (the same file after resolving links: the scenario, its
//! aircraft file, its DAVE-ML files, a sweep file, references, shard tables), never the same
//! path as another output, never a directory (unless it is a directory output, whose files are
//! checked by the names it may write); a missing parent directory is created and must then be
//! writable. Devices and FIFOs are written in place (the writers never rename onto them). A
//! refusal is bad input: exit 2, naming the path and the reason.

use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};

use windaxis_scenario::scenario::VehicleSetup;

use crate::Failure;

/// What a command writes at a path.
#[derive(Clone, Copy)]
pub enum Kind {
    /// A file written to `<path>.tmp` and renamed (or in place when it is a device or FIFO).
    File,
    /// A file written in place (opened and truncated).
    FileInPlace,
    /// A directory the command writes files into (created when missing); `writes` tells which
    /// file names it may write there, so that each of them is checked like a file output.
    Dir { writes: fn(&str) -> bool },
}

/// The inputs and outputs of one command.
#[derive(Default)]
pub struct Plan {
    inputs: Vec<(String, PathBuf)>,
    outputs: Vec<(String, PathBuf, Kind)>,
}

/// The identity of an existing file (device and inode: links and hard links resolve to it).
fn identity(path: &Path) -> Option<(u64, u64)> {
    std::fs::metadata(path).ok().map(|m| (m.dev(), m.ino()))
}

/// An absolute, link-resolved spelling of a path that may not exist yet: each existing prefix
/// resolved, the rest taken lexically (`..` removes the previous component).
fn resolved(path: &Path) -> PathBuf {
    if let Ok(p) = std::fs::canonicalize(path) {
        return p;
    }
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut out = PathBuf::new();
    for c in absolute.components() {
        let candidate = out.join(c);
        if let Ok(p) = std::fs::canonicalize(&candidate) {
            out = p;
        } else if c == std::path::Component::ParentDir {
            out.pop();
        } else if c != std::path::Component::CurDir {
            out = candidate;
        }
    }
    out
}

/// The directory a file is created in (`.` for a bare file name).
fn parent_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

fn tmp_of(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(".tmp");
    PathBuf::from(s)
}

fn refuse(path: &Path, reason: impl std::fmt::Display) -> Failure {
    Failure::input(format!(
        "{}: refusing to write this output: {reason}",
        path.display()
    ))
}

impl Plan {
    pub fn new() -> Self {
        Plan::default()
    }

    /// A file the command reads (`role`: "the scenario", "its aircraft file", …).
    pub fn input(&mut self, role: impl Into<String>, path: &Path) -> &mut Self {
        self.inputs.push((role.into(), path.to_path_buf()));
        self
    }

    /// A file or directory the command writes (`role`: "-o", "--csv", …).
    pub fn output(&mut self, role: impl Into<String>, path: &Path, kind: Kind) -> &mut Self {
        self.outputs.push((role.into(), path.to_path_buf(), kind));
        self
    }

    /// The inputs of a scenario: the file and the files its vehicle is read from.
    pub fn scenario<V: VehicleSetup>(
        &mut self,
        s: &windaxis_scenario::scenario::Scenario<V>,
    ) -> &mut Self {
        self.input("the scenario", &s.path);
        for (role, file) in s.vehicle.files() {
            self.input(role, file);
        }
        self
    }

    /// Checks every output; creates missing parent directories (and directory outputs).
    pub fn check(&self) -> Result<(), Failure> {
        // (role, path as given, file identity, resolved spelling)
        type Input<'a> = (&'a str, &'a Path, Option<(u64, u64)>, PathBuf);
        let inputs: Vec<Input> = self
            .inputs
            .iter()
            .map(|(r, p)| (r.as_str(), p.as_path(), identity(p), resolved(p)))
            .collect();
        let is_input = |path: &Path| {
            let id = identity(path);
            let spelled = resolved(path);
            inputs
                .iter()
                .find(|(_, _, iid, ispelled)| (id.is_some() && id == *iid) || spelled == *ispelled)
                .map(|(role, p, _, _)| {
                    format!("it is {role} ({}), an input of this command", p.display())
                })
        };
        for (i, (role, path, kind)) in self.outputs.iter().enumerate() {
            if path.as_os_str().is_empty() {
                return Err(refuse(path, format!("{role}: an empty path")));
            }
            if let Some(why) = is_input(path) {
                return Err(refuse(path, format!("{role}: {why}")));
            }
            for (other_role, other, _) in &self.outputs[..i] {
                let same = match (identity(path), identity(other)) {
                    (Some(a), Some(b)) => a == b,
                    _ => resolved(path) == resolved(other),
                };
                if same {
                    return Err(refuse(
                        path,
                        format!(
                            "{role} is the same file as {other_role} ({}): one would overwrite the other",
                            other.display()
                        ),
                    ));
                }
            }
            let meta = std::fs::metadata(path).ok();
            match kind {
                Kind::Dir { writes } => {
                    if meta.as_ref().is_some_and(|m| !m.is_dir()) {
                        return Err(refuse(
                            path,
                            format!("{role}: it exists and is not a directory"),
                        ));
                    }
                    std::fs::create_dir_all(path).map_err(|e| {
                        refuse(path, format!("{role}: cannot create the directory: {e}"))
                    })?;
                    writable_dir(path, role)?;
                    self.check_files_inside(i, path, *writes, &is_input)?;
                    continue;
                }
                Kind::File | Kind::FileInPlace => {
                    if meta.as_ref().is_some_and(|m| m.is_dir()) {
                        return Err(refuse(path, format!("{role}: it is a directory")));
                    }
                }
            }
            // A device or FIFO is written in place; its directory need not be writable.
            if meta.as_ref().is_some_and(|m| !m.is_file()) {
                continue;
            }
            if matches!(kind, Kind::File) {
                let tmp = tmp_of(path);
                if let Some(why) = is_input(&tmp) {
                    return Err(refuse(
                        path,
                        format!("{role}: it is written through {} and {why}", tmp.display()),
                    ));
                }
                if std::fs::metadata(&tmp).is_ok_and(|m| m.is_dir()) {
                    return Err(refuse(
                        path,
                        format!(
                            "{role}: it is written through {}, which is a directory",
                            tmp.display()
                        ),
                    ));
                }
            }
            let dir = parent_of(path);
            if std::fs::metadata(&dir).is_ok_and(|m| !m.is_dir()) {
                return Err(refuse(
                    path,
                    format!("{role}: its parent {} is not a directory", dir.display()),
                ));
            }
            std::fs::create_dir_all(&dir).map_err(|e| {
                refuse(
                    path,
                    format!("{role}: cannot create its directory {}: {e}", dir.display()),
                )
            })?;
            writable_dir(&dir, role).map_err(|_| {
                refuse(
                    path,
                    format!("{role}: its directory {} is not writable", dir.display()),
                )
            })?;
        }
        Ok(())
    }

    /// The files the directory output `i` may write into `dir`: none may be an input (an
    /// existing entry of that name, a link to an input included), a directory, or another
    /// output of the command.
    fn check_files_inside(
        &self,
        i: usize,
        dir: &Path,
        writes: fn(&str) -> bool,
        is_input: &dyn Fn(&Path) -> Option<String>,
    ) -> Result<(), Failure> {
        let role = &self.outputs[i].0;
        let entries = std::fs::read_dir(dir)
            .map_err(|e| refuse(dir, format!("{role}: cannot list the directory: {e}")))?;
        for entry in entries.flatten() {
            if !entry.file_name().to_str().is_some_and(writes) {
                continue;
            }
            let file = entry.path();
            if let Some(why) = is_input(&file) {
                return Err(refuse(
                    &file,
                    format!(
                        "{role} may write a file of this name into {}: {why}",
                        dir.display()
                    ),
                ));
            }
            if std::fs::metadata(&file).is_ok_and(|m| m.is_dir()) {
                return Err(refuse(
                    &file,
                    format!(
                        "{role} may write a file of this name into {}, and it is a directory",
                        dir.display()
                    ),
                ));
            }
        }
        let dir_spelled = resolved(dir);
        for (j, (other_role, other, _)) in self.outputs.iter().enumerate() {
            let inside = other
                .file_name()
                .and_then(|n| n.to_str())
                .is_some_and(writes)
                && resolved(&parent_of(other)) == dir_spelled;
            if j != i && inside {
                return Err(refuse(
                    other,
                    format!(
                        "{other_role} has a name {role} may write into {}: one could overwrite the other",
                        dir.display()
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// Whether files can be created in `dir`: by creating (and removing) one, which also holds for
/// root, ACLs and read-only mounts, where permission bits do not tell.
fn writable_dir(dir: &Path, role: &str) -> Result<(), Failure> {
    let probe = dir.join(format!(".windaxis-write-test-{}", std::process::id()));
    match std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
    {
        Ok(_) => {
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        Err(e) => Err(refuse(
            dir,
            format!("{role}: the directory is not writable: {e}"),
        )),
    }
}

/// The exit status when stdout turns out closed: 0 for informational output; a command whose
/// printed report carries a failing verdict sets its failure code first, so `| head` never turns
/// a failure into success.
pub static CLOSED_STDOUT_EXIT: std::sync::atomic::AtomicU8 = std::sync::atomic::AtomicU8::new(0);

/// A reader that closes stdout early (`windaxis modes … | head -1`) ends the program quietly
/// with status 0 (or the failure code of a failing verdict, [`CLOSED_STDOUT_EXIT`]): every file
/// a command writes is finished before it prints. Rust reports the closed pipe as a panic in
/// `println!`; this hook turns exactly that panic into a quiet exit and leaves every other panic
/// to the default hook.
pub fn quiet_on_closed_stdout() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let payload = info.payload();
        let message = payload
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| payload.downcast_ref::<&str>().copied())
            .unwrap_or("");
        // std's message: "failed printing to stdout: Broken pipe (os error 32)".
        if message.starts_with("failed printing to stdout") && message.contains("Broken pipe") {
            std::process::exit(i32::from(
                CLOSED_STDOUT_EXIT.load(std::sync::atomic::Ordering::SeqCst),
            ));
        }
        default(info)
    }));
}

/// Creates the directory an output goes into.
pub fn create_parent(path: &Path) -> Result<(), Failure> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| {
            Failure::input(format!(
                "{}: cannot create the directory: {e}",
                dir.display()
            ))
        })?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_dir(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("windaxis-outputs-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn message(r: Result<(), Failure>) -> String {
        match r {
            Ok(()) => panic!("expected a refusal"),
            Err(f) => {
                assert_eq!(f.code, 2, "{}", f.message);
                f.message
            }
        }
    }

    #[test]
    fn an_input_through_a_symlink_is_refused() {
        let d = temp_dir("link");
        let input = d.join("a.toml");
        std::fs::write(&input, "x").unwrap();
        let link = d.join("link.mcap");
        std::os::unix::fs::symlink(&input, &link).unwrap();
        let m = message(
            Plan::new()
                .input("the scenario", &input)
                .output("-o", &link, Kind::File)
                .check(),
        );
        assert!(m.contains("it is the scenario"), "{m}");
        // A hard link is the same file too.
        let hard = d.join("hard.csv");
        std::fs::hard_link(&input, &hard).unwrap();
        let m = message(
            Plan::new()
                .input("the scenario", &input)
                .output("--csv", &hard, Kind::File)
                .check(),
        );
        assert!(m.contains("--csv: it is the scenario"), "{m}");
        std::fs::write(&input, "x").unwrap();
        assert_eq!(std::fs::read_to_string(&input).unwrap(), "x");
    }

    #[test]
    fn two_outputs_at_one_path_are_refused_even_when_neither_exists() {
        let d = temp_dir("same");
        let a = d.join("sub/../out.mcap");
        let b = d.join("out.mcap");
        let m = message(
            Plan::new()
                .output("-o", &b, Kind::File)
                .output("--csv", &a, Kind::File)
                .check(),
        );
        assert!(m.contains("--csv is the same file as -o"), "{m}");
    }

    #[test]
    fn a_directory_output_and_an_unwritable_parent_are_refused() {
        let d = temp_dir("dir");
        let m = message(Plan::new().output("-o", &d, Kind::File).check());
        assert!(m.contains("it is a directory"), "{m}");
        let file = d.join("plain");
        std::fs::write(&file, "").unwrap();
        let m = message(
            Plan::new()
                .output("--plot-dir", &file, Kind::Dir { writes: |_| true })
                .check(),
        );
        assert!(m.contains("not a directory"), "{m}");
        let m = message(
            Plan::new()
                .output("-o", &file.join("x.mcap"), Kind::File)
                .check(),
        );
        assert!(m.contains("is not a directory"), "{m}");
    }

    #[test]
    fn a_missing_parent_is_created_and_a_device_needs_no_writable_parent() {
        let d = temp_dir("create");
        let out = d.join("new/dir/out.mcap");
        Plan::new()
            .output("-o", &out, Kind::File)
            .check()
            .map_err(|f| f.message)
            .unwrap();
        assert!(d.join("new/dir").is_dir());
        // No probe file is left behind.
        assert_eq!(std::fs::read_dir(d.join("new/dir")).unwrap().count(), 0);
        Plan::new()
            .output("-o", Path::new("/dev/null"), Kind::File)
            .check()
            .map_err(|f| f.message)
            .unwrap();
    }

    /// /proc refuses new files even to root (where permission bits would not tell).
    #[test]
    fn an_unwritable_parent_is_refused() {
        let m = message(
            Plan::new()
                .output("-o", Path::new("/proc/windaxis-test.mcap"), Kind::File)
                .check(),
        );
        assert!(m.contains("/proc is not writable"), "{m}");
    }

    #[test]
    fn the_temporary_file_of_an_output_must_not_be_an_input() {
        let d = temp_dir("tmp");
        let input = d.join("run.mcap.tmp");
        std::fs::write(&input, "x").unwrap();
        let m = message(
            Plan::new()
                .input("the file to recover", &input)
                .output("-o", &d.join("run.mcap"), Kind::File)
                .check(),
        );
        assert!(m.contains("written through"), "{m}");
    }
}
