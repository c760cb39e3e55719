//! Static inspection of the shipped FMU binaries (ELF and PE) without loading them: their
//! platform, exported functions, imported libraries and glibc symbol versions, read from the
//! object file's tables with the `object` crate. This is how binaries of other platforms
//! (win64, aarch64-linux) are checked on the build machine.

use std::collections::BTreeSet;

use object::read::elf::{Dyn, FileHeader};
use object::{elf, Architecture, BinaryFormat, Object, ObjectSection};

use crate::{Platform, EMBEDDED_DESCRIPTION_SYMBOL, MODEL_DESCRIPTION_SYMBOL, REQUIRED_SYMBOLS};

/// The oldest glibc the Linux binaries must load on (the manylinux2014 baseline).
pub const GLIBC_BASELINE: (u32, u32) = (2, 17);

/// Shared libraries a Linux binary may depend on (`DT_NEEDED`): the C runtime of glibc and
/// the unwinder. Names are compared without the version suffix (`libc.so.6` → `libc`).
pub const ALLOWED_ELF_LIBRARIES: &[&str] = &[
    "libc",
    "libm",
    "libpthread",
    "libdl",
    "librt",
    "libgcc_s",
    "ld-linux-x86-64",
    "ld-linux-aarch64",
];

/// DLLs a Windows binary may import: system DLLs present on every Windows 10 or newer (no
/// libgcc or winpthread DLL, which would have to be shipped). Compared case-insensitively.
pub const ALLOWED_PE_LIBRARIES: &[&str] = &[
    "kernel32.dll",
    "msvcrt.dll",
    "ntdll.dll",
    "userenv.dll",
    "ws2_32.dll",
    "bcryptprimitives.dll",
    "api-ms-win-core-synch-l1-2-0.dll",
];

/// What [`inspect`] reads from a binary.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct BinaryInfo {
    /// The platform its format and architecture belong to (`None`: none of ours).
    pub platform: Option<Platform>,
    /// Names of the exported (defined, global) functions and data.
    pub exports: BTreeSet<String>,
    /// Libraries it needs: ELF `DT_NEEDED` entries or PE import-table DLL names.
    pub libraries: BTreeSet<String>,
    /// The highest `GLIBC_x.y` symbol version it requires (ELF only).
    pub max_glibc: Option<(u32, u32)>,
}

/// Parses `GLIBC_2.17` into `(2, 17)` (`GLIBC_PRIVATE` and others: `None`).
fn glibc_version(name: &str) -> Option<(u32, u32)> {
    let v = name.strip_prefix("GLIBC_")?;
    let mut it = v.split('.');
    let major = it.next()?.parse().ok()?;
    let minor = it.next().map_or(Some(0), |m| m.parse().ok())?;
    Some((major, minor))
}

/// Reads platform, exports, needed libraries and glibc versions of an ELF or PE file.
pub fn inspect(data: &[u8]) -> Result<BinaryInfo, String> {
    let file = object::File::parse(data).map_err(|e| format!("not an object file: {e}"))?;
    let mut info = BinaryInfo {
        platform: match (file.format(), file.architecture(), file.is_64()) {
            (BinaryFormat::Elf, Architecture::X86_64, true) => Some(Platform::Linux64),
            (BinaryFormat::Elf, Architecture::Aarch64, true) => Some(Platform::Aarch64Linux),
            (BinaryFormat::Pe, Architecture::X86_64, true) => Some(Platform::Win64),
            _ => None,
        },
        ..BinaryInfo::default()
    };
    for e in file.exports().map_err(|e| format!("export table: {e}"))? {
        info.exports
            .insert(String::from_utf8_lossy(e.name()).into_owned());
    }
    match file.format() {
        BinaryFormat::Pe => {
            for i in file.imports().map_err(|e| format!("import table: {e}"))? {
                info.libraries
                    .insert(String::from_utf8_lossy(i.library()).into_owned());
            }
        }
        // 32-bit files are none of our platforms (`platform == None`)
        BinaryFormat::Elf if file.is_64() => read_elf64(data, &mut info)?,
        _ => {}
    }
    Ok(info)
}

/// The bytes of the exported data symbol [`EMBEDDED_DESCRIPTION_SYMBOL`] up to its NUL, read
/// from the section holding its address (ELF or PE; the address of a PE export includes the
/// image base, as the sections' addresses do). `Ok(None)`: the symbol is not exported;
/// `Ok(Some(empty))`: the binary carries no description.
pub fn embedded_description(data: &[u8]) -> Result<Option<Vec<u8>>, String> {
    let file = object::File::parse(data).map_err(|e| format!("not an object file: {e}"))?;
    let exports = file.exports().map_err(|e| format!("export table: {e}"))?;
    let Some(export) = exports
        .iter()
        .find(|e| e.name() == EMBEDDED_DESCRIPTION_SYMBOL.as_bytes())
    else {
        return Ok(None);
    };
    let address = export.address();
    let section = file
        .sections()
        .find(|s| (s.address()..s.address().saturating_add(s.size())).contains(&address))
        .ok_or_else(|| format!("{EMBEDDED_DESCRIPTION_SYMBOL}: no section holds {address:#x}"))?;
    let bytes = section
        .data()
        .map_err(|e| format!("{EMBEDDED_DESCRIPTION_SYMBOL}: section data: {e}"))?;
    let start = usize::try_from(address - section.address())
        .ok()
        .filter(|o| *o <= bytes.len())
        .ok_or_else(|| format!("{EMBEDDED_DESCRIPTION_SYMBOL}: {address:#x} is not in the file"))?;
    let rest = &bytes[start..];
    let end = rest
        .iter()
        .position(|b| *b == 0)
        .ok_or_else(|| format!("{EMBEDDED_DESCRIPTION_SYMBOL}: no terminating NUL"))?;
    Ok(Some(rest[..end].to_vec()))
}

/// `DT_NEEDED` and the `GLIBC_*` version needs of a 64-bit ELF file.
fn read_elf64(data: &[u8], info: &mut BinaryInfo) -> Result<(), String> {
    let header = elf::FileHeader64::<object::Endianness>::parse(data).map_err(|e| e.to_string())?;
    let endian = header.endian().map_err(|e| e.to_string())?;
    let sections = header
        .sections(endian, data)
        .map_err(|e| format!("section table: {e}"))?;
    if let Some((dyns, link)) = sections
        .dynamic(endian, data)
        .map_err(|e| format!("dynamic section: {e}"))?
    {
        let strings = sections
            .strings(endian, data, link)
            .map_err(|e| format!("dynamic strings: {e}"))?;
        for d in dyns {
            if d.tag32(endian) == Some(elf::DT_NEEDED) {
                let name = d.string(endian, strings).map_err(|e| e.to_string())?;
                info.libraries
                    .insert(String::from_utf8_lossy(name).into_owned());
            }
        }
    }
    if let Some((mut needs, link)) = sections
        .gnu_verneed(endian, data)
        .map_err(|e| format!("version needs: {e}"))?
    {
        let strings = sections
            .strings(endian, data, link)
            .map_err(|e| format!("version strings: {e}"))?;
        while let Some((_, mut aux)) = needs.next().map_err(|e| e.to_string())? {
            while let Some(a) = aux.next().map_err(|e| e.to_string())? {
                let name = a.name(endian, strings).map_err(|e| e.to_string())?;
                if let Some(v) = glibc_version(&String::from_utf8_lossy(name)) {
                    info.max_glibc = info.max_glibc.max(Some(v));
                }
            }
        }
    }
    Ok(())
}

/// Whether a needed library is allowed on `platform`.
pub fn library_allowed(platform: Platform, library: &str) -> bool {
    match platform {
        Platform::Win64 => ALLOWED_PE_LIBRARIES
            .iter()
            .any(|a| a.eq_ignore_ascii_case(library)),
        Platform::Linux64 | Platform::Aarch64Linux => {
            let stem = library.split(".so").next().unwrap_or(library);
            ALLOWED_ELF_LIBRARIES.contains(&stem)
        }
    }
}

/// Checks a binary stored for `platform` (`entry` names it in the messages): it is an object
/// file of that platform, exports every required `fmi2*` function and
/// `fmi2csModelDescription`, imports only the allowed libraries and (Linux) needs no
/// `GLIBC_` version above `max_glibc` (normally [`GLIBC_BASELINE`]; `None`: not checked).
/// Returns the problems found.
pub fn check_binary(
    platform: Platform,
    entry: &str,
    data: &[u8],
    max_glibc: Option<(u32, u32)>,
) -> Vec<String> {
    let info = match inspect(data) {
        Ok(i) => i,
        Err(e) => return vec![format!("{entry}: {e}")],
    };
    let mut problems = Vec::new();
    if info.platform != Some(platform) {
        problems.push(format!(
            "{entry}: not a {} binary (found {})",
            platform.folder(),
            info.platform
                .map_or("another format or architecture", |p| p.folder())
        ));
        return problems;
    }
    let missing: Vec<&str> = REQUIRED_SYMBOLS
        .iter()
        .chain(std::iter::once(&MODEL_DESCRIPTION_SYMBOL))
        .copied()
        .filter(|s| !info.exports.contains(*s))
        .collect();
    if !missing.is_empty() {
        problems.push(format!(
            "{entry} does not export {} required function(s): {}",
            missing.len(),
            missing.join(", ")
        ));
    }
    let foreign: Vec<&str> = info
        .libraries
        .iter()
        .map(String::as_str)
        .filter(|l| !library_allowed(platform, l))
        .collect();
    if !foreign.is_empty() {
        problems.push(format!(
            "{entry} needs libraries outside the allowed system set: {}",
            foreign.join(", ")
        ));
    }
    if let (Some(v), Some(max)) = (info.max_glibc, max_glibc) {
        if v > max {
            problems.push(format!(
                "{entry} needs GLIBC_{}.{}, above the baseline {}.{}",
                v.0, v.1, max.0, max.1
            ));
        }
    }
    problems
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glibc_versions_parse() {
        assert_eq!(glibc_version("GLIBC_2.17"), Some((2, 17)));
        assert_eq!(glibc_version("GLIBC_2.2.5"), Some((2, 2)));
        assert_eq!(glibc_version("GLIBC_2.34"), Some((2, 34)));
        assert!(glibc_version("GLIBC_2.34") > Some(GLIBC_BASELINE));
        assert_eq!(glibc_version("GLIBC_PRIVATE"), None);
        assert_eq!(glibc_version("GCC_3.0"), None);
    }

    #[test]
    fn allowed_libraries() {
        assert!(library_allowed(Platform::Linux64, "libc.so.6"));
        assert!(library_allowed(Platform::Aarch64Linux, "libgcc_s.so.1"));
        assert!(library_allowed(Platform::Linux64, "ld-linux-x86-64.so.2"));
        assert!(!library_allowed(Platform::Linux64, "libstdc++.so.6"));
        assert!(library_allowed(Platform::Win64, "KERNEL32.dll"));
        assert!(!library_allowed(Platform::Win64, "libgcc_s_seh-1.dll"));
        assert!(!library_allowed(Platform::Win64, "libwinpthread-1.dll"));
    }

    #[test]
    fn junk_is_an_error_not_a_panic() {
        let p = check_binary(
            Platform::Win64,
            "binaries/win64/x.dll",
            b"MZ junk",
            Some(GLIBC_BASELINE),
        );
        assert_eq!(p.len(), 1, "{p:?}");
        assert!(p[0].contains("not an object file"), "{p:?}");
        let e = embedded_description(b"\x7fELF junk").unwrap_err();
        assert!(e.contains("not an object file"), "{e}");
    }

    /// An object file without the data export has no embedded description (the shipped
    /// binaries' are compared in tests/python/test_platforms.py, on every platform).
    #[test]
    fn a_binary_without_the_export_embeds_nothing() {
        let Ok(exe) = std::env::current_exe().and_then(std::fs::read) else {
            return;
        };
        assert_eq!(embedded_description(&exe), Ok(None));
    }

    /// The running test executable is an x86-64 (or aarch64) Linux ELF file: its platform,
    /// libraries and glibc needs are read; it exports no fmi2 functions.
    #[test]
    fn the_test_executable_is_read() {
        let Ok(exe) = std::env::current_exe().and_then(std::fs::read) else {
            return;
        };
        let info = inspect(&exe).unwrap();
        let host = if cfg!(target_arch = "aarch64") {
            Platform::Aarch64Linux
        } else {
            Platform::Linux64
        };
        if cfg!(target_os = "linux") {
            assert_eq!(info.platform, Some(host));
            assert!(info.libraries.iter().any(|l| l.starts_with("libc.so")));
            assert!(info.max_glibc.is_some());
            let p = check_binary(host, "exe", &exe, Some(GLIBC_BASELINE));
            assert!(p.iter().any(|m| m.contains("fmi2DoStep")), "{p:?}");
            // this machine's glibc (2.36 on the build machine) is above the baseline
            let above = info.max_glibc > Some(GLIBC_BASELINE);
            assert_eq!(
                p.iter().any(|m| m.contains("above the baseline")),
                above,
                "{p:?}"
            );
            let p = check_binary(host, "exe", &exe, None);
            assert!(!p.iter().any(|m| m.contains("above the baseline")), "{p:?}");
            let p = check_binary(Platform::Win64, "exe", &exe, None);
            assert!(p[0].contains("not a win64 binary"), "{p:?}");
        }
    }
}
