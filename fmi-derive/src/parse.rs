//! Reading the struct a derive is applied to: its `#[fmi(...)]` keys, its fields with their
//! `#[variable(...)]` and `#[variables(...)]` attributes, and what a field's causality implies
//! for its variability, `initial` and settability.

use proc_macro2::TokenStream as Tokens;
use quote::{format_ident, quote};
use syn::spanned::Spanned;
use syn::{Data, DeriveInput, Error, Expr, Fields, Ident, Lit, Meta, Path, Type};

/// The base type of a field's elements.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Base {
    Real,
    Integer,
    Boolean,
}

impl Base {
    /// The Rust type of one element.
    pub fn rust(self) -> Tokens {
        match self {
            Base::Real => quote!(f64),
            Base::Integer => quote!(i32),
            Base::Boolean => quote!(bool),
        }
    }

    /// The `fmi_cs::spec::BaseType` of the variables.
    pub fn fmi(self) -> Tokens {
        match self {
            Base::Real => quote!(::fmi_cs::spec::BaseType::Real),
            Base::Integer => quote!(::fmi_cs::spec::BaseType::Integer),
            Base::Boolean => quote!(::fmi_cs::spec::BaseType::Boolean),
        }
    }

    /// The suffix of the typed accessors (`get_real`, `set_integer`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Base::Real => "real",
            Base::Integer => "integer",
            Base::Boolean => "boolean",
        }
    }

    pub const ALL: [Base; 3] = [Base::Real, Base::Integer, Base::Boolean];
}

/// The shape of a field: one value, a fixed-size array, or rows the model declares itself.
pub enum Shape {
    Scalar(Base),
    Array(Base, Expr),
    /// `fmi_cs::declare::Rows<P>`: the binding payload type `P`.
    Rows(Type),
}

/// The `#[variable(...)]` keys of one field.
#[derive(Default)]
pub struct VarAttr {
    pub name: Option<Expr>,
    pub description: Option<Expr>,
    pub causality: Option<Ident>,
    pub variability: Option<Ident>,
    pub initial: Option<Ident>,
    pub unit: Option<Expr>,
    pub start: Option<Expr>,
    pub min: Option<Expr>,
    pub max: Option<Expr>,
    pub nominal: Option<Expr>,
    pub enumeration: Option<Expr>,
    pub labels: Option<Expr>,
    pub depends_on: Option<Vec<Ident>>,
    pub check: Option<Path>,
}

/// The `#[variables(...)]` keys of a field of rows the model makes.
pub struct RowsAttr {
    /// `rows = f`: the function that makes the rows.
    pub rows: Path,
    /// `saved`: their values belong to the FMU state (the model serves them through
    /// `fmi_cs::declare::ServedRows`).
    pub saved: bool,
}

/// One field of the struct: one variable, an array of them, or rows the model makes.
pub struct Field {
    pub ident: Ident,
    /// The binding variant (the field's name in CamelCase).
    pub variant: Ident,
    /// The first paragraph of the doc comment, on one line.
    pub doc: String,
    pub shape: Shape,
    pub attr: VarAttr,
    /// `#[variables(...)]`, for a `Rows<P>` field.
    pub rows: Option<RowsAttr>,
    /// What the causality implies (`None` for a `Rows<P>` field).
    pub resolved: Option<Resolved>,
}

impl Field {
    /// The base type of the elements (`None` for a `Rows<P>` field).
    pub fn base(&self) -> Option<Base> {
        match &self.shape {
            Shape::Scalar(b) | Shape::Array(b, _) => Some(*b),
            Shape::Rows(_) => None,
        }
    }

    /// The number of elements as a const-generic argument (1 for a scalar).
    pub fn len(&self) -> Tokens {
        match &self.shape {
            Shape::Array(_, n) => quote!({ #n }),
            _ => quote!(1),
        }
    }

    /// The name pattern: the `name` attribute, or the field's name.
    pub fn name_pattern(&self) -> Tokens {
        match &self.attr.name {
            Some(e) => quote!(#e),
            None => {
                let s = self.ident.to_string();
                quote!(#s)
            }
        }
    }

    /// `Option<String>`: the label of element `index` (`labels`), if any.
    pub fn label_at(&self, index: &Tokens) -> Tokens {
        let nn = self.len();
        match &self.attr.labels {
            Some(l) => quote!(::core::option::Option::Some(
                <_ as ::fmi_cs::declare::Text<#nn>>::at(&(#l), #index)
            )),
            None => quote!(::core::option::Option::None),
        }
    }

    /// The pattern matching every binding of this field (`Binding::Gain`, `Binding::U(..)`).
    pub fn any_binding(&self, binding: &Ident) -> Tokens {
        let v = &self.variant;
        match &self.shape {
            Shape::Scalar(_) => quote!(#binding::#v),
            _ => quote!(#binding::#v(..)),
        }
    }

    /// The pattern of one binding of this field, an array element's index bound to `__i`.
    pub fn element_binding(&self, binding: &Ident) -> Tokens {
        let v = &self.variant;
        match &self.shape {
            Shape::Scalar(_) => quote!(#binding::#v),
            _ => quote!(#binding::#v(__i)),
        }
    }

    /// The element of the binding matched by [`Field::element_binding`] as a place:
    /// `self.gain`, or `self.u[__i]` checked against the array's length.
    pub fn slot(&self) -> Tokens {
        let fid = &self.ident;
        match &self.shape {
            Shape::Scalar(_) => quote!(self.#fid),
            _ => quote!((*self.#fid.get_mut(__i).ok_or(::fmi_cs::declare::OUT_OF_RANGE)?)),
        }
    }

    /// The value of the binding matched by [`Field::element_binding`] (a `Result`).
    pub fn value(&self) -> Tokens {
        let fid = &self.ident;
        match &self.shape {
            Shape::Scalar(_) => {
                quote!(::core::result::Result::<_, ::fmi_cs::ModelError>::Ok(self.#fid))
            }
            _ => quote!(self
                .#fid
                .get(__i)
                .copied()
                .ok_or(::fmi_cs::declare::OUT_OF_RANGE)),
        }
    }

    /// The element index of the binding matched by [`Field::element_binding`].
    pub fn index(&self) -> Tokens {
        match &self.shape {
            Shape::Scalar(_) => quote!(0usize),
            _ => quote!(__i),
        }
    }

    /// `String`: the name of element `index`, as its row has it.
    pub fn name_at(&self, index: &Tokens) -> Tokens {
        let nn = self.len();
        let name_pat = self.name_pattern();
        let label = self.label_at(index);
        quote!({
            let __label: ::core::option::Option<::std::string::String> = #label;
            ::fmi_cs::declare::expand(&<_ as ::fmi_cs::declare::Text<#nn>>::at(&(#name_pat), #index), #index, __label.as_deref())
        })
    }
}

/// The struct as the derive sees it.
pub struct Model {
    pub ident: Ident,
    pub vis: syn::Visibility,
    /// `#[fmi(binding = Name)]`, default `<Struct>Binding`.
    pub binding: Ident,
    /// `#[fmi(finish = f)]`.
    pub finish: Option<Path>,
    pub fields: Vec<Field>,
}

/// Reads the struct of `#[derive(FmiVariables)]`, checking every attribute.
pub fn model(input: &DeriveInput) -> syn::Result<Model> {
    let named = named_fields(input, "FmiVariables")?;
    let ident = input.ident.clone();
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
        if let Some(field) = field(f)? {
            fields.push(field);
        }
    }
    Ok(Model {
        ident,
        vis: input.vis.clone(),
        binding,
        finish,
        fields,
    })
}

/// One field with its attributes (`None` for a field without a name).
fn field(f: &syn::Field) -> syn::Result<Option<Field>> {
    let Some(fid) = f.ident.clone() else {
        return Ok(None);
    };
    let mut attr = VarAttr::default();
    let mut rows = None;
    let mut declared = false;
    for a in &f.attrs {
        if a.path().is_ident("variable") {
            parse_var_attr(a, &mut attr)?;
            declared = true;
        } else if a.path().is_ident("variables") {
            rows = Some(parse_rows_attr(a)?);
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
    let mut field = Field {
        variant: camel(&fid),
        doc: doc_of(&f.attrs),
        ident: fid,
        shape,
        attr,
        rows,
        resolved: None,
    };
    if let Some(base) = field.base() {
        field.resolved = Some(resolve(&field, base)?);
    }
    Ok(Some(field))
}

/// The named fields of the struct a derive is applied to.
pub fn named_fields<'a>(input: &'a DeriveInput, derive: &str) -> syn::Result<&'a syn::FieldsNamed> {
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

/// The first paragraph of the doc comment, its lines joined into one.
pub fn doc_of(attrs: &[syn::Attribute]) -> String {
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

pub fn base_of(ty: &Type) -> Option<Base> {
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

fn parse_rows_attr(attr: &syn::Attribute) -> syn::Result<RowsAttr> {
    let mut rows = None;
    let mut saved = false;
    attr.parse_nested_meta(|meta| {
        if meta.path.is_ident("rows") {
            rows = Some(meta.value()?.parse::<Path>()?);
            Ok(())
        } else if meta.path.is_ident("saved") {
            saved = true;
            Ok(())
        } else {
            Err(meta.error("#[variables] keys: rows = function(first_value_reference: u32) -> Vec<Variable<P>>, saved"))
        }
    })?;
    match rows {
        Some(rows) => Ok(RowsAttr { rows, saved }),
        None => Err(Error::new(
            attr.span(),
            "#[variables] needs rows = function(first_value_reference: u32) -> Vec<Variable<P>>",
        )),
    }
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
pub struct Resolved {
    pub causality: Ident,
    pub variability: Ident,
    pub initial: Option<Ident>,
    pub settable: bool,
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
pub fn opt(e: &Option<Expr>, base: Base, n: &Tokens, index: &Tokens) -> Tokens {
    let t = base.rust();
    match e {
        Some(e) => quote!(::core::option::Option::Some(
            <_ as ::fmi_cs::declare::Each<#t, #n>>::at(&(#e), #index)
        )),
        None => quote!(::core::option::Option::None),
    }
}
