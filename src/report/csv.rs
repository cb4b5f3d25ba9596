//! The one CSV field writer of every report.

/// A CSV field, quoted (RFC 4180) when it holds a comma, a quote or a line break.
///
/// ```
/// use pivot::report::csv_field;
/// assert_eq!(csv_field("SC1"), "SC1");
/// assert_eq!(csv_field("a,\"b\""), "\"a,\"\"b\"\"\"");
/// ```
pub fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}
