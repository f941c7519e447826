//! Emit stage: a validated packing → a type implementing the runtime's `Packing` and
//! `Specialised` traits with straight-line code (structural zeros removed).

use continuumnize_spec::algebra::{Atom, rational_to_f64};
use continuumnize_spec::expand::{self, ContactBlocks, Mat3};
use continuumnize_spec::{Dim, Packing, Poly, RawPacking};
use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::One;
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

/// Code that rebuilds the raw description at run time (for names and the interpreter).
fn raw_code(raw: &RawPacking) -> TokenStream {
    let name = &raw.name;
    let dim = raw.dim;
    let open = raw.open;
    let pnames: Vec<&String> = raw.params.iter().map(|(n, _)| n).collect();
    let pvals: Vec<&String> = raw.params.iter().map(|(_, v)| v).collect();
    let block = exprs(&raw.block);
    let contacts: Vec<TokenStream> = raw
        .contacts
        .iter()
        .map(|c| {
            let (n, r, nn, t, h) = (&c.name, exprs(&c.r), exprs(&c.n), exprs(&c.t), exprs(&c.half));
            quote!(::continuumnize::spec::RawContact { name: ::std::string::String::from(#n), r: #r, n: #nn, t: #t, half: #h })
        })
        .collect();
    let orders = match &raw.orders {
        None => quote!(::std::option::Option::None),
        Some(o) => quote!(::std::option::Option::Some(::std::vec![#(#o),*])),
    };
    quote! {
        ::continuumnize::spec::RawPacking {
            name: ::std::string::String::from(#name),
            dim: #dim,
            open: #open,
            params: ::std::vec![#((::std::string::String::from(#pnames), ::std::string::String::from(#pvals))),*],
            block: #block,
            contacts: ::std::vec![#(#contacts),*],
            orders: #orders,
        }
    }
}

fn mat_code(m: &Mat3) -> TokenStream {
    let e: Vec<TokenStream> = (0..3)
        .flat_map(|i| (0..3).map(move |j| (i, j)))
        .map(|(i, j)| poly_code(&m[i][j]))
        .collect();
    quote!(::continuumnize::nalgebra::Matrix3::new(#(#e),*))
}

fn vec_code(v: &[Poly; 3]) -> TokenStream {
    let e: Vec<TokenStream> = v.iter().map(poly_code).collect();
    quote!(::continuumnize::nalgebra::Vector3::new(#(#e),*))
}

/// Exact Taylor coefficients in z = x² of the order-N factors (x = ξ·r, y = 2x):
/// 1 − C_N(2x) = z Σ_j a_j z^j with a_j = (−1)^j 4^{j+1}/(2j+2)!, and
/// S_N(2x) = x Σ_j b_j z^j with b_j = (−1)^j 2^{2j+1}/(2j+1)!, degrees ≤ N; exact rationals
/// rounded once to f64.
fn taylor_coefficients(n: u32) -> (Vec<f64>, Vec<f64>) {
    let (mut a, mut b) = (Vec::new(), Vec::new());
    let mut term = BigRational::one(); // 2^m / m!
    for m in 1..=n {
        term *= BigRational::new(BigInt::from(2), BigInt::from(m));
        let sign = if (m / 2) % 2 == 0 { 1.0 } else { -1.0 };
        let v = rational_to_f64(&term);
        if m % 2 == 0 {
            // m = 2j+2: sign (−1)^j = (−1)^{m/2 − 1}
            a.push(-sign * v);
        } else {
            // m = 2j+1: sign (−1)^j = (−1)^{(m−1)/2}
            b.push(sign * v);
        }
    }
    (a, b)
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

/// The factor function of order N with its Horner coefficients baked in.
fn order_factor_fn(n: u32) -> TokenStream {
    let name = format_ident!("__factors_order_{}", n);
    let (a, b) = taylor_coefficients(n);
    let z = quote!(z);
    let omc = horner(&a, &z);
    let s = horner(&b, &z);
    let lower: Vec<f64> = a.iter().take(a.len().saturating_sub(1)).copied().collect();
    let omc_lower = horner(&lower, &z);
    quote! {
        #[inline(always)]
        fn #name(x: f64) -> ::continuumnize::characteristic::Factors {
            let z = x * x;
            let omc = z * #omc;
            let s = x * #s;
            let omc_lower = z * #omc_lower;
            ::continuumnize::characteristic::Factors {
                uu: 2.0 * omc, ut: 2.0 * s, bar: 2.0 * (2.0 - omc), bbar: 2.0 * omc,
                d_uu: 4.0 * s, d_ut: if #n == 0 { 0.0 } else { 4.0 * (1.0 - omc_lower) }, d_bar: -4.0 * s, d_bbar: 4.0 * s,
            }
        }
    }
}

/// Straight-line accumulation of R(ξ) and ∂R/∂ξ over the kept DOFs, only structural non-zeros.
fn accumulate_fn(p: &Packing, blocks: &[ContactBlocks]) -> TokenStream {
    let map: &[usize] = match p.dim {
        Dim::Two => &[0, 1, 5],
        Dim::Three => &[0, 1, 2, 3, 4, 5],
    };
    let n = map.len();
    let mut prelude = Vec::new();
    for (g, c) in p.contacts.iter().enumerate() {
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
    // Entry (i, j): list of (contact, weight field, matrix expression).
    let entry = |i: usize, j: usize, deriv: Option<usize>| -> TokenStream {
        let (gi, gj) = (map[i], map[j]);
        let mut terms = Vec::new();
        for (g, b) in blocks.iter().enumerate() {
            if let Some(k) = deriv
                && p.contacts[g].r[k].is_zero()
            {
                continue;
            }
            let cg = format_ident!("c{}", g);
            let fg = format_ident!("f{}", g);
            let w = |name: &str| {
                let field = if deriv.is_some() {
                    format_ident!("d_{}", name)
                } else {
                    format_ident!("{}", name)
                };
                quote!(#fg.#field)
            };
            let mut t: Vec<TokenStream> = Vec::new();
            match (gi >= 3, gj >= 3) {
                (false, false) => {
                    if !b.k[gi][gj].is_zero() {
                        let wf = w("uu");
                        t.push(quote!(#wf * #cg.k[(#gi, #gj)]));
                    }
                }
                (false, true) => {
                    let jj = gj - 3;
                    if !b.k_hat[gi][jj].is_zero() {
                        let wf = w("ut");
                        t.push(quote!(-#wf * #cg.k_hat[(#gi, #jj)]));
                    }
                }
                (true, false) => {
                    let ii = gi - 3;
                    if !b.k_hat[gj][ii].is_zero() {
                        let wf = w("ut");
                        t.push(quote!(-#wf * #cg.k_hat[(#gj, #ii)]));
                    }
                }
                (true, true) => {
                    let (ii, jj) = (gi - 3, gj - 3);
                    if !b.k_bar[ii][jj].is_zero() {
                        let wf = w("bar");
                        t.push(quote!(#wf * #cg.k_bar[(#ii, #jj)]));
                    }
                    if !b.k_bbar[ii][jj].is_zero() {
                        let wf = w("bbar");
                        t.push(quote!(#wf * #cg.k_bbar[(#ii, #jj)]));
                    }
                }
            }
            if t.is_empty() {
                continue;
            }
            let sum = quote!(#(#t)+*);
            terms.push(match deriv {
                Some(k) => quote!(#cg.r[#k] * (#sum)),
                None => sum,
            });
        }
        if terms.is_empty() {
            TokenStream::new()
        } else {
            quote!(#(#terms)+*)
        }
    };
    let fill = |deriv: Option<usize>, target: TokenStream| -> TokenStream {
        let mut stmts = Vec::new();
        for i in 0..n {
            for j in i..n {
                let e = entry(i, j, deriv);
                if e.is_empty() {
                    continue;
                }
                if i == j {
                    stmts.push(quote!(#target[(#i, #j)] = #e;));
                } else {
                    stmts.push(
                        quote!({ let v = #e; #target[(#i, #j)] = v; #target[(#j, #i)] = v; }),
                    );
                }
            }
        }
        quote!(#(#stmts)*)
    };
    let main = fill(None, quote!(r));
    let g0 = fill(Some(0), quote!(grad[0]));
    let g1 = fill(Some(1), quote!(grad[1]));
    let g2 = fill(Some(2), quote!(grad[2]));
    quote! {
        #[inline(always)]
        fn __accumulate<F: Fn(f64) -> ::continuumnize::characteristic::Factors>(
            d: &::continuumnize::Discrete,
            xi: &::continuumnize::nalgebra::Vector3<f64>,
            want_grad: bool,
            f: F,
        ) -> ::continuumnize::Assembly<#n> {
            #(#prelude)*
            let mut r = ::continuumnize::nalgebra::SMatrix::<f64, #n, #n>::zeros();
            #main
            let mut grad = [::continuumnize::nalgebra::SMatrix::<f64, #n, #n>::zeros(); 3];
            if want_grad {
                #g0
                #g1
                #g2
            }
            ::continuumnize::Assembly { r, grad }
        }
    }
}

/// The rustdoc lines listing the non-zero tensor components as formulas.
fn tensor_docs(p: &Packing) -> Vec<String> {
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
    for c in expand::tensors(p) {
        lines.push(format!("- `{}` = `{}`", c.label(), c.formula));
    }
    lines.push(String::new());
    lines.push(format!(
        "Specialised characteristic matrices: OC, ISC and Taylor orders {:?}.",
        p.orders
    ));
    lines
}

/// The whole expansion for a validated packing.
pub fn expand(input: &crate::parse::Input, p: &Packing) -> TokenStream {
    let attrs = &input.attrs;
    let vis = &input.vis;
    let ident = &input.ident;
    let raw = raw_code(&input.raw);
    let docs = tensor_docs(p);
    let n = p.dim.dofs();
    let dim = match p.dim {
        Dim::Two => quote!(::continuumnize::Dim::Two),
        Dim::Three => quote!(::continuumnize::Dim::Three),
    };
    let bindings: Vec<TokenStream> = p
        .params
        .iter()
        .enumerate()
        .map(|(i, q)| {
            let id = format_ident!("{}", q.name);
            quote!(let #id: f64 = __v[#i];)
        })
        .collect();
    let blocks: Vec<ContactBlocks> = p.contacts.iter().map(expand::contact_blocks).collect();
    let volume = poly_code(&expand::volume(p));
    let inertia = vec_code(&expand::inertia_per_density(p));
    let contacts: Vec<TokenStream> = p
        .contacts
        .iter()
        .zip(&blocks)
        .map(|(c, b)| {
            let name = &c.name;
            let r = vec_code(&c.r);
            let (k, kh, kb, kbb) = (mat_code(&b.k), mat_code(&b.k_hat), mat_code(&b.k_bar), mat_code(&b.k_bbar));
            let (n, t, s) = (vec_code(&c.n), vec_code(&c.t), vec_code(&c.s));
            let area = Poly::int(4).mul(&c.half[0]).mul(&c.half[1]);
            let (wn, wt) = (poly_code(&area.mul(&Poly::sym("k"))), poly_code(&area.mul(&Poly::sym("h"))));
            quote! {
                ::continuumnize::ContactBlocks {
                    name: ::std::string::String::from(#name), r: #r, k: #k, k_hat: #kh, k_bar: #kb, k_bbar: #kbb,
                    frame: [#n, #t, #s], springs: [#wn, #wt, #wt],
                }
            }
        })
        .collect();
    let tensor_values: Vec<TokenStream> = expand::tensors(p)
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
            quote!(::continuumnize::TensorValue { tensor: ::continuumnize::Tensor::#t, indices: ::std::vec![#(#idx),*], value: #v })
        })
        .collect();
    let accumulate = accumulate_fn(p, &blocks);
    let orders = &p.orders;
    let order_fns: Vec<TokenStream> = orders.iter().map(|&o| order_factor_fn(o)).collect();
    let order_arms: Vec<TokenStream> = orders
        .iter()
        .map(|&o| {
            let f = format_ident!("__factors_order_{}", o);
            quote!(::continuumnize::Model::Order(#o) => Self::__accumulate(d, xi, grad, Self::#f))
        })
        .collect();
    let (assemble_mine, assemble_other) = match p.dim {
        Dim::Two => (format_ident!("assemble2"), format_ident!("assemble3")),
        Dim::Three => (format_ident!("assemble3"), format_ident!("assemble2")),
    };
    let other_n = if n == 3 { 6usize } else { 3usize };
    quote! {
        #(#attrs)*
        #(#[doc = #docs])*
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
        #vis struct #ident;

        impl #ident {
            /// The description as declared (validated at compile time; rebuilt once at run time).
            pub fn raw() -> ::continuumnize::spec::RawPacking {
                #raw
            }

            fn __description() -> &'static ::continuumnize::spec::Packing {
                static DESC: ::std::sync::OnceLock<::continuumnize::spec::Packing> = ::std::sync::OnceLock::new();
                DESC.get_or_init(|| {
                    ::continuumnize::spec::validate(&Self::raw()).expect("validated by packing! at compile time")
                })
            }

            #[inline(always)]
            fn __factors_isc(x: f64) -> ::continuumnize::characteristic::Factors {
                let (s, c) = x.sin_cos();
                let s2 = 2.0 * s * c;
                let c2 = c * c - s * s;
                ::continuumnize::characteristic::Factors {
                    uu: 4.0 * s * s, ut: 2.0 * s2, bar: 4.0 * c * c, bbar: 4.0 * s * s,
                    d_uu: 4.0 * s2, d_ut: 4.0 * c2, d_bar: -4.0 * s2, d_bbar: 4.0 * s2,
                }
            }

            #[inline(always)]
            fn __factors_oc(x: f64) -> ::continuumnize::characteristic::Factors {
                ::continuumnize::characteristic::Factors {
                    uu: 4.0 * x * x, ut: 4.0 * x, bar: 4.0, bbar: 4.0 * x * x,
                    d_uu: 8.0 * x, d_ut: 4.0, d_bar: 0.0, d_bbar: 8.0 * x,
                }
            }

            #(#order_fns)*

            #accumulate
        }

        impl ::continuumnize::Packing for #ident {
            fn description(&self) -> &::continuumnize::spec::Packing {
                Self::__description()
            }

            #[allow(unused_variables, clippy::all)]
            fn discrete(&self, __params: &::continuumnize::Params, __material: &::continuumnize::Material) -> ::continuumnize::Discrete {
                let __v = __params.values();
                #(#bindings)*
                let k = __material.k;
                let h = __material.h;
                let __volume: f64 = #volume;
                let __mass = __material.rho * __volume;
                ::continuumnize::Discrete {
                    dim: #dim,
                    volume: __volume,
                    mass: __mass,
                    inertia: __material.rho * #inertia,
                    contacts: ::std::vec![#(#contacts),*],
                }
            }

            #[allow(unused_variables, clippy::all)]
            fn tensor_values(&self, __params: &::continuumnize::Params, __material: &::continuumnize::Material) -> ::std::vec::Vec<::continuumnize::TensorValue> {
                let __v = __params.values();
                #(#bindings)*
                let k = __material.k;
                let h = __material.h;
                ::std::vec![#(#tensor_values),*]
            }

            fn specialised(&self) -> ::std::option::Option<&dyn ::continuumnize::Specialised> {
                ::std::option::Option::Some(self)
            }

            fn is_generated(&self) -> bool {
                true
            }
        }

        impl ::continuumnize::Specialised for #ident {
            fn orders(&self) -> &'static [u32] {
                &[#(#orders),*]
            }

            #[allow(clippy::all)]
            fn #assemble_mine(
                &self,
                d: &::continuumnize::Discrete,
                model: ::continuumnize::Model,
                xi: &::continuumnize::nalgebra::Vector3<f64>,
                grad: bool,
            ) -> ::std::option::Option<::continuumnize::Assembly<#n>> {
                // One monomorphised accumulation per model: each factor function inlines.
                ::std::option::Option::Some(match model {
                    ::continuumnize::Model::Isc => Self::__accumulate(d, xi, grad, Self::__factors_isc),
                    ::continuumnize::Model::Oc => Self::__accumulate(d, xi, grad, Self::__factors_oc),
                    #(#order_arms,)*
                    _ => return ::std::option::Option::None,
                })
            }

            fn #assemble_other(
                &self,
                _d: &::continuumnize::Discrete,
                _model: ::continuumnize::Model,
                _xi: &::continuumnize::nalgebra::Vector3<f64>,
                _grad: bool,
            ) -> ::std::option::Option<::continuumnize::Assembly<#other_n>> {
                ::std::option::Option::None
            }
        }
    }
}
