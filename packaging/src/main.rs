//! `packaging`: builds, checks and zips the FMI 2.0 co-simulation `.fmu`s.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{anyhow, bail, Context, Result};
use packaging::builder::{build, find_workspace_root, BuildOptions, Profile};
use packaging::check::{check_fmu_file, summary, summary3};
use packaging::Platform;

const USAGE: &str = "\
usage:
  packaging build [--profile release|debug] [--dist DIR] [--only CRATE]
                  [--no-cargo] [--target-dir DIR] [--workspace DIR]
                  [--platform-dir PLATFORM=DIR]... [--max-glibc X.Y|any]
  packaging check [--no-load] [--max-glibc X.Y|any] FILE.fmu...
  packaging describe LIBRARY OUT.xml

build: cargo-builds the FMU crates, checks each library (modelDescription
       from fmi2csModelDescription(), validation, exported fmi2* functions,
       GUID) and writes dist/<modelIdentifier>.fmu. --platform-dir adds the
       libraries built for PLATFORM (linux64, win64, aarch64-linux) from DIR
       (linux64 defaults to <target>/<profile>).
check: checks archive entries (FMI 2.0 or FMI 3.0), the modelDescription.xml, every binary
       statically (format, exported fmi2* functions, imported libraries,
       glibc versions), and (unless --no-load) dlopens the linux64 binary and
       compares its description, and compares the description each binary
       embeds (fmi2csEmbeddedModelDescription) with the archive's.
       --max-glibc: the highest GLIBC_ symbol version a Linux binary may need
       (default 2.17; any: not checked).
describe: dlopens a library of this platform and writes the description its
       fmi2csModelDescription() generates to OUT.xml (what the platform builds
       of scripts/platforms.sh embed); an OUT.xml that already holds it is
       not written again (the platform builds would rebuild on its new mtime).";

fn parse_glibc(v: &str) -> Result<Option<(u32, u32)>> {
    if v == "any" {
        return Ok(None);
    }
    let (a, b) = v
        .split_once('.')
        .ok_or_else(|| anyhow!("--max-glibc needs X.Y or any, not {v:?}"))?;
    Ok(Some((
        a.parse().context("--max-glibc major")?,
        b.parse().context("--max-glibc minor")?,
    )))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

fn run(args: &[String]) -> Result<ExitCode> {
    match args.first().map(String::as_str) {
        Some("build") => cmd_build(&args[1..]),
        Some("check") => cmd_check(&args[1..]),
        Some("describe") => cmd_describe(&args[1..]),
        Some("-h" | "--help" | "help") => {
            println!("{USAGE}");
            Ok(ExitCode::SUCCESS)
        }
        _ => {
            eprintln!("{USAGE}");
            Ok(ExitCode::from(2))
        }
    }
}

fn value<'a>(it: &mut impl Iterator<Item = &'a String>, flag: &str) -> Result<&'a String> {
    it.next().ok_or_else(|| anyhow!("{flag} needs a value"))
}

fn cmd_build(args: &[String]) -> Result<ExitCode> {
    let mut profile = Profile::Release;
    let mut dist: Option<PathBuf> = None;
    let mut only = None;
    let mut run_cargo = true;
    let mut target_dir: Option<PathBuf> = None;
    let mut workspace: Option<PathBuf> = None;
    let mut platform_dirs = std::collections::BTreeMap::new();
    let mut max_glibc = Some(packaging::binary::GLIBC_BASELINE);
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--profile" => {
                let v = value(&mut it, a)?;
                profile = Profile::parse(v)
                    .ok_or_else(|| anyhow!("--profile must be release or debug, not {v:?}"))?;
            }
            "--dist" => dist = Some(value(&mut it, a)?.into()),
            "--only" => only = Some(value(&mut it, a)?.clone()),
            "--no-cargo" => run_cargo = false,
            "--target-dir" => target_dir = Some(value(&mut it, a)?.into()),
            "--workspace" => workspace = Some(value(&mut it, a)?.into()),
            "--platform-dir" => {
                let v = value(&mut it, a)?;
                let (name, dir) = v
                    .split_once('=')
                    .ok_or_else(|| anyhow!("--platform-dir needs PLATFORM=DIR, not {v:?}"))?;
                let platform = Platform::from_folder(name).ok_or_else(|| {
                    anyhow!(
                        "--platform-dir: unknown platform {name:?} (linux64, win64, aarch64-linux)"
                    )
                })?;
                platform_dirs.insert(platform, PathBuf::from(dir));
            }
            "--max-glibc" => max_glibc = parse_glibc(value(&mut it, a)?)?,
            _ => bail!("unknown argument {a:?}\n{USAGE}"),
        }
    }
    let cwd = std::env::current_dir().context("cannot read the current directory")?;
    let ws = match workspace {
        Some(w) => cwd.join(w),
        None => find_workspace_root(&cwd)
            .ok_or_else(|| anyhow!("no cargo workspace above {}", cwd.display()))?,
    };
    let mut opts = BuildOptions::for_workspace(&ws);
    opts.profile = profile;
    opts.only = only;
    opts.run_cargo = run_cargo;
    if let Some(d) = dist {
        opts.dist = cwd.join(d);
    }
    if let Some(t) = target_dir {
        opts.target_dir = cwd.join(t);
    }
    opts.platform_dirs = platform_dirs
        .into_iter()
        .map(|(p, d)| (p, cwd.join(d)))
        .collect();
    opts.max_glibc = max_glibc;
    let built = build(&opts, &mut |line| eprintln!("{line}"))?;
    for p in &built {
        println!("{}", p.fmu_path.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn cmd_describe(args: &[String]) -> Result<ExitCode> {
    let [lib, out] = args else {
        bail!("describe needs a library and an output file\n{USAGE}");
    };
    let library = packaging::library::FmuLibrary::open(std::path::Path::new(lib))
        .with_context(|| format!("cannot load {lib}"))?;
    let xml = library
        .model_description_xml()
        .with_context(|| format!("{lib}: no model description"))?;
    packaging::write_if_changed(std::path::Path::new(out), xml.as_bytes())
        .with_context(|| format!("cannot write {out}"))?;
    Ok(ExitCode::SUCCESS)
}

fn cmd_check(args: &[String]) -> Result<ExitCode> {
    let mut load = true;
    let mut files = Vec::new();
    let mut max_glibc = Some(packaging::binary::GLIBC_BASELINE);
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--no-load" => load = false,
            "--max-glibc" => max_glibc = parse_glibc(value(&mut it, a)?)?,
            s if s.starts_with('-') => bail!("unknown argument {a:?}\n{USAGE}"),
            _ => files.push(PathBuf::from(a)),
        }
    }
    if files.is_empty() {
        bail!("check needs an .fmu file\n{USAGE}");
    }
    let mut failed = false;
    for f in &files {
        let report = check_fmu_file(f, load, max_glibc)
            .with_context(|| format!("cannot check {}", f.display()))?;
        println!("== {}", f.display());
        if let Some(md) = &report.model_description {
            print!("{}", summary(md));
        }
        if let Some(md) = &report.model_description3 {
            print!("{}", summary3(md));
        }
        let folders: Vec<&str> = report
            .platforms
            .iter()
            .map(|p| {
                if report.model_description3.is_some() {
                    p.fmi3_folder()
                } else {
                    p.folder()
                }
            })
            .collect();
        println!("platforms:   {}", folders.join(" "));
        for w in &report.warnings {
            println!("warning: {w}");
        }
        for e in &report.errors {
            println!("error: {e}");
        }
        if report.is_ok() {
            println!("OK{}", if load { "" } else { " (binary not loaded)" });
        } else {
            println!("FAILED: {} problem(s)", report.errors.len());
            failed = true;
        }
    }
    Ok(if failed {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}
