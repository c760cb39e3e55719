//! Builds, checks and zips the FMI 2.0 co-simulation `.fmu` archives.
//!
//! The FMUs are known only through their generated descriptions: every FMU
//! shared library exports, besides the `fmi2*` functions, the non-standard
//! `const char* fmi2csModelDescription(void)` which returns its
//! `modelDescription.xml`. See the crate README for the commands, the checks,
//! the archive layout and the determinism guarantees.

use std::path::PathBuf;

pub mod archive;
pub mod binary;
pub mod builder;
pub mod check;
pub mod html;
pub mod library;

/// The FMU crates of the workspace: one table for the whole tool.
pub const FMU_CRATES: &[FmuCrate] = &[
    FmuCrate {
        name: "fmu-plant",
        dir: "fmu-plant",
        lib_file: "libfmu_plant.so",
        lib_name: "fmu_plant",
    },
    FmuCrate {
        name: "fmu-controller",
        dir: "fmu-controller",
        lib_file: "libfmu_controller.so",
        lib_name: "fmu_controller",
    },
];

/// One FMU crate: a cargo package building a `cdylib`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FmuCrate {
    /// Cargo package name (`-p NAME`).
    pub name: &'static str,
    /// Directory relative to the workspace root.
    pub dir: &'static str,
    /// File name of the built library in `target/<profile>/` (linux64).
    pub lib_file: &'static str,
    /// Cargo's library name (`lib<name>.so` on Linux, `<name>.dll` on Windows).
    pub lib_name: &'static str,
}

impl FmuCrate {
    /// File name of the library cargo builds for `platform`.
    pub fn lib_file_for(&self, platform: Platform) -> String {
        match platform {
            Platform::Linux64 | Platform::Aarch64Linux => format!("lib{}.so", self.lib_name),
            Platform::Win64 => format!("{}.dll", self.lib_name),
        }
    }
}

/// The non-standard symbol returning the NUL-terminated modelDescription.xml.
pub const MODEL_DESCRIPTION_SYMBOL: &str = "fmi2csModelDescription";

/// The non-standard function returning the generated FMI 3.0 modelDescription.xml
/// (`fmi_cs::export_fmi3!`).
pub const MODEL_DESCRIPTION_SYMBOL_3: &str = "fmi3csModelDescription";

/// Functions of `fmi3Functions.h` (FMI 3.0.1) every FMU library exports for its FMI 3.0
/// archive: the common, co-simulation and Model Exchange ones (fmpy resolves all of them).
pub const REQUIRED_SYMBOLS_3: &[&str] = &[
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3ActivateModelPartition",
];

/// The non-standard data symbol holding the NUL-terminated model description the binary was
/// built to carry (a lone NUL: none), read from the file without loading it
/// (`fmi_cs::export_fmi2!`).
pub const EMBEDDED_DESCRIPTION_SYMBOL: &str = "fmi2csEmbeddedModelDescription";

/// Functions of `fmi2Functions.h` every FMU library must export: the common
/// and co-simulation ones, plus the model-exchange ones that importers such
/// as fmpy resolve unconditionally.
pub const REQUIRED_SYMBOLS: &[&str] = &[
    // common
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    // co-simulation
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
    // model exchange
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
];

/// Platform directory of the host binary (the one `packaging` dlopens).
pub const PLATFORM: &str = "linux64";

/// A platform the FMUs ship a binary for.
///
/// FMI 2.0.4 (section 2.3, "FMU Distribution") standardizes the folders `win32`, `win64`,
/// `linux32`, `linux64`, `darwin32`, `darwin64` and lets vendors introduce further names.
/// 64-bit ARM Linux has no standard FMI 2.0 folder (`linux64` means x86-64 to every tool
/// that reads it), so its binary goes into `aarch64-linux`, the FMI 3.0 platform tuple of
/// that machine (FMI 3.0 section 2.5.1.4), the name the FMI Reference FMUs use as well.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Platform {
    /// x86-64 Linux, glibc 2.17 or newer.
    Linux64,
    /// x86-64 Windows (a DLL that imports only system DLLs).
    Win64,
    /// 64-bit ARM Linux, glibc 2.17 or newer.
    Aarch64Linux,
}

impl Platform {
    pub const ALL: [Platform; 3] = [Platform::Linux64, Platform::Win64, Platform::Aarch64Linux];

    /// Folder below `binaries/` in the archive.
    pub fn folder(self) -> &'static str {
        match self {
            Platform::Linux64 => "linux64",
            Platform::Win64 => "win64",
            Platform::Aarch64Linux => "aarch64-linux",
        }
    }

    /// The FMI 3.0 platform tuple of the folder below `binaries/` (FMI 3.0 section 2.5.1.4).
    pub fn fmi3_folder(self) -> &'static str {
        match self {
            Platform::Linux64 => "x86_64-linux",
            Platform::Win64 => "x86_64-windows",
            Platform::Aarch64Linux => "aarch64-linux",
        }
    }

    /// File extension of the shared library.
    pub fn extension(self) -> &'static str {
        match self {
            Platform::Linux64 | Platform::Aarch64Linux => "so",
            Platform::Win64 => "dll",
        }
    }

    /// The platform of a `binaries/` folder name.
    pub fn from_folder(folder: &str) -> Option<Platform> {
        Platform::ALL.into_iter().find(|p| p.folder() == folder)
    }

    /// Cargo's target triple of the platform.
    pub fn rust_target(self) -> &'static str {
        match self {
            Platform::Linux64 => "x86_64-unknown-linux-gnu",
            Platform::Win64 => "x86_64-pc-windows-gnu",
            Platform::Aarch64Linux => "aarch64-unknown-linux-gnu",
        }
    }
}

/// Path of the binary inside the archive for a platform and a model identifier.
/// Path of a platform's binary inside an FMI 3.0 archive.
pub fn binary_entry3_for(platform: Platform, model_identifier: &str) -> String {
    format!(
        "binaries/{}/{model_identifier}.{}",
        platform.fmi3_folder(),
        platform.extension()
    )
}

pub fn binary_entry_for(platform: Platform, model_identifier: &str) -> String {
    format!(
        "binaries/{}/{model_identifier}.{}",
        platform.folder(),
        platform.extension()
    )
}

/// Path of the linux64 binary inside the archive for a model identifier.
pub fn binary_entry(model_identifier: &str) -> String {
    binary_entry_for(Platform::Linux64, model_identifier)
}

/// Errors of the packaging library.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    // The causes are part of the messages (and deliberately not exposed as
    // `source()`), so that printing an error chain shows each cause once.
    #[error("{path}: {cause}")]
    Io {
        path: PathBuf,
        cause: std::io::Error,
    },
    #[error("zip: {0}")]
    Zip(zip::result::ZipError),
    #[error("cannot load library {path}: {cause}")]
    Load {
        path: PathBuf,
        cause: libloading::Error,
    },
    #[error("{path}: {message}")]
    Library { path: PathBuf, message: String },
    #[error("{context}:\n{}", bullet_list(.problems))]
    Problems {
        context: String,
        problems: Vec<String>,
    },
    #[error("{0}")]
    Other(String),
}

impl Error {
    pub(crate) fn io(path: impl Into<PathBuf>, cause: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            cause,
        }
    }
}

impl From<zip::result::ZipError> for Error {
    fn from(e: zip::result::ZipError) -> Self {
        Error::Zip(e)
    }
}

fn bullet_list(items: &[String]) -> String {
    items
        .iter()
        .map(|p| format!("  - {p}"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Writes `bytes` to `path` unless the file already holds exactly these bytes; returns whether
/// it wrote. The model descriptions the platform builds embed are read through
/// `cargo:rerun-if-changed` (by modification time): rewriting the same bytes would rebuild
/// the FMU crates of every platform.
pub fn write_if_changed(path: &std::path::Path, bytes: &[u8]) -> Result<bool, Error> {
    if std::fs::read(path).ok().as_deref() == Some(bytes) {
        return Ok(false);
    }
    std::fs::write(path, bytes).map_err(|e| Error::io(path, e))?;
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::write_if_changed;

    #[test]
    fn write_if_changed_leaves_an_identical_file_alone() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("d.xml");
        assert!(
            write_if_changed(&p, b"<a/>").unwrap(),
            "a new file is written"
        );
        let before = std::fs::metadata(&p).unwrap().modified().unwrap();
        std::thread::sleep(std::time::Duration::from_millis(20));
        assert!(
            !write_if_changed(&p, b"<a/>").unwrap(),
            "the same bytes are not"
        );
        assert_eq!(std::fs::metadata(&p).unwrap().modified().unwrap(), before);
        assert!(write_if_changed(&p, b"<b/>").unwrap(), "other bytes are");
        assert_eq!(std::fs::read(&p).unwrap(), b"<b/>");
        assert!(write_if_changed(&dir.path().join("no/such/dir/x"), b"x").is_err());
    }
}
