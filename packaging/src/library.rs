//! Access to a built FMU shared library through `dlopen` (crate `libloading`).

use std::ffi::{c_char, c_void, CStr};
use std::path::Path;

use libloading::Library;

use crate::{Error, MODEL_DESCRIPTION_SYMBOL, REQUIRED_SYMBOLS};

/// A loaded FMU library.
///
/// The library is intentionally never unloaded (`dlclose`): a Rust `cdylib`
/// may have registered thread-local destructors, and unloading it before the
/// process exits could crash. The process is short-lived, so this is harmless.
pub struct FmuLibrary {
    lib: std::mem::ManuallyDrop<Library>,
    path: std::path::PathBuf,
}

impl FmuLibrary {
    /// `dlopen`s the library at `path` (runs its initialisers).
    pub fn open(path: &Path) -> Result<Self, Error> {
        // An absolute path makes dlopen load exactly this file instead of
        // searching the library path.
        let abs = std::fs::canonicalize(path).map_err(|e| Error::io(path, e))?;
        // SAFETY: loading a shared library runs its initialisers; the FMU
        // libraries are our own Rust cdylibs (or a file the user asked to
        // check), which is the very purpose of this tool.
        let lib = unsafe { Library::new(&abs) }.map_err(|cause| Error::Load {
            path: abs.clone(),
            cause,
        })?;
        Ok(FmuLibrary {
            lib: std::mem::ManuallyDrop::new(lib),
            path: abs,
        })
    }

    /// Whether the library exports `name`.
    pub fn has_symbol(&self, name: &str) -> bool {
        let mut sym = name.as_bytes().to_vec();
        sym.push(0);
        // SAFETY: we only look the address up and never use it.
        unsafe { self.lib.get::<*const c_void>(&sym) }.is_ok()
    }

    /// The names of [`REQUIRED_SYMBOLS`] that the library does not export.
    pub fn missing_symbols(&self) -> Vec<&'static str> {
        REQUIRED_SYMBOLS
            .iter()
            .copied()
            .filter(|s| !self.has_symbol(s))
            .collect()
    }

    /// Calls `fmi2csModelDescription()` and copies the returned text.
    pub fn model_description_xml(&self) -> Result<String, Error> {
        self.description_from(MODEL_DESCRIPTION_SYMBOL)
    }

    /// Calls `fmi3csModelDescription()` (the FMI 3.0 description) and copies the text.
    pub fn model_description_xml3(&self) -> Result<String, Error> {
        self.description_from(crate::MODEL_DESCRIPTION_SYMBOL_3)
    }

    /// Calls the non-standard `const char* SYMBOL(void)` and copies the returned text.
    fn description_from(&self, symbol: &str) -> Result<String, Error> {
        let mut sym = symbol.as_bytes().to_vec();
        sym.push(0);
        // SAFETY: the symbol is documented as
        // `const char* SYMBOL(void)`.
        let f = unsafe {
            self.lib
                .get::<unsafe extern "C" fn() -> *const c_char>(&sym)
        }
        .map_err(|e| Error::Library {
            path: self.path.clone(),
            message: format!("does not export {symbol}: {e}"),
        })?;
        // SAFETY: the function takes no arguments and returns a pointer to a
        // static NUL-terminated string owned by the library (or NULL).
        let ptr = unsafe { f() };
        if ptr.is_null() {
            return Err(Error::Library {
                path: self.path.clone(),
                message: format!("{symbol}() returned NULL"),
            });
        }
        // SAFETY: non-null, NUL-terminated, static for the library's lifetime
        // (and the library is never unloaded).
        let text = unsafe { CStr::from_ptr(ptr) };
        text.to_str()
            .map(str::to_owned)
            .map_err(|e| Error::Library {
                path: self.path.clone(),
                message: format!("{symbol}() returned invalid UTF-8: {e}"),
            })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A system library that certainly exports no fmi2 symbols.
    fn libc_path() -> Option<&'static Path> {
        [
            "/lib/x86_64-linux-gnu/libc.so.6",
            "/usr/lib/x86_64-linux-gnu/libc.so.6",
            "/lib64/libc.so.6",
            "/usr/lib64/libc.so.6",
        ]
        .iter()
        .map(Path::new)
        .find(|p| p.exists())
    }

    #[test]
    fn non_library_file_is_an_error_not_a_panic() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("fake.so");
        std::fs::write(&p, b"not an ELF file").unwrap();
        let err = FmuLibrary::open(&p).err().expect("must fail");
        assert!(err.to_string().contains("cannot load library"), "{err}");
        assert!(FmuLibrary::open(&dir.path().join("absent.so")).is_err());
    }

    #[test]
    fn system_library_misses_all_fmi_symbols() {
        let Some(p) = libc_path() else {
            eprintln!("no libc.so.6 found: skipped");
            return;
        };
        let lib = FmuLibrary::open(p).unwrap();
        assert!(lib.has_symbol("malloc"));
        assert_eq!(lib.missing_symbols().len(), REQUIRED_SYMBOLS.len());
        let err = lib.model_description_xml().unwrap_err();
        assert!(err.to_string().contains(MODEL_DESCRIPTION_SYMBOL), "{err}");
    }

    /// With `PACKAGING_TEST_LIB=/path/to/libfmu_x.so` this checks a real FMU
    /// library; otherwise it is skipped.
    #[test]
    fn real_fmu_library_if_given() {
        let Some(p) = std::env::var_os("PACKAGING_TEST_LIB") else {
            eprintln!("PACKAGING_TEST_LIB not set: skipped");
            return;
        };
        let lib = FmuLibrary::open(Path::new(&p)).unwrap();
        assert_eq!(lib.missing_symbols(), Vec::<&str>::new());
        let xml = lib.model_description_xml().unwrap();
        let md = modeldescription::FmiModelDescription::from_xml(&xml).unwrap();
        assert_eq!(md.validate(), Vec::<String>::new());
    }
}
