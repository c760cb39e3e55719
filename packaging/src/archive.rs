//! Deterministic writing and reading of `.fmu` (zip) archives.

use std::collections::BTreeMap;
use std::io::{Cursor, Read, Write};
use std::path::{Path, PathBuf};

use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipArchive, ZipWriter};

use crate::{binary_entry_for, Error, Platform};

/// Deflate level used for every entry (fixed for reproducibility).
pub const DEFLATE_LEVEL: i64 = 6;
/// Unix permissions of regular entries.
pub const FILE_MODE: u32 = 0o644;
/// Unix permissions of the shared library.
pub const BINARY_MODE: u32 = 0o755;

/// Everything that goes into one `.fmu`.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct FmuContents {
    pub model_identifier: String,
    /// Written as `modelDescription.xml`, byte for byte.
    pub model_description_xml: String,
    /// One shared library per platform, written as
    /// `binaries/<platform folder>/<modelIdentifier>.<so|dll>`.
    pub binaries: BTreeMap<Platform, Vec<u8>>,
    /// Written as `documentation/index.html` when `Some`.
    pub documentation_html: Option<String>,
    /// Files below `resources/`: path relative to `resources/` with `/`
    /// separators, and content.
    pub resources: BTreeMap<String, Vec<u8>>,
    /// An FMI 3.0 archive: the binaries go into the FMI 3.0 platform-tuple folders
    /// (`binaries/x86_64-linux/`, …) instead of FMI 2.0's (`binaries/linux64/`, …).
    pub fmi3: bool,
}

impl FmuContents {
    /// All archive entries (name → (bytes, mode)), sorted by name.
    pub fn entries(&self) -> BTreeMap<String, (&[u8], u32)> {
        let mut e: BTreeMap<String, (&[u8], u32)> = BTreeMap::new();
        e.insert(
            "modelDescription.xml".into(),
            (self.model_description_xml.as_bytes(), FILE_MODE),
        );
        for (platform, binary) in &self.binaries {
            let name = if self.fmi3 {
                crate::binary_entry3_for(*platform, &self.model_identifier)
            } else {
                binary_entry_for(*platform, &self.model_identifier)
            };
            e.insert(name, (binary, BINARY_MODE));
        }
        if let Some(html) = &self.documentation_html {
            e.insert(
                "documentation/index.html".into(),
                (html.as_bytes(), FILE_MODE),
            );
        }
        for (rel, data) in &self.resources {
            e.insert(format!("resources/{rel}"), (data, FILE_MODE));
        }
        e
    }

    /// The zip archive as bytes. Deterministic: entries sorted by name, all
    /// timestamps 1980-01-01 00:00:00, modes 0644 (0755 for the binary),
    /// deflate level [`DEFLATE_LEVEL`], no extra fields, no comment.
    pub fn to_zip_bytes(&self) -> Result<Vec<u8>, Error> {
        for rel in self.resources.keys() {
            check_entry_name(rel).map_err(|m| Error::Other(format!("resource {rel:?}: {m}")))?;
        }
        let mut zw = ZipWriter::new(Cursor::new(Vec::new()));
        for (name, (data, mode)) in self.entries() {
            let opts = SimpleFileOptions::default()
                .compression_method(CompressionMethod::Deflated)
                .compression_level(Some(DEFLATE_LEVEL))
                .last_modified_time(DateTime::default())
                .unix_permissions(mode)
                .large_file(false);
            zw.start_file(name.as_str(), opts)?;
            zw.write_all(data)
                .map_err(|e| Error::io(format!("<zip entry {name}>"), e))?;
        }
        Ok(zw.finish()?.into_inner())
    }

    /// Writes the archive to `path` (via a temporary file and a rename, so a
    /// failed run never leaves a truncated `.fmu`). Creates parent dirs.
    pub fn write_to(&self, path: &Path) -> Result<(), Error> {
        let bytes = self.to_zip_bytes()?;
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
        }
        let mut tmp = path.as_os_str().to_owned();
        tmp.push(".tmp");
        let tmp = PathBuf::from(tmp);
        std::fs::write(&tmp, &bytes).map_err(|e| Error::io(&tmp, e))?;
        std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
    }
}

/// Problems with an archive entry name (absolute, `..`, backslashes, empty
/// components), `Ok` if it is a clean relative path.
pub fn check_entry_name(name: &str) -> Result<(), String> {
    if name.contains('\\') {
        return Err("contains a backslash".into());
    }
    if name.starts_with('/') {
        return Err("is an absolute path".into());
    }
    let comps: Vec<&str> = name.trim_end_matches('/').split('/').collect();
    if comps
        .iter()
        .any(|c| c.is_empty() || *c == "." || *c == "..")
    {
        return Err("has an empty, '.' or '..' path component".into());
    }
    Ok(())
}

/// Reads every regular file under `dir` (recursively) into a map of
/// `/`-separated relative path → content. `Ok(empty)` if `dir` is absent.
pub fn read_resources(dir: &Path) -> Result<BTreeMap<String, Vec<u8>>, Error> {
    let mut out = BTreeMap::new();
    if !dir.exists() {
        return Ok(out);
    }
    fn walk(base: &Path, dir: &Path, out: &mut BTreeMap<String, Vec<u8>>) -> Result<(), Error> {
        let mut entries: Vec<_> = std::fs::read_dir(dir)
            .map_err(|e| Error::io(dir, e))?
            .collect::<Result<_, _>>()
            .map_err(|e| Error::io(dir, e))?;
        entries.sort_by_key(|e| e.file_name());
        for entry in entries {
            let path = entry.path();
            let meta = std::fs::metadata(&path).map_err(|e| Error::io(&path, e))?;
            if meta.is_dir() {
                walk(base, &path, out)?;
            } else if meta.is_file() {
                let rel = path
                    .strip_prefix(base)
                    .map_err(|e| Error::Other(format!("{}: {e}", path.display())))?;
                let rel: Vec<String> = rel
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect();
                let data = std::fs::read(&path).map_err(|e| Error::io(&path, e))?;
                out.insert(rel.join("/"), data);
            }
        }
        Ok(())
    }
    walk(dir, dir, &mut out)?;
    Ok(out)
}

/// Reads all entries of an archive (directories are skipped), by name.
pub fn read_zip_entries(bytes: &[u8]) -> Result<BTreeMap<String, Vec<u8>>, Error> {
    let mut za = ZipArchive::new(Cursor::new(bytes))?;
    let mut out = BTreeMap::new();
    for i in 0..za.len() {
        let mut f = za.by_index(i)?;
        if f.is_dir() {
            continue;
        }
        let name = f.name().to_string();
        let mut data = Vec::with_capacity(f.size() as usize);
        f.read_to_end(&mut data)
            .map_err(|e| Error::io(format!("<zip entry {name}>"), e))?;
        out.insert(name, data);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn contents() -> FmuContents {
        let mut resources = BTreeMap::new();
        resources.insert("z.txt".to_string(), b"last".to_vec());
        resources.insert("sub/table.csv".to_string(), b"t,x\n0,1\n".to_vec());
        FmuContents {
            fmi3: false,
            model_identifier: "demo".into(),
            model_description_xml: "<fmiModelDescription/>\n".into(),
            binaries: [
                (
                    Platform::Linux64,
                    (0..5000u32).map(|i| (i % 251) as u8).collect(),
                ),
                (Platform::Win64, b"MZ".to_vec()),
            ]
            .into(),
            documentation_html: Some("<html></html>".into()),
            resources,
        }
    }

    #[test]
    fn zip_is_byte_identical_for_same_inputs() {
        let a = contents().to_zip_bytes().unwrap();
        std::thread::sleep(std::time::Duration::from_millis(1100));
        let b = contents().to_zip_bytes().unwrap();
        assert_eq!(a, b);
        // and via the file system
        let dir = tempfile::tempdir().unwrap();
        let (p1, p2) = (dir.path().join("a.fmu"), dir.path().join("x/b.fmu"));
        contents().write_to(&p1).unwrap();
        contents().write_to(&p2).unwrap();
        assert_eq!(std::fs::read(&p1).unwrap(), std::fs::read(&p2).unwrap());
        assert_eq!(std::fs::read(&p1).unwrap(), a);
        // changing content changes the archive
        let mut c = contents();
        c.binaries.get_mut(&Platform::Linux64).unwrap()[0] ^= 1;
        assert_ne!(c.to_zip_bytes().unwrap(), a);
    }

    #[test]
    fn layout_order_times_and_modes() {
        let bytes = contents().to_zip_bytes().unwrap();
        let mut za = ZipArchive::new(Cursor::new(&bytes)).unwrap();
        let names: Vec<String> = (0..za.len())
            .map(|i| za.by_index(i).unwrap().name().to_string())
            .collect();
        assert_eq!(
            names,
            vec![
                "binaries/linux64/demo.so",
                "binaries/win64/demo.dll",
                "documentation/index.html",
                "modelDescription.xml",
                "resources/sub/table.csv",
                "resources/z.txt",
            ]
        );
        for i in 0..za.len() {
            let f = za.by_index(i).unwrap();
            assert_eq!(f.compression(), CompressionMethod::Deflated);
            let t = f.last_modified().unwrap();
            assert_eq!((t.year(), t.month(), t.day()), (1980, 1, 1));
            assert_eq!((t.hour(), t.minute(), t.second()), (0, 0, 0));
            let mode = f.unix_mode().unwrap() & 0o777;
            if f.name().starts_with("binaries/") {
                assert_eq!(mode, 0o755);
            } else {
                assert_eq!(mode, 0o644);
            }
        }
        let entries = read_zip_entries(&bytes).unwrap();
        assert_eq!(entries["resources/sub/table.csv"], b"t,x\n0,1\n");
        assert_eq!(
            entries["binaries/linux64/demo.so"],
            contents().binaries[&Platform::Linux64]
        );
        assert_eq!(entries["binaries/win64/demo.dll"], b"MZ");
    }

    #[test]
    fn resources_are_read_recursively_and_sorted() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir_all(dir.path().join("b/c")).unwrap();
        std::fs::write(dir.path().join("b/c/d.bin"), [1u8, 2]).unwrap();
        std::fs::write(dir.path().join("a.txt"), "A").unwrap();
        let r = read_resources(dir.path()).unwrap();
        let keys: Vec<&str> = r.keys().map(String::as_str).collect();
        assert_eq!(keys, vec!["a.txt", "b/c/d.bin"]);
        assert!(read_resources(&dir.path().join("absent"))
            .unwrap()
            .is_empty());
    }

    #[test]
    fn bad_entry_names_are_rejected() {
        assert!(check_entry_name("a/b.txt").is_ok());
        assert!(check_entry_name("a\\b").is_err());
        assert!(check_entry_name("/etc/passwd").is_err());
        assert!(check_entry_name("../x").is_err());
        assert!(check_entry_name("a//b").is_err());
        let mut c = contents();
        c.resources.insert("../evil".into(), vec![]);
        assert!(c.to_zip_bytes().is_err());
    }
}
