//! Technique parameters: declared once per technique with their defaults and limits,
//! set from the command line with `--set key=value`, and reported in full in every JSON.

use std::collections::BTreeMap;
use std::fmt;

use crate::error::RenderError;

#[derive(Clone, Debug, PartialEq)]
pub enum ParamValue {
    Float(f32),
    Int(u32),
    Choice(String),
}

impl fmt::Display for ParamValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamValue::Float(x) => write!(f, "{x}"),
            ParamValue::Int(x) => write!(f, "{x}"),
            ParamValue::Choice(s) => write!(f, "{s}"),
        }
    }
}

/// What values a parameter takes.
#[derive(Clone, Copy, Debug)]
pub enum ParamKind {
    Float { min: f32, max: f32 },
    Int { min: u32, max: u32 },
    Choice(&'static [&'static str]),
}

#[derive(Clone, Copy, Debug)]
pub struct ParamSpec {
    pub name: &'static str,
    pub kind: ParamKind,
    /// Default, written as on the command line.
    pub default: &'static str,
    /// One line: meaning and unit.
    pub help: &'static str,
}

impl ParamSpec {
    pub fn parse(&self, text: &str) -> Result<ParamValue, String> {
        let t = text.trim();
        match self.kind {
            ParamKind::Float { min, max } => {
                let x: f32 = t
                    .parse()
                    .map_err(|_| format!("{}={text}: not a number", self.name))?;
                if !x.is_finite() {
                    return Err(format!("{}={text}: must be a finite number", self.name));
                }
                if x < min || x > max {
                    return Err(format!("{}={text}: must be in [{min}, {max}]", self.name));
                }
                Ok(ParamValue::Float(x))
            }
            ParamKind::Int { min, max } => {
                let x: u32 = t
                    .parse()
                    .map_err(|_| format!("{}={text}: not a whole number", self.name))?;
                if x < min || x > max {
                    return Err(format!("{}={text}: must be in [{min}, {max}]", self.name));
                }
                Ok(ParamValue::Int(x))
            }
            ParamKind::Choice(options) => {
                if options.contains(&t) {
                    Ok(ParamValue::Choice(t.to_string()))
                } else {
                    Err(format!(
                        "{}={text}: valid values are {}",
                        self.name,
                        options.join(", ")
                    ))
                }
            }
        }
    }

    /// The range or choices, for `penumbra list` and `--help`.
    pub fn domain(&self) -> String {
        match self.kind {
            ParamKind::Float { min, max } => format!("{min}..{max}"),
            ParamKind::Int { min, max } => format!("{min}..{max}"),
            ParamKind::Choice(o) => o.join("|"),
        }
    }
}

/// Every parameter of one technique, defaults filled in.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Params(pub BTreeMap<String, ParamValue>);

impl Params {
    /// Defaults of `specs`, overridden by `key=value` strings. Unknown keys and bad values are
    /// errors that name the key and list what is valid.
    pub fn from_sets(
        technique: &str,
        specs: &[ParamSpec],
        sets: &[String],
    ) -> Result<Params, RenderError> {
        let mut map = BTreeMap::new();
        for s in specs {
            let v = s
                .parse(s.default)
                .map_err(|e| RenderError::Input(format!("bad default {e}")))?;
            map.insert(s.name.to_string(), v);
        }
        for set in sets {
            let Some((k, v)) = set.split_once('=') else {
                return Err(RenderError::Input(format!(
                    "--set {set}: expected key=value"
                )));
            };
            let k = k.trim();
            let spec = specs.iter().find(|s| s.name == k).ok_or_else(|| {
                let valid: Vec<&str> = specs.iter().map(|s| s.name).collect();
                RenderError::Input(format!(
                    "--set {set}: technique {technique} has no parameter \"{k}\"; valid: {}",
                    if valid.is_empty() {
                        "(none)".to_string()
                    } else {
                        valid.join(", ")
                    }
                ))
            })?;
            let value = spec
                .parse(v)
                .map_err(|e| RenderError::Input(format!("--set {e}")))?;
            map.insert(k.to_string(), value);
        }
        Ok(Params(map))
    }

    pub fn float(&self, name: &str) -> f32 {
        match self.0.get(name) {
            Some(ParamValue::Float(x)) => *x,
            Some(ParamValue::Int(x)) => *x as f32,
            _ => panic!("technique reads undeclared float parameter {name}"),
        }
    }

    pub fn int(&self, name: &str) -> u32 {
        match self.0.get(name) {
            Some(ParamValue::Int(x)) => *x,
            _ => panic!("technique reads undeclared int parameter {name}"),
        }
    }

    pub fn choice(&self, name: &str) -> &str {
        match self.0.get(name) {
            Some(ParamValue::Choice(s)) => s,
            _ => panic!("technique reads undeclared choice parameter {name}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPECS: &[ParamSpec] = &[
        ParamSpec {
            name: "bias",
            kind: ParamKind::Float { min: 0.0, max: 1.0 },
            default: "0.01",
            help: "",
        },
        ParamSpec {
            name: "map_size",
            kind: ParamKind::Int {
                min: 16,
                max: 16384,
            },
            default: "2048",
            help: "",
        },
        ParamSpec {
            name: "cull",
            kind: ParamKind::Choice(&["back", "front", "none"]),
            default: "none",
            help: "",
        },
    ];

    fn sets(s: &[&str]) -> Vec<String> {
        s.iter().map(|x| x.to_string()).collect()
    }

    #[test]
    fn defaults_and_overrides() {
        let p = Params::from_sets("t", SPECS, &sets(&["bias=0", "cull=front"])).expect("ok");
        assert_eq!(p.float("bias"), 0.0);
        assert_eq!(p.int("map_size"), 2048);
        assert_eq!(p.choice("cull"), "front");
    }

    #[test]
    fn bad_sets_name_the_key_and_what_is_valid() {
        let e = |s: &[&str]| {
            Params::from_sets("t", SPECS, &sets(s))
                .unwrap_err()
                .to_string()
        };
        assert!(e(&["bais=1"]).contains("valid: bias, map_size, cull"));
        assert!(e(&["bias=nan"]).contains("finite"));
        assert!(e(&["bias=inf"]).contains("finite"));
        assert!(e(&["bias=2"]).contains("[0, 1]"));
        assert!(e(&["map_size=0"]).contains("[16, 16384]"));
        assert!(e(&["map_size=1.5"]).contains("whole number"));
        assert!(e(&["cull=sideways"]).contains("back, front, none"));
        assert!(e(&["bias"]).contains("key=value"));
    }
}
