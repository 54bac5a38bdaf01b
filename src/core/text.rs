//! User text as messages echo it: bounded, whatever its length (a leaf module: the
//! errors, the warnings and the parsers all shorten what they quote).

/// Characters of an expression shown around the position of a parse error.
const EXCERPT: usize = 60;

/// `text`, or for a long one the characters around `position` with `…` where cut.
pub fn excerpt(text: &str, position: usize) -> String {
    let n = text.chars().count();
    if n <= EXCERPT {
        return text.to_string();
    }
    let start = position.saturating_sub(EXCERPT / 2).min(n - EXCERPT);
    let body: String = text.chars().skip(start).take(EXCERPT).collect();
    let head = if start > 0 { "…" } else { "" };
    let tail = if start + EXCERPT < n { "…" } else { "" };
    format!("{head}{body}{tail}")
}

/// User text as it is echoed in messages: whole when short, else its first characters, `…`
/// and its length, so that no message grows with the input (one helper for every echo).
pub fn shorten(text: &str) -> String {
    let mut chars = text.char_indices();
    match chars.nth(EXCERPT) {
        None => text.to_string(),
        Some((cut, _)) => format!("{}… ({} characters)", &text[..cut], text.chars().count()),
    }
}
