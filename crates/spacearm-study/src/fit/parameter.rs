//! The fitted parameters: key paths with optional bounds, and the smooth transformation that
//! keeps a bounded parameter inside its bounds.
//!
//! `KEY`, `KEY=LOW:HIGH`, `KEY=LOW:` or `KEY=:HIGH`. The minimizer works on an unbounded
//! internal coordinate u of each parameter x:
//!
//! | bounds | x(u) | u(x) | dx/du |
//! |---|---|---|---|
//! | none | u | x | 1 |
//! | [L, ∞) | L + eᵘ | ln(x − L) | x − L |
//! | (−∞, H] | H − eᵘ | ln(H − x) | −(H − x) |
//! | [L, H] | L + (H − L)/(1 + e⁻ᵘ) | ln((x − L)/(H − x)) | (x − L)(H − x)/(H − L) |
//!
//! Each is smooth and monotonic, so a minimum inside the bounds is a minimum in u; a parameter
//! that the data push against a bound approaches it as u → ±∞ (and is named in the warnings).
//! The initial value must lie strictly inside the bounds.
//!
//! A key path is one of the resolved scenario (`spacearm::key_path`); `[*]` in place of one
//! index makes one parameter of every element (`joint[*].stiffness`: every joint's stiffness,
//! fitted as one value).

use super::FitError;

/// Bounds of one parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bounds {
    None,
    Lower(f64),
    Upper(f64),
    Both(f64, f64),
}

/// One fitted parameter as given.
#[derive(Debug, Clone, PartialEq)]
pub struct FitParameter {
    /// The key path as given (may hold `[*]`).
    pub key: String,
    pub bounds: Bounds,
}

fn bad(key: &str, message: impl Into<String>) -> FitError {
    FitError::Parameter {
        key: key.to_string(),
        message: message.into(),
    }
}

impl FitParameter {
    /// Parse `KEY[=LOW:HIGH]` (either bound may be left out).
    pub fn parse(text: &str) -> Result<FitParameter, FitError> {
        let text = text.trim();
        let Some((key, range)) = text.split_once('=') else {
            return FitParameter::new(text, Bounds::None);
        };
        let key = key.trim();
        let Some((lo, hi)) = range.split_once(':') else {
            return Err(bad(
                key,
                format!("bounds must be LOW:HIGH (either may be empty), got {range:?}"),
            ));
        };
        let number = |s: &str, which: &str| -> Result<Option<f64>, FitError> {
            let s = s.trim();
            if s.is_empty() {
                return Ok(None);
            }
            match s.parse::<f64>() {
                Ok(x) if x.is_finite() => Ok(Some(x)),
                _ => Err(bad(
                    key,
                    format!("the {which} bound must be a finite number, got {s:?}"),
                )),
            }
        };
        let bounds = match (number(lo, "lower")?, number(hi, "upper")?) {
            (None, None) => Bounds::None,
            (Some(l), None) => Bounds::Lower(l),
            (None, Some(h)) => Bounds::Upper(h),
            (Some(l), Some(h)) => Bounds::Both(l, h),
        };
        FitParameter::new(key, bounds)
    }

    /// A parameter with these bounds (LOW < HIGH).
    pub fn new(key: &str, bounds: Bounds) -> Result<FitParameter, FitError> {
        if key.is_empty() {
            return Err(bad(key, "empty key path"));
        }
        if let Bounds::Both(l, h) = bounds
            && l.partial_cmp(&h) != Some(std::cmp::Ordering::Less)
        {
            return Err(bad(
                key,
                format!("the lower bound {l} must be below the upper bound {h}"),
            ));
        }
        if key.matches("[*]").count() > 1 {
            return Err(bad(key, "at most one `[*]` in a key path"));
        }
        Ok(FitParameter {
            key: key.to_string(),
            bounds,
        })
    }

    /// Whether `x` lies strictly inside the bounds.
    pub fn inside(&self, x: f64) -> bool {
        match self.bounds {
            Bounds::None => true,
            Bounds::Lower(l) => x > l,
            Bounds::Upper(h) => x < h,
            Bounds::Both(l, h) => x > l && x < h,
        }
    }

    /// The bounds as text (`[L, H]`), for messages.
    pub fn bounds_text(&self) -> String {
        match self.bounds {
            Bounds::None => "(−∞, ∞)".into(),
            Bounds::Lower(l) => format!("({l}, ∞)"),
            Bounds::Upper(h) => format!("(−∞, {h})"),
            Bounds::Both(l, h) => format!("({l}, {h})"),
        }
    }

    /// u(x).
    pub fn to_internal(&self, x: f64) -> f64 {
        match self.bounds {
            Bounds::None => x,
            Bounds::Lower(l) => (x - l).ln(),
            Bounds::Upper(h) => (h - x).ln(),
            Bounds::Both(l, h) => ((x - l) / (h - x)).ln(),
        }
    }

    /// x(u).
    pub fn to_external(&self, u: f64) -> f64 {
        match self.bounds {
            Bounds::None => u,
            Bounds::Lower(l) => l + u.exp(),
            Bounds::Upper(h) => h - u.exp(),
            Bounds::Both(l, h) => {
                // written so that neither branch overflows
                if u >= 0.0 {
                    l + (h - l) / (1.0 + (-u).exp())
                } else {
                    let e = u.exp();
                    l + (h - l) * e / (1.0 + e)
                }
            }
        }
    }

    /// dx/du at u.
    pub fn derivative(&self, u: f64) -> f64 {
        match self.bounds {
            Bounds::None => 1.0,
            Bounds::Lower(_) => u.exp(),
            Bounds::Upper(_) => -u.exp(),
            Bounds::Both(l, h) => {
                let x = self.to_external(u);
                (x - l) * (h - x) / (h - l)
            }
        }
    }

    /// Whether x is within a relative 1e-6 of the bounds' span (or of |x|) from a bound.
    pub fn at_bound(&self, x: f64) -> Option<f64> {
        let near = |b: f64, scale: f64| (x - b).abs() <= 1e-6 * scale;
        match self.bounds {
            Bounds::None => None,
            Bounds::Lower(l) => near(l, l.abs().max(x.abs()).max(1e-300)).then_some(l),
            Bounds::Upper(h) => near(h, h.abs().max(x.abs()).max(1e-300)).then_some(h),
            Bounds::Both(l, h) => {
                if near(l, h - l) {
                    Some(l)
                } else if near(h, h - l) {
                    Some(h)
                } else {
                    None
                }
            }
        }
    }

    /// The key paths this parameter sets in `table`: itself, or one per element for `[*]`.
    pub fn expand(&self, table: &toml::Table) -> Result<Vec<String>, FitError> {
        let Some((before, after)) = self.key.split_once("[*]") else {
            return Ok(vec![self.key.clone()]);
        };
        let array = get(table, before)
            .and_then(toml::Value::as_array)
            .ok_or_else(|| bad(&self.key, format!("`{before}` is not an array of the resolved scenario, so `[*]` has nothing to range over")))?;
        if array.is_empty() {
            return Err(bad(&self.key, format!("`{before}` is empty")));
        }
        Ok((0..array.len())
            .map(|i| format!("{before}[{i}]{after}"))
            .collect())
    }
}

/// The value at a key path of a resolved scenario table (`link[1].mass`), if it exists.
pub fn get<'a>(table: &'a toml::Table, path: &str) -> Option<&'a toml::Value> {
    let mut here: Option<&toml::Value> = None;
    let mut tab = table;
    for part in path.split('.') {
        let (name, index) = match part.split_once('[') {
            Some((n, rest)) => (n, Some(rest.strip_suffix(']')?.parse::<usize>().ok()?)),
            None => (part, None),
        };
        let v = tab.get(name)?;
        let v = match index {
            Some(i) => v.as_array()?.get(i)?,
            None => v,
        };
        here = Some(v);
        if let Some(t) = v.as_table() {
            tab = t;
        }
    }
    here
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_keys_and_bounds() {
        let p = FitParameter::parse("joint[0].stiffness=100:500").unwrap();
        assert_eq!(p.key, "joint[0].stiffness");
        assert_eq!(p.bounds, Bounds::Both(100.0, 500.0));
        assert_eq!(
            FitParameter::parse("link[1].mass=0:").unwrap().bounds,
            Bounds::Lower(0.0)
        );
        assert_eq!(
            FitParameter::parse("a=:-1e-3").unwrap().bounds,
            Bounds::Upper(-1e-3)
        );
        assert_eq!(FitParameter::parse("a").unwrap().bounds, Bounds::None);
        for bad in ["a=1", "a=x:2", "a=2:1", "a=1:inf", "=1:2", "a[*].b[*].c"] {
            assert!(FitParameter::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn the_transformations_invert_and_differentiate() {
        for bounds in [
            Bounds::None,
            Bounds::Lower(2.0),
            Bounds::Upper(-1.0),
            Bounds::Both(-3.0, 5.0),
        ] {
            let p = FitParameter::new("a", bounds).unwrap();
            for x in [-2.5, -1.5, 0.5, 3.0, 4.9] {
                if !p.inside(x) {
                    continue;
                }
                let u = p.to_internal(x);
                assert!((p.to_external(u) - x).abs() < 1e-12, "{bounds:?} {x}");
                // dx/du against a central difference
                let h = 1e-6;
                let fd = (p.to_external(u + h) - p.to_external(u - h)) / (2.0 * h);
                assert!(
                    (p.derivative(u) - fd).abs() < 1e-7 * fd.abs().max(1.0),
                    "{bounds:?} {x}"
                );
            }
            // far out, the bounds hold
            for u in [-800.0, 800.0] {
                let x = p.to_external(u);
                assert!(
                    x.is_finite()
                        || bounds == Bounds::None
                        || matches!(bounds, Bounds::Lower(_) | Bounds::Upper(_))
                );
                if let Bounds::Both(l, h) = bounds {
                    assert!((l..=h).contains(&x));
                }
            }
        }
    }

    #[test]
    fn stars_expand_over_the_array() {
        let t: toml::Table =
            toml::from_str("[[joint]]\nstiffness = 1.0\n[[joint]]\nstiffness = 2.0\n").unwrap();
        let p = FitParameter::parse("joint[*].stiffness").unwrap();
        assert_eq!(
            p.expand(&t).unwrap(),
            vec!["joint[0].stiffness", "joint[1].stiffness"]
        );
        assert_eq!(
            get(&t, "joint[1].stiffness").and_then(|v| v.as_float()),
            Some(2.0)
        );
        assert!(get(&t, "joint[2].stiffness").is_none());
        assert!(
            FitParameter::parse("link[*].mass")
                .unwrap()
                .expand(&t)
                .is_err()
        );
    }
}
