//! Dependencies point one way: the layer order that `src/lib.rs` declares holds in
//! `src/`. Each file's imports of the crate's modules (`crate::name`, the names of a
//! `use crate::{...}` group, `super::` paths that climb out of a module, and the `say!`
//! macro, which prints through `cli`) must point to the file's own layer or one before
//! it, and the modules must not import each other in a cycle. Unit tests count: a test
//! module is part of its module.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The layers of `lib.rs`'s documentation, bottom first: each numbered item (with the
/// indented lines that continue it) names its modules as ``[`name`]`` before its first
/// colon.
fn declared_layers(lib: &str) -> Vec<Vec<String>> {
    let mut items: Vec<String> = Vec::new();
    let mut open = false;
    for line in lib.lines() {
        let Some(text) = line.strip_prefix("//! ") else {
            open = false;
            continue;
        };
        let numbered = text
            .split_once(". ")
            .filter(|(n, _)| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()));
        match numbered {
            Some((_, rest)) => {
                items.push(rest.to_string());
                open = true;
            }
            None if open && text.starts_with("  ") => {
                if let Some(item) = items.last_mut() {
                    item.push(' ');
                    item.push_str(text.trim());
                }
            }
            None => open = false,
        }
    }
    items
        .iter()
        .map(|item| {
            let head = item.split(':').next().unwrap_or("");
            head.split("[`")
                .skip(1)
                .filter_map(|part| part.split_once("`]").map(|(name, _)| name.to_string()))
                .collect()
        })
        .collect()
}

/// `code` without its comments (`//` to the end of the line, doc comments included).
fn without_comments(code: &str) -> String {
    code.lines()
        .map(|line| line.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The top-level modules the code of the module at `path` (its names from the crate
/// root, e.g. `["cli", "sweep", "folder"]`) imports.
fn imports(path: &[String], code: &str) -> BTreeSet<String> {
    let code = without_comments(code);
    let mut found = BTreeSet::new();
    let ident = |text: &str| -> String {
        text.chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect()
    };
    for part in code.split("crate::").skip(1) {
        if let Some(group) = part.strip_prefix('{') {
            // `use crate::{a::b, c};`: the first name of each item at depth 0.
            for item in split_top(group) {
                let name = ident(item.trim());
                if !name.is_empty() {
                    found.insert(name);
                }
            }
        } else {
            found.insert(ident(part));
        }
    }
    // `super::` chains that climb to the crate root name a top-level module.
    for (at, _) in code.match_indices("super::") {
        if at >= 7 && &code[at - 7..at] == "super::" {
            continue;
        }
        let mut rest = &code[at..];
        let mut climbs = 0;
        while let Some(next) = rest.strip_prefix("super::") {
            climbs += 1;
            rest = next;
        }
        if climbs >= path.len() {
            found.insert(ident(rest));
        }
    }
    if code.contains("say!(") {
        found.insert("cli".to_string());
    }
    found.remove("");
    found
}

/// The items of a `{...}` group's body at depth 0, up to its closing brace.
fn split_top(group: &str) -> Vec<&str> {
    let mut items = Vec::new();
    let (mut depth, mut from) = (0, 0);
    for (i, c) in group.char_indices() {
        match c {
            '{' => depth += 1,
            '}' if depth == 0 => {
                items.push(&group[from..i]);
                return items;
            }
            '}' => depth -= 1,
            ',' if depth == 0 => {
                items.push(&group[from..i]);
                from = i + 1;
            }
            _ => {}
        }
    }
    items
}

/// What breaks the order: every import that points up, and every cycle of imports,
/// of the files `(module path, code)` under the layers `layers`.
fn violations(files: &[(Vec<String>, String)], layers: &[Vec<String>]) -> Vec<String> {
    let layer_of: BTreeMap<&str, usize> = layers
        .iter()
        .enumerate()
        .flat_map(|(k, names)| names.iter().map(move |name| (name.as_str(), k)))
        .collect();
    let mut problems = Vec::new();
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (path, code) in files {
        let module = &path[0];
        let Some(&own) = layer_of.get(module.as_str()) else {
            problems.push(format!("module `{module}` is in no layer of lib.rs"));
            continue;
        };
        for imported in imports(path, code) {
            let Some(&theirs) = layer_of.get(imported.as_str()) else {
                continue;
            };
            if imported == *module {
                continue;
            }
            if theirs > own {
                problems.push(format!(
                    "{} imports `{imported}` (layer {}) from layer {}",
                    path.join("::"),
                    theirs + 1,
                    own + 1
                ));
            }
            edges.entry(module.clone()).or_default().insert(imported);
        }
    }
    // A cycle: a module that reaches itself.
    for start in edges.keys() {
        let mut seen = BTreeSet::new();
        let mut stack: Vec<&String> = edges[start].iter().collect();
        while let Some(next) = stack.pop() {
            if next == start {
                problems.push(format!("`{start}` imports itself through a cycle"));
                break;
            }
            if seen.insert(next.clone()) {
                stack.extend(edges.get(next).into_iter().flatten());
            }
        }
    }
    problems
}

/// Every `.rs` file under `src/` but the crate root, the binary and the build script,
/// as `(module path, code)`.
fn source_files(root: &Path) -> Vec<(Vec<String>, String)> {
    let mut files = Vec::new();
    let mut folders = vec![root.to_path_buf()];
    while let Some(folder) = folders.pop() {
        for entry in std::fs::read_dir(&folder).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                folders.push(path);
                continue;
            }
            if path.extension().is_none_or(|e| e != "rs") {
                continue;
            }
            let relative = path.strip_prefix(root).unwrap();
            let mut parts: Vec<String> = relative
                .iter()
                .map(|p| p.to_string_lossy().trim_end_matches(".rs").to_string())
                .collect();
            if parts.last().is_some_and(|last| last == "mod") {
                parts.pop();
            }
            if matches!(parts.as_slice(), [one] if ["lib", "main", "build"].contains(&one.as_str()))
            {
                continue;
            }
            files.push((parts, std::fs::read_to_string(&path).unwrap()));
        }
    }
    files
}

#[test]
fn every_import_points_down_the_declared_layers() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let lib = std::fs::read_to_string(root.join("lib.rs")).unwrap();
    let layers = declared_layers(&lib);
    assert!(layers.len() >= 10, "lib.rs declares {layers:?}");
    // Every module of lib.rs is in exactly one layer.
    let declared: Vec<&String> = layers.iter().flatten().collect();
    let modules: Vec<String> = lib
        .lines()
        .filter_map(|line| line.strip_prefix("pub mod ")?.strip_suffix(';'))
        .map(str::to_string)
        .collect();
    for module in &modules {
        let count = declared.iter().filter(|name| **name == module).count();
        assert_eq!(count, 1, "`{module}` is in {count} layers of lib.rs");
    }
    assert_eq!(declared.len(), modules.len(), "{declared:?}");
    let files = source_files(&root);
    assert!(files.len() > 100, "{} files", files.len());
    let problems = violations(&files, &layers);
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The check fails where it should: an import up, one through a group, one through
/// `super::`, `say!` below the command line, and a cycle within a layer.
#[test]
fn the_check_finds_imports_that_point_up() {
    let layers = vec![
        vec!["gas".to_string(), "lanes".to_string()],
        vec!["scene".to_string()],
        vec!["cli".to_string()],
    ];
    let file = |path: &[&str], code: &str| {
        (
            path.iter().map(|p| p.to_string()).collect::<Vec<_>>(),
            code.to_string(),
        )
    };
    let clean = [
        file(
            &["scene"],
            "use crate::gas::FluidState; // crate::cli in a comment",
        ),
        file(
            &["cli", "run"],
            "use crate::{gas, scene::{Scene, Profile}};",
        ),
        file(&["gas"], "use crate::lanes::Real;"),
    ];
    assert_eq!(violations(&clean, &layers), Vec::<String>::new());
    let cases = [
        file(&["scene"], "fn f() { crate::cli::say(); }"),
        file(
            &["scene", "load"],
            "use crate::{\n    gas::FluidState,\n    cli::BadInput,\n};",
        ),
        file(&["scene"], "use super::cli::BadInput;"),
        file(&["scene", "load"], "use super::super::cli::BadInput;"),
        file(&["scene"], "fn f() { crate::say!(\"x\"); }"),
    ];
    for case in cases {
        let problems = violations(std::slice::from_ref(&case), &layers);
        assert_eq!(problems.len(), 1, "{case:?}: {problems:?}");
        assert!(problems[0].contains("imports `cli`"), "{problems:?}");
    }
    let cycle = [
        file(&["gas"], "use crate::lanes::Real;"),
        file(&["lanes"], "use crate::gas::IdealGas;"),
    ];
    let problems = violations(&cycle, &layers);
    assert!(problems.iter().any(|p| p.contains("cycle")), "{problems:?}");
    let lib = "//! 1. [`gas`] and\n//!    [`lanes`]: the bottom, with [`scene`] named after it;\n\
               //! 2. [`scene`]: scenes;\n//! not 3. [`cli`]\n";
    assert_eq!(declared_layers(lib), [vec!["gas", "lanes"], vec!["scene"]]);
}
