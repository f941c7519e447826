//! `packing!`: declare a block packing in Rust source; at compile time it is validated (every
//! problem reported at once, at the offending tokens) and expanded into a type with
//! straight-line code for its stiffness blocks, continuum tensors and characteristic matrices.
//!
//! Stages: parse (tokens → the shared raw description) → validate (the shared rules of
//! `continuumnize-spec`) → lower to the spec's IR (exact, symbolic) → print it (`quote!`).

mod emit;
mod emit_cell;
mod parse;

use proc_macro::TokenStream;

/// Declares a packing type; see the crate documentation of `continuumnize` for the syntax.
///
/// One block per cell: `block: cuboid(hx, hy, hz)` and contacts `{ r, n, t, half }`. Several
/// blocks per cell (DERIVATION.md §8; the fields of a packing file's `[[blocks]]`, `lattice`
/// and `[[contact]]`):
///
/// ```ignore
/// continuumnize_macros::packing! {
///     pub Stack2 {
///         dim: 2,
///         params: { a = 0.05, b = 0.02 },
///         blocks: {
///             lower: { shape: cuboid(a, a, b), at: [0, 0] },           // centre `at`
///             upper: { shape: cuboid(a, a, b), at: [0, 2*a], rho: 2*rho },
///             // tri: { shape: polygon([[0, 0], [a, 0], [0, a]], b) }, // vertices, half_z
///         },
///         lattice: [[2*a, 0], [0, 4*a]],
///         contacts: {
///             // `to` in this cell, face midway between the centroids:
///             bed:  { from: lower, to: upper, n: [0, 1], t: [-1, 0], half: [a, b] },
///             // `to` in the cell at a lattice offset, the face centre `at` given:
///             up:   { from: upper, to: lower, cell: [0, 1], at: [0, 3*a], n: [0, 1], t: [-1, 0], half: [a, b] },
///             // or `d`, from `from`'s centroid to `to`'s; a joint's own [k_n, k_t]:
///             head: { from: lower, to: lower, d: [2*a, 0], n: [1, 0], t: [0, 1], half: [a, b], stiffness: [0.5*k, 0.5*h] },
///             // …
///         },
///     }
/// }
/// ```
///
/// A several-block packing expands to a unit type with `raw()`, `code()` (the straight-line
/// `bond::CellCode`: the cell at parameter values, the contacts' stiffness blocks and the
/// per-ξ Bloch accumulation, structural zeros dropped) and `packing()` (a `CellPacking`
/// carrying that code); one cuboid with every face midway is the one-block form and
/// gets the specialised code. `stiffness` is allowed in both forms.
///
/// Options go in an attribute on the type, `#[packing(...)]`, as serde's `#[serde(crate = …)]`:
///
/// - `crate = path`: the path that names the runtime in the emitted code (default
///   `::continuumnize`, the facade). A crate that depends on `continuumnize-runtime` directly
///   writes `#[packing(crate = ::continuumnize_runtime)]`; a crate that re-exports the runtime
///   under another name gives that path.
/// - `closed_forms = EXPR`: a constant expression (a unit struct, say) of a type implementing
///   `closed_forms::ClosedForms`; `Packing::closed_forms` returns it.
///
/// ```ignore
/// continuumnize_macros::packing! {
///     /// Stack bond.
///     #[packing(crate = ::continuumnize_runtime, closed_forms = StackBondForms)]
///     pub StackBond { dim: 2, params: { a1 = 0.03, a2 = 0.015, b = 0.02 }, /* … */ }
/// }
/// ```
#[proc_macro]
pub fn packing(input: TokenStream) -> TokenStream {
    let input = syn::parse_macro_input!(input as parse::Input);
    match continuumnize_spec::validate_any(&input.raw) {
        Ok(continuumnize_spec::Validated::Block(p)) => emit::expand(&input, &p).into(),
        Ok(continuumnize_spec::Validated::Cell(c)) => match &input.options.closed_forms {
            Some(e) => declare_with(
                &input,
                syn::Error::new_spanned(
                    e,
                    "`closed_forms` is not supported on a several-block packing yet (only on a one-block packing)",
                ),
            ),
            None => emit_cell::expand_cell(&input, &c).into(),
        },
        Err(continuumnize_spec::Violations(problems)) => {
            let mut errors = problems.iter().map(|pr| {
                let tokens = input.spans.tokens(&pr.place);
                syn::Error::new_spanned(tokens, format!("{}: {}", pr.place, pr.message))
            });
            let mut all = errors.next().expect("at least one problem");
            for e in errors {
                all.combine(e);
            }
            declare_with(&input, all)
        }
    }
}

/// The errors, and the type still declared so that one mistake does not cascade into others.
fn declare_with(input: &parse::Input, errors: syn::Error) -> TokenStream {
    let attrs = &input.attrs;
    let vis = &input.vis;
    let ident = &input.ident;
    let err = errors.to_compile_error();
    quote::quote!(#err #(#attrs)* #vis struct #ident;).into()
}
