//! Parameter tables: every method parameter has a name, unit, range, default and meaning.
//!
//! A method's parameters are one `#[repr(C)]` Rust struct whose layout matches the WGSL
//! struct of the same name (checked by a test with naga). The [`glint_params!`] macro writes
//! the struct and its table from one list, so the doc comment, the range used for validation
//! and viewer sliders, and the default can never disagree.

use std::collections::BTreeMap;
use std::fmt;

/// How a parameter is interpreted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParamKind {
    /// A real number in `[min, max]`.
    Float,
    /// An integer in `[min, max]`.
    Int,
    /// Off (0) or on (1).
    Bool,
    /// One of the named choices; stored as its index.
    Choice(&'static [&'static str]),
}

/// Scalar type of the field in the GPU struct.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scalar {
    F32,
    U32,
}

/// One row of a parameter table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamDesc {
    pub name: &'static str,
    pub unit: &'static str,
    pub min: f64,
    pub max: f64,
    pub default: f64,
    pub meaning: &'static str,
    pub kind: ParamKind,
    pub scalar: Scalar,
    /// Byte offset of the field in the GPU struct.
    pub offset: usize,
}

impl ParamDesc {
    /// Checks one value; the error names the parameter, its range and what to do.
    pub fn check(&self, v: f64) -> Result<(), ParamError> {
        let bad = |why: String| Err(ParamError { param: self.name.to_string(), why });
        if !v.is_finite() {
            return bad(format!("value {v} is not finite; give a number in {}", self.range_text()));
        }
        if v < self.min || v > self.max {
            return bad(format!("value {v} is outside its range {}; give a value inside it", self.range_text()));
        }
        if !matches!(self.kind, ParamKind::Float) && v.fract() != 0.0 {
            return bad(format!("value {v} must be a whole number in {}", self.range_text()));
        }
        Ok(())
    }

    pub fn range_text(&self) -> String {
        match self.kind {
            ParamKind::Choice(c) => format!("{{{}}}", c.join(", ")),
            ParamKind::Bool => "{false, true}".into(),
            _ => format!("[{}, {}]{}", self.min, self.max, if self.unit.is_empty() { String::new() } else { format!(" {}", self.unit) }),
        }
    }

    /// Human-readable form of a value (choice names for choices).
    pub fn value_text(&self, v: f64) -> String {
        match self.kind {
            ParamKind::Choice(c) => c.get(v as usize).copied().unwrap_or("?").to_string(),
            ParamKind::Bool => (v != 0.0).to_string(),
            _ => format!("{v}"),
        }
    }

    /// Parses a TOML value for this parameter (numbers, booleans, choice names).
    pub fn from_toml(&self, val: &toml::Value) -> Result<f64, ParamError> {
        let err = |why: String| ParamError { param: self.name.to_string(), why };
        let v = match (val, self.kind) {
            (toml::Value::String(s), ParamKind::Choice(c)) => c
                .iter()
                .position(|x| x.eq_ignore_ascii_case(s))
                .ok_or_else(|| err(format!("unknown choice \"{s}\"; use one of {}", self.range_text())))?
                as f64,
            (toml::Value::Boolean(b), ParamKind::Bool) => f64::from(u8::from(*b)),
            (toml::Value::Float(f), _) => *f,
            (toml::Value::Integer(i), _) => *i as f64,
            (other, _) => {
                return Err(err(format!("expected a number, got {}; give a value in {}", other.type_str(), self.range_text())));
            }
        };
        self.check(v)?;
        Ok(v)
    }
}

/// A bad parameter value: which one and why.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamError {
    pub param: String,
    pub why: String,
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "parameter `{}`: {}", self.param, self.why)
    }
}
impl std::error::Error for ParamError {}

/// Implemented by every GPU parameter struct (written by [`glint_params!`]).
pub trait ParamStruct: bytemuck::Pod + Default {
    /// Name of the struct in WGSL (same as the Rust name).
    const WGSL_NAME: &'static str;
    const TABLE: &'static [ParamDesc];
}

/// Values of a parameter table, in table order, with packing into the GPU struct's bytes.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamValues {
    pub table: &'static [ParamDesc],
    pub values: Vec<f64>,
    /// Size of the GPU struct in bytes.
    pub size: usize,
}

impl ParamValues {
    pub fn defaults(table: &'static [ParamDesc], size: usize) -> Self {
        Self { table, values: table.iter().map(|d| d.default).collect(), size }
    }

    pub fn index(&self, name: &str) -> Option<usize> {
        self.table.iter().position(|d| d.name == name)
    }

    pub fn get(&self, name: &str) -> Option<f64> {
        self.index(name).map(|i| self.values[i])
    }

    /// Sets one value after checking it against its range.
    pub fn set(&mut self, name: &str, v: f64) -> Result<(), ParamError> {
        let i = self.index(name).ok_or_else(|| ParamError {
            param: name.to_string(),
            why: format!("no such parameter; known: {}", self.names()),
        })?;
        self.table[i].check(v)?;
        self.values[i] = v;
        Ok(())
    }

    pub fn names(&self) -> String {
        if self.table.is_empty() {
            return "(none: this method has no parameters)".into();
        }
        self.table.iter().map(|d| d.name).collect::<Vec<_>>().join(", ")
    }

    /// Applies a TOML table `name = value` (all or nothing).
    pub fn apply_toml(&mut self, t: &BTreeMap<String, toml::Value>) -> Result<(), ParamError> {
        let mut next = self.clone();
        for (k, v) in t {
            let i = next.index(k).ok_or_else(|| ParamError {
                param: k.clone(),
                why: format!("no such parameter; known: {}", self.names()),
            })?;
            next.values[i] = next.table[i].from_toml(v)?;
        }
        *self = next;
        Ok(())
    }

    /// Bytes of the GPU struct (fields not in the table, i.e. padding, are zero).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut b = vec![0u8; self.size.max(4)];
        for (d, &v) in self.table.iter().zip(&self.values) {
            let word = match d.scalar {
                Scalar::F32 => (v as f32).to_ne_bytes(),
                Scalar::U32 => (v as u32).to_ne_bytes(),
            };
            b[d.offset..d.offset + 4].copy_from_slice(&word);
        }
        b
    }
}

#[doc(hidden)]
pub trait ScalarOf {
    const SCALAR: Scalar;
}
impl ScalarOf for f32 {
    const SCALAR: Scalar = Scalar::F32;
}
impl ScalarOf for u32 {
    const SCALAR: Scalar = Scalar::U32;
}

/// Writes a method's GPU parameter struct and its table from one list.
///
/// ```ignore
/// glint_params! {
///     /// Parameters of `example`.
///     pub struct ExampleParams {
///         /// Sparkle size, as a fraction of a grid cell.
///         size: f32 = 0.015, [0.001, 1.0], "cell", Float;
///     }
///     pad [_pad0, _pad1, _pad2]
/// }
/// ```
/// The first doc line of a field is its meaning; `pad` names trailing u32 padding fields
/// that keep the struct a multiple of 16 bytes, as WGSL's uniform layout needs.
#[macro_export]
macro_rules! glint_params {
    (
        $(#[$meta:meta])*
        pub struct $name:ident {
            $(
                #[doc = $doc:literal]
                $(#[doc = $more:literal])*
                $field:ident : $ty:ident = $default:literal, [$min:literal, $max:literal], $unit:literal, $kind:expr;
            )*
        }
        $(pad [$($pad:ident),*])?
    ) => {
        $(#[$meta])*
        #[repr(C)]
        #[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
        pub struct $name {
            $(
                #[doc = $doc]
                $(#[doc = $more])*
                #[doc = concat!("\n\nUnit: ", $unit, "; range [", stringify!($min), ", ", stringify!($max), "]; default ", stringify!($default), ".")]
                pub $field: $ty,
            )*
            $($(#[doc(hidden)] pub $pad: u32,)*)?
        }

        impl Default for $name {
            fn default() -> Self {
                Self { $($field: $default as $ty,)* $($($pad: 0,)*)? }
            }
        }

        impl $crate::params::ParamStruct for $name {
            const WGSL_NAME: &'static str = stringify!($name);
            const TABLE: &'static [$crate::params::ParamDesc] = {
                #[allow(unused_imports)]
                use $crate::params::ParamKind::*;
                &[
                    $($crate::params::ParamDesc {
                        name: stringify!($field),
                        unit: $unit,
                        min: $min as f64,
                        max: $max as f64,
                        default: $default as f64,
                        meaning: $doc.trim_ascii(),
                        kind: $kind,
                        scalar: <$ty as $crate::params::ScalarOf>::SCALAR,
                        offset: core::mem::offset_of!($name, $field),
                    },)*
                ]
            };
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    crate::glint_params! {
        /// A parameter struct for these tests.
        pub struct TestParams {
            /// Sparkle size.
            size: f32 = 0.015, [0.001, 1.0], "cell", Float;
            /// Grid count.
            grids: u32 = 3, [1, 10], "", Int;
            /// Normal distribution.
            ndf: u32 = 1, [0, 1], "", Choice(&["ggx", "beckmann"]);
            /// Noise on.
            noise: u32 = 1, [0, 1], "", Bool;
        }
    }

    fn values() -> ParamValues {
        ParamValues::defaults(TestParams::TABLE, std::mem::size_of::<TestParams>())
    }

    #[test]
    fn table_matches_struct() {
        let t = TestParams::TABLE;
        assert_eq!(t.iter().map(|d| d.name).collect::<Vec<_>>(), ["size", "grids", "ndf", "noise"]);
        assert_eq!(t[1].offset, std::mem::offset_of!(TestParams, grids));
        assert_eq!(t[0].meaning, "Sparkle size.");
        assert_eq!((t[0].min, t[0].max, t[0].default), (0.001, 1.0, 0.015));
        // Packing the table's defaults gives the struct's Default, byte for byte.
        assert_eq!(values().to_bytes(), bytemuck::bytes_of(&TestParams::default()));
    }

    #[test]
    fn validation_names_the_parameter() {
        let mut v = values();
        let e = v.set("size", 2.0).unwrap_err();
        assert!(e.to_string().contains("`size`") && e.to_string().contains("outside its range [0.001, 1] cell"), "{e}");
        assert!(v.set("size", f64::NAN).unwrap_err().to_string().contains("not finite"));
        assert!(v.set("grids", 2.5).unwrap_err().to_string().contains("whole number"));
        assert!(v.set("glitter", 1.0).unwrap_err().to_string().contains("no such parameter; known: size, grids, ndf, noise"));
        v.set("grids", 10.0).unwrap();
        assert_eq!(v.get("grids"), Some(10.0));
    }

    #[test]
    fn toml_values_choices_and_bools() {
        let mut v = values();
        let t: BTreeMap<String, toml::Value> = toml::from_str("ndf = \"GGX\"\nnoise = false\nsize = 1\n").unwrap();
        v.apply_toml(&t).unwrap();
        assert_eq!((v.get("ndf"), v.get("noise"), v.get("size")), (Some(0.0), Some(0.0), Some(1.0)));
        let bad: BTreeMap<String, toml::Value> = toml::from_str("ndf = \"phong\"\n").unwrap();
        assert!(v.apply_toml(&bad).unwrap_err().to_string().contains("{ggx, beckmann}"));
        // All or nothing: a bad entry leaves every value unchanged.
        let mixed: BTreeMap<String, toml::Value> = toml::from_str("size = 0.5\ngrids = 99\n").unwrap();
        assert!(v.apply_toml(&mixed).is_err());
        assert_eq!(v.get("size"), Some(1.0));
        let s: BTreeMap<String, toml::Value> = toml::from_str("size = \"big\"\n").unwrap();
        assert!(v.apply_toml(&s).unwrap_err().to_string().contains("expected a number"));
    }
}
