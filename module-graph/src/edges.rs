//! Which modules a module uses: the paths in its code that name another module of the crate.

use crate::graph::Graph;
use crate::lex::Tok;
use crate::modules::Module;
use std::collections::{BTreeMap, BTreeSet};

/// A path as written: its segments (`["crate", "a", "B"]`) and the name it is known by
/// where it is imported (the last segment, or the `as` alias; `None` for a glob).
#[derive(Debug, Clone, PartialEq)]
struct Written {
    segs: Vec<String>,
    name: Option<String>,
}

/// The paths of the use tree starting at `t[*i]` under `prefix`, appended to `out`; `*i`
/// ends after the tree. `self` in a group (`a::{self, b}`) is the prefix itself.
fn use_tree(t: &[Tok], i: &mut usize, prefix: &[String], out: &mut Vec<Written>) {
    let mut segs = prefix.to_vec();
    loop {
        match t.get(*i) {
            Some(Tok::Ident(s)) => {
                if s != "self" || segs.is_empty() {
                    segs.push(s.clone());
                }
                *i += 1;
                if t.get(*i) == Some(&Tok::PathSep) {
                    *i += 1;
                    continue;
                }
                let mut name = segs.last().cloned();
                if t.get(*i).is_some_and(|a| a.is("as")) {
                    name = match t.get(*i + 1) {
                        Some(Tok::Ident(alias)) => Some(alias.clone()),
                        _ => None,
                    };
                    *i += 2;
                }
                out.push(Written { segs, name });
                return;
            }
            Some(Tok::Punct('*')) => {
                *i += 1;
                out.push(Written { segs, name: None });
                return;
            }
            Some(Tok::Punct('{')) => {
                *i += 1;
                while let Some(tok) = t.get(*i) {
                    match tok {
                        Tok::Punct('}') => {
                            *i += 1;
                            break;
                        }
                        Tok::Punct(',') => *i += 1,
                        _ => {
                            let before = *i;
                            use_tree(t, i, &segs, out);
                            if *i == before {
                                *i += 1;
                            }
                        }
                    }
                }
                return;
            }
            // `use ::std::…`: an extern crate's path
            Some(Tok::PathSep) if segs.is_empty() => {
                *i += 1;
                segs.push("::".into());
            }
            _ => {
                if !segs.is_empty() {
                    out.push(Written { segs, name: None });
                }
                return;
            }
        }
    }
}

/// Every path of `code`: the trees of its `use` declarations, and every other path of two
/// or more segments (`a::b`, `super::f`, `$crate::x`) not preceded by `::` or `.`.
fn paths(code: &[Tok]) -> (Vec<Written>, Vec<Written>) {
    let (mut uses, mut others) = (Vec::new(), Vec::new());
    let mut i = 0;
    while i < code.len() {
        if code[i].is("use") {
            i += 1;
            use_tree(code, &mut i, &[], &mut uses);
            continue;
        }
        let after_sep = i > 0 && matches!(code[i - 1], Tok::PathSep | Tok::Punct('.'));
        let dollar = code[i] == Tok::Punct('$') && code.get(i + 1).is_some_and(|t| t.is("crate"));
        let start = if dollar { i + 1 } else { i };
        if let (false, Some(Tok::Ident(first)), Some(Tok::PathSep)) =
            (after_sep, code.get(start), code.get(start + 1))
        {
            let mut segs = vec![first.clone()];
            let mut j = start + 1;
            while code.get(j) == Some(&Tok::PathSep) {
                match code.get(j + 1) {
                    Some(Tok::Ident(s)) => segs.push(s.clone()),
                    _ => break,
                }
                j += 2;
            }
            others.push(Written { segs, name: None });
            i = j;
            continue;
        }
        i += 1;
    }
    (uses, others)
}

/// The modules of a crate and the names its root imports (`pub use a::B;` in `lib.rs`
/// makes `crate::B` a path into `a`).
struct Crate<'m> {
    known: BTreeSet<&'m [String]>,
    root_imports: BTreeMap<String, Vec<String>>,
}

impl<'m> Crate<'m> {
    fn new(modules: &'m [Module]) -> Self {
        let mut c = Crate {
            known: modules.iter().map(|m| m.path.as_slice()).collect(),
            root_imports: BTreeMap::new(),
        };
        if let Some(root) = modules.iter().find(|m| m.path.is_empty()) {
            for w in paths(&root.code).0 {
                if let (Some(name), Some(target)) = (&w.name, c.resolve(&[], &w.segs)) {
                    c.root_imports.insert(name.clone(), target);
                }
            }
        }
        c
    }

    /// The module of the crate that `segs`, written in the module `from`, leads into: the
    /// longest run of module names after `crate`, `self`, the `super`s, or a child module of
    /// `from`; through the root's imports for a `crate::Name` that is not a module. `None`
    /// for a path that starts elsewhere (an extern crate, a local type) and for the root.
    fn resolve(&self, from: &[String], segs: &[String]) -> Option<Vec<String>> {
        let first = segs.first()?;
        let (mut base, mut rest): (Vec<String>, &[String]) = match first.as_str() {
            "crate" => (Vec::new(), &segs[1..]),
            "self" => (from.to_vec(), &segs[1..]),
            "super" => {
                let ups = segs.iter().take_while(|s| *s == "super").count();
                let keep = from.len().checked_sub(ups)?;
                (from[..keep].to_vec(), &segs[ups..])
            }
            _ => (from.to_vec(), segs),
        };
        let start = base.len();
        while let Some(next) = rest.first() {
            base.push(next.clone());
            if self.known.contains(base.as_slice()) {
                rest = &rest[1..];
            } else {
                base.pop();
                break;
            }
        }
        // a relative path must start with a child module of `from`
        let relative = !matches!(first.as_str(), "crate" | "self" | "super");
        if relative && base.len() == start {
            return None;
        }
        if base.is_empty() {
            return rest.first().and_then(|n| self.root_imports.get(n)).cloned();
        }
        Some(base)
    }
}

/// The module graph of a crate: an edge from each module (but the root) to every other one
/// that a path in its code leads into (see `Crate::resolve`). The root (`lib.rs`, `main.rs`) is
/// the crate's front: it declares the modules and re-exports their items, so it is no node,
/// and a `crate::Name` it imports counts as an edge to the module the name comes from.
/// Every module but the root is a node, with or without edges.
pub fn module_graph(modules: &[Module]) -> Graph {
    let c = Crate::new(modules);
    let mut g = Graph::new();
    for m in modules.iter().filter(|m| !m.path.is_empty()) {
        let (uses, others) = paths(&m.code);
        let deps: BTreeSet<String> = uses
            .iter()
            .chain(&others)
            .filter_map(|w| c.resolve(&m.path, &w.segs))
            .filter(|t| *t != m.path)
            .map(|t| t.join("::"))
            .collect();
        g.insert(m.name(), deps);
    }
    g
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modules::module_tree;
    use crate::modules::tests::files;
    use std::path::Path;

    fn graph(fs: &[(&str, &str)]) -> Graph {
        module_graph(&module_tree(Path::new("src/lib.rs"), &files(fs)).unwrap())
    }

    fn edges(g: &Graph, m: &str) -> Vec<String> {
        g[m].iter().cloned().collect()
    }

    /// `crate::a::b` leads into the nested module, `use super::…` into the parent, grouped
    /// use trees into each of their modules, relative paths into children, a root
    /// re-export into the module it comes from; extern crates, local types, comments and
    /// tests do not count.
    #[test]
    fn paths_of_every_form_are_edges() {
        let g = graph(&[
            ("src/lib.rs", "pub mod a; pub mod c; pub mod z; pub use z::Thing as Renamed; pub use c::{d::D, E};"),
            ("src/a.rs", "pub mod b; use crate::{c::d::{self, D}, z::*}; fn f() { b::g(); Vec::<u8>::new(); }"),
            ("src/a/b.rs", "use super::helper; fn g() -> crate::Renamed { std::mem::take(x); }"),
            ("src/c/mod.rs", "pub mod d; pub struct E; fn e() { self::d::f(); }"),
            ("src/c/d.rs", "// crate::a::b\nfn f() -> super::super::z::T { crate::E }\n#[cfg(test)] mod tests { use crate::a; }"),
            ("src/z.rs", "pub struct Thing; macro_rules! m { () => { $crate::a::b::g() } }"),
        ]);
        assert_eq!(
            g.keys().cloned().collect::<Vec<_>>(),
            ["a", "a::b", "c", "c::d", "z"]
        );
        assert_eq!(edges(&g, "a"), ["a::b", "c::d", "z"]);
        assert_eq!(edges(&g, "a::b"), ["a", "z"]);
        assert_eq!(edges(&g, "c"), ["c::d"]);
        assert_eq!(edges(&g, "c::d"), ["c", "z"]);
        assert_eq!(edges(&g, "z"), ["a::b"]);
    }

    /// A cycle through a parent and its child (`super::` one way, a child path the other)
    /// is a cycle of the graph.
    #[test]
    fn a_child_that_uses_its_parent_which_uses_it_is_a_cycle() {
        let g = graph(&[
            ("src/lib.rs", "mod p;"),
            ("src/p.rs", "mod k; fn f() { k::g() }"),
            ("src/p/k.rs", "use super::f;"),
        ]);
        assert_eq!(
            crate::graph::find_cycle(&g),
            Some(vec!["p".into(), "p::k".into(), "p".into()])
        );
    }
}
