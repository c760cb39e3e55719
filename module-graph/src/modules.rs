//! The module tree of a crate from its root file: the modules declared with `mod name;`
//! (in `name.rs` or `name/mod.rs` beside the declaring file's own directory) and inline
//! `mod name { … }`, each with its own code, test-only code left out.

use crate::lex::{tokens, Tok};
use std::path::{Path, PathBuf};

/// One module of a crate.
#[derive(Debug, Clone, PartialEq)]
pub struct Module {
    /// Its path from the crate root (`[]` for the root, `["integrate", "kernel"]`).
    pub path: Vec<String>,
    /// The tokens of its own code: without its child modules' code and without the items
    /// under `#[cfg(test)]` (nor those of a module whose file starts with `#![cfg(test)]`).
    pub code: Vec<Tok>,
}

impl Module {
    /// Its path as written in Rust without the `crate::` (`integrate::kernel`; the root
    /// is the empty string).
    pub fn name(&self) -> String {
        self.path.join("::")
    }
}

/// A module's items split into its own code and its child modules.
struct Items {
    code: Vec<Tok>,
    /// `mod name;`: in a file of its own.
    file_mods: Vec<String>,
    /// `mod name { … }`: the tokens inside the braces.
    inline_mods: Vec<(String, Vec<Tok>)>,
    /// `#![cfg(test)]` on the module itself.
    test_only: bool,
}

/// The index of the token that closes the bracket opened at `open` (its match among `(`,
/// `[`, `{`), or the end.
fn closing(t: &[Tok], open: usize) -> usize {
    let mut depth = 0usize;
    for (j, tok) in t.iter().enumerate().skip(open) {
        match tok {
            Tok::Punct('(' | '[' | '{') => depth += 1,
            Tok::Punct(')' | ']' | '}') => {
                depth = depth.saturating_sub(1);
                if depth == 0 {
                    return j;
                }
            }
            _ => {}
        }
    }
    t.len()
}

/// Whether the attribute whose contents (between the brackets) are `attr` makes its item
/// test-only: `cfg(test)`, or a `cfg` whose predicate names `test` outside any `not`.
fn is_test_cfg(attr: &[Tok]) -> bool {
    attr.first().is_some_and(|t| t.is("cfg"))
        && attr.iter().any(|t| t.is("test"))
        && !attr.iter().any(|t| t.is("not"))
}

/// The index after the item starting at `i`: the next `;` outside brackets, or the bracket
/// that closes the first `{` outside brackets; the index of a closing bracket of the
/// enclosing block if it comes first.
fn item_end(t: &[Tok], mut i: usize) -> usize {
    while i < t.len() {
        match t[i] {
            Tok::Punct(';') => return i + 1,
            Tok::Punct('{') => return closing(t, i) + 1,
            Tok::Punct('(' | '[') => i = closing(t, i) + 1,
            Tok::Punct(')' | ']' | '}') => return i,
            _ => i += 1,
        }
    }
    t.len()
}

/// Splits the tokens of a module's body into its code and its child modules.
fn items(t: &[Tok]) -> Items {
    let mut it = Items {
        code: Vec::new(),
        file_mods: Vec::new(),
        inline_mods: Vec::new(),
        test_only: false,
    };
    let mut i = 0;
    while i < t.len() {
        // an attribute: `#[…]` on the next item, `#![…]` on the module
        if t[i] == Tok::Punct('#') {
            let inner = t.get(i + 1) == Some(&Tok::Punct('!'));
            let open = if inner { i + 2 } else { i + 1 };
            if t.get(open) == Some(&Tok::Punct('[')) {
                let close = closing(t, open);
                let attr = &t[open + 1..close.min(t.len())];
                if is_test_cfg(attr) {
                    if inner {
                        it.test_only = true;
                        i = close + 1;
                    } else {
                        // the item under it, with any further attributes
                        let mut j = close + 1;
                        while t.get(j) == Some(&Tok::Punct('#'))
                            && t.get(j + 1) == Some(&Tok::Punct('['))
                        {
                            j = closing(t, j + 1) + 1;
                        }
                        i = item_end(t, j);
                    }
                    continue;
                }
            }
        }
        // a macro's definition: code (its `$crate::` paths), but no module of this crate (a
        // `mod` in it is one of the crate that expands it)
        if t[i].is("macro_rules") && t.get(i + 1) == Some(&Tok::Punct('!')) {
            let open = i + 3;
            let end = if matches!(t.get(open), Some(Tok::Punct('{' | '(' | '['))) {
                closing(t, open) + 1
            } else {
                open
            };
            it.code.extend_from_slice(&t[i..end.min(t.len())]);
            i = end;
            continue;
        }
        // `mod name;` or `mod name { … }` (`mod` is a keyword: nothing else looks like it)
        if t[i].is("mod") {
            if let Some(Tok::Ident(name)) = t.get(i + 1) {
                match t.get(i + 2) {
                    Some(Tok::Punct(';')) => {
                        it.file_mods.push(name.clone());
                        i += 3;
                        continue;
                    }
                    Some(Tok::Punct('{')) => {
                        let close = closing(t, i + 2);
                        let body = t[i + 3..close.min(t.len())].to_vec();
                        it.inline_mods.push((name.clone(), body));
                        i = close + 1;
                        continue;
                    }
                    _ => {}
                }
            }
        }
        it.code.push(t[i].clone());
        i += 1;
    }
    it
}

/// Every module of the crate whose root file is `root` (`src/lib.rs`, `src/main.rs`,
/// `src/bin/x.rs`), the root first, each parent before its children; test-only modules
/// (`#[cfg(test)] mod tests;`, `#![cfg(test)]`) and their children left out. `read` gives
/// the text of a file, `None` if there is none.
///
/// The child `name` of a module whose files live in directory `d` (the root's directory for
/// the root, `d/m` for the module `m` in `d/m.rs`, `d/m/mod.rs` or inline) is in `d/name.rs`
/// or `d/name/mod.rs`; `#[path]` attributes are not followed.
///
/// # Errors
/// The root file cannot be read, or a declared module has neither file.
pub fn module_tree(
    root: &Path,
    read: &dyn Fn(&Path) -> Option<String>,
) -> Result<Vec<Module>, String> {
    let text = read(root).ok_or_else(|| format!("{}: cannot read", root.display()))?;
    let dir = root.parent().map_or_else(PathBuf::new, Path::to_path_buf);
    let mut out = Vec::new();
    visit(Vec::new(), &tokens(&text), &dir, read, &mut out)?;
    Ok(out)
}

/// Adds the module at `path` with body `t`, whose children live in `dir`, and its children.
fn visit(
    path: Vec<String>,
    t: &[Tok],
    dir: &Path,
    read: &dyn Fn(&Path) -> Option<String>,
    out: &mut Vec<Module>,
) -> Result<(), String> {
    let it = items(t);
    if it.test_only {
        return Ok(());
    }
    out.push(Module {
        path: path.clone(),
        code: it.code,
    });
    for name in it.file_mods {
        let (flat, nested) = (
            dir.join(format!("{name}.rs")),
            dir.join(&name).join("mod.rs"),
        );
        let text = read(&flat).or_else(|| read(&nested)).ok_or_else(|| {
            format!(
                "module {name} declared in {}: neither {} nor {}",
                dir.display(),
                flat.display(),
                nested.display()
            )
        })?;
        let mut child = path.clone();
        child.push(name.clone());
        visit(child, &tokens(&text), &dir.join(&name), read, out)?;
    }
    for (name, body) in it.inline_mods {
        let mut child = path.clone();
        child.push(name.clone());
        visit(child, &body, &dir.join(&name), read, out)?;
    }
    Ok(())
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use std::collections::BTreeMap;

    /// A reader of the files of `files` (path, text).
    pub(crate) fn files(files: &[(&str, &str)]) -> impl Fn(&Path) -> Option<String> {
        let m: BTreeMap<PathBuf, String> = files
            .iter()
            .map(|(p, t)| (PathBuf::from(p), t.to_string()))
            .collect();
        move |p: &Path| m.get(p).cloned()
    }

    /// Modules in `a.rs`, `a/b.rs`, `c/mod.rs`, `c/d.rs` and inline ones are found, with
    /// their own code only; test modules, in a file or inline, and test items are not.
    #[test]
    fn nested_modules_are_found_and_tests_left_out() {
        let read = files(&[
            (
                "src/lib.rs",
                "pub mod a; mod c; #[cfg(test)] mod tests; fn root() {}",
            ),
            (
                "src/a.rs",
                "pub mod b; fn in_a() {} #[cfg(test)] mod tests { fn t() {} }",
            ),
            (
                "src/a/b.rs",
                "fn in_b() {}\n#[cfg(test)]\n#[allow(unused)]\nfn helper() {}\nfn after() {}",
            ),
            (
                "src/c/mod.rs",
                "mod d; pub mod e { fn in_e() {} } macro_rules! m { () => { mod not_here {} } }",
            ),
            ("src/c/d.rs", "#![cfg(test)]\nmod x;"),
            ("src/tests.rs", "use crate::a;"),
        ]);
        let m = module_tree(Path::new("src/lib.rs"), &read).unwrap();
        let names: Vec<String> = m.iter().map(Module::name).collect();
        assert_eq!(names, ["", "a", "a::b", "c", "c::e"]);
        let idents = |k: usize| -> Vec<String> {
            m[k].code
                .iter()
                .filter_map(|t| match t {
                    Tok::Ident(s) if s != "fn" && s != "pub" => Some(s.clone()),
                    _ => None,
                })
                .collect()
        };
        assert_eq!(idents(0), ["root"]);
        assert_eq!(idents(1), ["in_a"]);
        assert_eq!(idents(2), ["in_b", "after"]);
        assert_eq!(idents(4), ["in_e"]);
        let e = module_tree(
            Path::new("src/lib.rs"),
            &files(&[("src/lib.rs", "mod gone;")]),
        );
        assert!(e.unwrap_err().contains("gone"));
    }
}
