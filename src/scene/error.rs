//! [`SceneError`], the one error of a scene, and for a TOML or serde error the field and the line
//! and column it lies at.

use super::hints::{allowed_hint, serde_wording};

/// A scene that cannot be used: which file, which field, and what is allowed.
///
/// Displayed as one line, `FILE: FIELD: MESSAGE`; [`SceneError::new`] replaces control characters
/// (a newline in a spacecraft name, say) by escapes so that it stays one line.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{file}: {field}: {message}")]
pub struct SceneError {
    pub file: String,
    /// The field's path in the file, e.g. `spacecraft[2] (SC3).mass` or `rotation[1].duration`.
    pub field: String,
    pub message: String,
}

impl SceneError {
    /// An error whose three parts are each made one line.
    pub fn new(
        file: impl AsRef<str>,
        field: impl AsRef<str>,
        message: impl AsRef<str>,
    ) -> SceneError {
        SceneError {
            file: one_line(file.as_ref()),
            field: one_line(field.as_ref()),
            message: one_line(message.as_ref()),
        }
    }
}

/// `s` with every control character written as an escape (`\n`, `\u{1b}`).
fn one_line(s: &str) -> String {
    if !s.chars().any(char::is_control) {
        return s.to_string();
    }
    s.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// One-line message from a TOML syntax error or a serde error: the field is found from the error's
/// span in the parsed document (`spacecraft[3] (SC3).mass`), and the message says what is allowed.
pub(crate) fn toml_error(file: &str, text: &str, e: &toml::de::Error) -> SceneError {
    let message = e.message().trim().to_string();
    let Some(span) = e.span() else {
        return SceneError::new(file, "(document)", message);
    };
    let at = floor_char_boundary(text, span.start);
    let location = line_column(text, at);
    match toml::de::DeTable::parse(text) {
        // The document is TOML: the error is about a value or key; find its path.
        Ok(doc) => {
            let mut path = Vec::new();
            locate(doc.get_ref(), at, &mut path);
            // `missing field `seed``: report it against the field that is missing.
            let missing = message
                .strip_prefix("missing field `")
                .and_then(|m| m.strip_suffix('`'))
                .map(str::to_string);
            if let Some(m) = &missing {
                path.push(m.clone());
            }
            let field = if path.is_empty() {
                "(document)".to_string()
            } else {
                path.join(".")
            };
            let mut message = serde_wording(&message);
            if missing.is_some() {
                message = "is missing".to_string();
            }
            let lists_allowed =
                message.starts_with("unknown field") || message.contains("expected \"optimal\"");
            if let (false, Some(hint)) = (lists_allowed, allowed_hint(&field)) {
                message = format!("{message}; allowed: {hint}");
            }
            SceneError::new(file, field, format!("{message} ({location})"))
        }
        // Not TOML at all.
        Err(_) => {
            let field = syntax_field(text, at);
            SceneError::new(
                file,
                field,
                format!(
                    "not valid TOML: {message} ({location}); see https://toml.io for the syntax"
                ),
            )
        }
    }
}

fn floor_char_boundary(text: &str, mut i: usize) -> usize {
    i = i.min(text.len());
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// `line L, column C` (1-based, columns in characters) of byte offset `at`.
fn line_column(text: &str, at: usize) -> String {
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map(|i| i + 1).unwrap_or(0);
    let column = before[line_start..].chars().count() + 1;
    format!("line {line}, column {column}")
}

fn span_has(span: std::ops::Range<usize>, at: usize) -> bool {
    span.contains(&at) || (span.is_empty() && span.start == at)
}

/// Whether `at` lies in `v` or in any key or value inside it.
fn covers(v: &toml::Spanned<toml::de::DeValue>, at: usize) -> bool {
    use toml::de::DeValue;
    span_has(v.span(), at)
        || match v.get_ref() {
            DeValue::Table(t) => t
                .iter()
                .any(|(k, v)| span_has(k.span(), at) || covers(v, at)),
            DeValue::Array(a) => a.iter().any(|e| covers(e, at)),
            _ => false,
        }
}

/// Appends to `path` the keys (and indices of arrays of tables) that lead to offset `at`.
fn locate(table: &toml::de::DeTable, at: usize, path: &mut Vec<String>) {
    use toml::de::DeValue;
    for (k, v) in table.iter() {
        let key = k.get_ref().to_string();
        if span_has(k.span(), at) {
            path.push(key);
            return;
        }
        if !covers(v, at) {
            continue;
        }
        match v.get_ref() {
            DeValue::Table(t) => {
                path.push(key);
                locate(t, at, path);
            }
            DeValue::Array(a) => {
                for (i, e) in a.iter().enumerate() {
                    if let (DeValue::Table(t), true) = (e.get_ref(), covers(e, at)) {
                        let name = match t.get("name").map(|n| n.get_ref()) {
                            Some(DeValue::String(n)) => n.to_string(),
                            _ => format!("SC{}", i + 1),
                        };
                        if key == "spacecraft" {
                            path.push(format!("{key}[{}] ({name})", i + 1));
                        } else {
                            path.push(format!("{key}[{}]", i + 1));
                        }
                        locate(t, at, path);
                        return;
                    }
                }
                path.push(key);
            }
            _ => path.push(key),
        }
        return;
    }
}

/// For a syntax error: the key on the error's line, under the table header above it
/// (`spacecraft[2].position` for a duplicate key), or the line itself.
fn syntax_field(text: &str, at: usize) -> String {
    let line_start = text[..at].rfind('\n').map(|i| i + 1).unwrap_or(0);
    let line_end = text[at..].find('\n').map(|i| at + i).unwrap_or(text.len());
    let line = text[line_start..line_end].trim();
    // The last table header above, and for an array of tables which one it is.
    let mut counts = std::collections::HashMap::<&str, usize>::new();
    let mut table: Option<String> = None;
    for l in text[..line_start].lines() {
        let l = l.trim();
        if let Some(h) = l.strip_prefix("[[").and_then(|h| h.split("]]").next()) {
            let h = h.trim();
            let n = counts.entry(h).or_insert(0);
            *n += 1;
            table = Some(format!("{h}[{n}]"));
        } else if let Some(h) = l.strip_prefix('[').and_then(|h| h.split(']').next()) {
            table = Some(h.trim().to_string());
        }
    }
    let key = line
        .split_once('=')
        .map(|(k, _)| k.trim())
        .filter(|k| !k.is_empty() && k.len() <= 64 && !k.starts_with('['));
    let prefix = table.unwrap_or_default();
    match (key, prefix.is_empty()) {
        (Some(k), true) => k.to_string(),
        (Some(k), false) => format!("{prefix}.{k}"),
        (None, _) => {
            let shown: String = line.chars().take(40).collect();
            if shown.is_empty() {
                "(document)".into()
            } else {
                format!("`{shown}`")
            }
        }
    }
}
