//! The module graphs of this crate and of the FMI layer (`fmi-cs`) are acyclic: every
//! `crate::<module>` path in the non-test, non-comment code of `src/<module>.rs` is an edge,
//! and a depth-first search finds no cycle. hinf's layering is listed in its README's
//! "Architecture" section.

use std::collections::BTreeMap;

/// The module graph of the crate whose `src` is `crate_dir/src` (relative to this crate).
fn edges_of(crate_dir: &str) -> BTreeMap<String, Vec<String>> {
    let dir = format!("{}/{crate_dir}/src", env!("CARGO_MANIFEST_DIR"));
    let mut g = BTreeMap::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let Some(name) = path.file_stem().and_then(|s| s.to_str()) else {
            continue;
        };
        if path.extension().and_then(|e| e.to_str()) != Some("rs") || name == "lib" {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let code = text.split("#[cfg(test)]").next().unwrap_or("");
        let mut deps = Vec::new();
        for line in code.lines() {
            let line = line.trim_start();
            if line.starts_with("//") {
                continue;
            }
            let mut rest = line;
            while let Some(i) = rest.find("crate::") {
                rest = &rest[i + "crate::".len()..];
                let m: String = rest
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                if !m.is_empty() && m != name && !deps.contains(&m) {
                    deps.push(m);
                }
            }
        }
        deps.sort();
        g.insert(name.to_string(), deps);
    }
    g
}

fn find_cycle(g: &BTreeMap<String, Vec<String>>) -> Option<Vec<String>> {
    // 0 = unvisited, 1 = on the stack, 2 = done
    fn dfs(
        v: &str,
        g: &BTreeMap<String, Vec<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(v.to_string(), 1);
        stack.push(v.to_string());
        for w in g.get(v).into_iter().flatten() {
            match state.get(w.as_str()).copied().unwrap_or(0) {
                1 => {
                    let i = stack.iter().position(|s| s == w).unwrap_or(0);
                    let mut c = stack[i..].to_vec();
                    c.push(w.clone());
                    return Some(c);
                }
                0 => {
                    if let Some(c) = dfs(w, g, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(v.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for v in g.keys() {
        if state.get(v.as_str()).copied().unwrap_or(0) == 0 {
            let mut stack = Vec::new();
            if let Some(c) = dfs(v, g, &mut state, &mut stack) {
                return Some(c);
            }
        }
    }
    None
}

#[test]
fn module_graph_is_acyclic() {
    let g = edges_of(".");
    for (m, d) in &g {
        println!("{m} -> {}", d.join(", "));
    }
    assert!(g.contains_key("decomp") && g.contains_key("riccati") && g.contains_key("ss"));
    if let Some(c) = find_cycle(&g) {
        panic!("import cycle: {}", c.join(" -> "));
    }
    // the decompositions depend only on the base layer: linalg, error and the QR kernel
    // (francis), which itself depends on error alone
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

#[test]
fn fmi_layer_module_graph_is_acyclic() {
    let g = edges_of("../fmi-cs");
    for (m, d) in &g {
        println!("{m} -> {}", d.join(", "));
    }
    assert!(g.contains_key("spec") && g.contains_key("describe") && g.contains_key("abi"));
    if let Some(c) = find_cycle(&g) {
        panic!("import cycle in fmi-cs: {}", c.join(" -> "));
    }
    // the variable table knows nothing of the XML generated from it
    assert!(
        !g["spec"].iter().any(|d| d == "describe"),
        "spec depends on describe"
    );
}

#[test]
fn cycle_detection_finds_a_cycle() {
    let mut g = BTreeMap::new();
    g.insert("a".to_string(), vec!["b".to_string()]);
    g.insert("b".to_string(), vec!["c".to_string()]);
    g.insert("c".to_string(), vec!["a".to_string()]);
    assert_eq!(find_cycle(&g).map(|c| c.len()), Some(4));
    g.insert("c".to_string(), vec![]);
    assert_eq!(find_cycle(&g), None);
}
