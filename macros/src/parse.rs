//! Parse stage: `packing!` tokens → the shared raw description, plus where each place was
//! written, so that validation problems point at the user's tokens.

use continuumnize_spec::{FieldName, Place, RawContact, RawDescription};
use proc_macro2::{Span, TokenStream, TokenTree};
use quote::ToTokens;
use syn::parse::{Parse, ParseStream};
use syn::{
    Attribute, Ident, LitBool, LitInt, LitStr, Token, Visibility, braced, bracketed, parenthesized,
};

/// The macro input: attributes, visibility, type name and the raw description.
pub struct Input {
    /// Outer attributes (doc comments) of the type, without `#[packing(...)]`.
    pub attrs: Vec<Attribute>,
    /// Options from `#[packing(...)]`.
    pub options: Options,
    /// `pub`, `pub(crate)`, …
    pub vis: Visibility,
    /// The generated type's name.
    pub ident: Ident,
    /// The description as written.
    pub raw: RawDescription,
    /// Where each place was written.
    pub spans: SpanTable,
}

/// Spans of the places of a description.
#[derive(Default)]
pub struct SpanTable {
    entries: Vec<(Place, TokenStream)>,
    /// The whole body, for problems without a better place.
    pub body: Option<TokenStream>,
}

impl SpanTable {
    fn add(&mut self, place: Place, tokens: TokenStream) {
        self.entries.push((place, tokens));
    }

    /// The tokens best matching a place: exact, else the same field, else the contact, else body.
    pub fn tokens(&self, place: &Place) -> TokenStream {
        let exact = self.entries.iter().find(|(p, _)| p == place);
        let field = || {
            self.entries.iter().find(|(p, _)| {
                p.contact == place.contact && p.field == place.field && p.component.is_none()
            })
        };
        let contact = || {
            self.entries.iter().find(|(p, _)| {
                place.contact.is_some()
                    && p.contact == place.contact
                    && p.field == FieldName::ContactName
            })
        };
        exact
            .or_else(field)
            .or_else(contact)
            .map(|(_, t)| t.clone())
            .or_else(|| self.body.clone())
            .unwrap_or_default()
    }
}

/// Splits a token stream at top-level commas into (text, tokens) per component.
/// An empty component (`[, 0]`, `[a1, , 0]`) is an error at its comma.
fn components(tokens: TokenStream) -> syn::Result<Vec<(String, TokenStream)>> {
    let mut out = Vec::new();
    let mut current = TokenStream::new();
    for tt in tokens {
        if let TokenTree::Punct(p) = &tt
            && p.as_char() == ','
        {
            if current.is_empty() {
                return Err(syn::Error::new(
                    p.span(),
                    "empty component before this comma",
                ));
            }
            out.push(std::mem::take(&mut current));
            continue;
        }
        current.extend([tt]);
    }
    if !current.is_empty() {
        out.push(current);
    }
    Ok(out.into_iter().map(|t| (t.to_string(), t)).collect())
}

fn expr_list(
    input: ParseStream,
    bracket: bool,
) -> syn::Result<(Vec<(String, TokenStream)>, TokenStream)> {
    let content;
    let group_span: Span;
    if bracket {
        let b = bracketed!(content in input);
        group_span = b.span.join();
    } else {
        let p = parenthesized!(content in input);
        group_span = p.span.join();
    }
    let inner: TokenStream = content.parse()?;
    let whole = if inner.is_empty() {
        quote::quote_spanned!(group_span=> [])
    } else {
        inner.clone()
    };
    Ok((components(inner)?, whole))
}

/// Options of the expansion, from `#[packing(crate = path, closed_forms = expr)]`.
pub struct Options {
    /// The path that names the runtime in the emitted code (default `::continuumnize`).
    pub krate: syn::Path,
    /// A constant expression implementing `ClosedForms`, returned by `Packing::closed_forms`.
    pub closed_forms: Option<syn::Expr>,
}

impl Options {
    fn from_attrs(attrs: &mut Vec<Attribute>) -> syn::Result<Self> {
        let mut options = Options {
            krate: syn::parse_quote!(::continuumnize),
            closed_forms: None,
        };
        let mut rest = Vec::new();
        for attr in attrs.drain(..) {
            if !attr.path().is_ident("packing") {
                rest.push(attr);
                continue;
            }
            attr.parse_nested_meta(|meta| {
                if meta.path.is_ident("crate") {
                    options.krate = meta.value()?.parse()?;
                    Ok(())
                } else if meta.path.is_ident("closed_forms") {
                    options.closed_forms = Some(meta.value()?.parse()?);
                    Ok(())
                } else {
                    Err(meta.error("unknown packing option: expected `crate` or `closed_forms`"))
                }
            })?;
        }
        *attrs = rest;
        Ok(options)
    }
}

impl Parse for Input {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let mut attrs = input.call(Attribute::parse_outer)?;
        let options = Options::from_attrs(&mut attrs)?;
        let vis: Visibility = input.parse()?;
        let ident: Ident = input.parse()?;
        let body;
        braced!(body in input);
        let mut spans = SpanTable {
            body: Some(ident.to_token_stream()),
            ..SpanTable::default()
        };
        let mut raw = RawDescription {
            name: kebab(&ident.to_string()),
            ..RawDescription::default()
        };
        let mut seen: Vec<String> = Vec::new();
        while !body.is_empty() {
            let key: Ident = body.parse()?;
            let key_s = key.to_string();
            if seen.contains(&key_s) {
                return Err(syn::Error::new(
                    key.span(),
                    format!("field `{key_s}` is given twice"),
                ));
            }
            seen.push(key_s.clone());
            body.parse::<Token![:]>()?;
            match key_s.as_str() {
                "name" => {
                    let s: LitStr = body.parse()?;
                    raw.name = s.value();
                    spans.add(Place::top(FieldName::Name), s.to_token_stream());
                }
                "dim" => {
                    let d: LitInt = body.parse()?;
                    raw.dim = d.base10_parse()?;
                    spans.add(Place::top(FieldName::Dim), d.to_token_stream());
                }
                "open" => {
                    let b: LitBool = body.parse()?;
                    raw.open = b.value;
                }
                "orders" => {
                    let content;
                    let br = bracketed!(content in body);
                    let list = content.parse_terminated(LitInt::parse, Token![,])?;
                    let mut orders = Vec::new();
                    for o in &list {
                        orders.push(o.base10_parse()?);
                    }
                    raw.orders = Some(orders);
                    let t = if list.is_empty() {
                        quote::quote_spanned!(br.span.join()=> [])
                    } else {
                        list.to_token_stream()
                    };
                    spans.add(Place::top(FieldName::Orders), t);
                }
                "params" => {
                    let content;
                    braced!(content in body);
                    spans.add(Place::top(FieldName::Param(None)), key.to_token_stream());
                    while !content.is_empty() {
                        let name: Ident = content.parse()?;
                        content.parse::<Token![=]>()?;
                        let mut value = TokenStream::new();
                        while !content.is_empty() && !content.peek(Token![,]) {
                            let tt: TokenTree = content.parse()?;
                            value.extend([tt]);
                        }
                        if value.is_empty() {
                            return Err(syn::Error::new(
                                name.span(),
                                format!("parameter `{name}` needs a default value"),
                            ));
                        }
                        let mut place_tokens = name.to_token_stream();
                        place_tokens.extend(value.clone());
                        spans.add(
                            Place::top(FieldName::Param(Some(name.to_string()))),
                            place_tokens,
                        );
                        raw.params.push((name.to_string(), value.to_string()));
                        if !content.is_empty() {
                            content.parse::<Token![,]>()?;
                        }
                    }
                }
                "block" => {
                    let shape: Ident = body.parse()?;
                    if shape != "cuboid" {
                        return Err(syn::Error::new(
                            shape.span(),
                            format!(
                                "unknown block shape `{shape}`: use `cuboid(hx, hy, hz)` with half-sizes"
                            ),
                        ));
                    }
                    let (comps, whole) = expr_list(&body, false)?;
                    spans.add(Place::top(FieldName::Block), whole);
                    for (i, (_, t)) in comps.iter().enumerate() {
                        spans.add(
                            Place {
                                component: Some(i),
                                ..Place::top(FieldName::Block)
                            },
                            t.clone(),
                        );
                    }
                    raw.block = comps.into_iter().map(|(s, _)| s).collect();
                }
                "contacts" => {
                    spans.add(Place::top(FieldName::Contacts), key.to_token_stream());
                    let content;
                    braced!(content in body);
                    while !content.is_empty() {
                        let ci = raw.contacts.len();
                        let cname: Ident = content.parse()?;
                        content.parse::<Token![:]>()?;
                        let fields;
                        braced!(fields in content);
                        let mut c = RawContact {
                            name: cname.to_string(),
                            ..RawContact::default()
                        };
                        let at = |field: FieldName, component: Option<usize>| Place {
                            block: None,
                            contact: Some((ci, cname.to_string())),
                            field,
                            component,
                        };
                        spans.add(at(FieldName::ContactName, None), cname.to_token_stream());
                        let mut fseen: Vec<String> = Vec::new();
                        while !fields.is_empty() {
                            let fkey: Ident = fields.parse()?;
                            let fk = fkey.to_string();
                            if fseen.contains(&fk) {
                                return Err(syn::Error::new(
                                    fkey.span(),
                                    format!("field `{fk}` is given twice"),
                                ));
                            }
                            fseen.push(fk.clone());
                            fields.parse::<Token![:]>()?;
                            let (field, slot) = match fk.as_str() {
                                "r" => (FieldName::R, &mut c.r),
                                "n" => (FieldName::N, &mut c.n),
                                "t" => (FieldName::T, &mut c.t),
                                "half" => (FieldName::Half, &mut c.half),
                                _ => {
                                    return Err(syn::Error::new(
                                        fkey.span(),
                                        format!(
                                            "unknown contact field `{fk}`: expected r, n, t or half"
                                        ),
                                    ));
                                }
                            };
                            let (comps, whole) = expr_list(&fields, true)?;
                            spans.add(at(field.clone(), None), whole);
                            for (i, (_, t)) in comps.iter().enumerate() {
                                spans.add(at(field.clone(), Some(i)), t.clone());
                            }
                            *slot = comps.into_iter().map(|(s, _)| s).collect();
                            if !fields.is_empty() {
                                fields.parse::<Token![,]>()?;
                            }
                        }
                        for need in ["r", "n", "t", "half"] {
                            if !fseen.iter().any(|f| f == need) {
                                return Err(syn::Error::new(
                                    cname.span(),
                                    format!("contact `{cname}` is missing field `{need}`"),
                                ));
                            }
                        }
                        raw.contacts.push(c);
                        if !content.is_empty() {
                            content.parse::<Token![,]>()?;
                        }
                    }
                }
                other => {
                    return Err(syn::Error::new(
                        key.span(),
                        format!(
                            "unknown field `{other}`: expected name, dim, open, params, block, contacts or orders"
                        ),
                    ));
                }
            }
            if !body.is_empty() {
                body.parse::<Token![,]>()?;
            }
        }
        for need in ["dim", "params", "block", "contacts"] {
            if !seen.iter().any(|s| s == need) {
                return Err(syn::Error::new(
                    ident.span(),
                    format!("packing `{ident}` is missing field `{need}`"),
                ));
            }
        }
        Ok(Input {
            attrs,
            options,
            vis,
            ident,
            raw,
            spans,
        })
    }
}

/// `RunningBond` → `running-bond`.
fn kebab(s: &str) -> String {
    let mut out = String::new();
    for (i, ch) in s.chars().enumerate() {
        if ch.is_uppercase() {
            if i > 0 {
                out.push('-');
            }
            out.extend(ch.to_lowercase());
        } else {
            out.push(ch);
        }
    }
    out
}
