//! The typed accessors `get_real`/`set_real`, `get_integer`/`set_integer`,
//! `get_boolean`/`set_boolean` by binding: the declared `min`/`max` and `check` functions
//! enforced on every set, outputs and calculated variables refused, rows the model makes left
//! to the model.

use crate::parse::{opt, Base, Field, Model};
use proc_macro2::TokenStream as Tokens;
use quote::{format_ident, quote};

/// The six accessor methods of the `Variables` impl.
pub fn accessors(m: &Model) -> Tokens {
    let binding = &m.binding;
    let methods = Base::ALL.map(|want| {
        let t = want.rust();
        let mut get_arms = Vec::new();
        let mut set_arms = Vec::new();
        for f in &m.fields {
            let (get, set) = arms(f, binding, want);
            get_arms.push(get);
            set_arms.push(set);
        }
        let get = format_ident!("get_{}", want.name());
        let set = format_ident!("set_{}", want.name());
        quote! {
            #[allow(unreachable_patterns, unused_variables)]
            fn #get(&self, b: #binding) -> ::core::result::Result<#t, ::fmi_cs::ModelError> {
                match b { #(#get_arms,)* }
            }
            #[allow(unreachable_patterns, unused_variables)]
            fn #set(&mut self, b: #binding, value: #t) -> ::core::result::Result<(), ::fmi_cs::ModelError> {
                match b { #(#set_arms,)* }
            }
        }
    });
    quote!(#(#methods)*)
}

/// The get and the set arm of field `f` in the accessors of base type `want`.
fn arms(f: &Field, binding: &syn::Ident, want: Base) -> (Tokens, Tokens) {
    let fid = &f.ident;
    let pat = f.any_binding(binding);
    let (Some(base), Some(r)) = (f.base(), &f.resolved) else {
        let computed = format!(
            "{}: the variables of this field are served by the model, not by the derived accessors",
            f.ident
        );
        // reads the (empty) field, so a private one is not reported as never read
        return (
            quote!(#pat => {
                let _ = &self.#fid;
                ::core::result::Result::Err(::fmi_cs::ModelError::Internal(#computed))
            }),
            quote!(#pat => ::core::result::Result::Err(::fmi_cs::ModelError::Internal(#computed))),
        );
    };
    if base != want {
        let expected = want.fmi();
        let wrong = quote!(#pat => ::core::result::Result::Err(::fmi_cs::ModelError::WrongType { expected: #expected }));
        return (wrong.clone(), wrong);
    }
    let one = f.element_binding(binding);
    let value = f.value();
    let get = quote!(#one => #value);
    if !r.settable {
        return (
            get,
            quote!(#one => ::core::result::Result::Err(::fmi_cs::ModelError::NotSettable)),
        );
    }
    let slot = f.slot();
    let check = check(f);
    let bounds = bounds(f, base);
    let set = quote! {
        #one => {
            #check
            #bounds
            #slot = value;
            ::core::result::Result::Ok(())
        }
    };
    (get, set)
}

/// `return Err(InvalidValue { name, value, requirement })`, for element `index` of `f`.
fn invalid(f: &Field, index: &Tokens) -> Tokens {
    let name = f.name_at(index);
    quote! {
        return ::core::result::Result::Err(::fmi_cs::ModelError::InvalidValue {
            name: #name,
            value: ::fmi_cs::declare::ToF64::to_f64(value),
            requirement,
        });
    }
}

/// The `check` function run on `value` (element index in scope as `Field::index`).
pub fn check(f: &Field) -> Option<Tokens> {
    let c = f.attr.check.as_ref()?;
    let fail = invalid(f, &f.index());
    Some(quote! {
        if let ::core::result::Result::Err(requirement) = #c(value) {
            #fail
        }
    })
}

/// The declared `min` and `max` checked on `value` (none for enumerations and booleans).
pub fn bounds(f: &Field, base: Base) -> Option<Tokens> {
    if f.attr.enumeration.is_some() || base == Base::Boolean {
        return None;
    }
    let index = f.index();
    let nn = f.len();
    let min = opt(&f.attr.min, base, &nn, &index);
    let max = opt(&f.attr.max, base, &nn, &index);
    let fail = invalid(f, &index);
    Some(quote! {
        if let ::core::option::Option::Some(requirement) = ::fmi_cs::declare::bounds(value, #min, #max) {
            #fail
        }
    })
}
