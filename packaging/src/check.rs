//! Checks of model descriptions, FMU libraries and `.fmu` archives.

use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;

use modeldescription::{fmi3, guid_from_content, Causality, FmiModelDescription};

use crate::archive::{check_entry_name, read_zip_entries};
use crate::binary::check_binary;
use crate::library::FmuLibrary;
use crate::{
    binary_entry, binary_entry3_for, binary_entry_for, Error, Platform, EMBEDDED_DESCRIPTION_SYMBOL,
};

/// Outcome of a check: errors make it fail, warnings are only reported.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Report {
    pub errors: Vec<String>,
    pub warnings: Vec<String>,
    /// The parsed description, if it could be parsed (an FMI 2.0 archive).
    pub model_description: Option<FmiModelDescription>,
    /// The parsed FMI 3.0 description, if the archive is an FMI 3.0 one and it could be parsed.
    pub model_description3: Option<fmi3::FmiModelDescription>,
    /// The platforms the archive carries a binary for.
    pub platforms: Vec<Platform>,
}

impl Report {
    pub fn is_ok(&self) -> bool {
        self.errors.is_empty()
    }
}

/// Parses and validates a modelDescription.xml text. `Err` carries the list
/// of problems (parse error, `validate()` findings, missing CoSimulation).
/// The GUID is checked separately with [`check_guid`].
pub fn check_model_description(xml: &str) -> Result<FmiModelDescription, Vec<String>> {
    let md = FmiModelDescription::from_xml(xml).map_err(|e| vec![e.to_string()])?;
    let mut problems = md.validate();
    if md.co_simulation.is_none() {
        problems.push("the description has no CoSimulation element".into());
    }
    if problems.is_empty() {
        Ok(md)
    } else {
        Err(problems)
    }
}

/// Parses and validates an FMI 3.0 modelDescription.xml text ([`modeldescription::fmi3`])
/// generated from the same variable table as the FMI 2.0 description `md2`. `Err` carries the
/// list of problems: a parse error, the `validate()` findings, and what does not match `md2`:
/// fmiVersion not `3.0`, no CoSimulation, an `instantiationToken` that is not `md2`'s GUID,
/// another `modelIdentifier`, a variable of `md2` missing or with another value reference or
/// causality, or a variable besides those and the independent variable.
pub fn check_model_description3(
    xml: &str,
    md2: &FmiModelDescription,
) -> Result<fmi3::FmiModelDescription, Vec<String>> {
    let md = fmi3::FmiModelDescription::from_xml(xml).map_err(|e| vec![e.to_string()])?;
    let mut problems = md.validate();
    if md.fmi_version != "3.0" {
        problems.push(format!(
            "the FMI 3.0 description has fmiVersion \"{}\", not \"3.0\"",
            md.fmi_version
        ));
    }
    if md.instantiation_token != md2.guid {
        problems.push(format!(
            "the FMI 3.0 description's instantiationToken \"{}\" is not the FMI 2.0 GUID {}",
            md.instantiation_token, md2.guid
        ));
    }
    match (md.model_identifier(), md2.model_identifier()) {
        (None, _) => problems.push("the FMI 3.0 description has no CoSimulation element".into()),
        (Some(a), Some(b)) if a != b => problems.push(format!(
            "the FMI 3.0 modelIdentifier \"{a}\" is not the FMI 2.0 one \"{b}\""
        )),
        _ => {}
    }
    for v2 in &md2.model_variables.variables {
        match md.variable_by_name(&v2.name) {
            None => problems.push(format!(
                "the FMI 2.0 variable \"{}\" is missing from the FMI 3.0 description",
                v2.name
            )),
            Some(v3) => {
                if v3.value_reference() != v2.value_reference {
                    problems.push(format!(
                        "the variable \"{}\" has value reference {} in the FMI 3.0 description \
                         but {} in the FMI 2.0 one",
                        v2.name,
                        v3.value_reference(),
                        v2.value_reference
                    ));
                }
                if v3.causality() != fmi3::Causality::from(v2.causality) {
                    problems.push(format!(
                        "the variable \"{}\" has causality \"{}\" in the FMI 3.0 description \
                         but \"{}\" in the FMI 2.0 one",
                        v2.name,
                        v3.causality().as_str(),
                        v2.causality.as_str()
                    ));
                }
            }
        }
    }
    for v3 in &md.model_variables.variables {
        let in_md2 = md2
            .model_variables
            .variables
            .iter()
            .any(|v2| v2.name == v3.name());
        if !in_md2 && v3.causality() != fmi3::Causality::Independent {
            problems.push(format!(
                "the FMI 3.0 variable \"{}\" is not in the FMI 2.0 description",
                v3.name()
            ));
        }
    }
    if problems.is_empty() {
        Ok(md)
    } else {
        Err(problems)
    }
}

/// `Some(problem)` if the GUID is not [`guid_from_content`] of the description.
pub fn check_guid(md: &FmiModelDescription) -> Option<String> {
    let expected = guid_from_content(md);
    (md.guid != expected).then(|| {
        format!(
            "guid \"{}\" does not match the content-derived GUID \"{expected}\"",
            md.guid
        )
    })
}

/// Checks a loaded FMU library: all [`crate::REQUIRED_SYMBOLS`] exported,
/// and (if `expected_xml` is given) its `fmi2csModelDescription()` text
/// equals `expected_xml` byte for byte. Returns the problems found.
pub fn check_library(lib: &FmuLibrary, expected_xml: Option<&str>) -> Vec<String> {
    let mut problems = Vec::new();
    let missing = lib.missing_symbols();
    if !missing.is_empty() {
        problems.push(format!(
            "{} does not export {} required FMI 2.0 function(s): {}",
            lib.path().display(),
            missing.len(),
            missing.join(", ")
        ));
    }
    if let Some(expected) = expected_xml {
        match lib.model_description_xml() {
            Err(e) => problems.push(e.to_string()),
            Ok(actual) if actual != expected => {
                let at = actual
                    .bytes()
                    .zip(expected.bytes())
                    .position(|(a, b)| a != b)
                    .unwrap_or(actual.len().min(expected.len()));
                problems.push(format!(
                    "the library's {}() text differs from the archive's modelDescription.xml \
                     (first difference at byte {at}; library {} bytes, archive {} bytes)",
                    crate::MODEL_DESCRIPTION_SYMBOL,
                    actual.len(),
                    expected.len()
                ));
            }
            Ok(_) => {}
        }
    }
    problems
}

/// Checks the entries of an archive without loading a binary: entry names,
/// `modelDescription.xml` (parse, validate, GUID), the binary
/// `binaries/linux64/<modelIdentifier>.so` (required), every file below `binaries/` (a
/// known platform folder and the library name of that platform), `documentation/index.html`.
/// The binaries themselves are checked by [`check_binaries`].
pub fn check_entries(entries: &BTreeMap<String, Vec<u8>>) -> Report {
    let mut r = Report::default();
    for name in entries.keys() {
        if let Err(m) = check_entry_name(name) {
            r.errors.push(format!("archive entry {name:?} {m}"));
        }
    }
    let Some(xml) = entries.get("modelDescription.xml") else {
        r.errors
            .push("the archive has no modelDescription.xml at its root".into());
        return r;
    };
    let xml = match std::str::from_utf8(xml) {
        Ok(s) => s,
        Err(e) => {
            r.errors
                .push(format!("modelDescription.xml is not valid UTF-8: {e}"));
            return r;
        }
    };
    if modeldescription::fmi_version_of(xml).is_ok_and(|v| v.starts_with("3.")) {
        check_entries3(entries, xml, &mut r);
        return r;
    }
    let md = match check_model_description(xml) {
        Ok(md) => md,
        Err(problems) => {
            r.errors.extend(
                problems
                    .into_iter()
                    .map(|p| format!("modelDescription.xml: {p}")),
            );
            // still parse it for the summary, if possible
            r.model_description = FmiModelDescription::from_xml(xml).ok();
            return r;
        }
    };
    if let Some(p) = check_guid(&md) {
        r.warnings.push(p);
    }
    if let Some(id) = md.model_identifier() {
        let bin = binary_entry(id);
        if !entries.contains_key(&bin) {
            r.errors.push(format!("the archive has no {bin}"));
        }
        for (name, data) in entries.range("binaries/".to_string()..) {
            let Some(rest) = name.strip_prefix("binaries/") else {
                break;
            };
            let platform = rest
                .split_once('/')
                .and_then(|(folder, _)| Platform::from_folder(folder));
            match platform {
                Some(p) if *name == binary_entry_for(p, id) => {
                    if data.is_empty() {
                        r.errors.push(format!("{name} is empty"));
                    }
                    r.platforms.push(p);
                }
                _ => r.errors.push(format!(
                    "unexpected archive entry {name} (binaries are \
                     binaries/{{linux64,win64,aarch64-linux}}/{id}.{{so,dll}})"
                )),
            }
        }
    }
    r.platforms.sort();
    if !entries.contains_key("documentation/index.html") {
        r.warnings
            .push("the archive has no documentation/index.html".into());
    }
    r.model_description = Some(md);
    r
}

/// [`check_entries`] of an FMI 3.0 archive: `modelDescription.xml` parses as an FMI 3.0
/// description and validates, `binaries/x86_64-linux/<modelIdentifier>.so` exists, every file
/// below `binaries/` is the library of a known platform in its FMI 3.0 platform-tuple folder.
fn check_entries3(entries: &BTreeMap<String, Vec<u8>>, xml: &str, r: &mut Report) {
    let md = match fmi3::FmiModelDescription::from_xml(xml) {
        Ok(md) => md,
        Err(e) => {
            r.errors.push(format!("modelDescription.xml: {e}"));
            return;
        }
    };
    r.errors.extend(
        md.validate()
            .into_iter()
            .map(|p| format!("modelDescription.xml: {p}")),
    );
    match md.model_identifier() {
        None => r
            .errors
            .push("modelDescription.xml: the description has no CoSimulation element".into()),
        Some(id) => {
            let bin = binary_entry3_for(Platform::Linux64, id);
            if !entries.contains_key(&bin) {
                r.errors.push(format!("the archive has no {bin}"));
            }
            for (name, data) in entries.range("binaries/".to_string()..) {
                if !name.starts_with("binaries/") {
                    break;
                }
                match Platform::ALL
                    .into_iter()
                    .find(|p| *name == binary_entry3_for(*p, id))
                {
                    Some(p) => {
                        if data.is_empty() {
                            r.errors.push(format!("{name} is empty"));
                        }
                        r.platforms.push(p);
                    }
                    None => r.errors.push(format!(
                        "unexpected archive entry {name} (binaries are \
                         binaries/{{x86_64-linux,x86_64-windows,aarch64-linux}}/{id}.{{so,dll}})"
                    )),
                }
            }
        }
    }
    r.platforms.sort();
    if !entries.contains_key("documentation/index.html") {
        r.warnings
            .push("the archive has no documentation/index.html".into());
    }
    r.model_description3 = Some(md);
}

/// The FMI 3.0 counterpart of [`check_embedded_description`]: the binary embeds the FMI 2.0
/// description of its table, and the archive's FMI 3.0 description `xml` must be the one of
/// the same table ([`check_model_description3`]).
fn check_embedded_description3(
    platform: Platform,
    entry: &str,
    data: &[u8],
    xml: &str,
) -> Result<Option<String>, Vec<String>> {
    let embedded = crate::binary::embedded_description(data)
        .map_err(|e| vec![format!("{entry}: {e}")])?
        .ok_or_else(|| {
            vec![format!(
                "{entry} does not export {EMBEDDED_DESCRIPTION_SYMBOL}"
            )]
        })?;
    if embedded.is_empty() {
        let what = format!("{entry} carries no embedded model description");
        return if platform == Platform::Linux64 {
            Ok(Some(format!(
                "{what}; it is compared by loading it (unless --no-load)"
            )))
        } else {
            Err(vec![format!(
                "{what}: it can only be compared on its platform"
            )])
        };
    }
    let md2 = std::str::from_utf8(&embedded)
        .map_err(|e| e.to_string())
        .and_then(|t| FmiModelDescription::from_xml(t).map_err(|e| e.to_string()))
        .map_err(|e| vec![format!("{entry}: its embedded FMI 2.0 description: {e}")])?;
    check_model_description3(xml, &md2).map_err(|problems| {
        problems
            .into_iter()
            .map(|p| format!("{entry}: against its embedded FMI 2.0 description: {p}"))
            .collect::<Vec<_>>()
    })?;
    Ok(None)
}

/// Static checks of every binary of the archive (after [`check_entries`] found them), without
/// loading any: [`check_binary`] (object format and architecture of the folder, exported
/// functions, imported libraries, glibc symbol versions).
pub fn check_binaries(
    entries: &BTreeMap<String, Vec<u8>>,
    max_glibc: Option<(u32, u32)>,
    r: &mut Report,
) {
    if let Some(md3) = &r.model_description3 {
        let Some(id) = md3.model_identifier().map(str::to_string) else {
            return;
        };
        let xml = entries
            .get("modelDescription.xml")
            .map(|x| String::from_utf8_lossy(x).into_owned());
        let mut problems = Vec::new();
        for p in r.platforms.clone() {
            let name = binary_entry3_for(p, &id);
            if let Some(data) = entries.get(&name).filter(|d| !d.is_empty()) {
                problems.extend(check_binary(p, &name, data, max_glibc));
                if let Some(xml) = &xml {
                    match check_embedded_description3(p, &name, data, xml) {
                        Ok(Some(warning)) => r.warnings.push(warning),
                        Ok(None) => {}
                        Err(e) => problems.extend(e),
                    }
                }
            }
        }
        r.errors.extend(problems);
        return;
    }
    let Some(id) = r
        .model_description
        .as_ref()
        .and_then(|m| m.model_identifier())
    else {
        return;
    };
    let xml = entries.get("modelDescription.xml");
    let mut problems = Vec::new();
    for p in &r.platforms {
        let name = binary_entry_for(*p, id);
        if let Some(data) = entries.get(&name).filter(|d| !d.is_empty()) {
            problems.extend(check_binary(*p, &name, data, max_glibc));
            if let Some(xml) = xml {
                match check_embedded_description(*p, &name, data, xml) {
                    Ok(Some(warning)) => r.warnings.push(warning),
                    Ok(None) => {}
                    Err(e) => problems.push(e),
                }
            }
        }
    }
    r.errors.extend(problems);
}

/// Compares the description the binary `entry` of `platform` embeds
/// ([`crate::binary::embedded_description`]) with the archive's `xml`, byte for byte. A
/// binary without one is an error, except the linux64 one, which [`check_fmu_file`] loads
/// and compares (`Ok(Some(warning))`).
pub fn check_embedded_description(
    platform: Platform,
    entry: &str,
    data: &[u8],
    xml: &[u8],
) -> Result<Option<String>, String> {
    let embedded = crate::binary::embedded_description(data)
        .map_err(|e| format!("{entry}: {e}"))?
        .ok_or_else(|| format!("{entry} does not export {EMBEDDED_DESCRIPTION_SYMBOL}"))?;
    if embedded.is_empty() {
        let here = platform == Platform::Linux64;
        let what = format!(
            "{entry} carries no embedded model description (scripts/build.sh builds the shipped \
             binaries with one)"
        );
        return if here {
            Ok(Some(format!(
                "{what}; it is compared by loading it (unless --no-load)"
            )))
        } else {
            Err(format!("{what}: it can only be compared on its platform"))
        };
    }
    if embedded != xml {
        let at = embedded
            .iter()
            .zip(xml)
            .position(|(a, b)| a != b)
            .unwrap_or(embedded.len().min(xml.len()));
        return Err(format!(
            "{entry}: its embedded model description differs from the archive's \
             modelDescription.xml (first difference at byte {at}; embedded {} bytes, archive {} \
             bytes)",
            embedded.len(),
            xml.len()
        ));
    }
    Ok(None)
}

/// Full check of an `.fmu` file: [`check_entries`], [`check_binaries`] (glibc versions up
/// to `max_glibc`), then (if `load_binary`)
/// extract the binary into a temporary directory, `dlopen` it and
/// [`check_library`] against the archive's XML.
pub fn check_fmu_file(
    path: &Path,
    load_binary: bool,
    max_glibc: Option<(u32, u32)>,
) -> Result<Report, Error> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let entries = read_zip_entries(&bytes)?;
    let mut r = check_entries(&entries);
    if r.is_ok() {
        check_binaries(&entries, max_glibc, &mut r);
    }
    if !load_binary || !r.is_ok() {
        return Ok(r);
    }
    if r.model_description3.is_some() {
        load_and_compare3(&entries, &mut r)?;
        return Ok(r);
    }
    let Some(md) = &r.model_description else {
        return Ok(r);
    };
    let Some(id) = md.model_identifier() else {
        return Ok(r);
    };
    let bin = binary_entry(id);
    let (Some(data), Some(xml)) = (entries.get(&bin), entries.get("modelDescription.xml")) else {
        return Ok(r);
    };
    let xml = String::from_utf8_lossy(xml).into_owned();
    let dir = tempfile::tempdir().map_err(|e| Error::io(std::env::temp_dir(), e))?;
    let so = dir.path().join(format!("{id}.so"));
    std::fs::write(&so, data).map_err(|e| Error::io(&so, e))?;
    match FmuLibrary::open(&so) {
        Ok(lib) => r.errors.extend(check_library(&lib, Some(&xml))),
        Err(e) => r.errors.push(format!("{bin}: {e}")),
    }
    Ok(r)
}

/// The load step of [`check_fmu_file`] for an FMI 3.0 archive: extract
/// `binaries/x86_64-linux/<modelIdentifier>.so`, `dlopen` it, check its FMI 2.0 and FMI 3.0
/// exports, compare its `fmi3csModelDescription()` text byte for byte with the archive's, and
/// check that text against the FMI 2.0 description the library generates
/// ([`check_model_description3`]).
fn load_and_compare3(entries: &BTreeMap<String, Vec<u8>>, r: &mut Report) -> Result<(), Error> {
    let Some(id) = r
        .model_description3
        .as_ref()
        .and_then(|m| m.model_identifier())
        .map(str::to_string)
    else {
        return Ok(());
    };
    let bin = binary_entry3_for(Platform::Linux64, &id);
    let (Some(data), Some(xml)) = (entries.get(&bin), entries.get("modelDescription.xml")) else {
        return Ok(());
    };
    let xml = String::from_utf8_lossy(xml).into_owned();
    let dir = tempfile::tempdir().map_err(|e| Error::io(std::env::temp_dir(), e))?;
    let so = dir.path().join(format!("{id}.so"));
    std::fs::write(&so, data).map_err(|e| Error::io(&so, e))?;
    let lib = match FmuLibrary::open(&so) {
        Ok(lib) => lib,
        Err(e) => {
            r.errors.push(format!("{bin}: {e}"));
            return Ok(());
        }
    };
    r.errors.extend(check_library(&lib, None));
    let missing: Vec<&str> = crate::REQUIRED_SYMBOLS_3
        .iter()
        .copied()
        .filter(|s| !lib.has_symbol(s))
        .collect();
    if !missing.is_empty() {
        r.errors.push(format!(
            "{bin} does not export {} required FMI 3.0 function(s): {}",
            missing.len(),
            missing.join(", ")
        ));
    }
    match lib.model_description_xml3() {
        Err(e) => r.errors.push(e.to_string()),
        Ok(actual) if actual != xml => r.errors.push(format!(
            "the library's {}() text differs from the archive's modelDescription.xml \
             ({} bytes, archive {} bytes)",
            crate::MODEL_DESCRIPTION_SYMBOL_3,
            actual.len(),
            xml.len()
        )),
        Ok(_) => {}
    }
    match lib
        .model_description_xml()
        .map_err(|e| e.to_string())
        .and_then(|t| FmiModelDescription::from_xml(&t).map_err(|e| e.to_string()))
    {
        Err(e) => r
            .errors
            .push(format!("{bin}: its FMI 2.0 description: {e}")),
        Ok(md2) => {
            if let Err(problems) = check_model_description3(&xml, &md2) {
                r.errors.extend(problems);
            }
        }
    }
    Ok(())
}

/// A human-readable summary of an FMI 3.0 description: identity, interfaces and variable
/// counts.
pub fn summary3(md: &fmi3::FmiModelDescription) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "model:       {} (FMI {})", md.model_name, md.fmi_version);
    let _ = writeln!(s, "token:       {}", md.instantiation_token);
    if let Some(id) = md.model_identifier() {
        let _ = writeln!(s, "identifier:  {id}");
    }
    let interfaces: Vec<&str> = [
        md.co_simulation.as_ref().map(|_| "co-simulation"),
        md.model_exchange.as_ref().map(|_| "Model Exchange"),
        md.scheduled_execution
            .as_ref()
            .map(|_| "Scheduled Execution"),
    ]
    .into_iter()
    .flatten()
    .collect();
    let _ = writeln!(s, "interfaces:  {}", interfaces.join(", "));
    let ms = &md.model_structure;
    let _ = writeln!(
        s,
        "structure:   {} outputs, {} continuous states, {} event indicators",
        ms.outputs.len(),
        ms.continuous_state_derivatives.len(),
        ms.event_indicators.len()
    );
    let vars = &md.model_variables.variables;
    let count = |c: fmi3::Causality| vars.iter().filter(|v| v.causality() == c).count();
    let _ = writeln!(
        s,
        "variables:   {} ({} parameters, {} calculated parameters, {} inputs, {} outputs, {} locals, {} independent)",
        vars.len(),
        count(fmi3::Causality::Parameter),
        count(fmi3::Causality::CalculatedParameter),
        count(fmi3::Causality::Input),
        count(fmi3::Causality::Output),
        count(fmi3::Causality::Local),
        count(fmi3::Causality::Independent)
    );
    for v in vars {
        let _ = writeln!(
            s,
            "  {:<32} vr={:<5} {:<12} {:<19} {:<11} start={}",
            v.name(),
            v.value_reference(),
            v.type_name(),
            v.causality().as_str(),
            v.effective_variability().as_str(),
            v.start_text().unwrap_or_else(|| "-".into())
        );
    }
    s
}

/// A human-readable summary of a description: identity, capabilities and
/// variable counts.
pub fn summary(md: &FmiModelDescription) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "model:       {} (FMI {})", md.model_name, md.fmi_version);
    let _ = writeln!(s, "guid:        {}", md.guid);
    if let Some(cs) = &md.co_simulation {
        let _ = writeln!(s, "identifier:  {}", cs.model_identifier);
        let mut caps = Vec::new();
        for (k, v) in [
            (
                "variableStepSize",
                cs.can_handle_variable_communication_step_size,
            ),
            ("interpolateInputs", cs.can_interpolate_inputs),
            ("getSetFMUstate", cs.can_get_and_set_fmu_state),
            ("serializeFMUstate", cs.can_serialize_fmu_state),
            ("directionalDerivative", cs.provides_directional_derivative),
            (
                "onlyOncePerProcess",
                cs.can_be_instantiated_only_once_per_process,
            ),
            ("needsExecutionTool", cs.needs_execution_tool),
        ] {
            if v == Some(true) {
                caps.push(k);
            }
        }
        let _ = writeln!(
            s,
            "capabilities: {}",
            if caps.is_empty() {
                "none".to_string()
            } else {
                caps.join(", ")
            }
        );
    }
    let interfaces: Vec<&str> = [
        md.co_simulation.as_ref().map(|_| "co-simulation"),
        md.model_exchange.as_ref().map(|_| "Model Exchange"),
    ]
    .into_iter()
    .flatten()
    .collect();
    let _ = writeln!(s, "interfaces:  {}", interfaces.join(", "));
    if md.model_exchange.is_some() {
        let _ = writeln!(
            s,
            "states:      {} continuous, {} event indicators",
            md.model_structure.derivatives.len(),
            md.number_of_event_indicators.unwrap_or(0)
        );
    }
    if let Some(de) = &md.default_experiment {
        let f = |v: Option<f64>| {
            v.map(modeldescription::fmt::format_f64)
                .unwrap_or("-".into())
        };
        let _ = writeln!(
            s,
            "experiment:  start {} stop {} step {} tolerance {}",
            f(de.start_time),
            f(de.stop_time),
            f(de.step_size),
            f(de.tolerance)
        );
    }
    let vars = &md.model_variables.variables;
    let count = |c: Causality| vars.iter().filter(|v| v.causality == c).count();
    let _ = writeln!(
        s,
        "variables:   {} ({} parameters, {} calculated parameters, {} inputs, {} outputs, {} locals, {} independent)",
        vars.len(),
        count(Causality::Parameter),
        count(Causality::CalculatedParameter),
        count(Causality::Input),
        count(Causality::Output),
        count(Causality::Local),
        count(Causality::Independent)
    );
    for v in vars {
        let _ = writeln!(
            s,
            "  {:<32} vr={:<5} {:<12} {:<19} {:<11} start={}",
            v.name,
            v.value_reference,
            v.kind.type_name(),
            v.causality.as_str(),
            v.variability.as_str(),
            v.start_text().unwrap_or_else(|| "-".into())
        );
    }
    s
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::archive::FmuContents;
    use crate::html::render_documentation;

    /// A tiny but complete co-simulation description (GUID filled in below).
    pub(crate) const FIXTURE_XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Fixture &amp; &lt;test&gt;" guid="GUID" generationTool="hand">
  <CoSimulation modelIdentifier="fixture" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="1" description="force" causality="input" variability="continuous">
      <Real unit="N" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="x" valueReference="2" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="n" valueReference="1" causality="output" variability="discrete" initial="exact">
      <Integer start="3"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies="1"/>
      <Unknown index="3" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="2" dependencies="1"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"#;

    /// The fixture XML with its content GUID.
    pub(crate) fn fixture_xml() -> String {
        let md = FmiModelDescription::from_xml(FIXTURE_XML).unwrap();
        FIXTURE_XML.replace("GUID", &guid_from_content(&md))
    }

    pub(crate) fn fixture_md() -> FmiModelDescription {
        FmiModelDescription::from_xml(&fixture_xml()).unwrap()
    }

    fn fixture_contents() -> FmuContents {
        let md = fixture_md();
        FmuContents {
            fmi3: false,
            model_identifier: "fixture".into(),
            model_description_xml: fixture_xml(),
            binaries: [(Platform::Linux64, b"\x7fELF not really a library".to_vec())].into(),
            documentation_html: Some(render_documentation(&md)),
            resources: [("data.txt".to_string(), b"1 2 3".to_vec())].into(),
        }
    }

    fn entries(c: &FmuContents) -> BTreeMap<String, Vec<u8>> {
        read_zip_entries(&c.to_zip_bytes().unwrap()).unwrap()
    }

    #[test]
    fn fixture_is_valid() {
        assert_eq!(check_model_description(&fixture_xml()).err(), None);
        assert_eq!(check_guid(&fixture_md()), None);
    }

    /// The FMI 3.0 description of the fixture's table (value reference of `n` made 3, unique
    /// over all variables as FMI 3.0 requires) and the FMI 2.0 description it belongs to.
    fn fixture3() -> (String, FmiModelDescription) {
        let mut md2 = fixture_md();
        md2.model_variables.variables[2].value_reference = 3;
        let xml = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Fixture" instantiationToken="TOKEN">
  <CoSimulation modelIdentifier="fixture" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
  </UnitDefinitions>
  <ModelVariables>
    <Float64 name="u" valueReference="1" causality="input" variability="continuous" unit="N" start="0.5"/>
    <Float64 name="x" valueReference="2" causality="output" variability="continuous" initial="calculated"/>
    <Int32 name="n" valueReference="3" causality="output" variability="discrete" initial="exact" start="3"/>
    <Float64 name="time" valueReference="4" causality="independent" variability="continuous"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2" dependencies="1"/>
    <Output valueReference="3" dependencies=""/>
    <InitialUnknown valueReference="2" dependencies="1"/>
  </ModelStructure>
</fmiModelDescription>
"#
        .replace("TOKEN", &md2.guid);
        (xml, md2)
    }

    #[test]
    fn fmi3_description_is_checked_through_its_types() {
        let (xml, md2) = fixture3();
        let md3 = check_model_description3(&xml, &md2).unwrap();
        assert_eq!(md3.model_variables.variables.len(), 4);
        let refused = |from: &str, to: &str, needle: &str| {
            assert!(xml.contains(from), "{from}");
            let p = check_model_description3(&xml.replacen(from, to, 1), &md2).unwrap_err();
            assert!(
                p.iter().any(|m| m.contains(needle)),
                "{needle:?} not in {p:#?}"
            );
        };
        refused(
            "instantiationToken=\"{",
            "instantiationToken=\"{0",
            "instantiationToken \"{0",
        );
        refused(
            "fmiVersion=\"3.0\"",
            "fmiVersion=\"3.1\"",
            "fmiVersion \"3.1\"",
        );
        refused(
            "modelIdentifier=\"fixture\"",
            "modelIdentifier=\"other\"",
            "modelIdentifier \"other\" is not the FMI 2.0 one \"fixture\"",
        );
        refused(
            "name=\"n\" valueReference=\"3\"",
            "name=\"n\" valueReference=\"5\"",
            "\"n\" has value reference 5 in the FMI 3.0 description but 3",
        );
        refused(
            "name=\"n\"",
            "name=\"m\"",
            "the FMI 2.0 variable \"n\" is missing",
        );
        // the FMI 3.0 rules: value references unique over all types, dependencies exist
        refused(
            "name=\"n\" valueReference=\"3\"",
            "name=\"n\" valueReference=\"1\"",
            "has the same value reference 1 as variable \"u\"",
        );
        refused(
            "dependencies=\"1\"/>",
            "dependencies=\"9\"/>",
            "dependency 9 is not the value reference of a variable",
        );
        refused(
            "    <Float64 name=\"time\" valueReference=\"4\" causality=\"independent\" variability=\"continuous\"/>\n",
            "",
            "Exactly one variable must have causality=\"independent\"",
        );
        // the FMI 2.0 text is not an FMI 3.0 description
        let p = check_model_description3(&fixture_xml(), &md2).unwrap_err();
        assert!(p[0].contains("cannot parse"), "{p:#?}");
    }

    #[test]
    fn fmi3_archive_entries_are_checked_through_the_fmi3_types() {
        let (xml, _) = fixture3();
        let mut c = fixture_contents();
        c.fmi3 = true;
        c.model_description_xml = xml.clone();
        let r = check_entries(&entries(&c));
        assert!(r.is_ok(), "{r:#?}");
        assert!(r.model_description.is_none());
        assert_eq!(r.model_description3.unwrap().model_name, "Fixture");
        assert_eq!(r.platforms, vec![Platform::Linux64]);

        // the FMI 2.0 folder is not where an FMI 3.0 archive keeps its binary
        let mut e = entries(&c);
        let data = e.remove("binaries/x86_64-linux/fixture.so").unwrap();
        e.insert("binaries/linux64/fixture.so".into(), data);
        let r = check_entries(&e);
        assert!(
            r.errors
                .iter()
                .any(|m| m.contains("the archive has no binaries/x86_64-linux/fixture.so")),
            "{r:#?}"
        );
        assert!(
            r.errors
                .iter()
                .any(|m| m.contains("unexpected archive entry binaries/linux64/fixture.so")),
            "{r:#?}"
        );

        // an invalid FMI 3.0 description is refused with the rule it breaks
        c.model_description_xml = xml.replace("dependencies=\"1\"/>", "dependencies=\"7\"/>");
        let r = check_entries(&entries(&c));
        assert!(
            r.errors
                .iter()
                .any(|m| m.starts_with("modelDescription.xml: ")
                    && m.contains("dependency 7 is not the value reference of a variable")),
            "{r:#?}"
        );
        c.model_description_xml = xml.replace("instantiationToken=", "token=");
        let r = check_entries(&entries(&c));
        assert!(
            r.errors.iter().any(|m| m.contains("instantiationToken")),
            "{r:#?}"
        );
    }

    #[test]
    fn synthetic_fmu_passes_entry_checks() {
        let r = check_entries(&entries(&fixture_contents()));
        assert!(r.is_ok(), "{r:#?}");
        assert!(r.warnings.is_empty(), "{r:#?}");
        let md = r.model_description.unwrap();
        let s = summary(&md);
        assert!(s.contains("identifier:  fixture"), "{s}");
        assert!(
            s.contains(
                "variables:   3 (0 parameters, 0 calculated parameters, 1 inputs, 2 outputs"
            ),
            "{s}"
        );
        assert!(s.contains("capabilities: variableStepSize"), "{s}");
    }

    #[test]
    fn missing_entries_are_errors() {
        let mut e = entries(&fixture_contents());
        e.remove("binaries/linux64/fixture.so");
        let r = check_entries(&e);
        assert!(
            r.errors
                .iter()
                .any(|m| m.contains("no binaries/linux64/fixture.so")),
            "{r:#?}"
        );

        let mut e = entries(&fixture_contents());
        e.remove("modelDescription.xml");
        let r = check_entries(&e);
        assert!(
            r.errors
                .iter()
                .any(|m| m.contains("no modelDescription.xml")),
            "{r:#?}"
        );

        let mut e = entries(&fixture_contents());
        e.remove("documentation/index.html");
        let r = check_entries(&e);
        assert!(r.is_ok());
        assert!(r
            .warnings
            .iter()
            .any(|m| m.contains("documentation/index.html")));
    }

    #[test]
    fn invalid_description_is_an_error() {
        let mut c = fixture_contents();
        // an input without start value
        c.model_description_xml = c
            .model_description_xml
            .replace("<Real unit=\"N\" start=\"0.5\"/>", "<Real unit=\"N\"/>");
        let r = check_entries(&entries(&c));
        assert!(
            r.errors.iter().any(|m| m.contains("has no start value")),
            "{r:#?}"
        );

        c.model_description_xml = "<fmiModelDescription".into();
        let r = check_entries(&entries(&c));
        assert!(!r.is_ok());
        assert!(r.errors[0].contains("cannot parse"), "{r:#?}");
    }

    #[test]
    fn wrong_guid_is_reported() {
        let mut c = fixture_contents();
        let md = fixture_md();
        c.model_description_xml = c
            .model_description_xml
            .replace(&md.guid, "{00000000-0000-0000-0000-000000000000}");
        let r = check_entries(&entries(&c));
        assert!(
            r.warnings
                .iter()
                .any(|m| m.contains("content-derived GUID")),
            "{r:#?}"
        );
    }

    #[test]
    fn bad_entry_names_are_errors() {
        let mut e = entries(&fixture_contents());
        e.insert("resources\\x.txt".into(), vec![1]);
        let r = check_entries(&e);
        assert!(r.errors.iter().any(|m| m.contains("backslash")), "{r:#?}");
    }

    #[test]
    fn binaries_of_all_platforms_are_listed_and_others_rejected() {
        let mut e = entries(&fixture_contents());
        e.insert("binaries/win64/fixture.dll".into(), b"MZ".to_vec());
        e.insert("binaries/aarch64-linux/fixture.so".into(), b"x".to_vec());
        let r = check_entries(&e);
        assert!(r.is_ok(), "{r:#?}");
        assert_eq!(r.platforms, Platform::ALL.to_vec());
        let mut r2 = r.clone();
        check_binaries(&e, None, &mut r2);
        for f in [
            "linux64/fixture.so",
            "win64/fixture.dll",
            "aarch64-linux/fixture.so",
        ] {
            assert!(
                r2.errors
                    .iter()
                    .any(|m| m.contains(f) && m.contains("not an object file")),
                "{f}: {r2:#?}"
            );
        }
        // a folder no tool of ours knows, and a wrong file name in a known folder
        for bad in ["binaries/linux32/fixture.so", "binaries/win64/fixture.so"] {
            let mut e2 = e.clone();
            e2.insert(bad.into(), b"x".to_vec());
            let r = check_entries(&e2);
            assert!(
                r.errors
                    .iter()
                    .any(|m| m.contains("unexpected archive entry") && m.contains(bad)),
                "{bad}: {r:#?}"
            );
        }
    }

    #[test]
    fn check_fmu_file_without_and_with_binary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("fixture.fmu");
        fixture_contents().write_to(&p).unwrap();
        // the synthetic binary is not a real library: a clear error, no panic, from the
        // static check already (without loading) and from both
        let r = check_fmu_file(&p, false, None).unwrap();
        assert_eq!(r.platforms, vec![Platform::Linux64]);
        assert!(
            r.errors.iter().any(|m| m.contains("not an object file")),
            "{r:#?}"
        );
        let r = check_fmu_file(&p, true, None).unwrap();
        assert!(!r.is_ok(), "{r:#?}");
        assert!(check_fmu_file(&dir.path().join("absent.fmu"), true, None).is_err());
        std::fs::write(dir.path().join("junk.fmu"), b"no zip").unwrap();
        assert!(check_fmu_file(&dir.path().join("junk.fmu"), true, None).is_err());
    }

    /// With `PACKAGING_TEST_LIB` set to a real FMU library, assemble an FMU
    /// from it and run the full check including dlopen.
    #[test]
    fn full_check_with_real_library_if_given() {
        let Some(lib) = std::env::var_os("PACKAGING_TEST_LIB") else {
            eprintln!("PACKAGING_TEST_LIB not set: skipped");
            return;
        };
        let l = FmuLibrary::open(Path::new(&lib)).unwrap();
        let xml = l.model_description_xml().unwrap();
        let md = check_model_description(&xml).unwrap();
        let c = FmuContents {
            fmi3: false,
            model_identifier: md.model_identifier().unwrap().to_string(),
            model_description_xml: xml,
            binaries: [(Platform::Linux64, std::fs::read(&lib).unwrap())].into(),
            documentation_html: Some(render_documentation(&md)),
            resources: BTreeMap::new(),
        };
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x.fmu");
        c.write_to(&p).unwrap();
        let r = check_fmu_file(&p, true, None).unwrap();
        assert!(r.is_ok(), "{r:#?}");

        // an archive whose XML differs from the library's text fails
        let mut tampered = c.clone();
        tampered.model_description_xml.push('\n');
        tampered.write_to(&p).unwrap();
        let r = check_fmu_file(&p, true, None).unwrap();
        assert!(
            r.errors
                .iter()
                .any(|m| m.contains("differs from the archive")),
            "{r:#?}"
        );
    }
}
