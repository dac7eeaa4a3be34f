//! Setting one value of a resolved scenario by its key path (sweeps, Python `with_value`).
//!
//! Key paths are dotted names into the resolved scenario ([`crate::Model::to_scenario`], every
//! default written out), with arrays of tables and arrays of numbers indexed from 0:
//! `link[1].mass`, `joint[0].friction.viscous`, `base.disturbance[0].seed`, `initial.rates[1]`,
//! `solver.rtol`. The key must exist and the value must have its type, except that an integer is
//! accepted for a float and a float with no fractional part for an integer.

/// Why a value could not be set.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KeyPathError {
    /// The path names no existing key or element.
    #[error("{0}")]
    Missing(String),
    /// The key exists but the value has another type.
    #[error("{0}")]
    Type(String),
}

/// Set the value at `path` in the resolved scenario `table`; returns the value as applied.
pub fn set_key_path(
    table: &mut toml::Table,
    path: &str,
    value: toml::Value,
) -> Result<toml::Value, KeyPathError> {
    let parts: Vec<&str> = path.split('.').collect();
    let mut table = table;
    for (i, part) in parts.iter().enumerate() {
        let last = i + 1 == parts.len();
        // `name` or `name[index]`
        let (name, index) = match part.split_once('[') {
            Some((n, rest)) => {
                let idx = rest
                    .strip_suffix(']')
                    .and_then(|x| x.parse::<usize>().ok())
                    .ok_or_else(|| KeyPathError::Missing(format!("bad index in `{part}`")))?;
                (n, Some(idx))
            }
            None => (*part, None),
        };
        if !table.contains_key(name) {
            let here = parts[..i].join(".");
            let known: Vec<&str> = table.keys().map(String::as_str).collect();
            return Err(KeyPathError::Missing(format!(
                "the resolved scenario has no key `{name}` {}(keys here: {})",
                if here.is_empty() {
                    String::new()
                } else {
                    format!("in `{here}` ")
                },
                known.join(", ")
            )));
        }
        let entry = table.get_mut(name).expect("checked above");
        let entry = match index {
            Some(idx) => {
                let arr = entry
                    .as_array_mut()
                    .ok_or_else(|| KeyPathError::Missing(format!("`{name}` is not an array")))?;
                let len = arr.len();
                arr.get_mut(idx).ok_or_else(|| {
                    KeyPathError::Missing(format!("`{name}` has {len} elements, no index {idx}"))
                })?
            }
            None => entry,
        };
        if last {
            let v = coerce(entry, value)?;
            *entry = v.clone();
            return Ok(v);
        }
        table = entry.as_table_mut().ok_or_else(|| {
            KeyPathError::Missing(format!(
                "`{part}` is not a table, so `{path}` does not exist"
            ))
        })?;
    }
    Err(KeyPathError::Missing("empty key path".into()))
}

/// `value` converted to the type of `old`, where that loses nothing.
fn coerce(old: &toml::Value, value: toml::Value) -> Result<toml::Value, KeyPathError> {
    use toml::Value::{Array, Float, Integer};
    match (old, value) {
        (Float(_), Integer(x)) => Ok(Float(x as f64)),
        // 9e15 < 2⁵³: every such float is an exact integer
        (Integer(_), Float(x)) if x.fract() == 0.0 && x.abs() < 9e15 => Ok(Integer(x as i64)),
        (Array(olds), Array(new)) => {
            // the element type of the old array (a resolved array is never mixed)
            match olds.first() {
                Some(first) => new
                    .into_iter()
                    .map(|x| coerce(first, x))
                    .collect::<Result<Vec<_>, KeyPathError>>()
                    .map(Array),
                None => Ok(Array(new)),
            }
        }
        (old, v) if old.same_type(&v) => Ok(v),
        (old, v) => Err(KeyPathError::Type(format!(
            "expected {} {}, got {v}",
            article(old.type_str()),
            old.type_str()
        ))),
    }
}

fn article(word: &str) -> &'static str {
    if word.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sets_existing_keys_and_refuses_the_rest() {
        let mut t: toml::Table =
            toml::from_str("a = 1.0\n[[link]]\nmass = 2.0\n[[link]]\nmass = 3.0\n").unwrap();
        assert_eq!(
            set_key_path(&mut t, "link[1].mass", toml::Value::Integer(5)),
            Ok(toml::Value::Float(5.0))
        );
        assert_eq!(t["link"][1]["mass"].as_float(), Some(5.0));
        assert!(matches!(
            set_key_path(&mut t, "link[2].mass", toml::Value::Float(1.0)),
            Err(KeyPathError::Missing(_))
        ));
        assert!(matches!(
            set_key_path(&mut t, "link[0].masss", toml::Value::Float(1.0)),
            Err(KeyPathError::Missing(_))
        ));
        assert!(matches!(
            set_key_path(&mut t, "a", toml::Value::String("x".into())),
            Err(KeyPathError::Type(_))
        ));
    }
}
