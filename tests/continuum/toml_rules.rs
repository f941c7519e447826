//! The TOML loader (`continuumnize::packing_file`) applies the same rules as `packing!`: for each
//! rule, a copy of the running bond twin broken in exactly one place, and the exact message
//! lines (file, contact, field, component). Plus TOML-level problems (unknown keys, wrong value
//! types, syntax errors), numbers written as TOML integers, floats and strings, and a property
//! test that the loader never panics on mutated files and always says why it rejects one.

use continuumnize::packing_file::{self, PackingFileError};
use continuumnize::packings::TOML_TWINS;
use continuumnize::{Interpreted, Packing};
use proptest::prelude::*;
use std::path::Path;

/// `packings/toml/running-bond.toml` without its comments (and without `orders`, so that the
/// default set applies); `the_base_text_is_the_running_bond_twin` keeps the two in step.
const BOND: &str = r#"name = "running-bond"
dim = 2
[params]
a1 = 0.03
a2 = 0.015
b = 0.02
[block]
cuboid = ["a1", "a2", "b"]
[[contact]]
name = "head"
r = ["a1", "0"]
n = ["1", "0"]
t = ["0", "1"]
half = ["a2", "b"]
[[contact]]
name = "bed_right"
r = ["a1/2", "a2"]
n = ["0", "1"]
t = ["-1", "0"]
half = ["a1/2", "b"]
[[contact]]
name = "bed_left"
r = ["-a1/2", "a2"]
n = ["0", "1"]
t = ["-1", "0"]
half = ["a1/2", "b"]
"#;

/// A 3D block 2a × 2a × 2c with its three neighbour pairs: the faces tessellate the block.
const CUBE: &str = r#"name = "cube-stack"
dim = 3
[params]
a = 0.02
c = 0.01
[block]
cuboid = ["a", "a", "c"]
[[contact]]
name = "x"
r = ["a", 0, 0]
n = [1, 0, 0]
t = [0, 1, 0]
half = ["a", "c"]
[[contact]]
name = "y"
r = [0, "a", 0]
n = [0, 1, 0]
t = [0, 0, 1]
half = ["c", "a"]
[[contact]]
name = "z"
r = [0, 0, "c"]
n = [0, 0, 1]
t = [1, 0, 0]
half = ["a", "a"]
"#;

const FILE: &str = "bond.toml";

fn load(text: &str) -> Result<Interpreted, PackingFileError> {
    packing_file::from_str(text, Path::new(FILE))
}

fn loads(text: &str) -> Interpreted {
    load(text).unwrap_or_else(|e| panic!("expected the text to load, got:\n{e}\n---\n{text}"))
}

/// The message lines of a rejection (each `bond.toml: …`), checked against the error's fields.
fn rejected(text: &str) -> Vec<String> {
    let e = match load(text) {
        Ok(_) => panic!("expected a rejection of:\n{text}"),
        Err(e) => e,
    };
    assert_eq!(e.file, Path::new(FILE));
    assert!(!e.problems.is_empty());
    let lines: Vec<String> = e.to_string().lines().map(String::from).collect();
    let expected: Vec<String> = e.problems.iter().map(|p| format!("{FILE}: {p}")).collect();
    assert_eq!(lines, expected, "one line per problem");
    lines
}

/// `text` with the only occurrence of `from` replaced by `to`.
fn edit(text: &str, from: &str, to: &str) -> String {
    assert_eq!(
        text.matches(from).count(),
        1,
        "`{from}` must occur exactly once"
    );
    text.replacen(from, to, 1)
}

/// `text` with `from` replaced by `to` inside the `[[contact]]` named `contact`.
fn edit_contact(text: &str, contact: &str, from: &str, to: &str) -> String {
    let start = text
        .find(&format!("name = \"{contact}\""))
        .unwrap_or_else(|| panic!("no contact `{contact}`"));
    let end = text[start..]
        .find("[[contact]]")
        .map_or(text.len(), |e| start + e);
    format!(
        "{}{}{}",
        &text[..start],
        edit(&text[start..end], from, to),
        &text[end..]
    )
}

/// `text` without the `[[contact]]` named `contact`.
fn drop_contact(text: &str, contact: &str) -> String {
    let name = text.find(&format!("name = \"{contact}\"")).unwrap();
    let start = text[..name].rfind("[[contact]]").unwrap();
    let end = text[name..]
        .find("[[contact]]")
        .map_or(text.len(), |e| name + e);
    format!("{}{}", &text[..start], &text[end..])
}

fn lines(expected: &[&str]) -> Vec<String> {
    expected.iter().map(|l| format!("{FILE}: {l}")).collect()
}

/// `line L, column C` (1-based, columns in characters) of byte offset `at` in `text`.
fn place(text: &str, at: usize) -> String {
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().unwrap().chars().count() + 1;
    format!("line {line}, column {col}")
}

/// The byte offset of the only occurrence of `what` in `text`.
fn at(text: &str, what: &str) -> usize {
    assert_eq!(
        text.matches(what).count(),
        1,
        "`{what}` must occur exactly once"
    );
    text.find(what).unwrap()
}

// ---------------------------------------------------------------------------------------------
// The base texts.

#[test]
fn the_base_text_is_the_running_bond_twin() {
    let twin = TOML_TWINS
        .iter()
        .find(|(n, _)| *n == "running-bond")
        .expect("running-bond twin")
        .1;
    let mut twin = packing_file::parse_raw(twin, Path::new("running-bond.toml")).unwrap();
    let base = packing_file::parse_raw(BOND, Path::new(FILE)).unwrap();
    twin.orders = None;
    assert_eq!(base, twin);
    let p = loads(BOND);
    assert_eq!(p.description().contacts.len(), 3);
    assert_eq!(p.default_params().names(), ["a1", "a2", "b"]);
    assert_eq!(p.default_params().values(), [0.03, 0.015, 0.02]);
}

#[test]
fn the_cube_loads() {
    let p = loads(CUBE);
    assert_eq!(p.description().dim, continuumnize::Dim::Three);
    assert_eq!(p.description().contacts.len(), 3);
}

// ---------------------------------------------------------------------------------------------
// The validation rules (spec/src/validate.rs), one per test.

#[test]
fn unknown_parameter() {
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "head",
            r#"r = ["a1", "0"]"#,
            r#"r = ["a3", "0"]"#
        )),
        lines(&["contact `head`, field `r` component 1: unknown parameter `a3`"])
    );
    assert_eq!(
        rejected(&edit(
            BOND,
            r#"cuboid = ["a1", "a2", "b"]"#,
            r#"cuboid = ["a1", "a2", "2*c"]"#
        )),
        lines(&["field `block` component 3: unknown parameter `c`"])
    );
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "bed_left",
            r#"half = ["a1/2", "b"]"#,
            r#"half = ["a1/2", "sqrt(B)"]"#
        )),
        lines(&["contact `bed_left`, field `half` component 2: unknown parameter `B`"])
    );
}

#[test]
fn wrong_number_of_components() {
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "head",
            r#"r = ["a1", "0"]"#,
            r#"r = ["a1", "0", "0"]"#
        )),
        lines(&["contact `head`, field `r`: r (dim 2) needs 2 components here, found 3"])
    );
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "bed_right",
            r#"n = ["0", "1"]"#,
            r#"n = ["1"]"#
        )),
        lines(&["contact `bed_right`, field `n`: n (dim 2) needs 2 components here, found 1"])
    );
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "bed_left",
            r#"t = ["-1", "0"]"#,
            "t = []"
        )),
        lines(&["contact `bed_left`, field `t`: t (dim 2) needs 2 components here, found 0"])
    );
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "head",
            r#"half = ["a2", "b"]"#,
            r#"half = ["a2", "b", "b"]"#
        )),
        lines(&["contact `head`, field `half`: half (b_t, b_s) needs 2 components here, found 3"])
    );
    assert_eq!(
        rejected(&edit(
            BOND,
            r#"cuboid = ["a1", "a2", "b"]"#,
            r#"cuboid = ["a1", "a2"]"#
        )),
        lines(&[
            "field `block`: block (cuboid half-sizes x, y, z) needs 3 components here, found 2"
        ])
    );
    // The cube in 3D, with one 2-component vector.
    assert_eq!(
        rejected(&edit_contact(CUBE, "y", "t = [0, 0, 1]", "t = [0, 1]")),
        lines(&["contact `y`, field `t`: t (dim 3) needs 3 components here, found 2"])
    );
    // The running bond declared 3D: every r, n and t is one component short.
    let mut expected = Vec::new();
    for c in ["head", "bed_right", "bed_left"] {
        for f in ["r", "n", "t"] {
            expected.push(format!(
                "{FILE}: contact `{c}`, field `{f}`: {f} (dim 3) needs 3 components here, found 2"
            ));
        }
    }
    assert_eq!(rejected(&edit(BOND, "dim = 2", "dim = 3")), expected);
}

#[test]
fn n_not_unit() {
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "bed_right",
            r#"n = ["0", "1"]"#,
            r#"n = ["0", "2"]"#
        )),
        lines(&["contact `bed_right`, field `n`: n must be a unit vector; |n| = 2.000000 here"])
    );
    // Within the tolerance (1e-9 relative) is unit; beyond it is not.
    loads(&edit_contact(
        BOND,
        "bed_right",
        r#"n = ["0", "1"]"#,
        r#"n = ["0", "1 + 1e-12"]"#,
    ));
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "bed_right",
            r#"n = ["0", "1"]"#,
            r#"n = ["0", "1 + 1e-6"]"#
        )),
        lines(&["contact `bed_right`, field `n`: n must be a unit vector; |n| = 1.000001 here"])
    );
}

#[test]
fn t_not_unit() {
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "head",
            r#"t = ["0", "1"]"#,
            r#"t = ["0", "1/2"]"#
        )),
        lines(&["contact `head`, field `t`: t must be a unit vector; |t| = 0.500000 here"])
    );
}

#[test]
fn n_and_t_not_orthogonal() {
    // t a unit vector (as TOML floats), at 53° to n.
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "head",
            r#"t = ["0", "1"]"#,
            "t = [0.6, 0.8]"
        )),
        lines(&["contact `head`, field `t`: t must be orthogonal to n; n·t = 0.600000 here"])
    );
    // t = n: orthogonality is the only rule broken.
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "bed_left",
            r#"t = ["-1", "0"]"#,
            r#"t = ["0", "1"]"#
        )),
        lines(&["contact `bed_left`, field `t`: t must be orthogonal to n; n·t = 1.000000 here"])
    );
}

#[test]
fn r_dot_n_not_positive() {
    // n (and t, to keep the frame right-handed) turned back into the block.
    let text = edit_contact(BOND, "head", r#"n = ["1", "0"]"#, r#"n = ["-1", "0"]"#);
    let text = edit_contact(&text, "head", r#"t = ["0", "1"]"#, r#"t = ["0", "-1"]"#);
    assert_eq!(
        rejected(&text),
        lines(&[
            "contact `head`, field `r`: r·n must be positive (n points from the block to the neighbour); r·n = -0.03 here"
        ])
    );
    // r in the face plane: r·n = 0.
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "head",
            r#"r = ["a1", "0"]"#,
            r#"r = ["0", "a2"]"#
        )),
        lines(&[
            "contact `head`, field `r`: r·n must be positive (n points from the block to the neighbour); r·n = 0 here"
        ])
    );
}

#[test]
fn half_size_not_positive() {
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "head",
            r#"half = ["a2", "b"]"#,
            r#"half = ["-a2", "b"]"#
        )),
        lines(&[
            "contact `head`, field `half` component 1: contact half-size b_t must be positive, is -0.015 here"
        ])
    );
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "bed_right",
            r#"half = ["a1/2", "b"]"#,
            r#"half = ["a1/2", "b - 2*b"]"#
        )),
        lines(&[
            "contact `bed_right`, field `half` component 2: contact half-size b_s must be positive, is -0.02 here"
        ])
    );
}

#[test]
fn block_size_not_positive() {
    assert_eq!(
        rejected(&edit(
            BOND,
            r#"cuboid = ["a1", "a2", "b"]"#,
            r#"cuboid = ["a1", "-a2", "b"]"#
        )),
        lines(&["field `block` component 2: block half-size must be positive, is -0.015 here"])
    );
    // A negative default makes the block negative where it is used.
    let text = edit(BOND, "a1 = 0.03", "a1 = -0.03");
    let got = rejected(&text);
    assert_eq!(
        got[0],
        format!(
            "{FILE}: field `block` component 1: block half-size must be positive, is -0.03 here"
        )
    );
}

#[test]
fn zero_sizes_read_as_zero() {
    assert_eq!(
        rejected(&edit(
            BOND,
            r#"cuboid = ["a1", "a2", "b"]"#,
            r#"cuboid = ["a1", "a2", 0]"#
        )),
        lines(&["field `block` component 3: block half-size must be positive, is 0 here"])
    );
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "head",
            r#"half = ["a2", "b"]"#,
            r#"half = ["a2", "b - b"]"#
        )),
        lines(&[
            "contact `head`, field `half` component 2: contact half-size b_s must be positive, is 0 here"
        ])
    );
}

#[test]
fn same_neighbour_twice() {
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "bed_left",
            r#"r = ["-a1/2", "a2"]"#,
            r#"r = ["a1/2", "a2"]"#
        )),
        lines(&[
            "contact `bed_left`, field `r`: describes the same neighbour as contact `bed_right` (each pair γ± once; γ− is implied at −r)"
        ])
    );
}

#[test]
fn opposite_neighbours() {
    let text = edit_contact(
        BOND,
        "bed_left",
        r#"r = ["-a1/2", "a2"]"#,
        r#"r = ["-a1/2", "-a2"]"#,
    );
    let text = edit_contact(&text, "bed_left", r#"n = ["0", "1"]"#, r#"n = ["0", "-1"]"#);
    assert_eq!(
        rejected(&text),
        lines(&[
            "contact `bed_left`, field `r`: describes the opposite neighbour as contact `bed_right` (each pair γ± once; γ− is implied at −r)"
        ])
    );
}

#[test]
fn faces_that_do_not_tessellate() {
    let text = drop_contact(BOND, "bed_left");
    assert_eq!(
        rejected(&text),
        lines(&[
            "field `contact`: contact faces do not tessellate the block: Σ_γ 4 b_t b_s (r·n) = 5.400000e-5 but the block volume is 7.200000e-5 (mark the packing `open` if that is intended)"
        ])
    );
    // The same, marked open, loads.
    let p = loads(&edit(&text, "dim = 2", "dim = 2\nopen = true"));
    assert!(p.description().open);
    assert_eq!(p.description().contacts.len(), 2);
    // `open = false` is the default.
    rejected(&edit(&text, "dim = 2", "dim = 2\nopen = false"));

    // In 3D the faces are pyramid bases: (2/3) Σ 4 b_t b_s (r·n) = V.
    assert_eq!(
        rejected(&drop_contact(CUBE, "z")),
        lines(&[
            "field `contact`: contact faces do not tessellate the block: (2/3) Σ_γ 4 b_t b_s (r·n) = 2.133333e-5 but the block volume is 3.200000e-5 (mark the packing `open` if that is intended)"
        ])
    );
    loads(&edit(
        &drop_contact(CUBE, "z"),
        "dim = 3",
        "dim = 3\nopen = true",
    ));
}

#[test]
fn division_by_zero() {
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "head",
            r#"half = ["a2", "b"]"#,
            r#"half = ["a2", "b/(a1 - a1)"]"#
        )),
        lines(&["contact `head`, field `half` component 2: division by zero"])
    );
    assert_eq!(
        rejected(&edit(
            BOND,
            r#"cuboid = ["a1", "a2", "b"]"#,
            r#"cuboid = ["a1", "a2", "b/0"]"#
        )),
        lines(&["field `block` component 3: division by zero"])
    );
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "bed_right",
            r#"r = ["a1/2", "a2"]"#,
            r#"r = ["a1/2", "a2^-1 * 0^-2"]"#
        )),
        lines(&["contact `bed_right`, field `r` component 2: division by zero"])
    );
    // In a default the value is computed, not kept as a formula.
    assert_eq!(
        rejected(&edit(BOND, "b = 0.02", r#"b = "1/(2 - 2)""#)),
        lines(&["field `params.b`: the default of `b` is not a finite number"])
    );
}

// ---------------------------------------------------------------------------------------------
// Description-level errors (the `packing!` parser's syntax errors, here caught by validation).

#[test]
fn bad_expression_syntax() {
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "head",
            r#"r = ["a1", "0"]"#,
            r#"r = ["a1 +", "0"]"#
        )),
        lines(&[
            "contact `head`, field `r` component 1: cannot parse expression `a1 +`: unexpected end"
        ])
    );
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "head",
            r#"r = ["a1", "0"]"#,
            r#"r = ["a1 $ 2", "0"]"#
        )),
        lines(&[
            "contact `head`, field `r` component 1: cannot parse expression `a1 $ 2`: unexpected character `$`"
        ])
    );
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "head",
            r#"r = ["a1", "0"]"#,
            r#"r = ["(a1", "0"]"#
        )),
        lines(&[
            "contact `head`, field `r` component 1: cannot parse expression `(a1`: missing `)`"
        ])
    );
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "head",
            r#"r = ["a1", "0"]"#,
            r#"r = ["", "0"]"#
        )),
        lines(&[
            "contact `head`, field `r` component 1: cannot parse expression ``: empty expression"
        ])
    );
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "head",
            r#"r = ["a1", "0"]"#,
            r#"r = ["a1^a2", "0"]"#
        )),
        lines(&[
            "contact `head`, field `r` component 1: cannot parse expression `a1^a2`: `^` takes an integer exponent"
        ])
    );
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "head",
            r#"r = ["a1", "0"]"#,
            r#"r = ["a1^65", "0"]"#
        )),
        lines(&[
            "contact `head`, field `r` component 1: cannot parse expression `a1^65`: exponent 65 is too large (at most 64)"
        ])
    );
    assert_eq!(
        rejected(&edit(BOND, "a1 = 0.03", r#"a1 = "0.0.3""#)),
        lines(&["field `params.a1`: cannot parse expression `0.0.3`: bad number `0.0.3`"])
    );
    // A TOML escape puts a line break into the expression: the problem stays one line, the
    // break shown as `\n` (found by `the_loader_never_panics_and_always_says_why`).
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "head",
            r#"half = ["a2", "b"]"#,
            r#"half = ["\n1e-3(sqrt(", "b"]"#
        )),
        lines(&[
            r"contact `head`, field `half` component 1: cannot parse expression `\n1e-3(sqrt(`: unexpected `(`"
        ])
    );
}

#[test]
fn unknown_function() {
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "head",
            r#"half = ["a2", "b"]"#,
            r#"half = ["cos(a2)", "b"]"#
        )),
        lines(&[
            "contact `head`, field `half` component 1: cannot parse expression `cos(a2)`: unknown function `cos` (only `sqrt` is allowed)"
        ])
    );
}

#[test]
fn duplicate_contact_name() {
    let text = edit(BOND, r#"name = "bed_left""#, r#"name = "bed_right""#);
    assert_eq!(
        rejected(&text),
        lines(&["contact `bed_right`, field `name`: contact name `bed_right` is used twice"])
    );
}

#[test]
fn invalid_names() {
    assert_eq!(
        rejected(&edit(BOND, r#"name = "head""#, r#"name = "head joint""#)),
        lines(&["contact `head joint`, field `name`: `head joint` is not a valid contact name"])
    );
    assert_eq!(
        rejected(&edit(BOND, r#"name = "running-bond""#, r#"name = " ""#)),
        lines(&["field `name`: the packing needs a name"])
    );
    // A line break in the name would split the headers and reports that print it.
    assert_eq!(
        rejected(&edit(
            BOND,
            r#"name = "running-bond""#,
            r#"name = "running\nbond""#
        )),
        lines(&[
            "field `name`: the packing's name `running\\nbond` holds the control character U+000A; a name is printed in headers and reports"
        ])
    );
    assert_eq!(
        rejected(&edit(BOND, "b = 0.02", "b = 0.02\n\"2b\" = 0.04")),
        lines(&["field `params.2b`: `2b` is not a valid parameter name"])
    );
}

#[test]
fn reserved_parameter_names() {
    for name in ["k", "h", "rho"] {
        assert_eq!(
            rejected(&edit(BOND, "b = 0.02", &format!("b = 0.02\n{name} = 1"))),
            lines(&[&format!(
                "field `params.{name}`: `{name}` is reserved (k, h, rho are the material constants, sqrt is a function, names starting with `__` belong to the generated code)"
            )])
        );
    }
    // `sqrt` is reserved too (it is the one function).
    let got = rejected(&edit(BOND, "b = 0.02", "b = 0.02\nsqrt = 1"));
    assert_eq!(got.len(), 1);
    assert!(
        got[0].starts_with(&format!("{FILE}: field `params.sqrt`: `sqrt` is reserved")),
        "{got:?}"
    );
}

#[test]
fn parameter_defaults_are_numbers() {
    assert_eq!(
        rejected(&edit(BOND, "a2 = 0.015", r#"a2 = "a1/2""#)),
        lines(&["field `params.a2`: the default of `a2` must be a number, not a formula in `a1`"])
    );
    // Exact arithmetic of numbers is fine.
    let p = loads(&edit(BOND, "a2 = 0.015", r#"a2 = "3/200""#));
    assert_eq!(p.default_params().get("a2"), Some(0.015));
    let p = loads(&edit(BOND, "b = 0.02", r#"b = "sqrt(4)/100""#));
    assert_eq!(p.default_params().get("b"), Some(0.02));
}

#[test]
fn no_parameters_or_no_contacts() {
    // Every expression a number, and no parameters.
    let numeric = BOND
        .replace(r#""a1/2""#, "0.015")
        .replace(r#""-a1/2""#, "-0.015")
        .replace(r#""a1""#, "0.03")
        .replace(r#""a2""#, "0.015")
        .replace(r#""b""#, "0.02");
    let numeric = edit(&numeric, "a1 = 0.03\na2 = 0.015\nb = 0.02\n", "");
    assert_eq!(
        rejected(&numeric),
        lines(&["field `params`: declare at least one geometric parameter"])
    );
    let head = BOND.split("[[contact]]").next().unwrap();
    assert_eq!(
        rejected(&edit(head, "dim = 2", "dim = 2\ncontact = []")),
        lines(&["field `contact`: declare at least one contact (neighbour pair)"])
    );
}

#[test]
fn dim_other_than_2_or_3() {
    for d in [0, 1, 4, -2] {
        let got = rejected(&edit(BOND, "dim = 2", &format!("dim = {d}")));
        assert_eq!(
            got[0],
            format!(
                "{FILE}: field `dim`: dim must be 2 (in-plane u1, u2, θ3) or 3 (six DOFs), not {d}"
            )
        );
        // The contacts are then read as 2D: nothing else is wrong.
        assert_eq!(got.len(), 1, "{got:?}");
    }
}

#[test]
fn bad_orders() {
    assert_eq!(
        rejected(&edit(
            BOND,
            "dim = 2",
            "dim = 2\norders = [2, 3, -4, 202, 8]"
        )),
        lines(&[
            "field `orders`: order 3 is not an even number from 0 to 200",
            "field `orders`: order -4 is not an even number from 0 to 200",
            "field `orders`: order 202 is not an even number from 0 to 200",
        ])
    );
    let p = loads(&edit(BOND, "dim = 2", "dim = 2\norders = [0, 200, 4, 4]"));
    assert_eq!(p.description().orders, [0, 200, 4]);
    let p = loads(&edit(BOND, "dim = 2", "dim = 2\norders = []"));
    assert!(p.description().orders.is_empty());
}

#[test]
fn several_problems_are_reported_at_once() {
    let text = edit(BOND, "dim = 2", "dim = 4\norders = [5]");
    let text = edit(&text, "b = 0.02", "b = 0.02\nrho = 1850");
    let text = edit_contact(&text, "head", r#"r = ["a1", "0"]"#, r#"r = ["a3", "0"]"#);
    let text = edit_contact(
        &text,
        "bed_right",
        r#"half = ["a1/2", "b"]"#,
        r#"half = ["q", "cos(b)"]"#,
    );
    let text = edit(&text, r#"name = "bed_left""#, r#"name = "head""#);
    assert_eq!(
        rejected(&text),
        lines(&[
            "field `dim`: dim must be 2 (in-plane u1, u2, θ3) or 3 (six DOFs), not 4",
            "field `params.rho`: `rho` is reserved (k, h, rho are the material constants, sqrt is a function, names starting with `__` belong to the generated code)",
            "contact `head`, field `r` component 1: unknown parameter `a3`",
            "contact `bed_right`, field `half` component 1: unknown parameter `q`",
            "contact `bed_right`, field `half` component 2: cannot parse expression `cos(b)`: unknown function `cos` (only `sqrt` is allowed)",
            "contact `head`, field `name`: contact name `head` is used twice",
            "field `orders`: order 5 is not an even number from 0 to 200",
        ])
    );
    // The geometric rules are checked once the description is well formed; then all at once.
    let text = edit(
        BOND,
        r#"cuboid = ["a1", "a2", "b"]"#,
        r#"cuboid = ["a1", "a2", "-b"]"#,
    );
    let text = edit_contact(&text, "head", r#"n = ["1", "0"]"#, r#"n = ["2", "0"]"#);
    let text = edit_contact(&text, "head", r#"t = ["0", "1"]"#, r#"t = ["1", "1"]"#);
    let text = edit_contact(
        &text,
        "bed_right",
        r#"half = ["a1/2", "b"]"#,
        r#"half = ["-a1/2", "b"]"#,
    );
    let text = edit_contact(
        &text,
        "bed_left",
        r#"r = ["-a1/2", "a2"]"#,
        r#"r = ["a1/2", "a2"]"#,
    );
    assert_eq!(
        rejected(&text),
        lines(&[
            "field `block` component 3: block half-size must be positive, is -0.02 here",
            "contact `head`, field `n`: n must be a unit vector; |n| = 2.000000 here",
            "contact `head`, field `t`: t must be a unit vector; |t| = 1.414214 here",
            "contact `head`, field `t`: t must be orthogonal to n; n·t = 2.000000 here",
            "contact `bed_right`, field `half` component 1: contact half-size b_t must be positive, is -0.015 here",
            "contact `bed_left`, field `r`: describes the same neighbour as contact `bed_right` (each pair γ± once; γ− is implied at −r)",
        ])
    );
}

// ---------------------------------------------------------------------------------------------
// TOML-level problems: reported with the line and column of the culprit; every unknown key at once.

#[test]
fn unknown_keys() {
    let text = edit(BOND, "dim = 2", "dim = 2\nshape = \"brick\"");
    assert_eq!(
        rejected(&text),
        lines(&[&format!(
            "invalid TOML at {}: unknown field `shape`, expected one of `name`, `dim`, `open`, `params`, `block`, `blocks`, `lattice`, `contact`, `orders`",
            place(&text, at(&text, "shape"))
        )])
    );
    let text = edit(BOND, r#"name = "head""#, "name = \"head\"\ncolour = 1");
    assert_eq!(
        rejected(&text),
        lines(&[&format!(
            "invalid TOML at {}: unknown field `colour`, expected one of `name`, `r`, `from`, `to`, `cell`, `d`, `at`, `n`, `t`, `half`, `stiffness`",
            place(&text, at(&text, "colour"))
        )])
    );
    let text = edit(BOND, "[block]", "[block]\nsphere = 1");
    assert_eq!(
        rejected(&text),
        lines(&[&format!(
            "invalid TOML at {}: unknown field `sphere`, expected `cuboid`",
            place(&text, at(&text, "sphere"))
        )])
    );
    // Every unknown key at once, in document order, each at its line and column.
    let text = edit(BOND, "dim = 2", "dim = 2\nshape = \"brick\"");
    let text = edit(&text, "[block]", "[block]\n  sphere = 1");
    let text = edit(&text, r#"name = "head""#, "name = \"head\"\ncolour = 1");
    let got = rejected(&text);
    assert_eq!(
        got,
        lines(&[
            &format!(
                "invalid TOML at {}: unknown field `shape`, expected one of `name`, `dim`, `open`, `params`, `block`, `blocks`, `lattice`, `contact`, `orders`",
                place(&text, at(&text, "shape"))
            ),
            &format!(
                "invalid TOML at {}: unknown field `sphere`, expected `cuboid`",
                place(&text, at(&text, "sphere"))
            ),
            &format!(
                "invalid TOML at {}: unknown field `colour`, expected one of `name`, `r`, `from`, `to`, `cell`, `d`, `at`, `n`, `t`, `half`, `stiffness`",
                place(&text, at(&text, "colour"))
            ),
        ])
    );
    assert!(got[1].contains("column 3"), "{got:?}");
    // `contacts` (the macro's spelling) is not the TOML key `contact`.
    let text = BOND.replace("[[contact]]", "[[contacts]]");
    let got = rejected(&text);
    assert_eq!(got.len(), 1);
    assert!(got[0].contains("unknown field `contacts`"), "{got:?}");
}

#[test]
fn missing_keys() {
    assert_eq!(
        rejected(&edit(BOND, "name = \"running-bond\"\n", "")),
        lines(&["invalid TOML at line 1, column 1: missing field `name`"])
    );
    assert_eq!(
        rejected(&edit(
            BOND,
            "[block]\ncuboid = [\"a1\", \"a2\", \"b\"]\n",
            ""
        )),
        lines(&[
            "field `block`: declare the block (`[block] cuboid = [...]`) or the cell's `[[blocks]]`"
        ])
    );
    let text = edit_contact(BOND, "bed_right", "half = [\"a1/2\", \"b\"]\n", "");
    let got = rejected(&text);
    assert_eq!(got.len(), 1);
    assert!(
        got[0].starts_with(&format!("{FILE}: invalid TOML at line ")),
        "{got:?}"
    );
    assert!(got[0].ends_with(": missing field `half`"), "{got:?}");
    assert_eq!(
        rejected(BOND.split("[[contact]]").next().unwrap()),
        lines(&["invalid TOML at line 1, column 1: missing field `contact`"])
    );
}

#[test]
fn wrong_value_types() {
    let cases: [(&str, &str, &str, &str); 9] = [
        (
            "dim = 2",
            "dim = \"2\"",
            "\"2\"",
            "invalid type: string \"2\", expected i64",
        ),
        (
            "dim = 2",
            "dim = 2.0",
            "2.0",
            "invalid type: floating point `2.0`, expected i64",
        ),
        (
            "dim = 2",
            "dim = 99999999999999999999",
            "99999999999999999999",
            "invalid type: integer `99999999999999999999` as i128, expected i64",
        ),
        (
            "dim = 2",
            "dim = 2\nopen = \"yes\"",
            "\"yes\"",
            "invalid type: string \"yes\", expected a boolean",
        ),
        (
            "dim = 2",
            "dim = 2\norders = [\"2\"]",
            "\"2\"]",
            "invalid type: string \"2\", expected i64",
        ),
        (
            "name = \"running-bond\"",
            "name = 3",
            "3",
            "invalid type: integer `3`, expected a string",
        ),
        (
            "cuboid = [\"a1\", \"a2\", \"b\"]",
            "cuboid = \"a1, a2, b\"",
            "\"a1, a2, b\"",
            "invalid type: string \"a1, a2, b\", expected a sequence",
        ),
        (
            // The whole table, so no key is left over to be reported as unknown instead.
            "[params]\na1 = 0.03\na2 = 0.015\nb = 0.02",
            "params = 1",
            "1",
            "invalid type: integer `1`, expected a map",
        ),
        (
            "r = [\"a1\", \"0\"]",
            "r = [true, \"0\"]",
            "[",
            "a number or an expression string",
        ),
    ];
    for (from, to, culprit, message) in cases {
        let text = edit(BOND, from, to);
        let got = rejected(&text);
        let offset = at(&text, to) + to.find(culprit).unwrap();
        assert_eq!(
            got,
            lines(&[&format!(
                "invalid TOML at {}: {message}",
                place(&text, offset)
            )]),
            "{to}"
        );
    }
    // A non-number default: every one named, without going on to validation.
    let text = edit(BOND, "a1 = 0.03", "a1 = true");
    let text = edit(&text, "b = 0.02", "b = [0.02]");
    let text = edit(&text, "a2 = 0.015", "a2 = 1979-05-27");
    assert_eq!(
        rejected(&text),
        lines(&[
            "field `params.a1`: the default must be a number, not a boolean",
            "field `params.a2`: the default must be a number, not a datetime",
            "field `params.b`: the default must be a number, not a array",
        ])
    );
    let got = rejected(&edit(BOND, "b = 0.02", "b = { value = 0.02 }"));
    assert_eq!(
        got,
        lines(&["field `params.b`: the default must be a number, not a table"])
    );
}

#[test]
fn toml_syntax_errors() {
    let cases: [(&str, &str, &str, &str); 5] = [
        ("dim = 2", "dim = = 2", "= 2", "extra `=`, expected nothing"),
        ("dim = 2", "dim = 2\ndim = 3", "dim = 3", "duplicate key"),
        (
            "[block]\n",
            "[block\n",
            "\n",
            "unclosed table, expected `]`",
        ),
        (
            "r = [\"a1\", \"0\"]",
            "r = [\"a1\" \"0\"]",
            "\"0\"",
            "missing comma between array elements, expected `,`",
        ),
        (
            "name = \"head\"\n",
            "name = \"head\n",
            "\n",
            "invalid basic string, expected `\"`",
        ),
    ];
    for (from, to, culprit, message) in cases {
        let text = edit(BOND, from, to);
        let got = rejected(&text);
        let offset = at(&text, to) + to.find(culprit).unwrap();
        assert_eq!(
            got,
            lines(&[&format!(
                "invalid TOML at {}: {message}",
                place(&text, offset)
            )]),
            "{to}"
        );
    }
    for text in [
        "",
        "\u{0}",
        "name = 'x'\n[params\n",
        "[[contact]]\n[[contact]]\n",
        "=\n",
        "🧱",
    ] {
        let got = rejected(text);
        assert!(
            got.len() == 1 && got[0].starts_with(&format!("{FILE}: invalid TOML")),
            "{text:?}: {got:?}"
        );
    }
}

#[test]
fn numbers_as_toml_integers_floats_and_strings() {
    let base = loads(BOND);
    let same = |text: &str| {
        let p = loads(text);
        assert_eq!(p.description(), base.description(), "{text}");
    };
    // Integers, floats and strings for the same exact values.
    same(&edit_contact(
        BOND,
        "head",
        r#"n = ["1", "0"]"#,
        "n = [1, 0]",
    ));
    same(&edit_contact(
        BOND,
        "head",
        r#"n = ["1", "0"]"#,
        "n = [1.0, 0.0]",
    ));
    same(&edit_contact(
        BOND,
        "head",
        r#"n = ["1", "0"]"#,
        "n = [1e0, -0.0]",
    ));
    same(&edit_contact(
        BOND,
        "head",
        r#"n = ["1", "0"]"#,
        "n = [0x1, 0o0]",
    ));
    same(&edit_contact(
        BOND,
        "head",
        r#"n = ["1", "0"]"#,
        r#"n = ["1.0", "0e5"]"#,
    ));
    same(&edit_contact(
        BOND,
        "head",
        r#"n = ["1", "0"]"#,
        r#"n = ["2/2", "0*a1"]"#,
    ));
    same(&edit_contact(
        BOND,
        "bed_left",
        r#"t = ["-1", "0"]"#,
        "t = [-1, +0]",
    ));
    // Defaults: a float, a string, an exponent, a fraction; decimals are kept exact.
    same(&edit(BOND, "a1 = 0.03", "a1 = 3e-2"));
    same(&edit(BOND, "a1 = 0.03", "a1 = 3.0e-2"));
    same(&edit(BOND, "a1 = 0.03", r#"a1 = "0.03""#));
    same(&edit(BOND, "a1 = 0.03", r#"a1 = "3/100""#));
    same(&edit(BOND, "b = 0.02", r#"b = "1/50""#));
    same(&edit(BOND, "b = 0.02", "b = 0.020_0"));
    // A half-size as a float: the value written, not its binary neighbour.
    let p = loads(&edit_contact(
        BOND,
        "head",
        r#"half = ["a2", "b"]"#,
        r#"half = [0.015, "b"]"#,
    ));
    let q = loads(&edit_contact(
        BOND,
        "head",
        r#"half = ["a2", "b"]"#,
        r#"half = ["3/200", "b"]"#,
    ));
    assert_eq!(p.description(), q.description());
    // An integer default is a number too.
    let p = loads(&edit(
        &edit(BOND, "a1 = 0.03", "a1 = 3"),
        "a2 = 0.015",
        "a2 = \"3/2\"",
    ));
    assert_eq!(p.default_params().values(), [3.0, 1.5, 0.02]);
}

#[test]
fn non_finite_toml_floats() {
    // In a vector, `inf` and `nan` are rejected as not finite, at their component.
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "head",
            r#"r = ["a1", "0"]"#,
            r#"r = [inf, "0"]"#
        )),
        lines(&["contact `head`, field `r` component 1: must be a finite number, not inf"])
    );
    assert_eq!(
        rejected(&edit_contact(
            BOND,
            "head",
            r#"r = ["a1", "0"]"#,
            r#"r = ["a1", nan]"#
        )),
        lines(&["contact `head`, field `r` component 2: must be a finite number, not NaN"])
    );
    // As a default, rejected as not finite.
    for (v, shown) in [("inf", "inf"), ("-inf", "-inf"), ("nan", "NaN")] {
        let got = rejected(&edit(BOND, "b = 0.02", &format!("b = {v}")));
        assert_eq!(
            got,
            lines(&[&format!(
                "field `params.b`: the default must be a finite number, not {shown}"
            )]),
        );
    }
    // Out of the f64 range: a TOML error.
    let text = edit(BOND, "a1 = 0.03", "a1 = 1e400");
    assert_eq!(
        rejected(&text),
        lines(&[&format!(
            "invalid TOML at {}: floating-point number overflowed",
            place(&text, at(&text, "1e400"))
        )])
    );
}

#[test]
fn parameters_keep_their_declaration_order() {
    let text = edit(
        BOND,
        "a1 = 0.03\na2 = 0.015\nb = 0.02",
        "b = 0.02\na2 = 0.015\na1 = 0.03",
    );
    assert_eq!(loads(&text).default_params().names(), ["b", "a2", "a1"]);
}

#[test]
fn load_names_the_file() {
    let path = Path::new("tests/no-such-packing.toml");
    let e = packing_file::load(path).expect_err("no such file");
    assert_eq!(e.file, path);
    assert_eq!(e.problems.len(), 1);
    assert!(
        e.to_string()
            .starts_with("tests/no-such-packing.toml: cannot read: "),
        "{e}"
    );
}

// ---------------------------------------------------------------------------------------------
// The loader never panics, and every rejection says why.

#[derive(Clone, Debug)]
enum Mutation {
    /// Replace the byte at (index mod len) by this byte (invalid UTF-8 is replaced lossily).
    FlipByte(usize, u8),
    /// Delete the line at (index mod lines).
    DeleteLine(usize),
    /// Duplicate the line at (index mod lines).
    DuplicateLine(usize),
    /// Swap two lines.
    SwapLines(usize, usize),
    /// Insert printable ASCII (and newlines) at (index mod len).
    Insert(usize, String),
    /// Replace the n-th quoted string by this expression.
    Expression(usize, String),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let expr = prop::collection::vec(
        prop_oneof![
            Just("a1"),
            Just("a2"),
            Just("b"),
            Just("q"),
            Just("0"),
            Just("1"),
            Just("2"),
            Just("0.5"),
            Just("1e-3"),
            Just("+"),
            Just("-"),
            Just("*"),
            Just("/"),
            Just("^2"),
            Just("^-1"),
            Just("("),
            Just(")"),
            Just("sqrt("),
            Just(" "),
        ],
        0..8,
    )
    .prop_map(|parts| parts.concat());
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Mutation::FlipByte(i, b)),
        any::<usize>().prop_map(Mutation::DeleteLine),
        any::<usize>().prop_map(Mutation::DuplicateLine),
        (any::<usize>(), any::<usize>()).prop_map(|(i, j)| Mutation::SwapLines(i, j)),
        (any::<usize>(), "[ -~\n]{1,12}").prop_map(|(i, s)| Mutation::Insert(i, s)),
        (any::<usize>(), expr).prop_map(|(i, s)| Mutation::Expression(i, s)),
    ]
}

fn apply(text: &str, m: &Mutation) -> String {
    let mut lines: Vec<&str> = text.lines().collect();
    match m {
        Mutation::FlipByte(i, b) => {
            let mut bytes = text.as_bytes().to_vec();
            if bytes.is_empty() {
                return text.to_string();
            }
            let i = i % bytes.len();
            bytes[i] = *b;
            String::from_utf8_lossy(&bytes).into_owned()
        }
        Mutation::DeleteLine(i) if !lines.is_empty() => {
            lines.remove(i % lines.len());
            lines.join("\n")
        }
        Mutation::DuplicateLine(i) if !lines.is_empty() => {
            let i = i % lines.len();
            lines.insert(i, lines[i]);
            lines.join("\n")
        }
        Mutation::SwapLines(i, j) if !lines.is_empty() => {
            let n = lines.len();
            lines.swap(i % n, j % n);
            lines.join("\n")
        }
        Mutation::Insert(i, s) => {
            let mut at = i % (text.len() + 1);
            while !text.is_char_boundary(at) {
                at -= 1;
            }
            format!("{}{}{}", &text[..at], s, &text[at..])
        }
        Mutation::Expression(i, s) => {
            // The quoted strings: every other piece of a split at `"`.
            let pieces: Vec<&str> = text.split('"').collect();
            let quoted = pieces.len() / 2;
            if quoted == 0 {
                return text.to_string();
            }
            let k = 2 * (i % quoted) + 1;
            let mut out: Vec<&str> = pieces.clone();
            out[k] = s;
            out.join("\"")
        }
        _ => text.to_string(),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn the_loader_never_panics_and_always_says_why(
        base in prop_oneof![Just(BOND), Just(CUBE)],
        mutations in prop::collection::vec(mutation(), 1..4),
    ) {
        let mut text = base.to_string();
        for m in &mutations {
            text = apply(&text, m);
        }
        match packing_file::from_str(&text, Path::new(FILE)) {
            Ok(p) => {
                // Accepted: a valid description, whose defaults pass the geometric rules.
                let d = p.description();
                prop_assert!(!d.contacts.is_empty());
                prop_assert!(continuumnize::spec::check_geometry(d, &d.defaults()).is_empty());
            }
            Err(e) => {
                prop_assert_eq!(e.file.as_path(), Path::new(FILE));
                prop_assert!(!e.problems.is_empty(), "no problem given for {:?}", text);
                for p in &e.problems {
                    prop_assert!(!p.trim().is_empty(), "an empty problem for {:?}", text);
                }
                let shown = e.to_string();
                for line in shown.lines() {
                    prop_assert!(line.starts_with("bond.toml: ") && line.len() > "bond.toml: ".len(), "{:?}", shown);
                }
            }
        }
    }
}
