//! Decoding of `fmuResourceLocation` (FMI 2.0 section 2.1.5: "an URI according to the IETF
//! RFC3986 syntax"). Accepted forms: `file:///abs/path`, `file://localhost/abs/path`,
//! `file:/abs/path` (a form several importers send), with percent-encoding decoded.

use std::path::PathBuf;

/// Converts a resource-location URI to a directory path.
pub fn resource_dir_from_uri(uri: &str) -> Result<PathBuf, String> {
    let rest = uri
        .strip_prefix("file:")
        .ok_or_else(|| format!("fmuResourceLocation '{uri}' is not a file: URI"))?;
    let path = if let Some(r) = rest.strip_prefix("//") {
        // authority: empty or "localhost"
        let slash = r
            .find('/')
            .ok_or_else(|| format!("fmuResourceLocation '{uri}' has no path"))?;
        let host = &r[..slash];
        if !host.is_empty() && !host.eq_ignore_ascii_case("localhost") {
            return Err(format!(
                "fmuResourceLocation '{uri}' names a remote host '{host}'"
            ));
        }
        &r[slash..]
    } else {
        rest
    };
    if !path.starts_with('/') {
        return Err(format!(
            "fmuResourceLocation '{uri}' is not an absolute path"
        ));
    }
    let decoded = percent_decode(path).map_err(|e| format!("fmuResourceLocation '{uri}': {e}"))?;
    Ok(PathBuf::from(decoded))
}

fn percent_decode(s: &str) -> Result<String, String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = b
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok())
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| format!("malformed percent-encoding in '{s}'"))?;
            out.push(hex);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| format!("percent-decoded path '{s}' is not UTF-8"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forms() {
        assert_eq!(
            resource_dir_from_uri("file:///tmp/a%20b/resources").unwrap(),
            PathBuf::from("/tmp/a b/resources")
        );
        assert_eq!(
            resource_dir_from_uri("file://localhost/x").unwrap(),
            PathBuf::from("/x")
        );
        assert_eq!(
            resource_dir_from_uri("file:/x/y/").unwrap(),
            PathBuf::from("/x/y/")
        );
        assert!(resource_dir_from_uri("http://host/x").is_err());
        assert!(resource_dir_from_uri("file://remote/x").is_err());
        let e = resource_dir_from_uri("file:///x%2").unwrap_err();
        assert!(e.contains("fmuResourceLocation 'file:///x%2'"), "{e}");
        assert!(resource_dir_from_uri("file:relative").is_err());
        assert!(resource_dir_from_uri("").is_err());
    }
}
