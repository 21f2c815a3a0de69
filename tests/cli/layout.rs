//! The tree's rules (issue 17), read from `src/` as a maintainer would:
//! no file passes 1000 lines, no import circle between files, and the
//! program holds no table of sensor names.
//!
//! An import is a `use crate::...`, `use super::...` or `use self::...` at
//! the top of a file, or a `crate::...`/`super::...` path in its code (not
//! in comments, not in its `#[cfg(test)] mod tests`). A path is followed
//! to the file that defines the item, through the `pub use` re-exports of
//! the module facades; a `pub use` itself is not an import (a facade
//! re-exporting its children is not a dependency on them).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// Every `.rs` file under `dir`, sorted.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).expect("src is readable") {
            let path = entry.expect("an entry").path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }
    out.sort();
    out
}

/// The file without comments and without its unit tests.
fn code_of(text: &str) -> String {
    let text = text.split("#[cfg(test)]\nmod tests").next().unwrap_or(text);
    text.lines()
        .map(|l| l.find("//").map_or(l, |k| &l[..k]))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The module path of a file under `src/` (`calib/mod.rs` -> `[calib]`).
fn module_of(rel: &Path) -> Vec<String> {
    let mut parts: Vec<String> = rel
        .with_extension("")
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if parts.last().is_some_and(|p| p == "mod" || p == "lib") {
        parts.pop();
    }
    parts
}

/// `a::{b, c::{d, e as f}}` as its leaves `[a, b]`, `[a, c, d]`, `[a, c, e]`,
/// each with its alias.
fn use_leaves(tree: &str) -> Vec<(Vec<String>, Option<String>)> {
    fn walk(prefix: &[String], s: &str, out: &mut Vec<(Vec<String>, Option<String>)>) {
        let s = s.trim();
        if let Some(open) = s.find('{') {
            let head: Vec<String> = s[..open]
                .split("::")
                .map(str::trim)
                .filter(|p| !p.is_empty())
                .map(String::from)
                .collect();
            let mut full = prefix.to_vec();
            full.extend(head);
            let inner = &s[open + 1..s.rfind('}').unwrap_or(s.len())];
            let (mut depth, mut start) = (0, 0);
            for (k, ch) in inner.char_indices() {
                match ch {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        walk(&full, &inner[start..k], out);
                        start = k + 1;
                    }
                    _ => {}
                }
            }
            walk(&full, &inner[start..], out);
        } else if !s.is_empty() {
            let (path, alias) = match s.split_once(" as ") {
                Some((p, a)) => (p, Some(a.trim().to_string())),
                None => (s, None),
            };
            let mut full = prefix.to_vec();
            full.extend(path.split("::").map(|p| p.trim().to_string()));
            out.push((full, alias));
        }
    }
    let mut out = Vec::new();
    walk(&[], tree, &mut out);
    out
}

/// The `use` statements of `code`: (is it a `pub` one, its tree), with the
/// line's indentation (0: the file's own; more: an inline module's).
fn uses(code: &str) -> Vec<(bool, usize, String)> {
    let mut out = Vec::new();
    let mut rest = code;
    let mut offset = 0;
    while let Some(k) = rest.find("use ") {
        let at = offset + k;
        let line_start = code[..at].rfind('\n').map_or(0, |n| n + 1);
        let before = &code[line_start..at];
        let indent = before.len() - before.trim_start().len();
        let head = before.trim();
        let is_stmt =
            head.is_empty() || head == "pub" || (head.starts_with("pub(") && head.ends_with(')'));
        let word_start = at == 0
            || !code.as_bytes()[at - 1].is_ascii_alphanumeric() && code.as_bytes()[at - 1] != b'_';
        if is_stmt
            && word_start
            && let Some(end) = code[at..].find(';')
        {
            out.push((!head.is_empty(), indent, code[at + 4..at + end].to_string()));
        }
        offset = at + 4;
        rest = &code[offset..];
    }
    out
}

/// Every `crate::a::b` and `super::a` path in `code` outside `use` lines.
fn inline_paths(code: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for line in code.lines() {
        let t = line.trim_start();
        if t.starts_with("use ") || t.starts_with("pub use ") || t.starts_with("pub(crate) use ") {
            continue;
        }
        for root in ["crate::", "super::"] {
            let mut from = 0;
            while let Some(k) = line[from..].find(root) {
                let at = from + k;
                let prev = line[..at].chars().next_back();
                from = at + root.len();
                if prev.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
                    continue;
                }
                let end = line[at..]
                    .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                    .map_or(line.len(), |e| at + e);
                let path: Vec<String> = line[at..end]
                    .split("::")
                    .filter(|p| !p.is_empty())
                    .map(String::from)
                    .collect();
                out.push(path);
            }
        }
    }
    out
}

/// The names a file defines (functions, types, traits, constants).
fn definitions(code: &str) -> BTreeSet<String> {
    let words: Vec<&str> = code
        .split(|c: char| !(c.is_alphanumeric() || c == '_'))
        .filter(|w| !w.is_empty())
        .collect();
    words
        .windows(2)
        .filter(|w| {
            matches!(
                w[0],
                "fn" | "struct" | "enum" | "trait" | "type" | "const" | "static"
            )
        })
        .map(|w| w[1].to_string())
        .collect()
}

struct Tree {
    root: PathBuf,
    /// file -> its code
    code: BTreeMap<PathBuf, String>,
    defs: BTreeMap<PathBuf, BTreeSet<String>>,
    /// file -> name -> the path it re-exports
    reexports: BTreeMap<PathBuf, BTreeMap<String, Vec<String>>>,
}

impl Tree {
    fn read() -> Self {
        let root = src();
        let mut tree = Self {
            root: root.clone(),
            code: BTreeMap::new(),
            defs: BTreeMap::new(),
            reexports: BTreeMap::new(),
        };
        for path in rust_files(&root) {
            let rel = path.strip_prefix(&root).expect("under src").to_path_buf();
            if rel.starts_with("bin") {
                continue;
            }
            let code = code_of(&std::fs::read_to_string(&path).expect("readable"));
            tree.defs.insert(rel.clone(), definitions(&code));
            let mut re = BTreeMap::new();
            for (public, _, t) in uses(&code) {
                if public {
                    for (leaf, alias) in use_leaves(&t) {
                        let name =
                            alias.unwrap_or_else(|| leaf.last().cloned().unwrap_or_default());
                        re.insert(name, leaf);
                    }
                }
            }
            tree.reexports.insert(rel.clone(), re);
            tree.code.insert(rel, code);
        }
        tree
    }

    fn file_of_module(&self, module: &[String]) -> Option<PathBuf> {
        if module.is_empty() {
            return Some(PathBuf::from("lib.rs"));
        }
        let p: PathBuf = module.iter().collect();
        let file = p.with_extension("rs");
        if self.root.join(&file).is_file() {
            return Some(file);
        }
        let m = p.join("mod.rs");
        self.root.join(&m).is_file().then_some(m)
    }

    /// `segs` from `module`, absolute; `None` for another crate's path.
    fn absolute(segs: &[String], module: &[String]) -> Option<Vec<String>> {
        let first = segs.first()?;
        match first.as_str() {
            "crate" => Some(segs[1..].to_vec()),
            "self" => Some([module, &segs[1..]].concat()),
            "super" => {
                let mut base = module.to_vec();
                let mut rest = segs;
                while rest.first().is_some_and(|s| s == "super") {
                    base.pop();
                    rest = &rest[1..];
                }
                Some([base.as_slice(), rest].concat())
            }
            "alloc" | "core" | "std" | "glam" | "serde" | "libm" | "pulp" | "csv" | "hmac"
            | "sha2" => None,
            _ => Some([module, segs].concat()),
        }
    }

    /// The file that defines the item at `path`.
    fn resolve(&self, path: &[String], depth: usize) -> Option<PathBuf> {
        for k in (0..=path.len()).rev() {
            let Some(file) = self.file_of_module(&path[..k]) else {
                continue;
            };
            let Some(name) = path.get(k) else {
                return Some(file);
            };
            if name == "*" || name == "self" || self.defs[&file].contains(name) || depth > 8 {
                return Some(file);
            }
            if let Some(target) = self.reexports[&file].get(name) {
                let module = module_of(&file);
                if let Some(abs) = Self::absolute(target, &module) {
                    return self.resolve(&abs, depth + 1);
                }
            }
            return Some(file);
        }
        None
    }

    /// file -> the files it imports.
    fn imports(&self) -> BTreeMap<PathBuf, BTreeSet<PathBuf>> {
        let mut edges = BTreeMap::new();
        for (file, code) in &self.code {
            let module = module_of(file);
            let mut paths = Vec::new();
            for (public, indent, t) in uses(code) {
                if !public && indent == 0 {
                    paths.extend(use_leaves(&t).into_iter().map(|(p, _)| p));
                }
            }
            paths.extend(inline_paths(code));
            let to: &mut BTreeSet<PathBuf> = edges.entry(file.clone()).or_default();
            for p in paths {
                if let Some(target) = Self::absolute(&p, &module).and_then(|a| self.resolve(&a, 0))
                    && &target != file
                {
                    to.insert(target);
                }
            }
        }
        edges
    }
}

/// A circle in `edges`, as the files around it, if there is one.
fn find_circle(edges: &BTreeMap<PathBuf, BTreeSet<PathBuf>>) -> Option<Vec<PathBuf>> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        New,
        Open,
        Done,
    }
    fn visit(
        v: &PathBuf,
        edges: &BTreeMap<PathBuf, BTreeSet<PathBuf>>,
        marks: &mut BTreeMap<PathBuf, Mark>,
        stack: &mut Vec<PathBuf>,
    ) -> Option<Vec<PathBuf>> {
        marks.insert(v.clone(), Mark::Open);
        stack.push(v.clone());
        for w in edges.get(v).into_iter().flatten() {
            match marks.get(w).copied().unwrap_or(Mark::New) {
                Mark::Open => {
                    let at = stack.iter().position(|s| s == w).unwrap_or(0);
                    return Some(stack[at..].to_vec());
                }
                Mark::New => {
                    if let Some(c) = visit(w, edges, marks, stack) {
                        return Some(c);
                    }
                }
                Mark::Done => {}
            }
        }
        stack.pop();
        marks.insert(v.clone(), Mark::Done);
        None
    }
    let mut marks = BTreeMap::new();
    for v in edges.keys() {
        if marks.get(v).copied().unwrap_or(Mark::New) == Mark::New
            && let Some(c) = visit(v, edges, &mut marks, &mut Vec::new())
        {
            return Some(c);
        }
    }
    None
}

#[test]
fn the_imports_between_src_files_make_no_circle() {
    let tree = Tree::read();
    let edges = tree.imports();
    // the reading finds what is there: the calibrator imports the formulas
    let calibrator = &edges[Path::new("calib/calibrator.rs")];
    assert!(
        calibrator.contains(Path::new("calib/formulas.rs")),
        "{calibrator:?}"
    );
    assert!(edges[Path::new("error.rs")].contains(Path::new("calib/error.rs")));
    if let Some(circle) = find_circle(&edges) {
        let names: Vec<String> = circle.iter().map(|p| p.display().to_string()).collect();
        unreachable!(
            "an import circle: {} -> (back to the first)",
            names.join(" -> ")
        );
    }
}

#[test]
fn the_circle_finder_finds_a_circle_of_three() {
    let e = |pairs: &[(&str, &str)]| {
        let mut m: BTreeMap<PathBuf, BTreeSet<PathBuf>> = BTreeMap::new();
        for (a, b) in pairs {
            m.entry(PathBuf::from(a))
                .or_default()
                .insert(PathBuf::from(b));
        }
        m
    };
    assert!(find_circle(&e(&[("a", "b"), ("b", "c")])).is_none());
    let c = find_circle(&e(&[("a", "b"), ("b", "c"), ("c", "a")])).expect("a circle");
    assert_eq!(c.len(), 3);
    // and the reading of a file's imports sees through braces and aliases
    let leaves = use_leaves("crate::{a::{B, c as d}, e}");
    assert_eq!(leaves.len(), 3);
    assert_eq!(
        leaves[1],
        (
            vec!["crate".into(), "a".into(), "c".into()],
            Some("d".into())
        )
    );
}

#[test]
fn no_src_file_passes_1000_lines() {
    for path in rust_files(&src()) {
        let lines = std::fs::read_to_string(&path)
            .expect("readable")
            .lines()
            .count();
        assert!(lines <= 1000, "{} has {lines} lines", path.display());
    }
}

#[test]
fn the_program_holds_no_table_of_sensor_names() {
    // the library's known names (skeleton::KNOWN_SENSOR_NAMES): a program
    // file that spells out more than two of them (a help text may give
    // one as an example) holds a table that belongs in the library
    for path in rust_files(&src().join("bin")) {
        let text = std::fs::read_to_string(&path).expect("readable");
        let named: Vec<&str> = mimu_calib::skeleton::KNOWN_SENSOR_NAMES
            .iter()
            .map(|(n, _)| *n)
            .filter(|n| text.contains(&format!("\"{n}\"")))
            .collect();
        assert!(
            named.len() <= 2,
            "{} spells out the sensor names {named:?}: the names live in the library",
            path.display()
        );
    }
}

/// Every path a file's code names: its private `use`s' leaves and the
/// paths written inline.
fn private_paths(code: &str) -> Vec<Vec<String>> {
    let mut paths: Vec<Vec<String>> = uses(code)
        .into_iter()
        .filter(|(public, _, _)| !public)
        .flat_map(|(_, _, t)| use_leaves(&t).into_iter().map(|(p, _)| p))
        .collect();
    paths.extend(inline_paths(code));
    paths
}

#[test]
fn no_src_file_imports_through_the_crate_roots_re_exports() {
    // the root's re-exports (`crate::rotation`, `crate::Calibration`, ...)
    // are for users; inside, a file names the folder an item lives in, so
    // that the layering shows (issue 30)
    let tree = Tree::read();
    let front_door: BTreeSet<&String> = tree.reexports[Path::new("lib.rs")].keys().collect();
    assert!(
        front_door.contains(&"Calibration".to_string()),
        "{front_door:?}"
    );
    for (file, code) in &tree.code {
        if file == Path::new("lib.rs") {
            continue;
        }
        let paths = private_paths(code);
        for p in paths {
            if p.first().is_some_and(|s| s == "crate")
                && let Some(name) = p.get(1)
            {
                assert!(
                    !front_door.contains(name),
                    "{} imports crate::{name} through the root: name its folder's path",
                    file.display()
                );
            }
        }
    }
}

#[test]
fn the_programs_files_make_no_import_circle_and_stay_under_300_lines() {
    let bin = src().join("bin").join("mimu");
    let files = rust_files(&bin);
    assert!(files.len() > 10, "{files:?}");
    // a file's module, as the program's other files name it
    let module = |path: &Path| {
        let rel = path.strip_prefix(&bin).expect("under bin");
        let stem = rel.file_stem().and_then(|s| s.to_str()).unwrap_or_default();
        match (rel.parent().and_then(|p| p.to_str()), stem) {
            (Some(""), "main") => "crate".to_string(),
            (Some(""), s) => s.to_string(),
            (Some(dir), "mod") => dir.to_string(),
            (Some(dir), s) => format!("{dir}::{s}"),
            (None, s) => s.to_string(),
        }
    };
    let modules: Vec<String> = files.iter().map(|f| module(f)).collect();
    let mut edges: BTreeMap<PathBuf, BTreeSet<PathBuf>> = BTreeMap::new();
    for (path, me) in files.iter().zip(&modules) {
        let text = std::fs::read_to_string(path).expect("readable");
        let lines = text.lines().count();
        assert!(lines <= 300, "{} has {lines} lines", path.display());
        let code = code_of(&text);
        let parent = me.rsplit_once("::").map_or("", |(p, _)| p);
        for (other_path, other) in files.iter().zip(&modules) {
            if other == me || other == "crate" {
                continue;
            }
            let leaf = other.rsplit("::").next().unwrap_or(other);
            let named = code.contains(&format!("crate::{other}::"))
                || code.contains(&format!("crate::{other};"))
                || (other.rsplit_once("::").map_or("", |(p, _)| p) == parent
                    && code.contains(&format!("super::{leaf}::")))
                || (other.starts_with(&format!("{me}::")) && code.contains(&format!("{leaf}::")));
            if named {
                edges
                    .entry(path.clone())
                    .or_default()
                    .insert(other_path.clone());
            }
        }
    }
    if let Some(circle) = find_circle(&edges) {
        let names: Vec<String> = circle.iter().map(|p| p.display().to_string()).collect();
        unreachable!("an import circle in the program: {}", names.join(" -> "));
    }
}

#[test]
fn only_where_the_parts_meet_is_the_umbrella_error_used() {
    // the umbrella `Error` is for what crosses parts (`src/across/`, issue
    // 30); each part returns its own (a file still on it would be named in
    // NOT_YET, so that no other is added)
    const NOT_YET: [&str; 0] = [];
    let tree = Tree::read();
    for (file, code) in &tree.code {
        let f = file.to_string_lossy().replace('\\', "/");
        if f == "lib.rs" || f == "error.rs" || f.starts_with("across/") {
            continue;
        }
        let paths = private_paths(code);
        let umbrella = paths.iter().any(|p| {
            p.len() >= 2
                && p[0] == "crate"
                && ((p[1] == "error" && p.get(2).is_some_and(|s| s == "Error")) || p[1] == "Error")
        });
        assert!(
            !umbrella || NOT_YET.contains(&f.as_str()),
            "{f} uses the umbrella Error: return the part's own, or move the function to src/across/"
        );
    }
}
