//! `save` and `load`: the values of the variables in an FMU state, in value-reference order.
//!
//! Both walk the variable table the model passes (`spec.variables`, the rows `declare()`
//! made) and match each row's binding: a field's element is written as its base type
//! (`fmi_cs::declare::Value`); a row of a `#[variables(rows = f, saved)]` field goes through
//! the model's `fmi_cs::declare::ServedRows`; the rows of other `Rows<P>` fields (computed by
//! the model) are skipped. `load` sets every settable value through the checks of the set
//! functions (the layer's, `Value::check`, then the derived setter's `check`, `min`, `max`),
//! and stores the others (outputs, calculated variables) after their declared `min`/`max`
//! and enumeration: a value a set function would refuse is refused with its message.

use crate::access::bounds;
use crate::parse::{Base, Field, Model};
use proc_macro2::TokenStream as Tokens;
use quote::{format_ident, quote};

/// The `save` and `load` methods of the `Variables` impl.
pub fn save_load(m: &Model) -> Tokens {
    let binding = &m.binding;
    let (mut saves, mut loads) = (Vec::new(), Vec::new());
    for f in &m.fields {
        let (save, load) = arms(f, binding);
        saves.push(save);
        loads.push(load);
    }
    quote! {
        #[allow(unused_variables, unreachable_patterns)]
        fn save<S: ::fmi_cs::declare::ServedRows<#binding> + ?::core::marker::Sized>(
            &self,
            served: &S,
            spec: &::fmi_cs::ModelSpec<#binding>,
            out: &mut ::std::vec::Vec<u8>,
        ) -> ::core::result::Result<(), ::fmi_cs::ModelError> {
            for __v in spec.variables.iter() {
                match __v.binding { #(#saves,)* }
            }
            ::core::result::Result::Ok(())
        }

        #[allow(unused_variables, unreachable_patterns)]
        fn load<S: ::fmi_cs::declare::ServedRows<#binding> + ?::core::marker::Sized>(
            &mut self,
            served: &mut S,
            spec: &::fmi_cs::ModelSpec<#binding>,
            r: &mut ::fmi_cs::ByteReader<'_>,
        ) -> ::core::result::Result<(), ::fmi_cs::ModelError> {
            for __v in spec.variables.iter() {
                match __v.binding { #(#loads,)* }
            }
            ::core::result::Result::Ok(())
        }
    }
}

/// The save and the load arm of field `f`.
fn arms(f: &Field, binding: &syn::Ident) -> (Tokens, Tokens) {
    let pat = f.any_binding(binding);
    let (Some(base), Some(r)) = (f.base(), &f.resolved) else {
        return match &f.rows {
            Some(rows) if rows.saved => (
                quote!(#pat => ::fmi_cs::declare::save_served(served, __v, out)?),
                quote!(#pat => ::fmi_cs::declare::load_served(served, __v, &spec.enum_types, r)?),
            ),
            // computed by the model from its own state
            _ => (quote!(#pat => {}), quote!(#pat => {})),
        };
    };
    let t = base.rust();
    let one = f.element_binding(binding);
    let value = f.value();
    let save = quote!(#one => ::fmi_cs::declare::Value::put(#value?, out));
    let read = quote! {
        let value: #t = ::fmi_cs::declare::Value::read(r, __v)?;
    };
    let load = if r.settable {
        let set = format_ident!("set_{}", base.name());
        quote! {
            #one => {
                #read
                ::fmi_cs::declare::Value::check(value, __v, &spec.enum_types)
                    .map_err(::fmi_cs::declare::refused)?;
                self.#set(__v.binding, value)
                    .map_err(|e| ::fmi_cs::declare::refused_by(__v, e))?;
            }
        }
    } else {
        let enumeration = (base == Base::Integer && f.attr.enumeration.is_some()).then(|| {
            quote! {
                ::fmi_cs::declare::Value::check(value, __v, &spec.enum_types)
                    .map_err(::fmi_cs::declare::refused)?;
            }
        });
        // the bounds return an InvalidValue: from a closure, to name the variable
        let bounds = bounds(f, base).map(|b| {
            quote! {
                let __declared = || -> ::core::result::Result<(), ::fmi_cs::ModelError> {
                    #b
                    ::core::result::Result::Ok(())
                };
                __declared().map_err(|e| ::fmi_cs::declare::refused_by(__v, e))?;
            }
        });
        let slot = f.slot();
        quote! {
            #one => {
                #read
                #enumeration
                #bounds
                #slot = value;
            }
        }
    };
    (save, load)
}
