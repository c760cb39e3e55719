//! Variables declared as the fields of a struct: `#[derive(FmiVariables)]` and the trait it
//! implements.
//!
//! A model keeps the values the importer sees in a plain struct and declares each field as a
//! variable, in the manner of rust-fmi's `fmi-export` (`#[derive(FmuModel)]` with
//! `#[variable(...)]`):
//!
//! ```
//! use fmi_cs::declare::{Rows, Variables};
//! use fmi_cs::{FmiVariables, Variable};
//!
//! fn positive(v: f64) -> Result<(), String> {
//!     if v > 0.0 { Ok(()) } else { Err("must be > 0".into()) }
//! }
//!
//! /// The computed rows of a model: their values come from the model, not from the struct.
//! fn modes(_first_vr: u32) -> Vec<Variable<usize>> {
//!     (0..2)
//!         .map(|k| Variable::real_output(&format!("mode{k}"), "m", "Modal amplitude", vec![], k))
//!         .collect()
//! }
//!
//! #[derive(FmiVariables)]
//! #[fmi(binding = Binding)]
//! struct Vars {
//!     /// Measured acceleration at wheel {n} ({label})
//!     #[variable(name = "a{n}", causality = input, unit = "m/s2", start = 0.0,
//!                labels = ["left", "right"])]
//!     accel: [f64; 2],
//!     /// Commanded force {n} (no direct feedthrough)
//!     #[variable(name = "F{n}", causality = output, unit = "N", depends_on = [])]
//!     force: [f64; 2],
//!     #[variables(rows = modes)]
//!     mode: Rows<usize>,
//!     /// Sample period of the controller
//!     #[variable(causality = parameter, unit = "s", start = 1e-3, check = positive)]
//!     sample_period: f64,
//!     /// Samples of loop delay
//!     #[variable(causality = parameter, start = 1, min = 0, max = 3)]
//!     loop_delay: i32,
//! }
//!
//! let rows = Vars::declare();
//! let names: Vec<&str> = rows.iter().map(|v| v.name.as_str()).collect();
//! assert_eq!(names, ["a1", "a2", "F1", "F2", "mode0", "mode1", "sample_period", "loop_delay"]);
//! assert_eq!(rows[0].description, "Measured acceleration at wheel 1 (left)");
//! assert_eq!(rows[4].binding, Binding::Mode(0));
//! let mut v = Vars::start();
//! v.set_real(Binding::Accel(1), 2.5).unwrap();
//! assert_eq!(v.accel, [0.0, 2.5]);
//! assert!(v.set_real(Binding::SamplePeriod, -1.0).is_err());
//! assert!(v.set_integer(Binding::LoopDelay, 4).is_err());
//! assert!(v.set_real(Binding::Force(0), 1.0).is_err()); // an output
//! ```
//!
//! ## Struct attributes: `#[fmi(...)]`
//! - `binding = Name`: the name of the generated binding enum (default `<Struct>Binding`);
//! - `finish = path`: a `fn(&mut Vec<Variable<Binding>>)` called on the complete table (for
//!   what needs every value reference, such as dependencies on rows declared further down).
//!
//! ## Field attributes: `#[variable(...)]`
//! A field is `f64` (Real), `i32` (Integer, or Enumeration with `enumeration`), `bool`
//! (Boolean) or a fixed-size array of them (one variable per element, value references in
//! element order). Keys:
//! - `causality` (required): `parameter`, `calculated_parameter`, `input`, `output`, `local`;
//! - `variability`: default `fixed` for parameters, `continuous` for other reals, `discrete`
//!   for other integers and booleans;
//! - `initial`: default `exact` for parameters (and locals with a start), `calculated` for
//!   outputs and calculated parameters, none for inputs;
//! - `start`: required exactly when the variable has a start value (inputs, `initial =
//!   exact|approx`); for an array either one value for every element or an array;
//! - `name`: the variable's name (default: the field's) or an array of names; a pattern where
//!   `{n}` is the element number from 1, `{i}` from 0 and `{label}` the element's label;
//! - `description`: an expression (a string, or an array with one per element); default the
//!   field's doc comment (its first paragraph, joined into one line), with the same patterns;
//! - `labels`: an array of strings, one per element, for `{label}`;
//! - `unit` (reals; a string or one per element), `nominal` (reals), `min`, `max` (reals and
//!   integers): written to the model description, `min` and `max` enforced on every set;
//! - `enumeration = "TypeName"`: an enumeration of the spec's `EnumType` of that name;
//! - `depends_on = [field, ...]`: for outputs, the fields whose variables the output depends
//!   on directly (`[]`: none; absent: all knowns);
//! - `check = path`: a `fn(T) -> Result<(), String>` run on every set, `Err` holding the
//!   requirement (`"must be > 0"`), reported as [`ModelError::InvalidValue`].
//!
//! ## Rows the model makes: `#[variables(rows = path)]`
//! On a field of type [`Rows<P>`]: `path` is a `fn(first_vr: u32) -> Vec<Variable<P>>` giving
//! rows whose number and names come from the model (outputs of a linear model, its states);
//! their binding is `Binding::Field(P)`. The derived accessors do not serve them: the model
//! matches these bindings itself before it hands the others to the struct. With `saved`
//! (`#[variables(rows = path, saved)]`) their values belong to the FMU state: the model
//! serves them to [`Variables::save`] and [`Variables::load`] through [`ServedRows`] (rows
//! without it are computed by the model, or saved by it in its own part of the state).
//!
//! ## FMU state: `save` and `load`
//! [`Variables::save`] writes the value of every variable of the table, in value-reference
//! order, as its [`Value`] (f64, i32, a byte 0/1; no lengths, no names: the layer's state
//! header carries the GUID, which fixes the table); [`Variables::load`] reads them back
//! through the checks of the set functions, so a corrupt or foreign state is refused with
//! the message an `fmi2Set*` of that value gets. A model's `FmuModel::save_state` writes this
//! block and then only its own internal state.
//!
//! Value references are positions in the table, so fields are appended, never reordered, to
//! keep the references of earlier versions.
//!
//! ## Declarations the derive refuses (at compile time)
//!
//! A variable without causality:
//! ```compile_fail
//! #[derive(fmi_cs::FmiVariables)]
//! struct V {
//!     #[variable(unit = "m", start = 0.0)]
//!     x: f64,
//! }
//! ```
//! A start value on a calculated variable (FMI 2.0 section 2.2.7), or none on an input:
//! ```compile_fail
//! #[derive(fmi_cs::FmiVariables)]
//! struct V {
//!     #[variable(causality = output, start = 1.0)]
//!     y: f64,
//! }
//! ```
//! ```compile_fail
//! #[derive(fmi_cs::FmiVariables)]
//! struct V {
//!     #[variable(causality = input)]
//!     u: f64,
//! }
//! ```
//! An array attribute of another length than its field:
//! ```compile_fail
//! #[derive(fmi_cs::FmiVariables)]
//! struct V {
//!     #[variable(causality = parameter, start = [1.0, 2.0])]
//!     k: [f64; 3],
//! }
//! ```
//! A field type that is no FMI type, a field that is not declared, an unknown key, a unit
//! on an integer, `depends_on` naming no field:
//! ```compile_fail
//! #[derive(fmi_cs::FmiVariables)]
//! struct V {
//!     #[variable(causality = parameter, start = 1)]
//!     n: u64,
//! }
//! ```
//! ```compile_fail
//! #[derive(fmi_cs::FmiVariables)]
//! struct V {
//!     #[variable(causality = parameter, start = 1.0)]
//!     k: f64,
//!     scratch: f64,
//! }
//! ```
//! ```compile_fail
//! #[derive(fmi_cs::FmiVariables)]
//! struct V {
//!     #[variable(causality = parameter, start = 1.0, units = "m")]
//!     k: f64,
//! }
//! ```
//! ```compile_fail
//! #[derive(fmi_cs::FmiVariables)]
//! struct V {
//!     #[variable(causality = parameter, start = 1, unit = "m")]
//!     n: i32,
//! }
//! ```
//! ```compile_fail
//! #[derive(fmi_cs::FmiVariables)]
//! struct V {
//!     #[variable(causality = output, depends_on = [nothing])]
//!     y: f64,
//! }
//! ```

use crate::bytes::{ByteReader, ByteWrite};
use crate::model::ModelError;
use crate::spec::{BaseType, EnumType, Kind, ModelSpec, Variable};
use std::fmt::Display;
use std::marker::PhantomData;

pub use fmi_derive::{FmiVariables, Parameters};

/// A struct of FMU variables (`#[derive(FmiVariables)]`).
pub trait Variables: Sized {
    /// What a value reference means: the field, and the element of an array field.
    type Binding: Copy + Send + Sync + 'static;

    /// The rows of the variable table, in value-reference order.
    fn declare() -> Vec<Variable<Self::Binding>>;

    /// Every field at its declared start value (calculated variables at their `Default`).
    fn start() -> Self;

    /// The value of a Real variable.
    fn get_real(&self, b: Self::Binding) -> Result<f64, ModelError>;
    /// Sets a Real input or parameter, checking its `min`, `max` and `check`.
    fn set_real(&mut self, b: Self::Binding, value: f64) -> Result<(), ModelError>;
    /// The value of an Integer or Enumeration variable.
    fn get_integer(&self, b: Self::Binding) -> Result<i32, ModelError>;
    /// Sets an Integer or Enumeration input or parameter, checking its `min`, `max`, `check`.
    fn set_integer(&mut self, b: Self::Binding, value: i32) -> Result<(), ModelError>;
    /// The value of a Boolean variable.
    fn get_boolean(&self, b: Self::Binding) -> Result<bool, ModelError>;
    /// Sets a Boolean input or parameter, checking its `check`.
    fn set_boolean(&mut self, b: Self::Binding, value: bool) -> Result<(), ModelError>;

    /// Appends the values of the variables to an FMU state, in the order of `spec`'s table
    /// (the rows of [`Variables::declare`]): every element of every field as its
    /// [`Value`], and the rows of a `#[variables(rows = f, saved)]` field as `served` gives
    /// them; the rows of other [`Rows`] fields are the model's to save (or to compute).
    fn save<S: ServedRows<Self::Binding> + ?Sized>(
        &self,
        served: &S,
        spec: &ModelSpec<Self::Binding>,
        out: &mut Vec<u8>,
    ) -> Result<(), ModelError>;

    /// Reads what [`Variables::save`] wrote, with the checks of the set functions: a
    /// settable variable (input, parameter) is set through the layer's check ([`Value::check`])
    /// and the derived setter (`check`, `min`, `max`), a saved row through `served` after the
    /// layer's check, and an output or calculated variable is stored after its declared `min`,
    /// `max` and enumeration. A value the set functions would refuse is refused as
    /// [`ModelError::InvalidState`] with their message (`"FMU state: 'k': k must be > 0, got
    /// -1"`); `self` is then partly loaded, so load into a fresh value.
    fn load<S: ServedRows<Self::Binding> + ?Sized>(
        &mut self,
        served: &mut S,
        spec: &ModelSpec<Self::Binding>,
        r: &mut ByteReader<'_>,
    ) -> Result<(), ModelError>;
}

/// The values of rows a model declares and serves itself (`#[variables(rows = f, saved)]`)
/// that belong to its FMU state, by binding: what the derived [`Variables::save`] reads and
/// [`Variables::load`] sets (after the layer's [`Value::check`]). A method a model does not
/// implement refuses; `()` serves no rows.
pub trait ServedRows<B> {
    fn get_real(&self, _b: B) -> Result<f64, ModelError> {
        Err(NOT_SERVED)
    }
    fn set_real(&mut self, _b: B, _value: f64) -> Result<(), ModelError> {
        Err(NOT_SERVED)
    }
    fn get_integer(&self, _b: B) -> Result<i32, ModelError> {
        Err(NOT_SERVED)
    }
    fn set_integer(&mut self, _b: B, _value: i32) -> Result<(), ModelError> {
        Err(NOT_SERVED)
    }
    fn get_boolean(&self, _b: B) -> Result<bool, ModelError> {
        Err(NOT_SERVED)
    }
    fn set_boolean(&mut self, _b: B, _value: bool) -> Result<(), ModelError> {
        Err(NOT_SERVED)
    }
}

impl<B> ServedRows<B> for () {}

const NOT_SERVED: ModelError = ModelError::Internal("a saved row the model does not serve");

/// A value of one of the base types the derive declares, as an FMU state holds it
/// (little-endian: an f64, an i32, a byte 0 or 1), with the check the layer's set function
/// makes of it before a model sees it.
pub trait Value: Copy + Sized {
    /// Appends the value to a serialized state.
    fn put(self, out: &mut Vec<u8>);
    /// Reads a value of variable `v` written by [`Value::put`].
    fn read<B>(r: &mut ByteReader<'_>, v: &Variable<B>) -> Result<Self, ModelError>;
    /// What `fmi2SetReal`/`fmi2SetInteger`/`fmi2SetBoolean` (and FMI 3.0's) refuse of
    /// variable `v` before the model sees the value: a real that is not finite, an
    /// enumeration value that is not one of its type's items (`enum_types`); `Err` holds the
    /// message.
    fn check<B>(self, v: &Variable<B>, enum_types: &[EnumType]) -> Result<(), String>;
}

impl Value for f64 {
    fn put(self, out: &mut Vec<u8>) {
        out.put_f64(self);
    }
    fn read<B>(r: &mut ByteReader<'_>, _v: &Variable<B>) -> Result<Self, ModelError> {
        Ok(r.f64()?)
    }
    fn check<B>(self, v: &Variable<B>, _enum_types: &[EnumType]) -> Result<(), String> {
        if self.is_finite() {
            Ok(())
        } else {
            Err(format!("value {self} for '{}' is not finite", v.name))
        }
    }
}

impl Value for i32 {
    fn put(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
    fn read<B>(r: &mut ByteReader<'_>, _v: &Variable<B>) -> Result<Self, ModelError> {
        Ok(i32::from_le_bytes(r.u32()?.to_le_bytes()))
    }
    fn check<B>(self, v: &Variable<B>, enum_types: &[EnumType]) -> Result<(), String> {
        let Kind::Enumeration { type_name, .. } = &v.kind else {
            return Ok(());
        };
        let n = enum_types
            .iter()
            .find(|e| &e.name == type_name)
            .map_or(0, |e| e.items.len() as i32);
        if self < 1 || self > n {
            return Err(format!(
                "value {self} for enumeration '{}' is not in 1..={n}",
                v.name
            ));
        }
        Ok(())
    }
}

impl Value for bool {
    fn put(self, out: &mut Vec<u8>) {
        out.put_u8(u8::from(self));
    }
    fn read<B>(r: &mut ByteReader<'_>, v: &Variable<B>) -> Result<Self, ModelError> {
        match r.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(refused(format!(
                "value {b} for '{}' is not a boolean (0 or 1)",
                v.name
            ))),
        }
    }
    fn check<B>(self, _v: &Variable<B>, _enum_types: &[EnumType]) -> Result<(), String> {
        Ok(())
    }
}

/// A value of an FMU state refused with the message `reason` of a set function.
pub fn refused(reason: String) -> ModelError {
    ModelError::InvalidState {
        reason: format!("FMU state: {reason}"),
    }
}

/// A value of variable `v` in an FMU state refused by the model's check `e`, named as the
/// set functions name it.
pub fn refused_by<B>(v: &Variable<B>, e: ModelError) -> ModelError {
    refused(format!("'{}': {e}", v.name))
}

/// Appends the value of a saved row `v` as `served` gives it (for [`Variables::save`]).
pub fn save_served<B: Copy, S: ServedRows<B> + ?Sized>(
    served: &S,
    v: &Variable<B>,
    out: &mut Vec<u8>,
) -> Result<(), ModelError> {
    match v.kind.base_type() {
        BaseType::Real => served.get_real(v.binding)?.put(out),
        BaseType::Integer => served.get_integer(v.binding)?.put(out),
        BaseType::Boolean => served.get_boolean(v.binding)?.put(out),
        BaseType::String => return Err(STRING_ROW),
    }
    Ok(())
}

/// Reads the value of a saved row `v` and sets it through `served` after the layer's
/// [`Value::check`] (for [`Variables::load`]).
pub fn load_served<B: Copy, S: ServedRows<B> + ?Sized>(
    served: &mut S,
    v: &Variable<B>,
    enum_types: &[EnumType],
    r: &mut ByteReader<'_>,
) -> Result<(), ModelError> {
    fn one<T: Value, B>(
        r: &mut ByteReader<'_>,
        v: &Variable<B>,
        enum_types: &[EnumType],
    ) -> Result<T, ModelError> {
        let x = T::read(r, v)?;
        x.check(v, enum_types).map_err(refused)?;
        Ok(x)
    }
    let set = match v.kind.base_type() {
        BaseType::Real => {
            let x = one(r, v, enum_types)?;
            served.set_real(v.binding, x)
        }
        BaseType::Integer => {
            let x = one(r, v, enum_types)?;
            served.set_integer(v.binding, x)
        }
        BaseType::Boolean => {
            let x = one(r, v, enum_types)?;
            served.set_boolean(v.binding, x)
        }
        BaseType::String => return Err(STRING_ROW),
    };
    set.map_err(|e| refused_by(v, e))
}

const STRING_ROW: ModelError = ModelError::Internal("a saved row of type String");

/// A field standing for rows the model declares itself (`#[variables(rows = f)]`); it holds
/// no value.
pub struct Rows<P>(PhantomData<P>);

impl<P> Default for Rows<P> {
    fn default() -> Self {
        Rows(PhantomData)
    }
}

impl<P> Clone for Rows<P> {
    fn clone(&self) -> Self {
        Rows(PhantomData)
    }
}

impl<P> std::fmt::Debug for Rows<P> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Rows")
    }
}

/// An array index beyond its field (a binding made up by the model, not one of the table).
pub const OUT_OF_RANGE: ModelError = ModelError::Internal("array variable index out of range");

/// Element `i` of an attribute value of a field of `N` elements: a single value stands for
/// every element, an array gives one per element and must have exactly `N` (a start value,
/// min, max or nominal of an array field; an array of another length does not compile).
pub trait Each<T, const N: usize> {
    fn at(&self, i: usize) -> T;
}

impl<T: Copy, const N: usize> Each<T, N> for T {
    fn at(&self, _i: usize) -> T {
        *self
    }
}

impl<T: Copy + Default, const N: usize> Each<T, N> for [T; N] {
    fn at(&self, i: usize) -> T {
        // i < N: the derive's loops run over the field's N elements
        self.get(i).copied().unwrap_or_default()
    }
}

/// Element `i` of a text attribute (a name, unit, description or label) of a field of `N`
/// elements: one string, or an array of exactly `N`.
pub trait Text<const N: usize> {
    fn at(&self, i: usize) -> String;
}

impl<const N: usize> Text<N> for &str {
    fn at(&self, _i: usize) -> String {
        (*self).to_string()
    }
}

impl<const N: usize> Text<N> for String {
    fn at(&self, _i: usize) -> String {
        self.clone()
    }
}

impl<const N: usize> Text<N> for [&str; N] {
    fn at(&self, i: usize) -> String {
        self.get(i).map(|s| s.to_string()).unwrap_or_default()
    }
}

impl<const N: usize> Text<N> for [String; N] {
    fn at(&self, i: usize) -> String {
        self.get(i).cloned().unwrap_or_default()
    }
}

/// `pattern` with `{n}` replaced by `i + 1`, `{i}` by `i` and `{label}` by `label`.
pub fn expand(pattern: &str, i: usize, label: Option<&str>) -> String {
    let mut s = pattern
        .replace("{n}", &(i + 1).to_string())
        .replace("{i}", &i.to_string());
    if let Some(l) = label {
        s = s.replace("{label}", l);
    }
    s
}

/// A value as the `f64` of [`ModelError::InvalidValue`].
pub trait ToF64 {
    fn to_f64(self) -> f64;
}

impl ToF64 for f64 {
    fn to_f64(self) -> f64 {
        self
    }
}

impl ToF64 for i32 {
    fn to_f64(self) -> f64 {
        self.into()
    }
}

impl ToF64 for bool {
    fn to_f64(self) -> f64 {
        if self {
            1.0
        } else {
            0.0
        }
    }
}

/// The requirement `value` violates of `min` and `max`, if any.
pub fn bounds<T: PartialOrd + Display>(value: T, min: Option<T>, max: Option<T>) -> Option<String> {
    let below = min.as_ref().is_some_and(|m| value < *m);
    let above = max.as_ref().is_some_and(|m| value > *m);
    if !(below || above) {
        return None;
    }
    Some(match (min, max) {
        (Some(lo), Some(hi)) => format!("must lie in [{lo}, {hi}]"),
        (Some(lo), None) => format!("must be >= {lo}"),
        (None, Some(hi)) => format!("must be <= {hi}"),
        (None, None) => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns_expand() {
        assert_eq!(expand("a{n}", 2, None), "a3");
        assert_eq!(expand("x{i}.{label}", 0, Some("left")), "x0.left");
        assert_eq!(expand("{label}", 0, None), "{label}");
    }

    #[test]
    fn bounds_name_the_requirement() {
        assert_eq!(bounds(1.0, Some(0.0), None), None);
        assert_eq!(
            bounds(-1.0, Some(0.0), None).as_deref(),
            Some("must be >= 0")
        );
        assert_eq!(
            bounds(4, Some(0), Some(3)).as_deref(),
            Some("must lie in [0, 3]")
        );
        assert_eq!(bounds(4, None, Some(3)).as_deref(), Some("must be <= 3"));
        // NaN never reaches a model (the layer refuses it), and is not "within" either
        assert_eq!(bounds(f64::NAN, None, None), None);
    }

    #[test]
    fn each_broadcasts_or_indexes() {
        assert_eq!(<_ as Each<f64, 6>>::at(&2.0, 5), 2.0);
        assert_eq!(<_ as Each<f64, 2>>::at(&[1.0, 2.0], 1), 2.0);
        assert_eq!(<_ as Text<2>>::at(&["a", "b"], 1), "b");
        assert_eq!(<_ as Text<2>>::at(&"c", 1), "c");
    }
}
