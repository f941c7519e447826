//! Emit stage: a validated description → its IR (`continuumnize_spec::ir`) → a type
//! implementing the runtime's `Packing` and `Specialised` traits with straight-line code
//! (structural zeros removed). This module prints the IR; it derives no formula of its own.
//! Every path in the output starts with the runtime's path (`#[packing(crate = …)]`).

use continuumnize_spec::algebra::{Atom, rational_to_f64};
use continuumnize_spec::expand::Mat3;
use continuumnize_spec::ir::{
    BlockKind, Entry, Ir, MATRIX_TERMS, Model, TaylorSum, Truncation, Weight, taylor_coefficients,
};
use continuumnize_spec::{Description, Dim, Poly, RawBlock, RawContact, RawDescription, RawShape};
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

/// Lowers an exact polynomial to f64 code over local bindings named after the symbols.
pub fn poly_code(p: &Poly) -> TokenStream {
    if p.is_zero() {
        return quote!(0.0f64);
    }
    let terms: Vec<TokenStream> = p
        .terms()
        .map(|(m, c)| {
            let mut num: Vec<TokenStream> = Vec::new();
            let mut den: Vec<TokenStream> = Vec::new();
            let cv = rational_to_f64(c);
            for (a, e) in m {
                let base = match a {
                    Atom::Sym(s) => {
                        let id = format_ident!("{}", s);
                        quote!(#id)
                    }
                    Atom::Sqrt(q) => {
                        let inner = poly_code(q);
                        quote!((#inner).sqrt())
                    }
                    Atom::Inv(q) => {
                        let inner = poly_code(q);
                        quote!((1.0f64 / (#inner)))
                    }
                };
                let pw = e.abs();
                let f = if pw == 1 {
                    base
                } else {
                    quote!(#base.powi(#pw))
                };
                if *e > 0 { num.push(f) } else { den.push(f) }
            }
            let mut t = quote!(#cv);
            for f in num {
                t = quote!(#t * #f);
            }
            for f in den {
                t = quote!(#t / #f);
            }
            t
        })
        .collect();
    quote!((#(#terms)+*))
}

fn exprs(v: &[String]) -> TokenStream {
    quote!(::std::vec![#(::std::string::String::from(#v)),*])
}

fn opt<T>(v: &Option<T>, f: impl Fn(&T) -> TokenStream) -> TokenStream {
    match v {
        None => quote!(::std::option::Option::None),
        Some(x) => {
            let x = f(x);
            quote!(::std::option::Option::Some(#x))
        }
    }
}

fn string(s: &String) -> TokenStream {
    quote!(::std::string::String::from(#s))
}

fn vec_of_exprs(v: &[Vec<String>]) -> TokenStream {
    let items: Vec<TokenStream> = v.iter().map(|x| exprs(x)).collect();
    quote!(::std::vec![#(#items),*])
}

/// Code that rebuilds the raw description at run time (for names and the interpreter): every
/// field, as written.
pub fn raw_code(raw: &RawDescription, krate: &syn::Path) -> TokenStream {
    let RawDescription {
        name,
        dim,
        open,
        params,
        block,
        blocks,
        lattice,
        contacts,
        orders,
    } = raw;
    let pnames: Vec<&String> = params.iter().map(|(n, _)| n).collect();
    let pvals: Vec<&String> = params.iter().map(|(_, v)| v).collect();
    let block = exprs(block);
    let blocks: Vec<TokenStream> = blocks
        .iter()
        .map(|b| {
            let RawBlock {
                name,
                shape,
                at,
                rho,
            } = b;
            let shape = match shape {
                RawShape::Cuboid(h) => {
                    let h = exprs(h);
                    quote!(#krate::spec::RawShape::Cuboid(#h))
                }
                RawShape::Polygon { vertices, half_z } => {
                    let v = vec_of_exprs(vertices);
                    quote!(#krate::spec::RawShape::Polygon { vertices: #v, half_z: ::std::string::String::from(#half_z) })
                }
            };
            let at = opt(at, |v| exprs(v));
            let rho = opt(rho, string);
            quote!(#krate::spec::RawBlock { name: ::std::string::String::from(#name), shape: #shape, at: #at, rho: #rho })
        })
        .collect();
    let lattice = opt(lattice, |l| vec_of_exprs(l));
    let contacts: Vec<TokenStream> = contacts
        .iter()
        .map(|c| {
            let RawContact {
                name,
                r,
                from,
                to,
                cell,
                d,
                at,
                stiffness,
                n,
                t,
                half,
            } = c;
            let (r, n, t, half) = (exprs(r), exprs(n), exprs(t), exprs(half));
            let (from, to) = (opt(from, string), opt(to, string));
            let (cell, d, at, stiffness) = (
                opt(cell, |v| exprs(v)),
                opt(d, |v| exprs(v)),
                opt(at, |v| exprs(v)),
                opt(stiffness, |v| exprs(v)),
            );
            quote!(#krate::spec::RawContact {
                name: ::std::string::String::from(#name), r: #r, from: #from, to: #to, cell: #cell,
                d: #d, at: #at, stiffness: #stiffness, n: #n, t: #t, half: #half,
            })
        })
        .collect();
    let orders = opt(orders, |o| quote!(::std::vec![#(#o),*]));
    quote! {
        #krate::spec::RawDescription {
            name: ::std::string::String::from(#name),
            dim: #dim,
            open: #open,
            params: ::std::vec![#((::std::string::String::from(#pnames), ::std::string::String::from(#pvals))),*],
            block: #block,
            blocks: ::std::vec![#(#blocks),*],
            lattice: #lattice,
            contacts: ::std::vec![#(#contacts),*],
            orders: #orders,
        }
    }
}

/// `let a1: f64 = __v[0];` … for every parameter, in declaration order (`__v`: the values).
pub fn param_bindings(params: &[continuumnize_spec::Param]) -> Vec<TokenStream> {
    params
        .iter()
        .enumerate()
        .map(|(i, q)| {
            let id = format_ident!("{}", q.name);
            quote!(let #id: f64 = __v[#i];)
        })
        .collect()
}

/// The runtime's `Dim` of a dimension.
pub fn dim_code(dim: Dim, krate: &syn::Path) -> TokenStream {
    match dim {
        Dim::Two => quote!(#krate::Dim::Two),
        Dim::Three => quote!(#krate::Dim::Three),
    }
}

fn mat_code(m: &Mat3, krate: &syn::Path) -> TokenStream {
    let e: Vec<TokenStream> = (0..3)
        .flat_map(|i| (0..3).map(move |j| (i, j)))
        .map(|(i, j)| poly_code(&m[i][j]))
        .collect();
    quote!(#krate::nalgebra::Matrix3::new(#(#e),*))
}

fn vec_code(v: &[Poly; 3], krate: &syn::Path) -> TokenStream {
    let e: Vec<TokenStream> = v.iter().map(poly_code).collect();
    quote!(#krate::nalgebra::Vector3::new(#(#e),*))
}

fn horner(coeffs: &[f64], z: &TokenStream) -> TokenStream {
    match coeffs.split_last() {
        None => quote!(0.0f64),
        Some((last, rest)) => {
            let mut acc = quote!(#last);
            for c in rest.iter().rev() {
                acc = quote!((#c + #z * #acc));
            }
            acc
        }
    }
}

/// The phases of one truncation at `x` as code: exact ones by the runtime, Taylor ones as
/// Horner polynomials in z = x² whose coefficients are the IR's exact ones rounded once:
/// 1 − C_N = z Σ_j a_j z^j, S_N = x Σ_j b_j z^j.
fn phases_code(t: Truncation, krate: &syn::Path) -> TokenStream {
    let phases = quote!(#krate::characteristic::Phases);
    match t {
        Truncation::Exact => quote!(#phases::exact(x)),
        Truncation::Degree(n) => {
            let (mut a, mut b) = (Vec::new(), Vec::new());
            for (term, c) in taylor_coefficients(n) {
                match term.sum {
                    TaylorSum::OneMinusCos => a.push(rational_to_f64(&c)),
                    TaylorSum::Sin => b.push(rational_to_f64(&c)),
                }
            }
            let z = quote!(z);
            let omc = horner(&a, &z);
            let s = horner(&b, &z);
            let omc_lower = horner(&a[..a.len().saturating_sub(1)], &z);
            quote! {{
                let z = x * x;
                #phases::from_taylor_sums(#n, z * #omc, x * #s, z * #omc_lower)
            }}
        }
    }
}

fn model_code(m: Model, krate: &syn::Path) -> TokenStream {
    match m {
        Model::Isc => quote!(#krate::Model::Isc),
        Model::Oc => quote!(#krate::Model::Oc),
        Model::Order(n) => {
            let n = n.get();
            quote!(#krate::Model::order_const(#n))
        }
    }
}

/// A match pattern for one model (the order's field is private: matched by a guard).
fn model_pattern(m: Model, krate: &syn::Path) -> TokenStream {
    match m {
        Model::Order(n) => {
            let n = n.get();
            quote!(#krate::Model::Order(__order) if __order.get() == #n)
        }
        _ => model_code(m, krate),
    }
}

fn factor_fn_name(m: Model) -> syn::Ident {
    match m {
        Model::Isc => format_ident!("__factors_isc"),
        Model::Oc => format_ident!("__factors_oc"),
        Model::Order(n) => format_ident!("__factors_order_{}", n.get()),
    }
}

/// The factor function of one model: its phases specialised per truncation, combined by the
/// runtime's interpreter of the IR's weight rules (inlined, so the rules fold away).
fn factor_fn(m: Model, krate: &syn::Path) -> TokenStream {
    let name = factor_fn_name(m);
    let model = model_code(m, krate);
    let mut truncations: Vec<Truncation> = Vec::new();
    for w in Weight::ALL {
        let t = m.truncation(w);
        if !truncations.contains(&t) {
            truncations.push(t);
        }
    }
    let arms: Vec<TokenStream> = truncations
        .iter()
        .map(|&t| {
            let pattern = match t {
                Truncation::Exact => quote!(#krate::spec::ir::Truncation::Exact),
                Truncation::Degree(n) => quote!(#krate::spec::ir::Truncation::Degree(#n)),
            };
            let code = phases_code(t, krate);
            quote!(#pattern => #code)
        })
        .collect();
    quote! {
        #[inline(always)]
        fn #name(x: f64) -> #krate::characteristic::Factors {
            #krate::characteristic::Factors::of(#model, |t| match t {
                #(#arms,)*
                _ => ::std::unreachable!("a truncation {} does not use", #model),
            })
        }
    }
}

fn weight_field(w: Weight, derivative: bool) -> syn::Ident {
    let name = match w {
        Weight::Uu => "uu",
        Weight::Ut => "ut",
        Weight::Bar => "bar",
        Weight::Bbar => "bbar",
    };
    if derivative {
        format_ident!("d_{}", name)
    } else {
        format_ident!("{}", name)
    }
}

fn block_field(b: BlockKind) -> syn::Ident {
    format_ident!(
        "{}",
        match b {
            BlockKind::K => "k",
            BlockKind::KHat => "k_hat",
            BlockKind::KBar => "k_bar",
            BlockKind::KBbar => "k_bbar",
        }
    )
}

/// The sum of an entry's terms: per contact `±w·block[(a, b)] + …`, times r_k for a gradient.
fn entry_code(e: &Entry, deriv: Option<usize>) -> TokenStream {
    let mut groups: Vec<(usize, Vec<TokenStream>)> = Vec::new();
    for t in &e.terms {
        let term = &MATRIX_TERMS[t.term];
        let cg = format_ident!("c{}", t.contact);
        let fg = format_ident!("f{}", t.contact);
        let wf = weight_field(term.weight, deriv.is_some());
        let bf = block_field(term.block);
        let (a, b) = t.at;
        let code = if term.sign < 0.0 {
            quote!(-#fg.#wf * #cg.#bf[(#a, #b)])
        } else {
            quote!(#fg.#wf * #cg.#bf[(#a, #b)])
        };
        match groups.last_mut() {
            Some((g, v)) if *g == t.contact => v.push(code),
            _ => groups.push((t.contact, vec![code])),
        }
    }
    let terms: Vec<TokenStream> = groups
        .into_iter()
        .map(|(g, t)| {
            let cg = format_ident!("c{}", g);
            let sum = quote!(#(#t)+*);
            match deriv {
                Some(k) => quote!(#cg.r[#k] * (#sum)),
                None => sum,
            }
        })
        .collect();
    quote!(#(#terms)+*)
}

/// Straight-line accumulation of R(ξ) and ∂R/∂ξ over the kept DOFs: the IR's structurally
/// non-zero entries only.
fn accumulate_fn(ir: &Ir, krate: &syn::Path) -> TokenStream {
    let n = ir.dofs.len();
    let mut prelude = Vec::new();
    for (g, c) in ir.contacts.iter().enumerate() {
        let cg = format_ident!("c{}", g);
        let xg = format_ident!("x{}", g);
        let fg = format_ident!("f{}", g);
        let parts: Vec<TokenStream> = (0..3)
            .filter(|&k| !c.r[k].is_zero())
            .map(|k| quote!(xi[#k] * #cg.r[#k]))
            .collect();
        let x = if parts.is_empty() {
            quote!(0.0f64)
        } else {
            quote!(#(#parts)+*)
        };
        prelude.push(quote! {
            let #cg = &d.contacts[#g];
            let #xg: f64 = #x;
            let #fg = f(#xg);
        });
    }
    let fill = |entries: &[Entry], deriv: Option<usize>, target: TokenStream| -> TokenStream {
        let stmts = entries.iter().map(|e| {
            let (i, j) = (e.row, e.col);
            let v = entry_code(e, deriv);
            if i == j {
                quote!(#target[(#i, #j)] = #v;)
            } else {
                quote!({ let v = #v; #target[(#i, #j)] = v; #target[(#j, #i)] = v; })
            }
        });
        quote!(#(#stmts)*)
    };
    let main = fill(&ir.matrix, None, quote!(r));
    let g0 = fill(&ir.gradient[0], Some(0), quote!(grad[0]));
    let g1 = fill(&ir.gradient[1], Some(1), quote!(grad[1]));
    let g2 = fill(&ir.gradient[2], Some(2), quote!(grad[2]));
    quote! {
        #[inline(always)]
        fn __accumulate<F: Fn(f64) -> #krate::characteristic::Factors>(
            d: &#krate::Discrete,
            xi: &#krate::nalgebra::Vector3<f64>,
            want_grad: bool,
            f: F,
            out: &mut #krate::Assembly<#n>,
        ) {
            #(#prelude)*
            // Written in place (the caller's buffer): no copy of the matrices on return.
            let r = &mut out.r;
            r.fill(0.0);
            #main
            let grad = &mut out.grad;
            for g in grad.iter_mut() {
                g.fill(0.0);
            }
            if want_grad {
                #g0
                #g1
                #g2
            }
        }
    }
}

/// The rustdoc lines listing the non-zero tensor components as formulas.
fn tensor_docs(p: &Description, ir: &Ir) -> Vec<String> {
    let mut lines = vec![
        String::new(),
        "# Continuum tensors (Eq. 7, corrected)".to_string(),
        String::new(),
        format!(
            "Non-zero components, in the parameters ({}) and the spring stiffnesses k, h (N/m³); c, q, d in N/m², v in N:",
            p.params
                .iter()
                .map(|p| p.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ),
        String::new(),
    ];
    for c in &ir.tensors {
        lines.push(format!("- `{}` = `{}`", c.label(), c.formula));
    }
    lines.push(String::new());
    lines.push(format!(
        "Specialised characteristic matrices: OC, ISC and Taylor orders {:?}.",
        p.orders
    ));
    lines
}

/// The whole expansion for a validated description.
pub fn expand(input: &crate::parse::Input, p: &Description) -> TokenStream {
    let krate = &input.options.krate;
    let ir = Ir::of(p);
    let attrs = &input.attrs;
    let vis = &input.vis;
    let ident = &input.ident;
    let raw = raw_code(&input.raw, krate);
    let docs = tensor_docs(p, &ir);
    let n = ir.dofs.len();
    let dim = dim_code(ir.dim, krate);
    let bindings = param_bindings(&p.params);
    let block = &ir.blocks[0];
    let volume = poly_code(&block.volume);
    let inertia = vec_code(&block.inertia_per_density, krate);
    let contacts: Vec<TokenStream> = ir
        .contacts
        .iter()
        .map(|c| {
            let name = &c.name;
            let r = vec_code(&c.r, krate);
            let b = &c.blocks;
            let (k, kh, kb, kbb) = (
                mat_code(&b.k, krate),
                mat_code(&b.k_hat, krate),
                mat_code(&b.k_bar, krate),
                mat_code(&b.k_bbar, krate),
            );
            let frame: Vec<TokenStream> = c.frame.iter().map(|d| vec_code(d, krate)).collect();
            let springs: Vec<TokenStream> = c.springs.iter().map(poly_code).collect();
            quote! {
                #krate::ContactBlocks {
                    name: ::std::string::String::from(#name), r: #r, k: #k, k_hat: #kh, k_bar: #kb, k_bbar: #kbb,
                    frame: [#(#frame),*], springs: [#(#springs),*],
                }
            }
        })
        .collect();
    let tensor_values: Vec<TokenStream> = ir
        .tensors
        .iter()
        .map(|c| {
            let t = match c.tensor {
                continuumnize_spec::Tensor::C => quote!(C),
                continuumnize_spec::Tensor::Q => quote!(Q),
                continuumnize_spec::Tensor::D => quote!(D),
                continuumnize_spec::Tensor::V => quote!(V),
            };
            let idx = &c.indices;
            let v = poly_code(&c.formula);
            quote!(#krate::TensorValue { tensor: #krate::Tensor::#t, indices: ::std::vec![#(#idx),*], value: #v })
        })
        .collect();
    let accumulate = accumulate_fn(&ir, krate);
    let orders = &p.orders;
    let factor_fns: Vec<TokenStream> = ir.models.iter().map(|&m| factor_fn(m, krate)).collect();
    let model_arms: Vec<TokenStream> = ir
        .models
        .iter()
        .map(|&m| {
            let f = factor_fn_name(m);
            let pattern = model_pattern(m, krate);
            quote!(#pattern => Self::__accumulate(d, xi, grad, Self::#f, out))
        })
        .collect();
    let (assemble_mine, assemble_other) = match ir.dim {
        Dim::Two => (format_ident!("assemble2"), format_ident!("assemble3")),
        Dim::Three => (format_ident!("assemble3"), format_ident!("assemble2")),
    };
    let other_n = if n == 3 { 6usize } else { 3usize };
    let closed_forms = input.options.closed_forms.as_ref().map(|e| {
        quote! {
            fn closed_forms(&self) -> ::std::option::Option<&dyn #krate::closed_forms::ClosedForms> {
                ::std::option::Option::Some(&#e)
            }
        }
    });
    quote! {
        #(#attrs)*
        #(#[doc = #docs])*
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
        #vis struct #ident;

        impl #ident {
            /// The description as declared (validated at compile time; rebuilt once at run time).
            pub fn raw() -> #krate::spec::RawDescription {
                #raw
            }

            fn __description() -> &'static #krate::spec::Description {
                static DESC: ::std::sync::OnceLock<#krate::spec::Description> = ::std::sync::OnceLock::new();
                DESC.get_or_init(|| {
                    #krate::spec::validate(&Self::raw()).expect("validated by packing! at compile time")
                })
            }

            #(#factor_fns)*

            #accumulate
        }

        impl #krate::Packing for #ident {
            fn description(&self) -> &#krate::spec::Description {
                Self::__description()
            }

            #[allow(unused_variables, clippy::all)]
            fn discrete(&self, __params: &#krate::Params, __material: &#krate::Material) -> #krate::Discrete {
                let __v = __params.values();
                #(#bindings)*
                let k = __material.k;
                let h = __material.h;
                let __volume: f64 = #volume;
                let __mass = __material.rho * __volume;
                #krate::Discrete {
                    dim: #dim,
                    volume: __volume,
                    mass: __mass,
                    inertia: __material.rho * #inertia,
                    contacts: ::std::vec![#(#contacts),*],
                }
            }

            #[allow(unused_variables, clippy::all)]
            fn tensor_values(&self, __params: &#krate::Params, __material: &#krate::Material) -> ::std::vec::Vec<#krate::TensorValue> {
                let __v = __params.values();
                #(#bindings)*
                let k = __material.k;
                let h = __material.h;
                ::std::vec![#(#tensor_values),*]
            }

            fn specialised(&self) -> ::std::option::Option<&dyn #krate::Specialised> {
                ::std::option::Option::Some(self)
            }

            #closed_forms
        }

        impl #krate::Specialised for #ident {
            fn orders(&self) -> &'static [u32] {
                &[#(#orders),*]
            }

            #[allow(clippy::all)]
            fn #assemble_mine(
                &self,
                d: &#krate::Discrete,
                model: #krate::Model,
                xi: &#krate::nalgebra::Vector3<f64>,
                grad: bool,
                out: &mut #krate::Assembly<#n>,
            ) -> bool {
                // One monomorphised accumulation per model: each factor function inlines.
                match model {
                    #(#model_arms,)*
                    _ => return false,
                }
                true
            }

            fn #assemble_other(
                &self,
                _d: &#krate::Discrete,
                _model: #krate::Model,
                _xi: &#krate::nalgebra::Vector3<f64>,
                _grad: bool,
                _out: &mut #krate::Assembly<#other_n>,
            ) -> bool {
                false
            }
        }
    }
}
