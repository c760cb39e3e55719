//! `packaging build`: cargo build, then check and package each FMU library.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::archive::{read_resources, FmuContents};
use crate::binary::check_binary;
use crate::check::{check_guid, check_library, check_model_description, check_model_description3};
use crate::html::render_documentation;
use crate::library::FmuLibrary;
use crate::{binary_entry_for, Error, FmuCrate, Platform, FMU_CRATES};

/// Cargo profile of the libraries to package.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Profile {
    Release,
    Debug,
}

impl Profile {
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "release" => Some(Profile::Release),
            "debug" | "dev" => Some(Profile::Debug),
            _ => None,
        }
    }

    /// Sub-directory of the target directory.
    pub fn dir(self) -> &'static str {
        match self {
            Profile::Release => "release",
            Profile::Debug => "debug",
        }
    }
}

/// Options of [`build`].
#[derive(Debug, Clone)]
pub struct BuildOptions {
    pub workspace: PathBuf,
    /// Cargo's target directory (libraries in `<target>/<profile>/`,
    /// resources in `<target>/fmu-resources/<modelIdentifier>/`).
    pub target_dir: PathBuf,
    pub profile: Profile,
    /// Output directory of the `.fmu` files.
    pub dist: PathBuf,
    /// Package only this crate.
    pub only: Option<String>,
    /// Run `cargo build` first (`false` with `--no-cargo`).
    pub run_cargo: bool,
    /// Directories holding the libraries built for each platform (`--platform-dir
    /// PLATFORM=DIR`); linux64 defaults to `<target>/<profile>/`. Every platform listed is
    /// packaged.
    pub platform_dirs: BTreeMap<Platform, PathBuf>,
    /// The highest `GLIBC_` symbol version the Linux libraries may need (`None`: any).
    pub max_glibc: Option<(u32, u32)>,
}

impl BuildOptions {
    /// Defaults for a workspace: `$CARGO_TARGET_DIR` or `<ws>/target`,
    /// release, `<ws>/dist`, all crates, run cargo.
    pub fn for_workspace(workspace: &Path) -> Self {
        BuildOptions {
            workspace: workspace.to_path_buf(),
            target_dir: default_target_dir(workspace),
            profile: Profile::Release,
            dist: workspace.join("dist"),
            only: None,
            run_cargo: true,
            platform_dirs: BTreeMap::new(),
            max_glibc: Some(crate::binary::GLIBC_BASELINE),
        }
    }
}

/// One packaged FMU.
#[derive(Debug, Clone)]
pub struct Packaged {
    pub model_identifier: String,
    pub fmu_path: PathBuf,
    /// The FMI 3.0 archive of the same binaries (`<dist>/fmi3/<modelIdentifier>.fmu`).
    pub fmu3_path: PathBuf,
    pub model_description: modeldescription::FmiModelDescription,
    pub resource_count: usize,
}

/// The nearest ancestor of `start` (itself included) whose `Cargo.toml` has a
/// `[workspace]` table.
pub fn find_workspace_root(start: &Path) -> Option<PathBuf> {
    start.ancestors().find_map(|d| {
        let toml = std::fs::read_to_string(d.join("Cargo.toml")).ok()?;
        toml.lines()
            .any(|l| l.trim() == "[workspace]")
            .then(|| d.to_path_buf())
    })
}

/// `$CARGO_TARGET_DIR` (relative to the workspace if relative) or `<ws>/target`.
pub fn default_target_dir(workspace: &Path) -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(d) if !d.is_empty() => workspace.join(d),
        _ => workspace.join("target"),
    }
}

/// The FMU crates to build: those of [`FMU_CRATES`] present in the workspace
/// (filtered by `only`), plus a notice for each one skipped.
pub fn select_crates(
    workspace: &Path,
    only: Option<&str>,
) -> Result<(Vec<&'static FmuCrate>, Vec<String>), Error> {
    if let Some(o) = only {
        let Some(c) = FMU_CRATES.iter().find(|c| c.name == o) else {
            let known: Vec<&str> = FMU_CRATES.iter().map(|c| c.name).collect();
            return Err(Error::Other(format!(
                "--only {o}: not an FMU crate (known: {})",
                known.join(", ")
            )));
        };
        if !workspace.join(c.dir).join("Cargo.toml").is_file() {
            return Err(Error::Other(format!(
                "--only {o}: crate not found in the workspace ({}/Cargo.toml missing)",
                c.dir
            )));
        }
        return Ok((vec![c], Vec::new()));
    }
    let mut selected = Vec::new();
    let mut notices = Vec::new();
    for c in FMU_CRATES {
        if workspace.join(c.dir).join("Cargo.toml").is_file() {
            selected.push(c);
        } else {
            notices.push(format!(
                "notice: skipping {}: not in the workspace yet ({}/Cargo.toml missing)",
                c.name, c.dir
            ));
        }
    }
    Ok((selected, notices))
}

/// Runs `cargo build [--release] -p A -p B ...` in the workspace.
pub fn run_cargo_build(
    workspace: &Path,
    target_dir: &Path,
    profile: Profile,
    crates: &[&FmuCrate],
) -> Result<(), Error> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(&cargo);
    cmd.arg("build").current_dir(workspace);
    if profile == Profile::Release {
        cmd.arg("--release");
    }
    for c in crates {
        cmd.arg("-p").arg(c.name);
    }
    cmd.env("CARGO_TARGET_DIR", target_dir);
    let status = cmd
        .status()
        .map_err(|e| Error::io(PathBuf::from(&cargo), e))?;
    if status.success() {
        Ok(())
    } else {
        Err(Error::Other(format!("cargo build failed ({status})")))
    }
}

/// Checks one built FMU library and writes `<dist>/<modelIdentifier>.fmu`.
///
/// Steps: dlopen the linux64 library `lib_path`, `fmi2csModelDescription()`, parse +
/// `validate()`, all required `fmi2*` symbols, GUID = `guid_from_content`, the static
/// checks of [`check_binary`] for it and for each library of `others` (the same crate built
/// for other platforms), generate `documentation/index.html`, collect
/// `<resources_root>/<modelIdentifier>/**`, write the deterministic zip.
pub fn package_library(
    lib_path: &Path,
    others: &BTreeMap<Platform, PathBuf>,
    max_glibc: Option<(u32, u32)>,
    resources_root: &Path,
    dist: &Path,
) -> Result<Packaged, Error> {
    let context = lib_path.display().to_string();
    let lib = FmuLibrary::open(lib_path)?;
    let xml = lib.model_description_xml()?;
    let md = check_model_description(&xml).map_err(|problems| Error::Problems {
        context: format!("{context}: invalid modelDescription.xml"),
        problems,
    })?;
    let mut problems = check_library(&lib, None);
    problems.extend(check_guid(&md));
    if !problems.is_empty() {
        return Err(Error::Problems { context, problems });
    }
    let id = md
        .model_identifier()
        .ok_or_else(|| Error::Other(format!("{context}: no CoSimulation/@modelIdentifier")))?
        .to_string();
    let mut binaries = BTreeMap::new();
    binaries.insert(
        Platform::Linux64,
        std::fs::read(lib_path).map_err(|e| Error::io(lib_path, e))?,
    );
    for (platform, path) in others {
        if *platform != Platform::Linux64 {
            binaries.insert(
                *platform,
                std::fs::read(path).map_err(|e| Error::io(path, e))?,
            );
        }
    }
    for (platform, data) in &binaries {
        problems.extend(check_binary(
            *platform,
            &binary_entry_for(*platform, &id),
            data,
            max_glibc,
        ));
    }
    if !problems.is_empty() {
        return Err(Error::Problems { context, problems });
    }
    let resources = read_resources(&resources_root.join(&id))?;
    let resource_count = resources.len();
    let xml3 = fmi3_description(&lib, &md).map_err(|problems| Error::Problems {
        context: format!("{context}: FMI 3.0"),
        problems,
    })?;
    let mut contents = FmuContents {
        fmi3: false,
        model_identifier: id.clone(),
        model_description_xml: xml,
        binaries,
        documentation_html: Some(render_documentation(&md)),
        resources,
    };
    let fmu_path = dist.join(format!("{id}.fmu"));
    contents.write_to(&fmu_path)?;
    // the FMI 3.0 archive: the same binaries, resources and variable documentation
    contents.fmi3 = true;
    contents.model_description_xml = xml3;
    let fmu3_path = dist.join("fmi3").join(format!("{id}.fmu"));
    contents.write_to(&fmu3_path)?;
    Ok(Packaged {
        model_identifier: id,
        fmu_path,
        fmu3_path,
        model_description: md,
        resource_count,
    })
}

/// The FMI 3.0 description the library generates, after the checks of
/// [`check_model_description3`]: the FMI 3.0 symbols are exported, the text parses as an FMI
/// 3.0 description and validates, its instantiationToken is the FMI 2.0 GUID of `md` and its
/// variables are `md`'s (same names, value references and causalities) plus `time`. The schema
/// itself is checked by `fmpy validate` in the test suite.
fn fmi3_description(
    lib: &FmuLibrary,
    md: &modeldescription::FmiModelDescription,
) -> Result<String, Vec<String>> {
    let missing: Vec<&str> = crate::REQUIRED_SYMBOLS_3
        .iter()
        .copied()
        .filter(|s| !lib.has_symbol(s))
        .collect();
    if !missing.is_empty() {
        return Err(vec![format!(
            "the library does not export {}",
            missing.join(", ")
        )]);
    }
    let xml = lib
        .model_description_xml3()
        .map_err(|e| vec![e.to_string()])?;
    check_model_description3(&xml, md)?;
    Ok(xml)
}

/// The whole `packaging build`. `log` receives progress lines and notices.
pub fn build(opts: &BuildOptions, log: &mut dyn FnMut(&str)) -> Result<Vec<Packaged>, Error> {
    let (crates, notices) = select_crates(&opts.workspace, opts.only.as_deref())?;
    for n in &notices {
        log(n);
    }
    if crates.is_empty() {
        return Err(Error::Other(
            "no FMU crate found in the workspace: nothing to package".into(),
        ));
    }
    if opts.run_cargo {
        let names: Vec<&str> = crates.iter().map(|c| c.name).collect();
        log(&format!(
            "cargo build ({}) -p {}",
            opts.profile.dir(),
            names.join(" -p ")
        ));
        run_cargo_build(&opts.workspace, &opts.target_dir, opts.profile, &crates)?;
    }
    let lib_dir = opts
        .platform_dirs
        .get(&Platform::Linux64)
        .cloned()
        .unwrap_or_else(|| opts.target_dir.join(opts.profile.dir()));
    let resources_root = opts.target_dir.join("fmu-resources");
    let mut out = Vec::new();
    for c in crates {
        let lib_path = lib_dir.join(c.lib_file);
        let mut others = BTreeMap::new();
        for (platform, dir) in &opts.platform_dirs {
            if *platform == Platform::Linux64 {
                continue;
            }
            let p = dir.join(c.lib_file_for(*platform));
            if !p.is_file() {
                return Err(Error::Other(format!(
                    "{}: {} library {} not found",
                    c.name,
                    platform.folder(),
                    p.display()
                )));
            }
            others.insert(*platform, p);
        }
        if !lib_path.is_file() {
            return Err(Error::Other(format!(
                "{}: library {} not found{}",
                c.name,
                lib_path.display(),
                if opts.run_cargo {
                    ""
                } else {
                    " (built without --no-cargo first?)"
                }
            )));
        }
        let p = package_library(
            &lib_path,
            &others,
            opts.max_glibc,
            &resources_root,
            &opts.dist,
        )?;
        let platforms: Vec<&str> = std::iter::once("linux64")
            .chain(others.keys().map(|p| p.folder()))
            .collect();
        log(&format!(
            "{}: {} variables, {} resource file(s), binaries {} -> {} and {} (FMI 3.0)",
            c.name,
            p.model_description.model_variables.variables.len(),
            p.resource_count,
            platforms.join(" "),
            p.fmu_path.display(),
            p.fmu3_path.display()
        ));
        out.push(p);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crates_absent_from_workspace_are_skipped_with_a_notice() {
        let ws = tempfile::tempdir().unwrap();
        std::fs::write(ws.path().join("Cargo.toml"), "[workspace]\nmembers = []\n").unwrap();
        std::fs::create_dir_all(ws.path().join("fmu-plant")).unwrap();
        std::fs::write(ws.path().join("fmu-plant/Cargo.toml"), "").unwrap();
        let (sel, notices) = select_crates(ws.path(), None).unwrap();
        assert_eq!(sel.len(), 1);
        assert_eq!(sel[0].name, "fmu-plant");
        assert_eq!(notices.len(), 1);
        assert!(notices[0].contains("fmu-controller"));
        assert_eq!(
            select_crates(ws.path(), Some("fmu-plant")).unwrap().0.len(),
            1
        );
        assert!(select_crates(ws.path(), Some("fmu-controller")).is_err());
        assert!(select_crates(ws.path(), Some("nope")).is_err());

        let sub = ws.path().join("fmu-plant");
        assert_eq!(find_workspace_root(&sub).unwrap(), ws.path());
    }

    #[test]
    fn build_without_libraries_fails_cleanly() {
        let ws = tempfile::tempdir().unwrap();
        std::fs::create_dir_all(ws.path().join("fmu-plant")).unwrap();
        std::fs::write(ws.path().join("fmu-plant/Cargo.toml"), "").unwrap();
        let mut opts = BuildOptions::for_workspace(ws.path());
        opts.target_dir = ws.path().join("target");
        opts.run_cargo = false;
        let mut lines = Vec::new();
        let err = build(&opts, &mut |l| lines.push(l.to_string())).unwrap_err();
        assert!(
            err.to_string().contains("libfmu_plant.so not found"),
            "{err}"
        );
        assert!(lines.iter().any(|l| l.contains("skipping fmu-controller")));
    }

    #[test]
    fn package_library_rejects_a_non_library() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("libfmu_plant.so");
        std::fs::write(&p, b"junk").unwrap();
        let err = package_library(
            &p,
            &BTreeMap::new(),
            None,
            dir.path(),
            &dir.path().join("dist"),
        )
        .unwrap_err();
        assert!(err.to_string().contains("cannot load library"), "{err}");
        assert!(!dir.path().join("dist").exists());
    }

    #[test]
    fn profiles() {
        assert_eq!(Profile::parse("release"), Some(Profile::Release));
        assert_eq!(Profile::parse("debug").unwrap().dir(), "debug");
        assert_eq!(Profile::parse("fast"), None);
    }
}
