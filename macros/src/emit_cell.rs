//! Emit stage of a several-block packing: its validated description → the cell IR
//! (`continuumnize_spec::cell_ir`) → a unit type whose `packing()` carries straight-line code for
//! the cell at parameter values, the contacts' stiffness blocks and the per-ξ accumulation of
//! the Bloch matrix (`continuumnize_runtime::bond::CellCode`), structural zeros dropped. This
//! module prints the IR; it derives no formula of its own.

use crate::emit::{dim_code, param_bindings, poly_code, raw_code};
use continuumnize_spec::cell_ir::{BlockIr, CellIr, ContactIr, Source, centroid_symbols};
use continuumnize_spec::{CellDescription, Poly};
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

fn vector(v: &[Poly; 3], krate: &syn::Path) -> TokenStream {
    let e: Vec<TokenStream> = v.iter().map(poly_code).collect();
    quote!(#krate::nalgebra::Vector3::new(#(#e),*))
}

fn matrix(m: &[[Poly; 3]; 3], krate: &syn::Path) -> TokenStream {
    let e: Vec<TokenStream> = m.iter().flatten().map(poly_code).collect();
    quote!(#krate::nalgebra::Matrix3::new(#(#e),*))
}

/// The expression that reads one of a contact's numbers from `c: &CellContact`.
fn source(s: Source) -> TokenStream {
    match s {
        Source::P(k) => quote!(c.p[#k]),
        Source::LeverJ(k) => quote!((c.p[#k] - c.d[#k])),
        Source::K(r, q) => quote!(c.k[(#r, #q)]),
        Source::KBbar(r, q) => quote!(c.k_bbar[(#r, #q)]),
    }
}

/// `fn __cell`: the numeric cell, every number printed from its polynomial.
fn cell_fn(desc: &CellDescription, ir: &CellIr, krate: &syn::Path) -> TokenStream {
    let bindings = param_bindings(&desc.params);
    let mut polygons = Vec::new();
    let mut blocks = Vec::new();
    let mut half_z = Vec::new();
    for (b, (block, rho)) in ir.blocks.iter().zip(&ir.rho).enumerate() {
        let name = &desc.blocks[b].name;
        let rho = poly_code(rho);
        let (centroid, volume, inertia, hz) = match block {
            BlockIr::Cuboid {
                centre,
                half,
                volume,
                inertia_per_density,
            } => (
                vector(centre, krate),
                poly_code(volume),
                vector(inertia_per_density, krate),
                poly_code(&half[2]),
            ),
            BlockIr::Polygon { vertices, half_z } => {
                let [gx, gy] = centroid_symbols(b).map(|s| format_ident!("{}", s));
                let (area, polar) = (format_ident!("__area{}", b), format_ident!("__polar{}", b));
                let vs: Vec<TokenStream> = vertices
                    .iter()
                    .map(|v| {
                        let (x, y) = (poly_code(&v[0]), poly_code(&v[1]));
                        quote!([#x, #y])
                    })
                    .collect();
                polygons.push(quote! {
                    let (#area, [#gx, #gy], #polar) =
                        #krate::spec::cell::polygon_properties(&[#(#vs),*]);
                });
                let hz = poly_code(half_z);
                (
                    quote!(#krate::nalgebra::Vector3::new(#gx, #gy, 0.0f64)),
                    quote!(2.0f64 * (#hz) * #area),
                    quote!(#krate::nalgebra::Vector3::new(0.0f64, 0.0f64, 2.0f64 * (#hz) * #polar)),
                    hz,
                )
            }
        };
        half_z.push(hz);
        blocks.push(quote! {{
            let __rho: f64 = #rho;
            #krate::bond::CellBlock {
                name: ::std::string::String::from(#name),
                centroid: #centroid,
                mass: __rho * (#volume),
                inertia: #inertia * __rho,
            }
        }});
    }
    let lattice: Vec<TokenStream> = ir
        .lattice
        .iter()
        .map(|l| {
            let e: Vec<TokenStream> = l.iter().map(poly_code).collect();
            quote!([#(#e),*])
        })
        .collect();
    let thickness = half_z
        .first()
        .map_or(quote!(0.0f64), |h| quote!(2.0f64 * (#h)));
    let contacts: Vec<TokenStream> = ir
        .contacts
        .iter()
        .map(|c| {
            let (name, from, to) = (&c.name, c.from, c.to);
            let (d, p) = (vector(&c.d, krate), vector(&c.p, krate));
            let (k, kb) = (matrix(&c.k, krate), matrix(&c.k_bbar, krate));
            quote! {
                #krate::bond::CellContact {
                    name: ::std::string::String::from(#name), from: #from, to: #to,
                    d: #d, p: #p, k: #k, k_bbar: #kb,
                }
            }
        })
        .collect();
    let dim = dim_code(ir.dim, krate);
    let name = &desc.name;
    quote! {
        #[allow(unused_variables, clippy::all)]
        fn __cell(__params: &#krate::Params, __material: &#krate::Material) -> #krate::bond::Cell {
            let __v = __params.values();
            #(#bindings)*
            let k = __material.k;
            let h = __material.h;
            let rho = __material.rho;
            #(#polygons)*
            let __lattice: ::std::vec::Vec<[f64; 3]> = ::std::vec![#(#lattice),*];
            #krate::bond::Cell {
                name: ::std::string::String::from(#name),
                dim: #dim,
                volume: #krate::spec::cell::cell_volume(&__lattice, #thickness),
                lattice: __lattice
                    .iter()
                    .map(|l| #krate::nalgebra::Vector3::new(l[0], l[1], l[2]))
                    .collect(),
                blocks: ::std::vec![#(#blocks),*],
                contacts: ::std::vec![#(#contacts),*],
                code: ::std::option::Option::Some(Self::code()),
            }
        }
    }
}

/// `fn __applies`: the same shape of cell and every structural zero exactly zero.
fn applies_fn(ir: &CellIr, krate: &syn::Path) -> TokenStream {
    let dim = dim_code(ir.dim, krate);
    let (nb, nc) = (ir.blocks.len(), ir.contacts.len());
    let syms = ContactIr::symbols();
    let checks: Vec<TokenStream> = ir
        .contacts
        .iter()
        .enumerate()
        .map(|(g, c)| {
            let (from, to) = (c.from, c.to);
            let zeros: Vec<TokenStream> = syms
                .iter()
                .zip(&c.zero)
                .filter(|(_, z)| **z)
                .map(|((_, s), _)| {
                    let x = source(*s);
                    quote!(&& #x == 0.0)
                })
                .collect();
            quote!(&& { let c = &cell.contacts[#g]; c.from == #from && c.to == #to #(#zeros)* })
        })
        .collect();
    quote! {
        #[allow(clippy::all)]
        fn __applies(cell: &#krate::bond::Cell) -> bool {
            cell.dim == #dim && cell.blocks.len() == #nb && cell.contacts.len() == #nc #(#checks)*
        }
    }
}

fn block_code(m: &[Vec<Poly>], krate: &syn::Path) -> TokenStream {
    let n = m.len();
    let e: Vec<TokenStream> = m.iter().flatten().map(poly_code).collect();
    quote!(#krate::nalgebra::DMatrix::from_row_slice(#n, #n, &[#(#e),*]))
}

/// `fn __stiffness`: every contact's blocks from its own numbers.
fn stiffness_fn(ir: &CellIr, krate: &syn::Path) -> TokenStream {
    let syms = ContactIr::symbols();
    let trans: Vec<usize> = ir.dim.translations().collect();
    let nt = trans.len();
    let contacts: Vec<TokenStream> = ir
        .contacts
        .iter()
        .enumerate()
        .map(|(g, c)| {
            let reads: Vec<TokenStream> = syms
                .iter()
                .zip(&c.zero)
                .filter(|(_, z)| !**z)
                .map(|((name, s), _)| {
                    let id = format_ident!("{}", name);
                    let x = source(*s);
                    quote!(let #id: f64 = #x;)
                })
                .collect();
            let (from, to) = (c.from, c.to);
            let (ii, jj, rest, lever) = (
                block_code(&c.ii, krate),
                block_code(&c.jj, krate),
                block_code(&c.ij_rest, krate),
                block_code(&c.ij_lever, krate),
            );
            let tt: Vec<TokenStream> = trans
                .iter()
                .flat_map(|&a| trans.iter().map(move |&e| quote!(c.k[(#a, #e)])))
                .collect();
            quote! {{
                let c = &cell.contacts[#g];
                #(#reads)*
                #krate::bond::ContactStiffness {
                    from: #from, to: #to, d: c.d,
                    k_ii: #ii, k_jj: #jj, k_ij_rest: #rest, k_ij_lever: #lever,
                    k_tt: #krate::nalgebra::DMatrix::from_row_slice(#nt, #nt, &[#(#tt),*]),
                }
            }}
        })
        .collect();
    quote! {
        #[allow(unused_variables, clippy::all)]
        fn __stiffness(cell: &#krate::bond::Cell) -> ::std::vec::Vec<#krate::bond::ContactStiffness> {
            ::std::vec![#(#contacts),*]
        }
    }
}

/// `fn __add_phased`: the structurally non-zero entries of k^{ij} (and its transpose), each
/// at its constant place in the Bloch matrix.
fn add_phased_fn(ir: &CellIr, krate: &syn::Path) -> TokenStream {
    let n = ir.dofs.len();
    let mut stmts = Vec::new();
    for (g, c) in ir.contacts.iter().enumerate() {
        for (part, m, z) in [
            (quote!(k_ij_rest), &c.ij_rest, quote!(z)),
            (quote!(k_ij_lever), &c.ij_lever, quote!(zl)),
        ] {
            let mut adds = Vec::new();
            for (r, row) in m.iter().enumerate() {
                for (s, x) in row.iter().enumerate() {
                    if x.is_zero() {
                        continue;
                    }
                    let (i, j) = (c.from * n + r, c.to * n + s);
                    adds.push(quote! {
                        let v = m[(#r, #s)];
                        re[(#i, #j)] += v * zr;
                        im[(#i, #j)] += v * zi;
                        re[(#j, #i)] += v * zr;
                        im[(#j, #i)] -= v * zi;
                    });
                }
            }
            if !adds.is_empty() {
                stmts.push(quote! {{
                    let m = &cs[#g].#part;
                    let (zr, zi) = (#z[#g].re, #z[#g].im);
                    #(#adds)*
                }});
            }
        }
    }
    quote! {
        #[allow(unused_variables, clippy::all)]
        fn __add_phased(
            cs: &[#krate::bond::ContactStiffness],
            z: &[#krate::bond::hermitian::C64],
            zl: &[#krate::bond::hermitian::C64],
            re: &mut #krate::nalgebra::DMatrix<f64>,
            im: &mut #krate::nalgebra::DMatrix<f64>,
        ) {
            #(#stmts)*
        }
    }
}

/// The expansion of a several-block packing.
pub fn expand_cell(input: &crate::parse::Input, desc: &CellDescription) -> TokenStream {
    let krate = &input.options.krate;
    let attrs = &input.attrs;
    let vis = &input.vis;
    let ident = &input.ident;
    let raw = raw_code(&input.raw, krate);
    let ir = CellIr::of(desc);
    let name = &desc.name;
    let cell = cell_fn(desc, &ir, krate);
    let applies = applies_fn(&ir, krate);
    let stiffness = stiffness_fn(&ir, krate);
    let add_phased = add_phased_fn(&ir, krate);
    quote! {
        #(#attrs)*
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
        #vis struct #ident;

        impl #ident {
            /// The description as written.
            pub fn raw() -> #krate::spec::RawDescription {
                #raw
            }

            /// The packing (validated at compile time) with its compiled code.
            pub fn packing() -> #krate::CellPacking {
                #krate::CellPacking::from_raw(&Self::raw())
                    .expect("validated by packing!")
                    .with_code(Self::code())
            }

            /// The straight-line code compiled for this packing: the cell at parameter values,
            /// the contacts' stiffness blocks and the Bloch accumulation.
            pub fn code() -> #krate::bond::CellCode {
                #krate::bond::CellCode {
                    name: #name,
                    cell: Self::__cell,
                    applies: Self::__applies,
                    stiffness: Self::__stiffness,
                    add_phased: Self::__add_phased,
                }
            }

            #cell

            #applies

            #stiffness

            #add_phased
        }
    }
}
