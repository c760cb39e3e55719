//! `#[derive(FmiVariables)]`: the variables of an FMU declared as the fields of a plain Rust
//! struct, in the manner of rust-fmi's `fmi-export` (`#[derive(FmuModel)]` with
//! `#[variable(...)]` attributes). Use it through `fmi_cs::FmiVariables`; the generated code
//! implements `fmi_cs::declare::Variables`, whose documentation describes the attributes.
//!
//! From one struct the derive generates
//! - the *binding* enum: one variant per field (`SamplePeriod`; `Accel(usize)` for an array
//!   field, the element index; `Output(P)` for a field of rows the model makes itself)
//!   (module `binding`),
//! - `declare()`: the rows of the variable table in field order (value reference = position),
//!   which `fmi_cs` turns into the FMI 2.0 and 3.0 model descriptions, and `start()`: the
//!   struct with every field at its declared start value (module `rows`),
//! - typed `get_*`/`set_*` by binding, with the declared `min`/`max` and `check` functions
//!   enforced on every set, and outputs refused (module `access`),
//! - `save`/`load`: the variables' values in an FMU state, loaded through the same checks
//!   (module `state`).
//!
//! Module `parse` reads the struct and its attributes; module `parameters` is
//! `#[derive(Parameters)]`. The generated code uses only `::fmi_cs` paths and plain Rust: a
//! model declared this way stays free of FFI.

use proc_macro::TokenStream;
use proc_macro2::TokenStream as Tokens;
use quote::quote;
use syn::DeriveInput;

mod access;
mod binding;
mod parameters;
mod parse;
mod rows;
mod state;

/// Derives `fmi_cs::declare::Variables` for a struct with named fields; see that trait for
/// the `#[fmi(...)]`, `#[variable(...)]` and `#[variables(...)]` attributes.
#[proc_macro_derive(FmiVariables, attributes(fmi, variable, variables))]
pub fn derive_fmi_variables(input: TokenStream) -> TokenStream {
    let input = syn::parse_macro_input!(input as DeriveInput);
    match expand(&input) {
        Ok(t) => t.into(),
        Err(e) => e.to_compile_error().into(),
    }
}

/// The binding enum and the `Variables` impl of the struct.
fn expand(input: &DeriveInput) -> syn::Result<Tokens> {
    let m = parse::model(input)?;
    let (ident, binding) = (&m.ident, &m.binding);
    let binding_enum = binding::binding_enum(&m);
    let declare = rows::declare(&m)?;
    let start = rows::start(&m);
    let accessors = access::accessors(&m);
    let save_load = state::save_load(&m);
    Ok(quote! {
        #binding_enum

        impl ::fmi_cs::declare::Variables for #ident {
            type Binding = #binding;

            #[allow(unused_mut, unused_variables, clippy::let_and_return)]
            fn declare() -> ::std::vec::Vec<::fmi_cs::Variable<#binding>> {
                #declare
            }

            fn start() -> Self {
                #start
            }

            #accessors

            #save_load
        }
    })
}

/// Derives an associated constant `PARAMETERS` for a struct of real parameters: one entry
/// `(name, unit, description, accessor)` per `f64` (or element of an `[f64; N]` field) marked
/// `#[param(...)]`, in field order, `accessor` a `fn(&mut Self) -> &mut f64`. The generated
/// code is a plain constant (no trait, no dependency), so a model crate can name its own
/// parameters without depending on an FMI crate.
///
/// Keys: `name` (default the field's; `{n}` = element number from 1), `unit` (one string, or
/// `units = [...]` one per element), `description` (default the doc comment; or
/// `descriptions = [...]` one per element).
#[proc_macro_derive(Parameters, attributes(param))]
pub fn derive_parameters(input: TokenStream) -> TokenStream {
    let input = syn::parse_macro_input!(input as DeriveInput);
    match parameters::expand_parameters(&input) {
        Ok(t) => t.into(),
        Err(e) => e.to_compile_error().into(),
    }
}
