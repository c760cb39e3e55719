//! Directed graphs of modules and the search for a cycle in them.

use std::collections::{BTreeMap, BTreeSet};

/// A directed graph: each node (a module path such as `integrate::kernel`) with the nodes it
/// uses. A node used but not listed as a key has no edges of its own.
pub type Graph = BTreeMap<String, BTreeSet<String>>;

/// A cycle of `g` if it has one, as the nodes along it with the first repeated at the end
/// (`[a, b, a]`; a node that uses itself gives `[a, a]`); `None` if `g` is acyclic.
///
/// Method: depth-first search from every node not visited yet, in the graph's order, with
/// the nodes on the current path marked; an edge to a marked node closes a cycle, which is
/// the path from that node on (Tarjan, "Depth-first search and linear graph algorithms",
/// SIAM J. Comput. 1(2), 1972). Linear in the number of nodes and edges; recursive, so its
/// depth is that of the longest path (a few dozen modules here).
pub fn find_cycle(g: &Graph) -> Option<Vec<String>> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        OnPath,
        Done,
    }
    fn visit<'g>(
        v: &'g str,
        g: &'g Graph,
        mark: &mut BTreeMap<&'g str, Mark>,
        path: &mut Vec<&'g str>,
    ) -> Option<Vec<String>> {
        mark.insert(v, Mark::OnPath);
        path.push(v);
        for w in g.get(v).into_iter().flatten() {
            match mark.get(w.as_str()) {
                Some(Mark::OnPath) => {
                    let from = path.iter().position(|p| *p == w).unwrap_or(0);
                    let mut cycle: Vec<String> =
                        path[from..].iter().map(|s| s.to_string()).collect();
                    cycle.push(w.clone());
                    return Some(cycle);
                }
                Some(Mark::Done) => {}
                None => {
                    if let Some(c) = visit(w, g, mark, path) {
                        return Some(c);
                    }
                }
            }
        }
        path.pop();
        mark.insert(v, Mark::Done);
        None
    }
    let mut mark = BTreeMap::new();
    for v in g.keys() {
        if !mark.contains_key(v.as_str()) {
            if let Some(c) = visit(v, g, &mut mark, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn graph(edges: &[(&str, &[&str])]) -> Graph {
        edges
            .iter()
            .map(|(v, ws)| (v.to_string(), ws.iter().map(|w| w.to_string()).collect()))
            .collect()
    }

    /// a → b → c → a is found, as the path around it; without the edge c → a, or with
    /// only a diamond of edges, there is none.
    #[test]
    fn a_cycle_is_found_and_a_diamond_is_not_one() {
        let g = graph(&[("a", &["b"]), ("b", &["c"]), ("c", &["a"])]);
        assert_eq!(
            find_cycle(&g),
            Some(vec!["a".into(), "b".into(), "c".into(), "a".into()])
        );
        let g = graph(&[("a", &["b"]), ("b", &["c"]), ("c", &[])]);
        assert_eq!(find_cycle(&g), None);
        let g = graph(&[("a", &["b", "c"]), ("b", &["d"]), ("c", &["d"]), ("d", &[])]);
        assert_eq!(find_cycle(&g), None);
    }

    /// A cycle behind an acyclic part is reported from where it closes; a self-loop and a
    /// two-node cycle through a node that is only a target elsewhere are cycles too.
    #[test]
    fn cycles_deeper_in_the_graph_are_found() {
        let g = graph(&[("a", &["b"]), ("b", &["c"]), ("c", &["d"]), ("d", &["c"])]);
        assert_eq!(
            find_cycle(&g),
            Some(vec!["c".into(), "d".into(), "c".into()])
        );
        let g = graph(&[("a", &["a"])]);
        assert_eq!(find_cycle(&g), Some(vec!["a".into(), "a".into()]));
        let g = graph(&[("x", &["y"]), ("y", &["z"]), ("z", &["y"])]);
        assert_eq!(find_cycle(&g).map(|c| c.len()), Some(3));
        assert_eq!(find_cycle(&Graph::new()), None);
    }
}
