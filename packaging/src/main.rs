//! `packaging`: builds, checks and zips the FMI 2.0 co-simulation `.fmu`s.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{anyhow, bail, Context, Result};
use packaging::builder::{build, find_workspace_root, BuildOptions, Profile};
use packaging::check::{check_fmu_file, summary};

const USAGE: &str = "\
usage:
  packaging build [--profile release|debug] [--dist DIR] [--only CRATE]
                  [--no-cargo] [--target-dir DIR] [--workspace DIR]
  packaging check [--no-load] FILE.fmu...

build: cargo-builds the FMU crates, checks each library (modelDescription
       from fmi2csModelDescription(), validation, exported fmi2* functions,
       GUID) and writes dist/<modelIdentifier>.fmu.
check: checks archive entries, the modelDescription.xml, and (unless
       --no-load) dlopens the binary and compares its description.";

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
    let built = build(&opts, &mut |line| eprintln!("{line}"))?;
    for p in &built {
        println!("{}", p.fmu_path.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn cmd_check(args: &[String]) -> Result<ExitCode> {
    let mut load = true;
    let mut files = Vec::new();
    for a in args {
        match a.as_str() {
            "--no-load" => load = false,
            s if s.starts_with('-') => bail!("unknown argument {a:?}\n{USAGE}"),
            _ => files.push(PathBuf::from(a)),
        }
    }
    if files.is_empty() {
        bail!("check needs an .fmu file\n{USAGE}");
    }
    let mut failed = false;
    for f in &files {
        let report =
            check_fmu_file(f, load).with_context(|| format!("cannot check {}", f.display()))?;
        println!("== {}", f.display());
        if let Some(md) = &report.model_description {
            print!("{}", summary(md));
        }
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
