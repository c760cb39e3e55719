//! The module graph of every crate of the workspace is acyclic, and the crates whose README
//! documents a layering keep it.
//!
//! Where this lives: one workspace-level test, in the `module-graph` crate at the top of the
//! repository (its own folder, beside the crates it checks), that reads the members from the
//! workspace's `Cargo.toml` — so a crate added to the workspace is checked without a line
//! here, and a newcomer looking for the rule finds it by the folder's name. The graph is the
//! one [`module_graph::module_graph`] reads from the sources (the crate's docs say what
//! counts as an edge); each library and binary target of a member has its own.

use module_graph::{find_cycle, members, package_graphs, Graph};
use std::path::{Path, PathBuf};

/// The workspace's root directory (this crate's parent).
fn workspace_root() -> PathBuf {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    here.parent().unwrap_or(here).to_path_buf()
}

/// The module graph of the library of the workspace member `member`.
fn lib_graph(member: &str) -> Graph {
    let graphs = package_graphs(&workspace_root().join(member)).unwrap();
    let lib = graphs.into_iter().find(|(target, _)| target == "lib");
    lib.unwrap_or_else(|| panic!("{member} has no src/lib.rs"))
        .1
}

fn print(label: &str, g: &Graph) {
    println!("{label}:");
    for (m, deps) in g {
        let deps: Vec<&str> = deps.iter().map(String::as_str).collect();
        println!("  {m} -> {}", deps.join(", "));
    }
}

/// Every member's every target: no module cycle (each cycle found is listed).
#[test]
fn no_workspace_crate_has_a_module_cycle() {
    let root = workspace_root();
    let toml = std::fs::read_to_string(root.join("Cargo.toml")).unwrap();
    let members = members(&toml);
    for m in ["hinf", "suspension-designs", "fmi-cs", "module-graph"] {
        assert!(members.iter().any(|x| x == m), "{m} not among {members:?}");
    }
    let mut cycles = Vec::new();
    for member in &members {
        let graphs = package_graphs(&root.join(member)).unwrap();
        assert!(
            !graphs.is_empty(),
            "{member}: no src/lib.rs, src/main.rs or src/bin"
        );
        for (target, g) in graphs {
            let label = format!("{member} ({target})");
            print(&label, &g);
            if let Some(c) = find_cycle(&g) {
                cycles.push(format!("{label}: {}", c.join(" -> ")));
            }
        }
    }
    assert!(cycles.is_empty(), "module cycles:\n{}", cycles.join("\n"));
}

/// hinf (README, "Architecture"): the decompositions depend only on the base layer
/// (linalg, error and the QR kernel, francis, which itself depends on error alone); the
/// state-space type does not depend on the equation solvers.
#[test]
fn hinf_keeps_its_layers() {
    let g = lib_graph("hinf");
    assert!(g.contains_key("decomp") && g.contains_key("riccati") && g.contains_key("ss"));
    for d in &g["decomp"] {
        assert!(
            d == "linalg" || d == "error" || d == "francis",
            "decomp depends on {d}"
        );
    }
    for d in &g["francis"] {
        assert!(d == "error", "francis depends on {d}");
    }
    for d in &g["ss"] {
        assert!(
            d != "riccati" && d != "lyap",
            "ss must not depend on the equation solvers ({d})"
        );
    }
}

/// fmi-cs: the variable table knows nothing of the XML generated from it.
#[test]
fn fmi_cs_spec_does_not_depend_on_its_description() {
    let g = lib_graph("fmi-cs");
    assert!(g.contains_key("spec") && g.contains_key("describe") && g.contains_key("abi"));
    assert!(
        !g["spec"].iter().any(|d| d == "describe"),
        "spec depends on describe"
    );
}

/// suspension-designs (README, "Modules"): the weights depend on the transfer functions
/// alone; the checks of a given controller (robustness) lie below the design pipeline, and
/// the design below the checked synthesis that uses it.
#[test]
fn suspension_designs_keeps_its_layers() {
    let g = lib_graph("suspension-designs");
    let deps = |m: &str| -> Vec<&str> {
        let d = g.get(m).unwrap_or_else(|| panic!("no module {m}"));
        d.iter().map(String::as_str).collect()
    };
    assert_eq!(deps("weights"), ["tf"]);
    assert_eq!(deps("plant"), ["tf", "weights"]);
    assert_eq!(deps("robustness"), ["analysis", "weights"]);
    for above in ["design", "checked", "pipeline", "output"] {
        for m in ["tf", "weights", "plant", "analysis", "robustness"] {
            assert!(!deps(m).contains(&above), "{m} depends on {above}");
        }
    }
    assert!(!deps("design").contains(&"checked"));
}
