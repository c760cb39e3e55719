//! Deterministic GUIDs derived from the model description's content.

use sha2::{Digest, Sha256};

use crate::{Error, FmiModelDescription};

/// Derives a GUID from the content of `md`.
///
/// Algorithm: clone `md`, set `guid` to the empty string, serialise it with
/// [`FmiModelDescription::to_xml`], compute SHA-256 of the UTF-8 bytes and
/// format the first 16 bytes of the digest as lower-case hex in the
/// `{8-4-4-4-12}` layout, braces included, e.g.
/// `{3f2a9c1e-0b7d-4e55-9a01-c2d3e4f5a6b7}`. Any change in the description
/// (variables, units, capabilities, ...) therefore changes the GUID, and the
/// same description always gives the same GUID.
///
/// Serialisation of these types cannot fail in practice; should it ever, this
/// falls back to hashing the `Debug` text of the blanked description (still
/// deterministic). Use [`try_guid_from_content`] to see such an error.
pub fn guid_from_content(md: &FmiModelDescription) -> String {
    match try_guid_from_content(md) {
        Ok(g) => g,
        Err(_) => {
            let mut blank = md.clone();
            blank.guid.clear();
            format_guid(&Sha256::digest(format!("{blank:?}").as_bytes()))
        }
    }
}

/// Like [`guid_from_content`], but reports a serialisation error.
pub fn try_guid_from_content(md: &FmiModelDescription) -> Result<String, Error> {
    let mut blank = md.clone();
    blank.guid.clear();
    let xml = blank.to_xml()?;
    Ok(format_guid(&Sha256::digest(xml.as_bytes())))
}

fn format_guid(digest: &[u8]) -> String {
    let hex: String = digest.iter().take(16).map(|b| format!("{b:02x}")).collect();
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}
