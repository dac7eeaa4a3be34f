//! Where a mistake is: every error about a scenario becomes a [`ScenarioError`] with the file,
//! line, column and key path, and what was expected.
//!
//! Key paths come from the TOML parser's document tree (the spans of keys and values), never from
//! the raw text of a line: a syntax error, which has no tree, names no key. Serde's wording is
//! put in TOML's terms ("an array", "a table", "use [[load]]").

use toml::de::{DeTable, DeValue};

use crate::error::ModelError;

use super::spec::Scenario;

/// A scenario file could not be used: where, which key, and what was expected.
///
/// ```
/// let e = spacearm::load_str("duration = 1.0\noutput_rate = -5.0\n", "bad.toml").unwrap_err();
/// assert_eq!((e.line, e.column, e.key.as_str()), (2, 15, "output_rate"));
/// assert_eq!(e.to_string(), "bad.toml:2:15: output_rate: must be positive, got -5");
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}:{line}:{column}: {key}: {message}", key = if key.is_empty() { "(document)" } else { key })]
pub struct ScenarioError {
    /// The file name as given.
    pub file: String,
    /// 1-based line (0 when unknown).
    pub line: usize,
    /// 1-based column (0 when unknown).
    pub column: usize,
    /// Key path (`link[1].mass`), empty for the whole document (and for a syntax error).
    pub key: String,
    /// What is wrong and what was expected.
    pub message: String,
}

/// The arrays of tables of a scenario file (`[[link]]`, …), by key path.
const TABLE_ARRAYS: [&str; 5] = ["link", "joint", "load", "capture", "base.disturbance"];

/// The (single) tables of a scenario file (`[solver]`, …), by key path.
const TABLES: [&str; 6] = [
    "solver",
    "initial",
    "base",
    "base.rotation",
    "analysis",
    "output",
];

/// Parse a scenario without validating it.
pub fn parse(source: &str, file: &str) -> Result<Scenario, ScenarioError> {
    // a syntax error: located by the parser; its key is the one the parser read on that line
    // before the error, if any (from the tree it recovers), never a guess from the raw text
    let doc = DeTable::parse(source).map_err(|e| {
        let offset = e.span().map_or(0, |s| s.start.min(source.len()));
        let (line, column) = line_col(source, offset);
        let (recovered, _) = DeTable::parse_recoverable(source);
        ScenarioError {
            file: file.into(),
            line,
            column,
            key: key_before(recovered.get_ref(), source, offset),
            message: one_line(e.message()),
        }
    })?;
    toml::from_str::<Scenario>(source).map_err(|e| data_error(source, file, doc.get_ref(), &e))
}

/// A deserialization error (a wrong type, an unknown or missing key) located in the tree `doc`.
fn data_error(source: &str, file: &str, doc: &DeTable<'_>, e: &toml::de::Error) -> ScenarioError {
    let message = one_line(e.message());
    // a field missing from a table is named in the message; the span is the table's
    let missing = message
        .strip_prefix("missing field `")
        .and_then(|r| r.split('`').next())
        .map(str::to_string);
    let span = e
        .span()
        .filter(|s| !(s.start == 0 && s.end >= source.len()));
    let (line, column, key) = match (span, missing) {
        (Some(s), Some(field)) => {
            let (l, c) = line_col(source, s.start);
            let table = table_at(doc, s.start);
            (l, c, join(&table, &field))
        }
        (Some(s), None) => {
            let (l, c) = line_col(source, s.start);
            (l, c, path_at(doc, s.start))
        }
        (None, Some(field)) => (1, 1, field),
        (None, None) => (1, 1, String::new()),
    };
    let message = match value_type(doc, &key) {
        Some(found) if TABLES.contains(&key.as_str()) && found != "table" => {
            format!("invalid type: {found}, expected a table: write [{key}] with its keys below it")
        }
        _ => toml_wording(&key, &message),
    };
    ScenarioError {
        file: file.into(),
        line,
        column,
        key,
        message,
    }
}

/// The TOML type of the value at the key path `key` of `doc` (no indices), if there is one.
fn value_type(doc: &DeTable<'_>, key: &str) -> Option<&'static str> {
    let mut table = doc;
    let mut parts = key.split('.').peekable();
    while let Some(part) = parts.next() {
        let value = table.get(part)?.get_ref();
        if parts.peek().is_none() {
            return Some(value.type_str());
        }
        table = value.as_table()?;
    }
    None
}

/// Serde's words for TOML's: a sequence is an array, a map a table, and an array of tables is
/// written `[[name]]`.
fn toml_wording(key: &str, message: &str) -> String {
    if TABLE_ARRAYS.contains(&key) && message.contains("expected a sequence") {
        let found = message
            .strip_prefix("invalid type: ")
            .and_then(|r| r.split(", expected").next())
            .unwrap_or("another type");
        return if found == "map" {
            format!(
                "invalid type: table, expected an array of tables: write each entry as [[{key}]], not [{key}]"
            )
        } else {
            format!(
                "invalid type: {found}, expected an array of tables: write each entry as [[{key}]]"
            )
        };
    }
    message
        .replace("expected a sequence", "expected an array")
        .replace("invalid type: sequence", "invalid type: array")
        .replace("invalid type: map", "invalid type: table")
        .replace("expected a map", "expected a table")
}

/// A parser message on one line.
fn one_line(message: &str) -> String {
    message.trim().replace('\n', " ")
}

/// `table.field`, or whichever of them is not empty.
fn join(table: &str, field: &str) -> String {
    match (table.is_empty(), field.is_empty()) {
        (true, _) => field.to_string(),
        (false, true) => table.to_string(),
        (false, false) => format!("{table}.{field}"),
    }
}

/// Turn a validation error into a located one, by finding the key in the document.
pub(crate) fn locate(source: &str, file: &str, e: ModelError) -> ScenarioError {
    let offset = span_of(source, &e.key);
    let (line, column) = offset.map_or((0, 0), |o| line_col(source, o));
    ScenarioError {
        file: file.into(),
        line,
        column,
        key: e.key,
        message: e.kind.to_string(),
    }
}

/// 1-based line and column of a byte offset.
pub(crate) fn line_col(source: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(source.len());
    while !source.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &source[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// The key path (`link[1].mass`) of the innermost key or value of `table` whose span holds
/// byte `offset`; empty when none does (the top level).
///
/// A table's span is its header (`[initial]`, `[[link]]`), not its keys, so the innermost
/// candidate is the one with the shortest span; of equal ones (an array of tables and its first
/// element share the header), the deeper path.
fn path_at(table: &DeTable<'_>, offset: usize) -> String {
    let mut best: Option<(usize, String)> = None;
    collect(table, "", offset, &mut best);
    best.map(|(_, path)| path).unwrap_or_default()
}

/// The key path of the last key that the parser read on the line of byte `offset`, before it;
/// empty when there is none.
fn key_before(table: &DeTable<'_>, source: &str, offset: usize) -> String {
    let line_start = source[..offset].rfind('\n').map_or(0, |i| i + 1);
    let mut best: Option<(usize, String)> = None;
    keys_in(table, "", &(line_start..offset), &mut best);
    best.map(|(_, path)| path).unwrap_or_default()
}

/// The key (with its path) of `table` that starts last within `range`, into `best`.
fn keys_in(
    table: &DeTable<'_>,
    prefix: &str,
    range: &std::ops::Range<usize>,
    best: &mut Option<(usize, String)>,
) {
    for (key, value) in table {
        let path = join(prefix, key.get_ref().as_ref());
        let start = key.span().start;
        if range.contains(&start) && best.as_ref().is_none_or(|(s, _)| start >= *s) {
            *best = Some((start, path.clone()));
        }
        match value.get_ref() {
            DeValue::Table(t) => keys_in(t, &path, range, best),
            DeValue::Array(a) => {
                for (i, el) in a.iter().enumerate() {
                    if let DeValue::Table(t) = el.get_ref() {
                        keys_in(t, &format!("{path}[{i}]"), range, best);
                    }
                }
            }
            _ => {}
        }
    }
}

/// The key path of the table (or array-of-tables element) whose header holds byte `offset`;
/// empty for the top level.
fn table_at(table: &DeTable<'_>, offset: usize) -> String {
    let mut best: Option<(usize, String)> = None;
    collect_tables(table, "", offset, &mut best);
    best.map(|(_, path)| path).unwrap_or_default()
}

/// Offer every table and array-of-tables element of `table` (at `prefix`) holding `offset`.
fn collect_tables(
    table: &DeTable<'_>,
    prefix: &str,
    offset: usize,
    best: &mut Option<(usize, String)>,
) {
    for (key, value) in table {
        let path = join(prefix, key.get_ref().as_ref());
        match value.get_ref() {
            DeValue::Table(t) => {
                offer(&value.span(), &path, offset, best);
                collect_tables(t, &path, offset, best);
            }
            DeValue::Array(a) => {
                for (i, el) in a.iter().enumerate() {
                    if let DeValue::Table(t) = el.get_ref() {
                        let at = format!("{path}[{i}]");
                        offer(&el.span(), &at, offset, best);
                        collect_tables(t, &at, offset, best);
                    }
                }
            }
            _ => {}
        }
    }
}

/// Offer every key, value and array-of-tables element of `table` (at `prefix`) holding `offset`.
fn collect(table: &DeTable<'_>, prefix: &str, offset: usize, best: &mut Option<(usize, String)>) {
    for (key, value) in table {
        let path = join(prefix, key.get_ref().as_ref());
        offer(&key.span(), &path, offset, best);
        offer(&value.span(), &path, offset, best);
        match value.get_ref() {
            DeValue::Table(t) => collect(t, &path, offset, best),
            DeValue::Array(a) => {
                for (i, el) in a.iter().enumerate() {
                    if let DeValue::Table(t) = el.get_ref() {
                        let at = format!("{path}[{i}]");
                        offer(&el.span(), &at, offset, best);
                        collect(t, &at, offset, best);
                    }
                }
            }
            _ => {}
        }
    }
}

/// Keep `path` as the best candidate if `span` holds `offset` and is shorter (or as short and
/// deeper) than the best so far.
fn offer(
    span: &std::ops::Range<usize>,
    path: &str,
    offset: usize,
    best: &mut Option<(usize, String)>,
) {
    let holds = span.contains(&offset) || (span.is_empty() && span.start == offset);
    let better = best
        .as_ref()
        .is_none_or(|(len, p)| span.len() < *len || (span.len() == *len && path.len() > p.len()));
    if holds && better {
        *best = Some((span.len(), path.to_string()));
    }
}

/// Byte offset of the value (or, failing that, the closest enclosing table) at a key path.
fn span_of(source: &str, key: &str) -> Option<usize> {
    let doc = DeTable::parse(source).ok()?;
    let mut best: Option<usize> = None;
    let mut table = doc.get_ref();
    let mut parts = key.split('.').peekable();
    while let Some(part) = parts.next() {
        let (name, index) = match part.split_once('[') {
            Some((n, i)) => (n, i.trim_end_matches(']').parse::<usize>().ok()),
            None => (part, None),
        };
        let Some(value) = table.get(name) else {
            return best;
        };
        best = Some(value.span().start);
        let value = match (index, value.get_ref().as_array()) {
            (Some(i), Some(arr)) => {
                let el = arr.get(i)?;
                best = Some(el.span().start);
                el
            }
            _ => value,
        };
        match value.get_ref().as_table() {
            Some(t) if parts.peek().is_some() => table = t,
            _ => {
                if parts.peek().is_some() {
                    return best;
                }
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_paths_follow_array_tables() {
        let src = "duration = 1.0\n[[link]]\nmass = 1\n[[link]]\nmass = 2\n[[joint]]\n[joint.friction]\nmodel = \"x\"\n";
        let doc = DeTable::parse(src).unwrap();
        let at = |needle: &str, nth: usize| src.match_indices(needle).nth(nth).unwrap().0;
        assert_eq!(path_at(doc.get_ref(), at("duration", 0)), "duration");
        assert_eq!(path_at(doc.get_ref(), at("mass", 1)), "link[1].mass");
        assert_eq!(path_at(doc.get_ref(), at("2", 0)), "link[1].mass");
        assert_eq!(
            path_at(doc.get_ref(), at("model", 0)),
            "joint[0].friction.model"
        );
    }

    #[test]
    fn spans_are_found_for_nested_keys() {
        let src = "duration = 1.0\noutput_rate = 10.0\n[[link]]\nmass = 1\n[[link]]\nmass = -2\n";
        let o = span_of(src, "link[1].mass").unwrap();
        assert_eq!(line_col(src, o).0, 6);
    }
}
