//! Technique parameters: declared once per technique with their defaults and limits,
//! set from the command line with `--set key=value`, and reported in full in every JSON.
//!
//! A technique declares its parameters as a typed struct with [`param_set!`](crate::param_set)
//! (and its choices as enums with [`choice!`](crate::choice)): the one declaration yields the
//! struct, its [`ParamSpec`]s (which `list`, `--set`, the viewer's panel, `tune` and the fuzzer
//! read) and the conversion from [`Params`]. Shared parameters (the shadow-map family's
//! `MapParams`) are one struct embedded as the `base` of each member, which may change a
//! base default for itself. No technique looks a parameter up by its name.

use std::collections::BTreeMap;
use std::fmt;

use crate::error::RenderError;

/// One parameter's value.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamValue {
    /// A real number.
    Float(f32),
    /// A whole number.
    Int(u32),
    /// One of the parameter's named choices.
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
    /// A finite real number in `[min, max]`.
    Float {
        /// Smallest value.
        min: f32,
        /// Largest value.
        max: f32,
    },
    /// A whole number in `[min, max]`.
    Int {
        /// Smallest value.
        min: u32,
        /// Largest value.
        max: u32,
    },
    /// One of these names.
    Choice(&'static [&'static str]),
}

/// The declaration of one parameter.
#[derive(Clone, Copy, Debug)]
pub struct ParamSpec {
    /// Its name on the command line and in JSON.
    pub name: &'static str,
    /// What values it takes.
    pub kind: ParamKind,
    /// Default, written as on the command line.
    pub default: &'static str,
    /// One line: meaning and unit.
    pub help: &'static str,
}

impl ParamSpec {
    /// The value of `text`, or a one-line error naming the parameter and what is valid.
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

    /// The value of parameter `name`, if these parameters have it.
    pub fn get(&self, name: &str) -> Option<&ParamValue> {
        self.0.get(name)
    }

    /// A real parameter (a whole one converted), if these parameters have it.
    pub fn get_float(&self, name: &str) -> Option<f32> {
        match self.0.get(name) {
            Some(ParamValue::Float(x)) => Some(*x),
            Some(ParamValue::Int(x)) => Some(*x as f32),
            _ => None,
        }
    }

    /// A whole parameter, if these parameters have it.
    pub fn get_int(&self, name: &str) -> Option<u32> {
        match self.0.get(name) {
            Some(ParamValue::Int(x)) => Some(*x),
            _ => None,
        }
    }

    /// These parameters with `name` set to `value`, checked against `specs` (the value's type
    /// and range): what `tune` and a sweep use instead of formatting numbers into `--set`
    /// strings.
    pub fn with(
        &self,
        specs: &[ParamSpec],
        name: &str,
        value: ParamValue,
    ) -> Result<Params, RenderError> {
        let spec = specs
            .iter()
            .find(|s| s.name == name)
            .ok_or_else(|| RenderError::Input(format!("no parameter \"{name}\"")))?;
        let checked = spec.parse(&value.to_string()).map_err(RenderError::Input)?;
        if std::mem::discriminant(&checked) != std::mem::discriminant(&value)
            && !matches!(
                (&checked, &value),
                (ParamValue::Float(_), ParamValue::Int(_))
            )
        {
            return Err(RenderError::Input(format!("{name}={value}: wrong type")));
        }
        let mut out = self.clone();
        // Exactly the value given (a Float holds every f32 as parsed back from its Display).
        out.0.insert(name.to_string(), checked);
        Ok(out)
    }

    /// Parameter `name` converted to a typed field (what [`param_set!`](crate::param_set)'s
    /// conversion calls); the error names a missing or mistyped parameter.
    pub fn field<T: ParamField>(&self, name: &str) -> Result<T, RenderError> {
        self.0.get(name).and_then(T::from_value).ok_or_else(|| {
            RenderError::Input(format!(
                "parameter \"{name}\" is missing or of the wrong type for this technique"
            ))
        })
    }
}

/// A type a parameter can have in a typed parameter struct: `u32` (whole), `f32` (real) or a
/// [`choice!`](crate::choice) enum.
pub trait ParamField: Sized {
    /// The field's value from a parameter's (None if of another type or not a choice).
    fn from_value(v: &ParamValue) -> Option<Self>;
    /// The parameter's value of the field.
    fn to_value(&self) -> ParamValue;
}

impl ParamField for u32 {
    fn from_value(v: &ParamValue) -> Option<u32> {
        match v {
            ParamValue::Int(x) => Some(*x),
            _ => None,
        }
    }
    fn to_value(&self) -> ParamValue {
        ParamValue::Int(*self)
    }
}

impl ParamField for f32 {
    fn from_value(v: &ParamValue) -> Option<f32> {
        match v {
            ParamValue::Float(x) => Some(*x),
            ParamValue::Int(x) => Some(*x as f32),
            _ => None,
        }
    }
    fn to_value(&self) -> ParamValue {
        ParamValue::Float(*self)
    }
}

/// An enum whose variants are a choice parameter's names (made by [`choice!`](crate::choice)).
pub trait Choice: Sized + Copy + 'static {
    /// The names, in declaration order.
    const NAMES: &'static [&'static str];
    /// The variant of a name.
    fn from_name(name: &str) -> Option<Self>;
    /// The name of a variant.
    fn name(self) -> &'static str;
}

/// A typed parameter struct (made by [`param_set!`](crate::param_set)).
pub trait ParamSet: Sized + Clone + PartialEq + std::fmt::Debug {
    /// Every parameter's declaration, the base's first.
    const SPECS: &'static [ParamSpec];
    /// The struct from parameters built over [`ParamSet::SPECS`].
    fn from_params(p: &Params) -> Result<Self, RenderError>;
    /// Writes every field into `p`.
    fn write(&self, p: &mut Params);
    /// The defaults.
    fn defaults() -> Self {
        // The defaults parse (a unit test holds every technique to that).
        Self::from_params(&Params::from_sets("defaults", Self::SPECS, &[]).unwrap_or_default())
            .expect("the declared defaults are valid")
    }
    /// The struct as parameters.
    fn to_params(&self) -> Params {
        let mut p = Params::default();
        self.write(&mut p);
        p
    }
}

/// `base`'s declarations with some defaults changed, then `own`'s: the specs of a struct that
/// embeds another. A name in `defaults` that `base` lacks fails to compile.
pub const fn compose<const N: usize>(
    base: &[ParamSpec],
    defaults: &[(&'static str, &'static str)],
    own: &[ParamSpec],
) -> [ParamSpec; N] {
    assert!(base.len() + own.len() == N, "compose: wrong length");
    let blank = ParamSpec {
        name: "",
        kind: ParamKind::Int { min: 0, max: 0 },
        default: "",
        help: "",
    };
    let mut out = [blank; N];
    let mut i = 0;
    while i < base.len() {
        out[i] = base[i];
        i += 1;
    }
    let mut d = 0;
    while d < defaults.len() {
        let mut found = false;
        let mut j = 0;
        while j < base.len() {
            if str_eq(base[j].name, defaults[d].0) {
                out[j].default = defaults[d].1;
                found = true;
            }
            j += 1;
        }
        assert!(found, "compose: a changed default names no base parameter");
        d += 1;
    }
    let mut k = 0;
    while k < own.len() {
        out[base.len() + k] = own[k];
        k += 1;
    }
    out
}

const fn str_eq(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// A choice parameter's enum: `choice! { /// doc  pub enum Cull { None = "none", Back =
/// "back" } }` gives the enum (Copy, Eq, Debug) and its [`Choice`] and [`ParamField`] impls.
#[macro_export]
macro_rules! choice {
    (
        $(#[$meta:meta])*
        $vis:vis enum $name:ident { $( $(#[$vmeta:meta])* $variant:ident = $text:literal ),+ $(,)? }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        $vis enum $name { $( $(#[$vmeta])* $variant ),+ }

        impl $crate::params::Choice for $name {
            const NAMES: &'static [&'static str] = &[$($text),+];
            fn from_name(name: &str) -> Option<Self> {
                match name {
                    $($text => Some($name::$variant),)+
                    _ => None,
                }
            }
            fn name(self) -> &'static str {
                match self {
                    $($name::$variant => $text,)+
                }
            }
        }

        impl $crate::params::ParamField for $name {
            fn from_value(v: &$crate::params::ParamValue) -> Option<Self> {
                match v {
                    $crate::params::ParamValue::Choice(s) => {
                        <$name as $crate::params::Choice>::from_name(s)
                    }
                    _ => None,
                }
            }
            fn to_value(&self) -> $crate::params::ParamValue {
                $crate::params::ParamValue::Choice(
                    <$name as $crate::params::Choice>::name(*self).to_string(),
                )
            }
        }
    };
}

/// A technique's typed parameters, declared once:
///
/// ```ignore
/// param_set! {
///     /// pcf's parameters.
///     pub struct PcfParams {
///         @base map: MapParams { bias = "0.005" };   // optional: an embedded struct, defaults changed
///         samples: u32 = "16", Int(1, 64), "comparison taps per pixel";
///         radius: f32 = "2", Float(0.0, 64.0), "kernel radius in texels";
///         pattern: Pattern = "poisson", Choice, "tap pattern";
///     }
/// }
/// ```
///
/// gives the struct (each field documented by its help), its [`ParamSet`] impl (`SPECS`,
/// `from_params`, `write`).
#[macro_export]
macro_rules! param_set {
    (@kind $ty:ty, Int($min:expr, $max:expr)) => {
        $crate::params::ParamKind::Int { min: $min, max: $max }
    };
    (@kind $ty:ty, Float($min:expr, $max:expr)) => {
        $crate::params::ParamKind::Float { min: $min, max: $max }
    };
    (@kind $ty:ty, Choice) => {
        $crate::params::ParamKind::Choice(<$ty as $crate::params::Choice>::NAMES)
    };
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident {
            $(@base $base:ident : $base_ty:ty { $($dname:ident = $dval:literal),* $(,)? };)?
            $(
                $field:ident : $ty:ty = $default:literal, $kname:ident $(($($karg:expr),*))?, $help:expr;
            )*
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq)]
        $vis struct $name {
            $(
                #[doc = "The shared parameters."]
                pub $base: $base_ty,
            )?
            $(
                #[doc = $help]
                pub $field: $ty,
            )*
        }

        impl $name {
            const OWN: &'static [$crate::params::ParamSpec] = &[
                $($crate::params::ParamSpec {
                    name: stringify!($field),
                    kind: $crate::param_set!(@kind $ty, $kname $(($($karg),*))?),
                    default: $default,
                    help: $help,
                },)*
            ];
            const BASE: &'static [$crate::params::ParamSpec] =
                $crate::param_set!(@base_specs $($base_ty)?);
            const DEFAULTS: &'static [(&'static str, &'static str)] =
                &[$($((stringify!($dname), $dval)),*)?];
            const ALL: [$crate::params::ParamSpec; <$name>::BASE.len() + <$name>::OWN.len()] =
                $crate::params::compose(<$name>::BASE, <$name>::DEFAULTS, <$name>::OWN);
        }

        impl $crate::params::ParamSet for $name {
            const SPECS: &'static [$crate::params::ParamSpec] = &<$name>::ALL;
            fn from_params(
                p: &$crate::params::Params,
            ) -> Result<Self, $crate::error::RenderError> {
                Ok($name {
                    $($base: <$base_ty as $crate::params::ParamSet>::from_params(p)?,)?
                    $($field: p.field(stringify!($field))?,)*
                })
            }
            fn write(&self, p: &mut $crate::params::Params) {
                $(<$base_ty as $crate::params::ParamSet>::write(&self.$base, p);)?
                $(p.0.insert(
                    stringify!($field).to_string(),
                    $crate::params::ParamField::to_value(&self.$field),
                );)*
            }
        }
    };
    (@base_specs $base_ty:ty) => { <$base_ty as $crate::params::ParamSet>::SPECS };
    (@base_specs) => { &[] };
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
        assert_eq!(p.get_float("bias"), Some(0.0));
        assert_eq!(p.get_int("map_size"), Some(2048));
        assert_eq!(p.get("cull"), Some(&ParamValue::Choice("front".into())));
    }

    crate::choice! {
        /// A test choice.
        pub enum Side {
            /// Left.
            Left = "left",
            /// Right.
            Right = "right",
        }
    }

    crate::param_set! {
        /// A base.
        pub struct Base {
            size: u32 = "64", Int(1, 128), "a size";
            side: Side = "left", Choice, "a side";
        }
    }

    crate::param_set! {
        /// A struct embedding the base, one of its defaults changed.
        pub struct Member {
            @base base: Base { size = "32" };
            gain: f32 = "0.5", Float(0.0, 2.0), "a gain";
        }
    }

    /// One declaration gives the specs (the base's first, its changed default), the typed
    /// values, and back.
    #[test]
    fn a_param_set_declares_once_and_converts_both_ways() {
        let names: Vec<&str> = Member::SPECS.iter().map(|s| s.name).collect();
        assert_eq!(names, ["size", "side", "gain"]);
        assert_eq!(Member::SPECS[0].default, "32");
        assert_eq!(Base::SPECS[0].default, "64");
        assert_eq!(Member::SPECS[1].domain(), "left|right");
        let d = Member::defaults();
        assert_eq!((d.base.size, d.base.side, d.gain), (32, Side::Left, 0.5));
        let p =
            Params::from_sets("m", Member::SPECS, &sets(&["side=right", "gain=2"])).expect("valid");
        let m = Member::from_params(&p).expect("typed");
        assert_eq!((m.base.size, m.base.side, m.gain), (32, Side::Right, 2.0));
        assert_eq!(m.to_params(), p);
        // Parameters of another technique are an error naming the parameter, not a panic.
        let e = Member::from_params(&Params::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("\"size\""), "{e}");
    }

    /// `with` sets one value exactly, checked against the declaration.
    #[test]
    fn with_sets_a_typed_value_within_its_range() {
        let p = Member::defaults().to_params();
        let q = p
            .with(Member::SPECS, "gain", ParamValue::Float(0.005))
            .expect("in range");
        assert_eq!(Member::from_params(&q).expect("typed").gain, 0.005);
        assert!(
            p.with(Member::SPECS, "gain", ParamValue::Float(3.0))
                .is_err()
        );
        assert!(
            p.with(Member::SPECS, "gian", ParamValue::Float(1.0))
                .is_err()
        );
        assert!(
            p.with(Member::SPECS, "size", ParamValue::Float(1.5))
                .is_err()
        );
        assert!(
            p.with(Member::SPECS, "side", ParamValue::Choice("up".into()))
                .is_err()
        );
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
