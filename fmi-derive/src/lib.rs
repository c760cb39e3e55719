//! `#[derive(FmiVariables)]`: the variables of an FMU declared as the fields of a plain Rust
//! struct, in the manner of rust-fmi's `fmi-export` (`#[derive(FmuModel)]` with
//! `#[variable(...)]` attributes). Use it through `fmi_cs::FmiVariables`; the generated code
//! implements `fmi_cs::declare::Variables`, whose documentation describes the attributes.
//!
//! From one struct the derive generates
//! - the *binding* enum: one variant per field (`SamplePeriod`; `Accel(usize)` for an array
//!   field, the element index; `Output(P)` for a field of rows the model makes itself),
//! - `declare()`: the rows of the variable table in field order (value reference = position),
//!   which `fmi_cs` turns into the FMI 2.0 and 3.0 model descriptions,
//! - `start()`: the struct with every field at its declared start value,
//! - typed `get_*`/`set_*` by binding, with the declared `min`/`max` and `check` functions
//!   enforced on every set, and outputs refused.
//!
//! The generated code uses only `::fmi_cs` paths and plain Rust: a model declared this way
//! stays free of FFI.

use proc_macro::TokenStream;
use proc_macro2::{Span, TokenStream as Tokens};
use quote::{format_ident, quote};
use syn::spanned::Spanned;
use syn::{Data, DeriveInput, Error, Expr, Fields, Ident, Lit, Meta, Path, Type};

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

/// The base type of a field's elements.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Base {
    Real,
    Integer,
    Boolean,
}

impl Base {
    fn rust(self) -> Tokens {
        match self {
            Base::Real => quote!(f64),
            Base::Integer => quote!(i32),
            Base::Boolean => quote!(bool),
        }
    }
    fn fmi(self) -> Tokens {
        match self {
            Base::Real => quote!(::fmi_cs::spec::BaseType::Real),
            Base::Integer => quote!(::fmi_cs::spec::BaseType::Integer),
            Base::Boolean => quote!(::fmi_cs::spec::BaseType::Boolean),
        }
    }
}

/// The shape of a field: one value, a fixed-size array, or rows the model declares itself.
enum Shape {
    Scalar(Base),
    Array(Base, Expr),
    /// `fmi_cs::declare::Rows<P>`: the binding payload type `P`.
    Rows(Type),
}

/// The `#[variable(...)]` keys of one field.
#[derive(Default)]
struct VarAttr {
    name: Option<Expr>,
    description: Option<Expr>,
    causality: Option<Ident>,
    variability: Option<Ident>,
    initial: Option<Ident>,
    unit: Option<Expr>,
    start: Option<Expr>,
    min: Option<Expr>,
    max: Option<Expr>,
    nominal: Option<Expr>,
    enumeration: Option<Expr>,
    labels: Option<Expr>,
    depends_on: Option<Vec<Ident>>,
    check: Option<Path>,
}

struct Field {
    ident: Ident,
    variant: Ident,
    doc: String,
    shape: Shape,
    attr: VarAttr,
    /// `#[variables(rows = f)]`.
    rows: Option<Path>,
}

impl Field {
    /// The number of elements as a const-generic argument (1 for a scalar).
    fn len(&self) -> Tokens {
        match &self.shape {
            Shape::Array(_, n) => quote!({ #n }),
            _ => quote!(1),
        }
    }

    /// The name pattern: the `name` attribute, or the field's name.
    fn name_pattern(&self) -> Tokens {
        match &self.attr.name {
            Some(e) => quote!(#e),
            None => {
                let s = self.ident.to_string();
                quote!(#s)
            }
        }
    }

    /// `Option<String>`: the label of element `index` (`labels`), if any.
    fn label_at(&self, index: &Tokens) -> Tokens {
        let nn = self.len();
        match &self.attr.labels {
            Some(l) => quote!(::core::option::Option::Some(
                <_ as ::fmi_cs::declare::Text<#nn>>::at(&(#l), #index)
            )),
            None => quote!(::core::option::Option::None),
        }
    }
}

fn camel(ident: &Ident) -> Ident {
    let s = ident.to_string();
    let mut out = String::new();
    for part in s
        .trim_start_matches("r#")
        .split('_')
        .filter(|p| !p.is_empty())
    {
        let mut c = part.chars();
        if let Some(f) = c.next() {
            out.extend(f.to_uppercase());
            out.push_str(c.as_str());
        }
    }
    Ident::new(&out, ident.span())
}

fn doc_of(attrs: &[syn::Attribute]) -> String {
    let mut lines = Vec::new();
    for a in attrs {
        if let Meta::NameValue(nv) = &a.meta {
            if nv.path.is_ident("doc") {
                if let Expr::Lit(l) = &nv.value {
                    if let Lit::Str(s) = &l.lit {
                        lines.push(s.value().trim().to_string());
                    }
                }
            }
        }
    }
    // a paragraph per blank line; the description is the first paragraph, on one line
    let mut out = Vec::new();
    for l in lines {
        if l.is_empty() {
            if !out.is_empty() {
                break;
            }
            continue;
        }
        out.push(l);
    }
    out.join(" ")
}

fn base_of(ty: &Type) -> Option<Base> {
    let Type::Path(p) = ty else { return None };
    let id = p.path.get_ident()?;
    match id.to_string().as_str() {
        "f64" => Some(Base::Real),
        "i32" => Some(Base::Integer),
        "bool" => Some(Base::Boolean),
        _ => None,
    }
}

fn shape_of(ty: &Type) -> syn::Result<Shape> {
    if let Some(b) = base_of(ty) {
        return Ok(Shape::Scalar(b));
    }
    if let Type::Array(a) = ty {
        if let Some(b) = base_of(&a.elem) {
            return Ok(Shape::Array(b, a.len.clone()));
        }
    }
    if let Type::Path(p) = ty {
        if let Some(last) = p.path.segments.last() {
            if last.ident == "Rows" {
                if let syn::PathArguments::AngleBracketed(args) = &last.arguments {
                    if let Some(syn::GenericArgument::Type(t)) = args.args.first() {
                        return Ok(Shape::Rows(t.clone()));
                    }
                }
            }
        }
    }
    Err(Error::new(
        ty.span(),
        "FmiVariables: a variable field is f64, i32, bool, an array [T; N] of them, or fmi_cs::declare::Rows<P> (with #[variables(rows = f)])",
    ))
}

fn parse_var_attr(attr: &syn::Attribute, out: &mut VarAttr) -> syn::Result<()> {
    attr.parse_nested_meta(|meta| {
        let key = meta
            .path
            .get_ident()
            .map(|i| i.to_string())
            .unwrap_or_default();
        let expr = || -> syn::Result<Expr> { meta.value()?.parse::<Expr>() };
        let ident = || -> syn::Result<Ident> { meta.value()?.parse::<Ident>() };
        match key.as_str() {
            "name" => out.name = Some(expr()?),
            "description" => out.description = Some(expr()?),
            "causality" => out.causality = Some(ident()?),
            "variability" => out.variability = Some(ident()?),
            "initial" => out.initial = Some(ident()?),
            "unit" => out.unit = Some(expr()?),
            "start" => out.start = Some(expr()?),
            "min" => out.min = Some(expr()?),
            "max" => out.max = Some(expr()?),
            "nominal" => out.nominal = Some(expr()?),
            "enumeration" => out.enumeration = Some(expr()?),
            "labels" => out.labels = Some(expr()?),
            "check" => out.check = Some(meta.value()?.parse::<Path>()?),
            "depends_on" => {
                let e = expr()?;
                let Expr::Array(arr) = e else {
                    return Err(meta.error("depends_on = [field, ...] (the fields whose variables this one depends on directly; [] for none)"));
                };
                let mut ids = Vec::new();
                for el in arr.elems {
                    match el {
                        Expr::Path(p) if p.path.get_ident().is_some() => {
                            if let Some(i) = p.path.get_ident() {
                                ids.push(i.clone());
                            }
                        }
                        other => {
                            return Err(Error::new(other.span(), "depends_on lists field names"))
                        }
                    }
                }
                out.depends_on = Some(ids);
            }
            _ => {
                return Err(meta.error(
                    "unknown #[variable] key; expected name, description, causality, variability, initial, unit, start, min, max, nominal, enumeration, labels, depends_on or check",
                ))
            }
        }
        Ok(())
    })
}

/// The variant of `Causality`, `Variability` or `Initial` an attribute value names, in
/// snake_case (`calculated_parameter`), the XML's camelCase or as the variant itself.
fn variant(id: &Ident, what: &str, variants: &[&str]) -> syn::Result<Ident> {
    let flat = id.to_string().replace('_', "").to_lowercase();
    variants
        .iter()
        .find(|v| v.to_lowercase() == flat)
        .map(|v| Ident::new(v, id.span()))
        .ok_or_else(|| Error::new(id.span(), format!("{what}: one of {}", variants.join(", "))))
}

const CAUSALITIES: [&str; 5] = [
    "Parameter",
    "CalculatedParameter",
    "Input",
    "Output",
    "Local",
];
const VARIABILITIES: [&str; 5] = ["Constant", "Fixed", "Tunable", "Discrete", "Continuous"];
const INITIALS: [&str; 3] = ["Exact", "Approx", "Calculated"];

/// What a field's causality implies when the attribute does not say otherwise: its
/// variability, its `initial`, and whether it can be set.
struct Resolved {
    causality: Ident,
    variability: Ident,
    initial: Option<Ident>,
    settable: bool,
}

fn resolve(f: &Field, base: Base) -> syn::Result<Resolved> {
    let a = &f.attr;
    let Some(c) = &a.causality else {
        return Err(Error::new(
            f.ident.span(),
            "#[variable] needs causality = parameter | calculated_parameter | input | output | local",
        ));
    };
    let causality = variant(c, "causality", &CAUSALITIES)?;
    let cs = causality.to_string();
    let default_variability = match cs.as_str() {
        "Parameter" | "CalculatedParameter" => "Fixed",
        _ if base != Base::Real => "Discrete",
        _ => "Continuous",
    };
    let variability = match &a.variability {
        Some(v) => variant(v, "variability", &VARIABILITIES)?,
        None => Ident::new(default_variability, f.ident.span()),
    };
    let default_initial = match cs.as_str() {
        "Parameter" => Some("Exact"),
        "CalculatedParameter" | "Output" => Some("Calculated"),
        "Local" if a.start.is_some() => Some("Exact"),
        "Local" => Some("Calculated"),
        _ => None,
    };
    let initial = match &a.initial {
        Some(i) => Some(variant(i, "initial", &INITIALS)?),
        None => default_initial.map(|s| Ident::new(s, f.ident.span())),
    };
    let init = initial.as_ref().map(|i| i.to_string());
    let needs_start = cs == "Input" || matches!(init.as_deref(), Some("Exact") | Some("Approx"));
    if needs_start && a.start.is_none() {
        return Err(Error::new(
            f.ident.span(),
            "this variable needs a start value (start = ...): inputs and initial = exact/approx have one",
        ));
    }
    if !needs_start && a.start.is_some() {
        return Err(Error::new(
            f.ident.span(),
            "a calculated variable has no start value (FMI 2.0 section 2.2.7)",
        ));
    }
    if base != Base::Real && (a.unit.is_some() || a.nominal.is_some()) {
        return Err(Error::new(
            f.ident.span(),
            "unit and nominal belong to f64 variables",
        ));
    }
    if (base == Base::Boolean || a.enumeration.is_some()) && (a.min.is_some() || a.max.is_some()) {
        return Err(Error::new(
            f.ident.span(),
            "min and max belong to f64 and i32 variables",
        ));
    }
    if a.enumeration.is_some() && base != Base::Integer {
        return Err(Error::new(
            f.ident.span(),
            "an enumeration variable is an i32 field",
        ));
    }
    if a.depends_on.is_some() && cs != "Output" {
        return Err(Error::new(
            f.ident.span(),
            "depends_on belongs to outputs (ModelStructure/Outputs)",
        ));
    }
    let settable = cs == "Input" || cs == "Parameter" || needs_start;
    Ok(Resolved {
        causality,
        variability,
        initial,
        settable,
    })
}

/// `Some(element index of the attribute e)` for a field of `n` elements (`n` in the type
/// of `Each`, so an array attribute of another length does not compile), or `None`.
fn opt(e: &Option<Expr>, base: Base, n: &Tokens, index: &Tokens) -> Tokens {
    let t = base.rust();
    match e {
        Some(e) => quote!(::core::option::Option::Some(
            <_ as ::fmi_cs::declare::Each<#t, #n>>::at(&(#e), #index)
        )),
        None => quote!(::core::option::Option::None),
    }
}

/// The named fields of the struct a derive is applied to.
fn named_fields<'a>(input: &'a DeriveInput, derive: &str) -> syn::Result<&'a syn::FieldsNamed> {
    match &input.data {
        Data::Struct(syn::DataStruct {
            fields: Fields::Named(named),
            ..
        }) => Ok(named),
        _ => Err(Error::new(
            input.span(),
            format!("{derive} is derived for a struct with named fields"),
        )),
    }
}

fn expand(input: &DeriveInput) -> syn::Result<Tokens> {
    let named = named_fields(input, "FmiVariables")?;
    let ident = &input.ident;
    let vis = &input.vis;
    let mut binding = format_ident!("{}Binding", ident);
    let mut finish: Option<Path> = None;
    for a in &input.attrs {
        if a.path().is_ident("fmi") {
            a.parse_nested_meta(|meta| {
                if meta.path.is_ident("binding") {
                    binding = meta.value()?.parse::<Ident>()?;
                } else if meta.path.is_ident("finish") {
                    finish = Some(meta.value()?.parse::<Path>()?);
                } else {
                    return Err(meta.error("#[fmi] keys: binding = Name, finish = function"));
                }
                Ok(())
            })?;
        }
    }

    let mut fields = Vec::new();
    for f in &named.named {
        let Some(fid) = f.ident.clone() else { continue };
        let mut attr = VarAttr::default();
        let mut rows = None;
        let mut declared = false;
        for a in &f.attrs {
            if a.path().is_ident("variable") {
                parse_var_attr(a, &mut attr)?;
                declared = true;
            } else if a.path().is_ident("variables") {
                a.parse_nested_meta(|meta| {
                    if meta.path.is_ident("rows") {
                        rows = Some(meta.value()?.parse::<Path>()?);
                        Ok(())
                    } else {
                        Err(meta.error("#[variables] key: rows = function(first_value_reference: u32) -> Vec<Variable<P>>"))
                    }
                })?;
                declared = true;
            }
        }
        if !declared {
            return Err(Error::new(
                fid.span(),
                "every field of an FmiVariables struct is a variable: #[variable(...)] or #[variables(rows = ...)]",
            ));
        }
        let shape = shape_of(&f.ty)?;
        match (&shape, &rows) {
            (Shape::Rows(_), None) => {
                return Err(Error::new(
                    fid.span(),
                    "a Rows<P> field needs #[variables(rows = f)]",
                ))
            }
            (Shape::Scalar(_) | Shape::Array(..), Some(_)) => {
                return Err(Error::new(
                    fid.span(),
                    "#[variables(rows = f)] is for a field of type fmi_cs::declare::Rows<P>",
                ))
            }
            _ => {}
        }
        fields.push(Field {
            variant: camel(&fid),
            doc: doc_of(&f.attrs),
            ident: fid,
            shape,
            attr,
            rows,
        });
    }

    // ---- the binding enum
    let mut variants = Vec::new();
    for f in &fields {
        let v = &f.variant;
        let doc = if f.doc.is_empty() {
            format!("`{}`", f.ident)
        } else {
            f.doc.clone()
        };
        variants.push(match &f.shape {
            Shape::Scalar(_) => quote!(#[doc = #doc] #v),
            Shape::Array(..) => {
                quote!(#[doc = #doc] #[doc = ""] #[doc = "Element index (0-based)."] #v(usize))
            }
            Shape::Rows(p) => quote!(#[doc = #doc] #v(#p)),
        });
    }
    let binding_doc = format!(
        "What a value reference of [`{ident}`] means: its field, and the element of an array field (generated by `#[derive(FmiVariables)]`)."
    );

    // ---- declare(): one group of rows per field
    let mut groups = Vec::new();
    let mut resolved = Vec::new();
    for f in &fields {
        let v = &f.variant;
        let (base, len) = match &f.shape {
            Shape::Rows(_) => {
                let rows = &f.rows;
                groups.push(quote! {
                    #rows(__next)
                        .into_iter()
                        .map(|v| v.map_binding(#binding::#v))
                        .collect::<::std::vec::Vec<_>>()
                });
                resolved.push(None);
                continue;
            }
            Shape::Scalar(b) => (*b, quote!(1usize)),
            Shape::Array(b, n) => (*b, quote!((#n) as usize)),
        };
        let r = resolve(f, base)?;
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
        let kind = match base {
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
        };
        let causality = &r.causality;
        let variability = &r.variability;
        let initial = match &r.initial {
            Some(x) => quote!(::core::option::Option::Some(::fmi_cs::Initial::#x)),
            None => quote!(::core::option::Option::None),
        };
        let bind = match &f.shape {
            Shape::Array(..) => quote!(#binding::#v(__i)),
            _ => quote!(#binding::#v),
        };
        groups.push(quote! {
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
        });
        resolved.push(Some((r, base)));
    }
    let index_of = |id: &Ident| fields.iter().position(|f| &f.ident == id);
    let mut deps = Vec::new();
    for (k, f) in fields.iter().enumerate() {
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
    let finish_call = finish.map(|p| quote!(#p(&mut __vars);));

    // ---- start()
    let mut starts = Vec::new();
    for f in &fields {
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
        starts.push(quote!(#fid: #value));
    }

    // ---- get/set by base type
    let accessors = [Base::Real, Base::Integer, Base::Boolean].map(|want| {
        let t = want.rust();
        let expected = want.fmi();
        let mut get_arms = Vec::new();
        let mut set_arms = Vec::new();
        for (f, r) in fields.iter().zip(&resolved) {
            let v = &f.variant;
            let fid = &f.ident;
            let pat = match &f.shape {
                Shape::Scalar(_) => quote!(#binding::#v),
                _ => quote!(#binding::#v(..)),
            };
            let Some((r, base)) = r else {
                let computed = format!(
                    "{}: the variables of this field are served by the model, not by the derived accessors",
                    f.ident
                );
                // reads the (empty) field, so a private one is not reported as never read
                get_arms.push(quote!(#pat => {
                    let _ = &self.#fid;
                    ::core::result::Result::Err(::fmi_cs::ModelError::Internal(#computed))
                }));
                set_arms.push(quote!(#pat => ::core::result::Result::Err(::fmi_cs::ModelError::Internal(#computed))));
                continue;
            };
            if *base != want {
                get_arms.push(quote!(#pat => ::core::result::Result::Err(::fmi_cs::ModelError::WrongType { expected: #expected })));
                set_arms.push(quote!(#pat => ::core::result::Result::Err(::fmi_cs::ModelError::WrongType { expected: #expected })));
                continue;
            }
            let (get, slot, index) = match &f.shape {
                Shape::Scalar(_) => (
                    quote!(#binding::#v => ::core::result::Result::Ok(self.#fid)),
                    quote!(&mut self.#fid),
                    quote!(0usize),
                ),
                _ => (
                    quote!(#binding::#v(__i) => self.#fid.get(__i).copied().ok_or(::fmi_cs::declare::OUT_OF_RANGE)),
                    quote!(self.#fid.get_mut(__i).ok_or(::fmi_cs::declare::OUT_OF_RANGE)?),
                    quote!(__i),
                ),
            };
            get_arms.push(get);
            let set_pat = match &f.shape {
                Shape::Scalar(_) => quote!(#binding::#v),
                _ => quote!(#binding::#v(__i)),
            };
            if !r.settable {
                set_arms.push(quote!(#set_pat => ::core::result::Result::Err(::fmi_cs::ModelError::NotSettable)));
                continue;
            }
            let a = &f.attr;
            let nn = f.len();
            let name_pat = f.name_pattern();
            let label = f.label_at(&index);
            let name = quote!({
                let __label: ::core::option::Option<::std::string::String> = #label;
                ::fmi_cs::declare::expand(&<_ as ::fmi_cs::declare::Text<#nn>>::at(&(#name_pat), #index), #index, __label.as_deref())
            });
            let check = a.check.as_ref().map(|c| {
                quote! {
                    if let ::core::result::Result::Err(requirement) = #c(value) {
                        return ::core::result::Result::Err(::fmi_cs::ModelError::InvalidValue {
                            name: #name,
                            value: ::fmi_cs::declare::ToF64::to_f64(value),
                            requirement,
                        });
                    }
                }
            });
            let bounds = (a.enumeration.is_none() && want != Base::Boolean).then(|| {
                let min = opt(&a.min, want, &nn, &index);
                let max = opt(&a.max, want, &nn, &index);
                quote! {
                    if let ::core::option::Option::Some(requirement) = ::fmi_cs::declare::bounds(value, #min, #max) {
                        return ::core::result::Result::Err(::fmi_cs::ModelError::InvalidValue {
                            name: #name,
                            value: ::fmi_cs::declare::ToF64::to_f64(value),
                            requirement,
                        });
                    }
                }
            });
            set_arms.push(quote! {
                #set_pat => {
                    #check
                    #bounds
                    *#slot = value;
                    ::core::result::Result::Ok(())
                }
            });
        }
        let get = format_ident!("get_{}", base_name(want));
        let set = format_ident!("set_{}", base_name(want));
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
    let _ = Span::call_site();
    Ok(quote! {
        #[doc = #binding_doc]
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        #vis enum #binding {
            #(#variants,)*
        }

        impl ::fmi_cs::declare::Variables for #ident {
            type Binding = #binding;

            #[allow(unused_mut, unused_variables, clippy::let_and_return)]
            fn declare() -> ::std::vec::Vec<::fmi_cs::Variable<#binding>> {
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
            }

            fn start() -> Self {
                #ident { #(#starts,)* }
            }

            #(#accessors)*
        }
    })
}

fn base_name(b: Base) -> &'static str {
    match b {
        Base::Real => "real",
        Base::Integer => "integer",
        Base::Boolean => "boolean",
    }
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
    match expand_parameters(&input) {
        Ok(t) => t.into(),
        Err(e) => e.to_compile_error().into(),
    }
}

fn lit_strs(e: &Expr) -> syn::Result<Vec<String>> {
    let Expr::Array(a) = e else {
        return Err(Error::new(e.span(), "an array of string literals"));
    };
    a.elems
        .iter()
        .map(|x| match x {
            Expr::Lit(l) => match &l.lit {
                Lit::Str(s) => Ok(s.value()),
                _ => Err(Error::new(x.span(), "a string literal")),
            },
            _ => Err(Error::new(x.span(), "a string literal")),
        })
        .collect()
}

fn expand_parameters(input: &DeriveInput) -> syn::Result<Tokens> {
    let ident = &input.ident;
    let named = named_fields(input, "Parameters")?;
    let mut entries = Vec::new();
    for f in &named.named {
        let Some(fid) = &f.ident else { continue };
        let Some(attr) = f.attrs.iter().find(|a| a.path().is_ident("param")) else {
            continue;
        };
        let (mut name, mut unit, mut units, mut description, mut descriptions) =
            (None, None, None, None, None);
        attr.parse_nested_meta(|meta| {
            let key = meta
                .path
                .get_ident()
                .map(|i| i.to_string())
                .unwrap_or_default();
            let lit =
                || -> syn::Result<String> { Ok(meta.value()?.parse::<syn::LitStr>()?.value()) };
            match key.as_str() {
                "name" => name = Some(lit()?),
                "unit" => unit = Some(lit()?),
                "description" => description = Some(lit()?),
                "units" => units = Some(lit_strs(&meta.value()?.parse::<Expr>()?)?),
                "descriptions" => descriptions = Some(lit_strs(&meta.value()?.parse::<Expr>()?)?),
                _ => {
                    return Err(
                        meta.error("#[param] keys: name, unit, units, description, descriptions")
                    )
                }
            }
            Ok(())
        })?;
        let doc = description.unwrap_or_else(|| doc_of(&f.attrs));
        let name = name.unwrap_or_else(|| fid.to_string());
        let len = match &f.ty {
            Type::Path(_) if base_of(&f.ty) == Some(Base::Real) => None,
            Type::Array(a) if base_of(&a.elem) == Some(Base::Real) => match &a.len {
                Expr::Lit(l) => match &l.lit {
                    Lit::Int(n) => Some(n.base10_parse::<usize>()?),
                    _ => None,
                },
                _ => None,
            }
            .or(Some(usize::MAX)),
            _ => {
                return Err(Error::new(
                    f.ty.span(),
                    "a #[param] field is f64 or [f64; N] (N a literal)",
                ))
            }
        };
        match len {
            None => {
                let u = unit.clone().unwrap_or_default();
                entries.push(quote!((#name, #u, #doc, |p: &mut #ident| &mut p.#fid)));
            }
            Some(usize::MAX) => {
                return Err(Error::new(
                    f.ty.span(),
                    "the length of a #[param] array is a literal",
                ))
            }
            Some(n) => {
                for i in 0..n {
                    let nm = name.replace("{n}", &(i + 1).to_string());
                    let u = match (&units, &unit) {
                        (Some(us), _) => us.get(i).cloned().ok_or_else(|| {
                            Error::new(fid.span(), "units has fewer entries than the array")
                        })?,
                        (None, Some(u)) => u.clone(),
                        (None, None) => String::new(),
                    };
                    let d = match &descriptions {
                        Some(ds) => ds.get(i).cloned().ok_or_else(|| {
                            Error::new(fid.span(), "descriptions has fewer entries than the array")
                        })?,
                        None => doc.clone(),
                    };
                    entries.push(quote!((#nm, #u, #d, |p: &mut #ident| &mut p.#fid[#i])));
                }
            }
        }
    }
    let n = entries.len();
    let doc = format!(
        "Every scalar parameter of [`{ident}`] as (name, unit, description, field), in field order (generated by `#[derive(Parameters)]`)."
    );
    Ok(quote! {
        impl #ident {
            #[doc = #doc]
            #[allow(clippy::type_complexity)]
            pub const PARAMETERS: [(&'static str, &'static str, &'static str, fn(&mut #ident) -> &mut f64); #n] = [
                #(#entries,)*
            ];
        }
    })
}
