//! `declare()`, the rows of the variable table (one group per field, value reference =
//! position), and `start()`, the struct at its declared start values.

use crate::parse::{opt, Base, Field, Model, Resolved, Shape};
use proc_macro2::TokenStream as Tokens;
use quote::quote;
use syn::Error;

/// The body of `fn declare() -> Vec<Variable<Binding>>`.
pub fn declare(m: &Model) -> syn::Result<Tokens> {
    let binding = &m.binding;
    let groups: Vec<Tokens> = m.fields.iter().map(|f| group(f, binding)).collect();
    let deps = dependencies(m)?;
    let finish_call = m.finish.as_ref().map(|p| quote!(#p(&mut __vars);));
    let ngroups = groups.len();
    let group_pushes = groups.iter().map(|g| {
        quote! {
            let __g = #g;
            let __first = __next;
            __next += __g.len() as u32;
            __ranges.push(__first..__next);
            __groups.push(__g);
        }
    });
    Ok(quote! {
        let mut __groups: ::std::vec::Vec<::std::vec::Vec<::fmi_cs::Variable<#binding>>> =
            ::std::vec::Vec::with_capacity(#ngroups);
        let mut __ranges: ::std::vec::Vec<::core::ops::Range<u32>> =
            ::std::vec::Vec::with_capacity(#ngroups);
        let mut __next: u32 = 0;
        #(#group_pushes)*
        #(#deps)*
        let mut __vars: ::std::vec::Vec<::fmi_cs::Variable<#binding>> =
            __groups.into_iter().flatten().collect();
        #finish_call
        __vars
    })
}

/// The rows of one field: a `Vec<Variable<Binding>>` expression.
fn group(f: &Field, binding: &syn::Ident) -> Tokens {
    let v = &f.variant;
    let (base, len, r) = match (&f.shape, &f.resolved) {
        (Shape::Rows(_), _) | (_, None) => {
            let rows = f.rows.as_ref().map(|r| &r.rows);
            return quote! {
                #rows(__next)
                    .into_iter()
                    .map(|v| v.map_binding(#binding::#v))
                    .collect::<::std::vec::Vec<_>>()
            };
        }
        (Shape::Scalar(b), Some(r)) => (*b, quote!(1usize), r),
        (Shape::Array(b, n), Some(r)) => (*b, quote!((#n) as usize), r),
    };
    let a = &f.attr;
    let i = quote!(__i);
    let nn = f.len();
    let name_pat = f.name_pattern();
    let label = f.label_at(&i);
    let desc = match &a.description {
        Some(e) => quote!(<_ as ::fmi_cs::declare::Text<#nn>>::at(&(#e), __i)),
        None => {
            let d = &f.doc;
            quote!(::std::string::String::from(#d))
        }
    };
    let kind = kind(f, base);
    let Resolved {
        causality,
        variability,
        ..
    } = r;
    let initial = match &r.initial {
        Some(x) => quote!(::core::option::Option::Some(::fmi_cs::Initial::#x)),
        None => quote!(::core::option::Option::None),
    };
    let bind = match &f.shape {
        Shape::Array(..) => quote!(#binding::#v(__i)),
        _ => quote!(#binding::#v),
    };
    quote! {
        (0..#len)
            .map(|__i| {
                let __label: ::core::option::Option<::std::string::String> = #label;
                ::fmi_cs::Variable {
                    name: ::fmi_cs::declare::expand(&<_ as ::fmi_cs::declare::Text<#nn>>::at(&(#name_pat), __i), __i, __label.as_deref()),
                    description: ::fmi_cs::declare::expand(&#desc, __i, __label.as_deref()),
                    causality: ::fmi_cs::Causality::#causality,
                    variability: ::fmi_cs::Variability::#variability,
                    initial: #initial,
                    kind: #kind,
                    dependencies: ::core::option::Option::None,
                    derivative_of: ::core::option::Option::None,
                    binding: #bind,
                }
            })
            .collect::<::std::vec::Vec<_>>()
    }
}

/// The `fmi_cs::Kind` of element `__i` of a field of base type `base`.
fn kind(f: &Field, base: Base) -> Tokens {
    let a = &f.attr;
    let i = quote!(__i);
    let nn = f.len();
    match base {
        Base::Real => {
            let unit = match &a.unit {
                Some(u) => {
                    quote!(::core::option::Option::Some(<_ as ::fmi_cs::declare::Text<#nn>>::at(&(#u), __i)))
                }
                None => quote!(::core::option::Option::None),
            };
            let start = opt(&a.start, base, &nn, &i);
            let min = opt(&a.min, base, &nn, &i);
            let max = opt(&a.max, base, &nn, &i);
            let nominal = opt(&a.nominal, base, &nn, &i);
            quote!(::fmi_cs::Kind::Real { unit: #unit, start: #start, min: #min, max: #max, nominal: #nominal })
        }
        Base::Integer => {
            let start = opt(&a.start, base, &nn, &i);
            match &a.enumeration {
                Some(t) => {
                    quote!(::fmi_cs::Kind::Enumeration { type_name: ::std::string::String::from(#t), start: #start })
                }
                None => {
                    let min = opt(&a.min, base, &nn, &i);
                    let max = opt(&a.max, base, &nn, &i);
                    quote!(::fmi_cs::Kind::Integer { start: #start, min: #min, max: #max })
                }
            }
        }
        Base::Boolean => {
            let start = opt(&a.start, base, &nn, &i);
            quote!(::fmi_cs::Kind::Boolean { start: #start })
        }
    }
}

/// `depends_on`: the statements setting each output's dependencies to the value references
/// of the fields it names (known once every group has its range).
fn dependencies(m: &Model) -> syn::Result<Vec<Tokens>> {
    let index_of = |id: &syn::Ident| m.fields.iter().position(|f| &f.ident == id);
    let mut deps = Vec::new();
    for (k, f) in m.fields.iter().enumerate() {
        if let Some(list) = &f.attr.depends_on {
            let mut idx = Vec::new();
            for d in list {
                match index_of(d) {
                    Some(j) => idx.push(j),
                    None => return Err(Error::new(d.span(), "depends_on: no field of this name")),
                }
            }
            deps.push(quote! {
                let __deps: ::std::vec::Vec<u32> = [#(#idx),*]
                    .iter()
                    .flat_map(|&j: &usize| __ranges[j].clone())
                    .collect();
                for v in __groups[#k].iter_mut() {
                    v.dependencies = ::core::option::Option::Some(__deps.clone());
                }
            });
        }
    }
    Ok(deps)
}

/// The body of `fn start() -> Self`.
pub fn start(m: &Model) -> Tokens {
    let ident = &m.ident;
    let starts = m.fields.iter().map(|f| {
        let fid = &f.ident;
        let value = match (&f.shape, &f.attr.start) {
            (Shape::Scalar(b), Some(e)) => {
                let t = b.rust();
                quote!(<_ as ::fmi_cs::declare::Each<#t, 1>>::at(&(#e), 0))
            }
            (Shape::Array(b, _), Some(e)) => {
                let t = b.rust();
                let nn = f.len();
                quote!(::core::array::from_fn(|__i| <_ as ::fmi_cs::declare::Each<#t, #nn>>::at(&(#e), __i)))
            }
            _ => quote!(::core::default::Default::default()),
        };
        quote!(#fid: #value)
    });
    quote!(#ident { #(#starts,)* })
}
