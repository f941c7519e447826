//! `packing!` diagnostics in a user crate (trybuild): one `tests/ui/<rule>.rs` per validation
//! rule and per syntax-level error, each with its checked-in `.stderr` (regenerate with
//! `TRYBUILD=overwrite cargo test --release --test continuum compile_fail`, then read every diff), plus declarations
//! that must compile and run (`tests/ui/pass/`).

#[test]
fn ui() {
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*.rs");
    t.pass("tests/ui/pass/*.rs");
}
