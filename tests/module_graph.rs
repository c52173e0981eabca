//! One direction of data flow inside every crate (docs/architecture.md; issue 20, item 5: "no two
//! modules import each other"): the graph of `crate::<module>` references between the top-level
//! modules of each crate's src/ (and of the CLI's src/) has no cycle. References in comments and
//! in `#[cfg(test)]` code do not count.

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use common::root;

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The top-level module a file of `src` belongs to (`campaign/file.rs` → `campaign`), or None
/// for the crate root.
fn module_of(src: &Path, file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src).unwrap();
    let first = rel
        .components()
        .next()?
        .as_os_str()
        .to_string_lossy()
        .into_owned();
    let name = first.strip_suffix(".rs").unwrap_or(&first).to_string();
    (name != "lib" && name != "main").then_some(name)
}

/// Module → the modules it references, for one src/ directory.
fn graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for file in files {
        let Some(module) = module_of(src, &file) else {
            continue;
        };
        let text = std::fs::read_to_string(&file).unwrap();
        let code = text.split("#[cfg(test)]").next().unwrap_or("");
        for line in code.lines().filter(|l| !l.trim_start().starts_with("//")) {
            for (i, _) in line.match_indices("crate::") {
                let name: String = line[i + 7..]
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() && name != module && name.chars().next().unwrap().is_lowercase()
                {
                    edges.entry(module.clone()).or_default().insert(name);
                }
            }
        }
    }
    edges
}

/// A cycle of the graph, if any (depth-first).
fn cycle(edges: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        u: &str,
        edges: &BTreeMap<String, BTreeSet<String>>,
        stack: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(i) = stack.iter().position(|s| s == u) {
            let mut c = stack[i..].to_vec();
            c.push(u.to_string());
            return Some(c);
        }
        if done.contains(u) {
            return None;
        }
        stack.push(u.to_string());
        for v in edges.get(u).into_iter().flatten() {
            if let Some(c) = visit(v, edges, stack, done) {
                return Some(c);
            }
        }
        stack.pop();
        done.insert(u.to_string());
        None
    }
    let mut done = BTreeSet::new();
    edges
        .keys()
        .find_map(|u| visit(u, edges, &mut Vec::new(), &mut done))
}

#[test]
fn no_module_imports_one_that_imports_it() {
    let mut sources = vec![root().join("src")];
    for entry in std::fs::read_dir(root().join("crates")).unwrap() {
        let src = entry.unwrap().path().join("src");
        if src.is_dir() {
            sources.push(src);
        }
    }
    let mut checked = 0;
    for src in &sources {
        let edges = graph(src);
        checked += edges.len();
        if let Some(c) = cycle(&edges) {
            panic!(
                "{}: modules import each other: {}",
                src.display(),
                c.join(" → ")
            );
        }
    }
    // The scan sees the modules (a broken scan finding none would pass vacuously).
    assert!(checked > 30, "{checked} modules with references");
}

/// The scan finds a cycle where there is one (the test above cannot pass by missing them).
#[test]
fn the_scan_finds_a_cycle() {
    let d = common::scratch("module_graph", "cycle");
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.join("b")).unwrap();
    std::fs::write(
        d.join("a.rs"),
        "use crate::b::Thing;\n// crate::c in a comment\n",
    )
    .unwrap();
    std::fs::write(d.join("b/mod.rs"), "pub fn f() { crate::a::g() }\n").unwrap();
    std::fs::write(d.join("c.rs"), "#[cfg(test)]\nuse crate::a;\n").unwrap();
    let edges = graph(&d);
    assert_eq!(
        cycle(&edges),
        Some(vec!["a".into(), "b".into(), "a".into()])
    );
    assert!(!edges.contains_key("c"), "test code does not count");
}
