//! Build script of the FMU crates (`build = "../fmi-cs/embed_description.rs"`): writes
//! `$OUT_DIR/modelDescription.xml`, the NUL-terminated bytes that
//! `fmi_cs::export_fmi2!(M, embedded_description = ...)` exports as
//! `fmi2csEmbeddedModelDescription`.
//!
//! With `FMI_EMBED_DESCRIPTION_DIR` set (scripts/platforms.sh sets it for the shipped
//! platform builds, to the descriptions the host build generated), the file is
//! `$FMI_EMBED_DESCRIPTION_DIR/<package name>.xml` followed by a NUL; without it, a lone NUL
//! (no description embedded: the development and test builds).

use std::path::PathBuf;

fn main() {
    const VAR: &str = "FMI_EMBED_DESCRIPTION_DIR";
    println!("cargo:rerun-if-env-changed={VAR}");
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let mut bytes = Vec::new();
    if let Some(dir) = std::env::var_os(VAR).filter(|d| !d.is_empty()) {
        let package = std::env::var("CARGO_PKG_NAME").expect("cargo sets CARGO_PKG_NAME");
        let file = PathBuf::from(dir).join(format!("{package}.xml"));
        println!("cargo:rerun-if-changed={}", file.display());
        bytes = std::fs::read(&file)
            .unwrap_or_else(|e| panic!("{VAR}: cannot read {}: {e}", file.display()));
        if bytes.contains(&0) {
            panic!(
                "{}: contains a NUL byte (a model description has none)",
                file.display()
            );
        }
    }
    bytes.push(0);
    std::fs::write(out.join("modelDescription.xml"), bytes).expect("OUT_DIR is writable");
}
