//! # module-graph
//!
//! The module graph of a crate, read from its sources: a node for every module (`src/a.rs`,
//! `src/a/b.rs`, `src/a/mod.rs`, inline `mod a { … }`), an edge from a module to every other
//! one that a path in its non-test code leads into (`use crate::a::b::X`, `use super::*`,
//! `self::c::f()`, a child `c::f()`, `$crate::…`, grouped use trees; a `crate::Name` the crate
//! root re-exports leads into the module it comes from). Comments, doc links and literals do
//! not count; items under `#[cfg(test)]` and test modules do not either.
//!
//! `tests/workspace.rs` runs it on every member of the workspace's `Cargo.toml` and fails on
//! a cycle, and checks the layering rules some crates document (hinf's README,
//! "Architecture"; suspension-designs' README, "Modules").
//!
//! Modules: [`lex`] (tokens) ← [`modules`] (the module tree) ← [`edges`] (the graph)
//! ← [`workspace`] (members, crate roots); [`graph`] (the cycle search) beside them.

pub mod edges;
pub mod graph;
pub mod lex;
pub mod modules;
pub mod workspace;

pub use edges::module_graph;
pub use graph::{find_cycle, Graph};
pub use modules::{module_tree, Module};
pub use workspace::{crate_roots, members, package_graphs};
