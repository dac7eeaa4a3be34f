//! Setting one value of a resolved scenario by its key path (sweeps, Python `with_value`).
//!
//! Key paths are dotted names into the resolved scenario ([`crate::Model::to_scenario`], every
//! default written out), with arrays of tables and arrays of numbers indexed from 0:
//! `link[1].mass`, `joint[0].friction.viscous`, `base.disturbance[0].seed`, `initial.rates[1]`,
//! `solver.rtol`. The key must exist and the value must have its type, except that an integer is
//! accepted for a float and a float with no fractional part for an integer.
//!
//! Two kinds of keys behave specially:
//! - **Optional keys that a resolved scenario may leave out** ([`OPTIONAL`]: `base.rotation`,
//!   `solver.step`, `analysis.tail`, `capture[i].velocity`, …) are created with their defaults
//!   when a path goes into them, so `base.rotation.frequency` works on a scenario without
//!   `[base.rotation]` (which is then created with `rate_amplitude = 0`: no rotation until the
//!   amplitude is set too). `initial.motor_angles`, `initial.motor_rates` and `initial.bristle`
//!   ([`DERIVED`]) are created from `initial.angles`, `initial.rates` and zeros.
//! - **A table's selector**: setting `joint[i].friction.model` to another law replaces the
//!   whole friction table by that law with its defaults (the old law's coefficients do not
//!   belong to the new one). A table value (`joint[0].friction = {model = "viscous-coulomb",
//!   viscous = 0.5}`) replaces a table as a whole.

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

/// Keys a resolved scenario may leave out, with the value a key path into them creates. `[]`
/// stands for any index.
pub const OPTIONAL: [(&str, &str); 7] = [
    (
        "base.rotation",
        "{ rate_amplitude = 0.0, frequency = 1.0, phase = 0.0 }",
    ),
    ("solver.step", "0.0"),
    ("analysis.tail", "0.0"),
    ("capture[].velocity", "[0.0, 0.0]"),
    ("capture[].angular_velocity", "0.0"),
    ("base.disturbance[].rms", "0.0"),
    ("joint[].friction", "{ model = \"none\" }"),
];

/// Keys whose value selects which other keys its table has: changing it resets the table.
const SELECTORS: [&str; 1] = ["joint[].friction.model"];

/// `path` with every index written `[]` (`link[1].mass` → `link[].mass`).
fn pattern(parts: &[&str]) -> String {
    parts
        .iter()
        .map(|p| match p.split_once('[') {
            Some((n, _)) => format!("{n}[]"),
            None => p.to_string(),
        })
        .collect::<Vec<_>>()
        .join(".")
}

/// The default value of an optional key path pattern.
fn optional_default(pattern: &str) -> Option<toml::Value> {
    let (_, text) = OPTIONAL.iter().find(|(p, _)| *p == pattern)?;
    let doc: toml::Table = toml::from_str(&format!("v = {text}")).ok()?;
    doc.get("v").cloned()
}

/// Keys a resolved scenario leaves out whose default is another key's value in the same table
/// ([`DERIVED`]), and [`OPTIONAL`]'s: the default of `pattern` in the table `here` that lacks it.
fn default_in(here: &toml::Table, pattern: &str) -> Option<toml::Value> {
    // `initial.motor_angles[1]`: the array is created whole
    let whole = pattern.strip_suffix("[]").unwrap_or(pattern);
    match DERIVED.iter().find(|(p, _)| *p == whole) {
        Some((_, "zeros like angles")) => here.get("angles").and_then(|a| {
            a.as_array()
                .map(|a| toml::Value::Array(vec![toml::Value::Float(0.0); a.len()]))
        }),
        Some((_, from)) => here.get(*from).cloned(),
        None => optional_default(pattern),
    }
}

/// Keys of `[initial]` that a resolved scenario leaves out when they take their defaults, with
/// where a key path into them takes its value: the motors start at the links' angles and rates
/// (so that sweeping `initial.angles` moves both), the bristles at 0.
pub const DERIVED: [(&str, &str); 3] = [
    ("initial.motor_angles", "angles"),
    ("initial.motor_rates", "rates"),
    ("initial.bristle", "zeros like angles"),
];

/// The first optional table or key on `path` that `table` lacks (and [`set_key_path`] would
/// create with its defaults), if any.
pub fn absent_optional(table: &toml::Table, path: &str) -> Option<String> {
    let parts: Vec<&str> = path.split('.').collect();
    let mut here = table;
    for (i, part) in parts.iter().enumerate() {
        let (name, index) = match part.split_once('[') {
            Some((n, rest)) => (
                n,
                rest.strip_suffix(']').and_then(|x| x.parse::<usize>().ok()),
            ),
            None => (*part, None),
        };
        let Some(entry) = here.get(name) else {
            return default_in(here, &pattern(&parts[..=i])).map(|_| parts[..=i].join("."));
        };
        let entry = match (index, entry) {
            (Some(k), toml::Value::Array(a)) => a.get(k)?,
            _ => entry,
        };
        here = entry.as_table()?;
    }
    None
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
        if !table.contains_key(name)
            && let Some(default) = default_in(table, &pattern(&parts[..=i]))
        {
            table.insert(name.to_string(), default);
        }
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
        if last && index.is_none() && SELECTORS.contains(&pattern(&parts).as_str()) {
            let old = table.get(name).expect("checked above");
            let v = coerce(old, value)?;
            if *old != v {
                // another law: its table holds only the selector, the rest takes the defaults
                table.retain(|k, _| k == name);
            }
            table.insert(name.to_string(), v.clone());
            return Ok(v);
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
    fn every_optional_default_parses() {
        for (p, _) in OPTIONAL {
            assert!(optional_default(p).is_some(), "{p}");
        }
    }

    #[test]
    fn absent_optional_tables_are_created_with_their_defaults() {
        let mut t: toml::Table = toml::from_str("[base]\nvelocity = [0.0, 0.0]\n").unwrap();
        assert_eq!(
            absent_optional(&t, "base.rotation.frequency").as_deref(),
            Some("base.rotation")
        );
        set_key_path(&mut t, "base.rotation.frequency", toml::Value::Integer(3)).unwrap();
        assert_eq!(t["base"]["rotation"]["frequency"].as_float(), Some(3.0));
        assert_eq!(
            t["base"]["rotation"]["rate_amplitude"].as_float(),
            Some(0.0)
        );
        assert_eq!(absent_optional(&t, "base.rotation.frequency"), None);
        // not optional: still an error
        assert!(set_key_path(&mut t, "base.spin", toml::Value::Float(1.0)).is_err());
    }

    #[test]
    fn absent_initial_joint_states_start_from_the_links_values() {
        let mut t: toml::Table =
            toml::from_str("[initial]\nangles = [0.1, 0.2]\nrates = [0.0, 3.0]\n").unwrap();
        assert_eq!(
            absent_optional(&t, "initial.motor_rates").as_deref(),
            Some("initial.motor_rates")
        );
        set_key_path(&mut t, "initial.motor_angles[1]", toml::Value::Float(0.5)).unwrap();
        set_key_path(&mut t, "initial.motor_rates[0]", toml::Value::Integer(1)).unwrap();
        set_key_path(&mut t, "initial.bristle[0]", toml::Value::Float(1e-4)).unwrap();
        let f = |k: &str| -> Vec<f64> {
            t["initial"][k]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_float().unwrap())
                .collect()
        };
        assert_eq!(f("motor_angles"), [0.1, 0.5]);
        assert_eq!(f("motor_rates"), [1.0, 3.0]);
        assert_eq!(f("bristle"), [1e-4, 0.0]);
        assert_eq!(absent_optional(&t, "initial.motor_rates"), None);
    }

    #[test]
    fn changing_the_friction_law_resets_its_table() {
        let mut t: toml::Table = toml::from_str(
            "[[joint]]\nstiffness = 1.0\n[joint.friction]\nmodel = \"stribeck-tanh\"\nviscous = 1.0\ncoulomb = 0.2\n",
        )
        .unwrap();
        set_key_path(
            &mut t,
            "joint[0].friction.model",
            toml::Value::String("stribeck-tanh".into()),
        )
        .unwrap();
        assert_eq!(t["joint"][0]["friction"]["viscous"].as_float(), Some(1.0));
        set_key_path(
            &mut t,
            "joint[0].friction.model",
            toml::Value::String("none".into()),
        )
        .unwrap();
        assert_eq!(t["joint"][0]["friction"].as_table().unwrap().len(), 1);
    }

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
