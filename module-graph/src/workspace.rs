//! The workspace's crates: the members listed in its `Cargo.toml` and the crate roots of each.

use crate::edges::module_graph;
use crate::graph::Graph;
use crate::modules::module_tree;
use std::path::{Path, PathBuf};

/// The members of the `[workspace]` table of the manifest text `toml`: the strings of its
/// `members = [ … ]` array (which may span lines and hold `#` comments), in order. Glob
/// patterns are returned as written.
pub fn members(toml: &str) -> Vec<String> {
    let mut in_workspace = false;
    let mut in_members = false;
    let mut out = Vec::new();
    for line in toml.lines() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.starts_with('[') && !in_members {
            in_workspace = line == "[workspace]";
            continue;
        }
        let mut rest = line;
        if !in_members {
            match line.split_once('=') {
                Some((key, value)) if in_workspace && key.trim() == "members" => {
                    in_members = true;
                    rest = value.trim().trim_start_matches('[');
                }
                _ => continue,
            }
        }
        let (items, closed) = match rest.split_once(']') {
            Some((items, _)) => (items, true),
            None => (rest, false),
        };
        out.extend(
            items
                .split(',')
                .map(|s| s.trim().trim_matches('"'))
                .filter(|s| !s.is_empty())
                .map(String::from),
        );
        if closed {
            in_members = false;
        }
    }
    out
}

/// The crate roots of the package in `dir` that have a module tree of their own, by target:
/// `lib` (`src/lib.rs`), `bin <package dir>` (`src/main.rs`), `bin <name>`
/// (`src/bin/<name>.rs`, `src/bin/<name>/main.rs`); in that order, the binaries by name.
pub fn crate_roots(dir: &Path) -> Vec<(String, PathBuf)> {
    let src = dir.join("src");
    let mut out = Vec::new();
    if src.join("lib.rs").is_file() {
        out.push(("lib".to_string(), src.join("lib.rs")));
    }
    if src.join("main.rs").is_file() {
        let name = dir
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into());
        out.push((format!("bin {name}"), src.join("main.rs")));
    }
    let mut bins: Vec<(String, PathBuf)> = std::fs::read_dir(src.join("bin"))
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let p = e.path();
            let name = p.file_stem()?.to_string_lossy().to_string();
            if p.extension().is_some_and(|x| x == "rs") {
                Some((format!("bin {name}"), p))
            } else if p.join("main.rs").is_file() {
                Some((format!("bin {name}"), p.join("main.rs")))
            } else {
                None
            }
        })
        .collect();
    bins.sort();
    out.extend(bins);
    out
}

/// The module graph ([`module_graph`]) of each crate root of the package in `dir`
/// ([`crate_roots`]), read from the files on disk.
///
/// # Errors
/// A file of a module tree that cannot be read ([`module_tree`]).
pub fn package_graphs(dir: &Path) -> Result<Vec<(String, Graph)>, String> {
    let read = |p: &Path| std::fs::read_to_string(p).ok();
    crate_roots(dir)
        .into_iter()
        .map(|(target, root)| Ok((target, module_graph(&module_tree(&root, &read)?))))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The members array over several lines, with comments and a trailing comma, and on
    /// one line; other tables' arrays are not members.
    #[test]
    fn members_are_read_from_the_workspace_table() {
        let toml = r#"
[workspace]
resolver = "2"
# a comment with "quotes"
members = [
    "fmu-plant",   # the plant
    "hinf",
    "ride",
]

[workspace.dependencies]
members = ["not-this"]
"#;
        assert_eq!(members(toml), ["fmu-plant", "hinf", "ride"]);
        assert_eq!(
            members("[workspace]\nmembers = [\"a\", \"b\"]\n"),
            ["a", "b"]
        );
        assert!(members("[package]\nname = \"x\"\n").is_empty());
    }
}
