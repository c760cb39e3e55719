//! The tokens of Rust source that paths are made of: identifiers, `::` and punctuation, with
//! comments (doc comments too), string, byte and character literals, lifetimes and numbers
//! left out.

/// One token.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Tok {
    /// An identifier or keyword (`crate`, `super`, `mod`, …; a raw identifier without `r#`).
    Ident(String),
    /// `::`.
    PathSep,
    /// Any other character that is not white space (`{`, `;`, `#`, `$`, …).
    Punct(char),
}

impl Tok {
    /// Whether this is the identifier or keyword `s`.
    pub fn is(&self, s: &str) -> bool {
        matches!(self, Tok::Ident(i) if i == s)
    }
}

fn ident_char(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// The tokens of `src`.
///
/// Method: one pass over the characters. `//` to the end of the line and nested `/* */` are
/// comments; `"…"` (with `\` escapes), `r#"…"#` (any number of `#`), and their `b`/`c`
/// prefixed forms are string literals; `'x'`, `'\n'`, `'\u{…}'` are character literals and
/// `'a` a lifetime (a quote whose next-but-one character is not a quote); a digit starts a
/// number. Source that does not compile may give any tokens, never a panic.
pub fn tokens(src: &str) -> Vec<Tok> {
    let c: Vec<char> = src.chars().collect();
    let at = |i: usize| c.get(i).copied().unwrap_or('\0');
    let mut out = Vec::new();
    let mut i = 0;
    while i < c.len() {
        let ch = c[i];
        let prev_ident = i > 0 && ident_char(c[i - 1]);
        if ch == '/' && at(i + 1) == '/' {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if ch == '/' && at(i + 1) == '*' {
            let mut depth = 0usize;
            while i < c.len() {
                if c[i] == '/' && at(i + 1) == '*' {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && at(i + 1) == '/' {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if let Some(end) = (!prev_ident).then(|| raw_string_end(&c, i)).flatten() {
            i = end;
        } else if ch == '"' || (!prev_ident && matches!(ch, 'b' | 'c') && at(i + 1) == '"') {
            i += if ch == '"' { 1 } else { 2 };
            while i < c.len() && c[i] != '"' {
                i += if c[i] == '\\' { 2 } else { 1 };
            }
            i += 1;
        } else if ch == '\'' || (!prev_ident && ch == 'b' && at(i + 1) == '\'') {
            if ch == 'b' {
                i += 1;
            }
            if at(i + 1) == '\\' {
                // an escaped character: past the quote, the backslash and the character
                // after it (itself a quote in '\''), then to the closing quote
                i += 3;
                while i < c.len() && c[i] != '\'' {
                    i += 1;
                }
                i += 1;
            } else if at(i + 2) == '\'' {
                i += 3;
            } else {
                // a lifetime or label: the quote and its name
                i += 1;
                while i < c.len() && ident_char(c[i]) {
                    i += 1;
                }
            }
        } else if ch.is_ascii_digit() {
            while i < c.len() && (ident_char(c[i]) || (c[i] == '.' && at(i + 1).is_ascii_digit())) {
                i += 1;
            }
        } else if ident_char(ch) {
            if ch == 'r' && at(i + 1) == '#' && ident_char(at(i + 2)) {
                i += 2;
            }
            let start = i;
            while i < c.len() && ident_char(c[i]) {
                i += 1;
            }
            out.push(Tok::Ident(c[start..i].iter().collect()));
        } else if ch == ':' && at(i + 1) == ':' {
            out.push(Tok::PathSep);
            i += 2;
        } else {
            if !ch.is_whitespace() {
                out.push(Tok::Punct(ch));
            }
            i += 1;
        }
    }
    out
}

/// The index after the raw string literal starting at `i` (`r"…"`, `r#"…"#`, `br"…"`,
/// `cr#"…"#`), or `None` if none starts there.
fn raw_string_end(c: &[char], i: usize) -> Option<usize> {
    let mut j = i;
    if matches!(c.get(j), Some('b' | 'c')) {
        j += 1;
    }
    if c.get(j) != Some(&'r') {
        return None;
    }
    j += 1;
    let hashes = c[j..].iter().take_while(|&&h| h == '#').count();
    j += hashes;
    if c.get(j) != Some(&'"') {
        return None;
    }
    j += 1;
    while j < c.len() {
        if c[j] == '"'
            && c[j + 1..]
                .iter()
                .take(hashes)
                .filter(|&&h| h == '#')
                .count()
                == hashes
        {
            return Some(j + 1 + hashes);
        }
        j += 1;
    }
    Some(c.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn idents(src: &str) -> Vec<String> {
        tokens(src)
            .into_iter()
            .filter_map(|t| match t {
                Tok::Ident(s) => Some(s),
                _ => None,
            })
            .collect()
    }

    /// Paths in comments, doc comments and literals of every kind are not code; lifetimes,
    /// labels and numbers give no identifiers; raw identifiers lose their `r#`.
    #[test]
    fn comments_and_literals_are_not_code() {
        let src = r####"
            /// [`crate::doc_link`]
            //! crate::inner_doc
            /* crate::block /* crate::nested */ still comment */
            fn f<'a>(x: &'a str) -> char {
                let s = "crate::in_string \" crate::escaped";
                let r = r#"crate::raw " still"#;
                let b = b"crate::bytes";
                let q = '"';
                let e = '\'';
                let u = '\u{1F600}';
                'outer: loop { break 'outer; }
                let n = 1.5e3 + 0x_ff;
                r#type::x
            }
        "####;
        assert_eq!(
            idents(src),
            [
                "fn", "f", "x", "str", "char", "let", "s", "let", "r", "let", "b", "let", "q",
                "let", "e", "let", "u", "loop", "break", "let", "n", "type", "x"
            ]
        );
        let t = tokens("crate::a::{b, c}");
        assert_eq!(t[1], Tok::PathSep);
        assert_eq!(t[4], Tok::Punct('{'));
    }
}
