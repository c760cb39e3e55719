//! Decoding of `fmuResourceLocation` (FMI 2.0 section 2.1.5: "an URI according to the IETF
//! RFC3986 syntax"; RFC 8089 for the `file` scheme) into a directory path.
//!
//! Accepted forms, with percent-encoding (RFC 3986 section 2.1, UTF-8 octets) decoded:
//!
//! | URI | POSIX path | Windows path |
//! |---|---|---|
//! | `file:///abs/path` | `/abs/path` | `\abs\path` (current drive) |
//! | `file://localhost/abs/path` | `/abs/path` | `\abs\path` |
//! | `file:/abs/path` (sent by several importers) | `/abs/path` | `\abs\path` |
//! | `file:///C:/dir`, `file:/C:/dir`, `file:C:/dir`, `file://localhost/C:/dir`, `file:///C|/dir` | error (no drive letters) | `C:\dir` |
//! | `file://server/share/dir` (UNC, RFC 8089 appendix E.3) | error (remote host) | `\\server\share\dir` |
//!
//! The style follows the platform the FMU runs on ([`PathStyle::HOST`]); both are testable on
//! any platform through [`resource_dir_from_uri_as`].

use std::path::PathBuf;

/// How a decoded `file:` URI maps to a path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PathStyle {
    /// Absolute paths start with `/`; a host other than `localhost` is an error.
    Posix,
    /// Drive letters (`C:`), UNC hosts (`\\server\share`), `\` as separator.
    Windows,
}

impl PathStyle {
    /// The style of the platform this library was built for.
    pub const HOST: PathStyle = if cfg!(windows) {
        PathStyle::Windows
    } else {
        PathStyle::Posix
    };
}

/// Converts a resource-location URI to a directory path of the host platform.
pub fn resource_dir_from_uri(uri: &str) -> Result<PathBuf, String> {
    resource_dir_from_uri_as(uri, PathStyle::HOST).map(PathBuf::from)
}

/// Converts a resource-location URI to a path string in the given style.
pub fn resource_dir_from_uri_as(uri: &str, style: PathStyle) -> Result<String, String> {
    let err = |what: &str| format!("fmuResourceLocation '{uri}' {what}");
    let scheme_len = "file:".len();
    if uri.len() < scheme_len || !uri[..scheme_len].eq_ignore_ascii_case("file:") {
        return Err(err("is not a file: URI"));
    }
    let rest = &uri[scheme_len..];
    // Split off the authority of `file://host/path`.
    let (host, path) = match rest.strip_prefix("//") {
        Some(r) => {
            let slash = r.find('/').ok_or_else(|| err("has no path"))?;
            (&r[..slash], &r[slash..])
        }
        None => ("", rest),
    };
    let host = if host.eq_ignore_ascii_case("localhost") {
        ""
    } else {
        host
    };
    let mut decoded = percent_decode(path).map_err(|e| err(&e))?;
    if style == PathStyle::Windows && host.is_empty() && has_drive_letter(&decoded) {
        // `file:C:/dir` (RFC 8089 appendix E.2): a drive letter without the leading slash.
        decoded.insert(0, '/');
    }
    if decoded.contains('\0') {
        return Err(err("contains a NUL character"));
    }
    if !decoded.starts_with('/') {
        return Err(err("is not an absolute path"));
    }
    match style {
        PathStyle::Posix => {
            if !host.is_empty() {
                return Err(err(&format!("names a remote host '{host}'")));
            }
            if has_drive_letter(&decoded[1..]) {
                return Err(err(
                    "names a Windows drive, which this platform does not have",
                ));
            }
            Ok(decoded)
        }
        PathStyle::Windows => {
            let body = &decoded[1..];
            if !host.is_empty() {
                // UNC: \\server\share\...
                if body.is_empty() {
                    return Err(err("names a host but no share"));
                }
                return Ok(format!(r"\\{host}\{}", body.replace('/', r"\")));
            }
            if has_drive_letter(body) {
                // `C|` is the legacy form of `C:` (RFC 8089 appendix E.2.2).
                let mut p = String::with_capacity(body.len());
                p.push_str(&body[..1]);
                p.push(':');
                p.push_str(&body[2..].replace('/', r"\"));
                if p.len() == 2 {
                    p.push('\\');
                }
                return Ok(p);
            }
            Ok(decoded.replace('/', r"\"))
        }
    }
}

/// `C:`, `C:/...`, `C|/...` at the start of a path (after its leading slash).
fn has_drive_letter(s: &str) -> bool {
    let b = s.as_bytes();
    b.len() >= 2
        && b[0].is_ascii_alphabetic()
        && (b[1] == b':' || b[1] == b'|')
        && (b.len() == 2 || b[2] == b'/')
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
                .ok_or_else(|| format!("has a malformed percent-encoding in '{s}'"))?;
            out.push(hex);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out)
        .map_err(|_| format!("has a percent-decoded path '{s}' that is not UTF-8"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use PathStyle::{Posix, Windows};

    fn ok(uri: &str, style: PathStyle) -> String {
        match resource_dir_from_uri_as(uri, style) {
            Ok(p) => p,
            Err(e) => panic!("{uri} ({style:?}): {e}"),
        }
    }

    #[test]
    fn posix_forms() {
        assert_eq!(
            ok("file:///tmp/a%20b/resources", Posix),
            "/tmp/a b/resources"
        );
        assert_eq!(ok("file://localhost/x", Posix), "/x");
        assert_eq!(ok("file://LOCALHOST/x", Posix), "/x");
        assert_eq!(ok("FILE:///x", Posix), "/x");
        assert_eq!(ok("file:/x/y/", Posix), "/x/y/");
        assert_eq!(ok("file:///d/%C3%A9t%C3%A9/r", Posix), "/d/été/r");
        assert_eq!(ok("file:///d/été/r", Posix), "/d/été/r");
        assert!(resource_dir_from_uri_as("http://host/x", Posix).is_err());
        assert!(resource_dir_from_uri_as("file://remote/x", Posix).is_err());
        assert!(resource_dir_from_uri_as("file:///C:/x", Posix).is_err());
        let e = resource_dir_from_uri_as("file:///x%2", Posix).unwrap_err();
        assert!(e.contains("fmuResourceLocation 'file:///x%2'"), "{e}");
        assert!(resource_dir_from_uri_as("file:///x%00y", Posix).is_err());
        assert!(resource_dir_from_uri_as("file:///x%ff", Posix).is_err());
        assert!(resource_dir_from_uri_as("file:relative", Posix).is_err());
        assert!(resource_dir_from_uri_as("file://host", Posix).is_err());
        assert!(resource_dir_from_uri_as("file:", Posix).is_err());
        assert!(resource_dir_from_uri_as("fil", Posix).is_err());
        assert!(resource_dir_from_uri_as("", Posix).is_err());
    }

    #[test]
    fn windows_forms() {
        assert_eq!(ok("file:///C:/dir/resources", Windows), r"C:\dir\resources");
        assert_eq!(ok("file:/C:/dir/resources/", Windows), r"C:\dir\resources\");
        assert_eq!(ok("file://localhost/c:/dir", Windows), r"c:\dir");
        assert_eq!(ok("file:///C|/dir", Windows), r"C:\dir");
        assert_eq!(ok("file:///C%3A/dir", Windows), r"C:\dir");
        assert_eq!(ok("file:///Z:", Windows), r"Z:\");
        assert_eq!(
            ok("file:///C:/Program%20Files/My%20FMU/r%C3%A9s", Windows),
            r"C:\Program Files\My FMU\rés"
        );
        assert_eq!(
            ok("file://server/share/fmus/resources", Windows),
            r"\\server\share\fmus\resources"
        );
        assert_eq!(ok("file:///tmp/x", Windows), r"\tmp\x");
        assert!(resource_dir_from_uri_as("file://server/", Windows).is_err());
        assert_eq!(ok("file:C:/x", Windows), r"C:\x");
        assert!(resource_dir_from_uri_as("file:dir/x", Windows).is_err());
        assert!(resource_dir_from_uri_as("file:///C:/x%2", Windows).is_err());
    }

    #[test]
    fn host_style_matches_the_build() {
        assert_eq!(PathStyle::HOST == Windows, cfg!(windows));
        let p = resource_dir_from_uri("file:///x/y").unwrap();
        if cfg!(windows) {
            assert_eq!(p, PathBuf::from(r"\x\y"));
        } else {
            assert_eq!(p, PathBuf::from("/x/y"));
        }
    }
}
