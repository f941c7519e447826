//! Parse stage: `packing!` tokens → the shared raw description, plus where each place was
//! written, so that validation problems point at the user's tokens.

use continuumnize_spec::{FieldName, Place, RawBlock, RawContact, RawDescription, RawShape};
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

    /// The tokens best matching a place: exact, else the same field without component, else
    /// the contact's name, else the block's name, else the body.
    pub fn tokens(&self, place: &Place) -> TokenStream {
        let exact = self.entries.iter().find(|(p, _)| p == place);
        let field = || {
            self.entries.iter().find(|(p, _)| {
                p.block == place.block
                    && p.contact == place.contact
                    && p.field == place.field
                    && p.component.is_none()
            })
        };
        let contact = || {
            self.entries.iter().find(|(p, _)| {
                place.contact.is_some()
                    && p.contact == place.contact
                    && p.field == FieldName::ContactName
            })
        };
        let block = || {
            self.entries.iter().find(|(p, _)| {
                place.block.is_some()
                    && p.block == place.block
                    && p.contact.is_none()
                    && p.field == FieldName::Blocks
                    && p.component.is_none()
            })
        };
        exact
            .or_else(field)
            .or_else(contact)
            .or_else(block)
            .map(|(_, t)| t.clone())
            .or_else(|| self.body.clone())
            .unwrap_or_default()
    }

    /// Records a field's whole tokens and each component's.
    fn add_list(&mut self, place: Place, whole: TokenStream, comps: &[(String, TokenStream)]) {
        for (i, (_, t)) in comps.iter().enumerate() {
            self.add(
                Place {
                    component: Some(i),
                    ..place.clone()
                },
                t.clone(),
            );
        }
        self.add(place, whole);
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

/// The tokens up to the next top-level comma (an expression written bare: a parameter's
/// default, a block's `rho`).
fn bare_expr(input: ParseStream) -> syn::Result<TokenStream> {
    let mut value = TokenStream::new();
    while !input.is_empty() && !input.peek(Token![,]) {
        let tt: TokenTree = input.parse()?;
        value.extend([tt]);
    }
    Ok(value)
}

/// Refuses a field given twice in one braced list.
fn once(seen: &mut Vec<String>, key: &Ident) -> syn::Result<String> {
    let k = key.to_string();
    if seen.contains(&k) {
        return Err(syn::Error::new(
            key.span(),
            format!("field `{k}` is given twice"),
        ));
    }
    seen.push(k.clone());
    Ok(k)
}

/// Integer lattice offsets, `[1, -1]`: (text, tokens) per component.
fn integer_list(input: ParseStream) -> syn::Result<(Vec<(String, TokenStream)>, TokenStream)> {
    let content;
    let b = bracketed!(content in input);
    let mut out = Vec::new();
    let mut whole = TokenStream::new();
    while !content.is_empty() {
        let mut tokens = TokenStream::new();
        let mut text = String::new();
        if content.peek(Token![-]) {
            let minus: Token![-] = content.parse()?;
            minus.to_tokens(&mut tokens);
            text.push('-');
        }
        let lit: LitInt = content.parse().map_err(|e| {
            syn::Error::new(
                e.span(),
                "a cell offset is an integer literal (the lattice offset of `to`'s cell)",
            )
        })?;
        if !lit.suffix().is_empty() {
            return Err(syn::Error::new(
                lit.span(),
                "a cell offset is an integer literal without a suffix",
            ));
        }
        text.push_str(lit.base10_digits());
        lit.to_tokens(&mut tokens);
        whole.extend(tokens.clone());
        out.push((text, tokens));
        if !content.is_empty() {
            let comma: Token![,] = content.parse()?;
            comma.to_tokens(&mut whole);
        }
    }
    if whole.is_empty() {
        whole = quote::quote_spanned!(b.span.join()=> []);
    }
    Ok((out, whole))
}

/// A block's shape: `cuboid(hx, hy, hz)` or `polygon([[x, y], …], half_z)`. Records the
/// spans: the whole shape; a cuboid's half-sizes as components 0..3; a polygon's vertices as
/// components 0..n and its half_z as component n.
fn shape(input: ParseStream, place: &Place, spans: &mut SpanTable) -> syn::Result<RawShape> {
    let kind: Ident = input.parse()?;
    let mut whole = kind.to_token_stream();
    match kind.to_string().as_str() {
        "cuboid" => {
            let fork = input.fork();
            let (comps, _) = expr_list(input, false)?;
            let group: proc_macro2::Group = fork.parse()?;
            whole.extend([TokenTree::Group(group)]);
            spans.add_list(place.clone(), whole, &comps);
            Ok(RawShape::Cuboid(
                comps.into_iter().map(|(s, _)| s).collect(),
            ))
        }
        "polygon" => {
            let fork = input.fork();
            let args;
            let paren = parenthesized!(args in input);
            let vlist;
            let vb = bracketed!(vlist in args);
            let mut vertices = Vec::new();
            while !vlist.is_empty() {
                let fork = vlist.fork();
                let (comps, _) = expr_list(&vlist, true)?;
                let group: proc_macro2::Group = fork.parse()?;
                spans.add(
                    Place {
                        component: Some(vertices.len()),
                        ..place.clone()
                    },
                    group.to_token_stream(),
                );
                vertices.push(comps.into_iter().map(|(s, _)| s).collect());
                if !vlist.is_empty() {
                    vlist.parse::<Token![,]>()?;
                }
            }
            if args.is_empty() {
                return Err(syn::Error::new(
                    vb.span.join(),
                    "`polygon([[x, y], …], half_z)`: the half-thickness half_z follows the vertices",
                ));
            }
            args.parse::<Token![,]>()?;
            let half_z = bare_expr(&args)?;
            if !args.is_empty() {
                args.parse::<Token![,]>()?;
            }
            if half_z.is_empty() || !args.is_empty() {
                return Err(syn::Error::new(
                    paren.span.join(),
                    "`polygon([[x, y], …], half_z)` takes the vertices and one half-thickness",
                ));
            }
            spans.add(
                Place {
                    component: Some(vertices.len()),
                    ..place.clone()
                },
                half_z.clone(),
            );
            let group: proc_macro2::Group = fork.parse()?;
            whole.extend([TokenTree::Group(group)]);
            spans.add(place.clone(), whole);
            Ok(RawShape::Polygon {
                vertices,
                half_z: half_z.to_string(),
            })
        }
        other => Err(syn::Error::new(
            kind.span(),
            format!(
                "unknown block shape `{other}`: use `cuboid(hx, hy, hz)` with half-sizes or `polygon([[x, y], …], half_z)` (2D, counter-clockwise)"
            ),
        )),
    }
}

/// `blocks: { name: { shape: …, at: [...], rho: expr }, … }`.
fn blocks(input: ParseStream, spans: &mut SpanTable) -> syn::Result<Vec<RawBlock>> {
    let content;
    let br = braced!(content in input);
    let mut out = Vec::new();
    while !content.is_empty() {
        let bi = out.len();
        let bname: Ident = content.parse()?;
        content.parse::<Token![:]>()?;
        let fields;
        braced!(fields in content);
        let at = |field: FieldName| Place {
            block: Some((bi, bname.to_string())),
            ..Place::top(field)
        };
        spans.add(at(FieldName::Blocks), bname.to_token_stream());
        let mut b = RawBlock {
            name: bname.to_string(),
            ..RawBlock::default()
        };
        let mut seen = Vec::new();
        while !fields.is_empty() {
            let key: Ident = fields.parse()?;
            let k = once(&mut seen, &key)?;
            fields.parse::<Token![:]>()?;
            match k.as_str() {
                "shape" => b.shape = shape(&fields, &at(FieldName::Shape), spans)?,
                "at" => {
                    let (comps, whole) = expr_list(&fields, true)?;
                    spans.add_list(at(FieldName::At), whole, &comps);
                    b.at = Some(comps.into_iter().map(|(s, _)| s).collect());
                }
                "rho" => {
                    let value = bare_expr(&fields)?;
                    if value.is_empty() {
                        return Err(syn::Error::new(
                            key.span(),
                            "`rho` needs an expression (in the parameters and the material's rho)",
                        ));
                    }
                    spans.add(at(FieldName::Rho), value.clone());
                    b.rho = Some(value.to_string());
                }
                _ => {
                    return Err(syn::Error::new(
                        key.span(),
                        format!("unknown block field `{k}`: expected shape, at or rho"),
                    ));
                }
            }
            if !fields.is_empty() {
                fields.parse::<Token![,]>()?;
            }
        }
        if !seen.iter().any(|f| f == "shape") {
            return Err(syn::Error::new(
                bname.span(),
                format!(
                    "block `{bname}` is missing field `shape`: `cuboid(hx, hy, hz)` or `polygon([[x, y], …], half_z)`"
                ),
            ));
        }
        out.push(b);
        if !content.is_empty() {
            content.parse::<Token![,]>()?;
        }
    }
    if out.is_empty() {
        return Err(syn::Error::new(
            br.span.join(),
            "declare at least one block: `name: { shape: cuboid(hx, hy, hz), at: [x, y] }`",
        ));
    }
    Ok(out)
}

/// `lattice: [[x, y], [x, y]]`: vector i is component i of the field.
fn lattice(input: ParseStream, spans: &mut SpanTable) -> syn::Result<Vec<Vec<String>>> {
    let content;
    let br = bracketed!(content in input);
    let mut out = Vec::new();
    let mut whole = TokenStream::new();
    while !content.is_empty() {
        let fork = content.fork();
        let (comps, _) = expr_list(&content, true)?;
        let group: proc_macro2::Group = fork.parse()?;
        spans.add(
            Place {
                component: Some(out.len()),
                ..Place::top(FieldName::Lattice)
            },
            group.to_token_stream(),
        );
        whole.extend(group.to_token_stream());
        out.push(comps.into_iter().map(|(s, _)| s).collect());
        if !content.is_empty() {
            let comma: Token![,] = content.parse()?;
            comma.to_tokens(&mut whole);
        }
    }
    if whole.is_empty() {
        whole = quote::quote_spanned!(br.span.join()=> []);
    }
    spans.add(Place::top(FieldName::Lattice), whole);
    Ok(out)
}

/// `contacts: { name: { r | from, to, cell | d, at, n, t, half, stiffness }, … }`.
fn contacts(input: ParseStream, spans: &mut SpanTable) -> syn::Result<Vec<RawContact>> {
    let content;
    braced!(content in input);
    let mut out = Vec::new();
    while !content.is_empty() {
        let ci = out.len();
        let cname: Ident = content.parse()?;
        content.parse::<Token![:]>()?;
        let fields;
        braced!(fields in content);
        let mut c = RawContact {
            name: cname.to_string(),
            ..RawContact::default()
        };
        let at = |field: FieldName| Place {
            block: None,
            contact: Some((ci, cname.to_string())),
            field,
            component: None,
        };
        spans.add(at(FieldName::ContactName), cname.to_token_stream());
        let mut fseen: Vec<String> = Vec::new();
        while !fields.is_empty() {
            let fkey: Ident = fields.parse()?;
            let fk = once(&mut fseen, &fkey)?;
            fields.parse::<Token![:]>()?;
            let block_name = |field: FieldName, spans: &mut SpanTable| -> syn::Result<String> {
                let name: Ident = fields.parse()?;
                spans.add(at(field), name.to_token_stream());
                Ok(name.to_string())
            };
            match fk.as_str() {
                "from" => c.from = Some(block_name(FieldName::From, spans)?),
                "to" => c.to = Some(block_name(FieldName::To, spans)?),
                "cell" => {
                    let (comps, whole) = integer_list(&fields)?;
                    spans.add_list(at(FieldName::Cell), whole, &comps);
                    c.cell = Some(comps.into_iter().map(|(s, _)| s).collect());
                }
                "r" | "n" | "t" | "half" | "d" | "at" | "stiffness" => {
                    let field = match fk.as_str() {
                        "r" => FieldName::R,
                        "n" => FieldName::N,
                        "t" => FieldName::T,
                        "half" => FieldName::Half,
                        "d" => FieldName::D,
                        "at" => FieldName::At,
                        _ => FieldName::Stiffness,
                    };
                    let (comps, whole) = expr_list(&fields, true)?;
                    spans.add_list(at(field.clone()), whole, &comps);
                    let v: Vec<String> = comps.into_iter().map(|(s, _)| s).collect();
                    match field {
                        FieldName::R => c.r = v,
                        FieldName::N => c.n = v,
                        FieldName::T => c.t = v,
                        FieldName::Half => c.half = v,
                        FieldName::D => c.d = Some(v),
                        FieldName::At => c.at = Some(v),
                        _ => c.stiffness = Some(v),
                    }
                }
                _ => {
                    return Err(syn::Error::new(
                        fkey.span(),
                        format!(
                            "unknown contact field `{fk}`: expected r, from, to, cell, d, at, n, t, half or stiffness"
                        ),
                    ));
                }
            }
            if !fields.is_empty() {
                fields.parse::<Token![,]>()?;
            }
        }
        let has = |f: &str| fseen.iter().any(|s| s == f);
        if !has("r") && !has("from") && !has("to") {
            return Err(syn::Error::new(
                cname.span(),
                format!(
                    "contact `{cname}` is missing field `r` (one block per cell) or `from` and `to` (with `blocks`)"
                ),
            ));
        }
        for need in ["n", "t", "half"] {
            if !has(need) {
                return Err(syn::Error::new(
                    cname.span(),
                    format!("contact `{cname}` is missing field `{need}`"),
                ));
            }
        }
        out.push(c);
        if !content.is_empty() {
            content.parse::<Token![,]>()?;
        }
    }
    Ok(out)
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
            let key_s = once(&mut seen, &key)?;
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
                        let value = bare_expr(&content)?;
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
                                "unknown block shape `{shape}`: use `cuboid(hx, hy, hz)` with half-sizes (a polygon is declared in `blocks`)"
                            ),
                        ));
                    }
                    // The whole field is `cuboid(…)`, as a block's shape.
                    let fork = body.fork();
                    let (comps, _) = expr_list(&body, false)?;
                    let group: proc_macro2::Group = fork.parse()?;
                    let mut whole = shape.to_token_stream();
                    whole.extend([TokenTree::Group(group)]);
                    spans.add_list(Place::top(FieldName::Block), whole, &comps);
                    raw.block = comps.into_iter().map(|(s, _)| s).collect();
                }
                "blocks" => {
                    spans.add(Place::top(FieldName::Blocks), key.to_token_stream());
                    raw.blocks = blocks(&body, &mut spans)?;
                }
                "lattice" => raw.lattice = Some(lattice(&body, &mut spans)?),
                "contacts" => {
                    spans.add(Place::top(FieldName::Contacts), key.to_token_stream());
                    raw.contacts = contacts(&body, &mut spans)?;
                }
                other => {
                    return Err(syn::Error::new(
                        key.span(),
                        format!(
                            "unknown field `{other}`: expected name, dim, open, params, block, blocks, lattice, contacts or orders"
                        ),
                    ));
                }
            }
            if !body.is_empty() {
                body.parse::<Token![,]>()?;
            }
        }
        for need in ["dim", "params", "contacts"] {
            if !seen.iter().any(|s| s == need) {
                return Err(syn::Error::new(
                    ident.span(),
                    format!("packing `{ident}` is missing field `{need}`"),
                ));
            }
        }
        if !seen.iter().any(|s| s == "block" || s == "blocks") {
            return Err(syn::Error::new(
                ident.span(),
                format!(
                    "packing `{ident}` is missing field `block` (one block per cell) or `blocks` (several)"
                ),
            ));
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
