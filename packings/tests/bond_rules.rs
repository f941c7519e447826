//! Each rule of the several-block form (DERIVATION.md §8) rejects a TOML packing with a message
//! that names the file, the block or contact, the field and the rule.

use continuumnize_runtime::packing_file::from_str_any;
use std::path::Path;

const FLEMISH: &str = include_str!("../toml/flemish-bond.toml");
const HEX: &str = include_str!("../toml/hexagonal.toml");

fn problems(text: &str) -> Vec<String> {
    match from_str_any(text, Path::new("bond.toml")) {
        Ok(_) => vec![],
        Err(e) => e.problems,
    }
}

/// The text with `from` replaced by `to` once (which must be present).
fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "{from}");
    text.replacen(from, to, 1)
}

fn expect(text: &str, place: &str, rule: &str) {
    let p = problems(text);
    assert!(
        p.iter().any(|m| m.contains(place) && m.contains(rule)),
        "expected `{place}` … `{rule}` in {p:#?}"
    );
}

#[test]
fn unknown_block() {
    expect(
        &edit(FLEMISH, "to = \"header\"", "to = \"closer\""),
        "contact `head_sh`, field `to`",
        "unknown block `closer` (blocks: stretcher, header)",
    );
}

#[test]
fn face_centre_not_on_the_boundary() {
    expect(
        &edit(FLEMISH, "at = [\"a1\", \"0\"]", "at = [\"a1/2\", \"0\"]"),
        "contact `head_sh`, field `at`",
        "is not on the boundary of block `stretcher`",
    );
}

#[test]
fn faces_that_do_not_meet() {
    // The header's right face, but the wrong neighbour cell: its mirror is inside nothing.
    expect(
        &edit(FLEMISH, "cell = [1, 0]", "cell = [1, 1]"),
        "contact `head_hs`, field `at`",
        "the two faces do not meet",
    );
}

#[test]
fn n_not_the_outward_normal() {
    expect(
        &edit(
            FLEMISH,
            "at = [\"a1\", \"0\"]             # the face is not midway between centroids of unequal blocks\nn = [\"1\", \"0\"]\nt = [\"0\", \"1\"]",
            "at = [\"a1\", \"0\"]\nn = [\"0\", \"1\"]\nt = [\"-1\", \"0\"]",
        ),
        "contact `head_sh`, field `n`",
        "n must be the outward normal",
    );
}

#[test]
fn faces_that_do_not_coincide_over_the_half_sizes() {
    expect(
        &edit(FLEMISH, "half = [\"a3\", \"b\"]", "half = [\"a1\", \"b\"]"),
        "contact `bed_sh`, field `half`",
        "reaches beyond the face of block",
    );
}

#[test]
fn overlapping_blocks() {
    expect(
        &edit(FLEMISH, "at = [\"a1 + a3\", \"0\"]", "at = [\"a1\", \"0\"]"),
        "block `header`",
        "overlaps block `stretcher`",
    );
}

#[test]
fn faces_that_do_not_tessellate_a_block() {
    // Cut one contact out: the stretchers' left bed joints are then missing.
    let start = FLEMISH.find("[[contact]]\nname = \"bed_ss_left\"").unwrap();
    let end = FLEMISH[start + 1..].find("[[contact]]").unwrap() + start + 1;
    let cut = format!("{}{}", &FLEMISH[..start], &FLEMISH[end..]);
    expect(&cut, "block `stretcher`", "do not tessellate it");
    assert!(problems(&cut.replacen("dim = 2", "dim = 2\nopen = true", 1)).is_empty());
}

#[test]
fn degenerate_lattice() {
    expect(
        &edit(
            FLEMISH,
            "lattice = [[\"2*a1 + 2*a3\", \"0\"], [\"a1 + a3\", \"2*a2\"]]",
            "lattice = [[\"2*a1 + 2*a3\", \"0\"], [\"a1 + a3\", \"0\"]]",
        ),
        "field `lattice`",
        "degenerate",
    );
}

#[test]
fn a_contact_declared_twice_or_reversed() {
    let dup = FLEMISH.replace("name = \"bed_hs\"", "name = \"bed_hs2\"");
    let start = FLEMISH.find("[[contact]]\nname = \"bed_hs\"").unwrap();
    let twice = format!("{dup}\n{}", &FLEMISH[start..]);
    expect(
        &twice,
        "contact `bed_hs`",
        "describes the same pair of blocks as contact `bed_hs2`",
    );
    let reverse = format!(
        "{FLEMISH}\n[[contact]]\nname = \"back\"\nfrom = \"stretcher\"\nto = \"header\"\ncell = [0, -1]\nat = [\"a1 + a3\", \"-a2\"]\nn = [\"0\", \"-1\"]\nt = [\"1\", \"0\"]\nhalf = [\"a3\", \"b\"]\n"
    );
    expect(&reverse, "contact `back`", "reversed");
}

#[test]
fn non_convex_and_clockwise_polygons() {
    let clockwise = edit(
        HEX,
        "polygon = [[\"s\", \"0\"], [\"s/2\", \"sqrt(3)*s/2\"], [\"-s/2\", \"sqrt(3)*s/2\"], [\"-s\", \"0\"], [\"-s/2\", \"-sqrt(3)*s/2\"], [\"s/2\", \"-sqrt(3)*s/2\"]]",
        "polygon = [[\"s/2\", \"-sqrt(3)*s/2\"], [\"-s/2\", \"-sqrt(3)*s/2\"], [\"-s\", \"0\"], [\"-s/2\", \"sqrt(3)*s/2\"], [\"s/2\", \"sqrt(3)*s/2\"], [\"s\", \"0\"]]",
    );
    expect(
        &clockwise,
        "block `hex`, field `shape`",
        "the polygon's vertices go clockwise",
    );
    let dent = edit(HEX, "[\"-s\", \"0\"]", "[\"-s/4\", \"0\"]");
    expect(
        &dent,
        "block `hex`, field `shape`",
        "does not turn left at vertex",
    );
}

#[test]
fn a_stiffness_not_positive_at_the_defaults() {
    expect(
        &edit(
            FLEMISH,
            "half = [\"a3\", \"b\"]",
            "half = [\"a3\", \"b\"]\nstiffness = [\"-k\", \"h\"]",
        ),
        "contact `bed_sh`, field `stiffness`",
        "must be positive",
    );
    expect(
        &edit(
            FLEMISH,
            "half = [\"a3\", \"b\"]",
            "half = [\"a3\", \"b\"]\nstiffness = [\"q*k\", \"h\"]",
        ),
        "contact `bed_sh`, field `stiffness` component 1",
        "unknown name `q`",
    );
}

#[test]
fn one_block_form_fields_are_not_mixed_in() {
    expect(
        &edit(
            FLEMISH,
            "half = [\"a3\", \"b\"]",
            "half = [\"a3\", \"b\"]\nr = [\"0\", \"a2\"]",
        ),
        "contact `bed_sh`, field `r`",
        "`r` is the one-block form",
    );
    expect(
        &edit(
            FLEMISH,
            "[params]",
            "[block]\ncuboid = [\"a1\", \"a2\", \"b\"]\n[params]",
        ),
        "field `block`",
        "not both",
    );
}

#[test]
fn a_block_touching_itself_needs_an_offset() {
    expect(
        &edit(HEX, "cell = [1, 0]", "cell = [0, 0]"),
        "contact `right`",
        "does not touch itself",
    );
}

#[test]
fn a_lattice_offset_beyond_a_thousand_is_refused_whatever_its_size() {
    // i64::MIN has no absolute value in i64: it slipped past `|n| ≤ 1000` (and panicked where
    // overflow is checked).
    for n in [
        "1001",
        "-1001",
        "9223372036854775807",
        "-9223372036854775808",
    ] {
        expect(
            &edit(FLEMISH, "cell = [1, 0]", &format!("cell = [{n}, 0]")),
            "contact `head_hs`, field `cell` component 1",
            &format!("`{n}` is not an integer lattice offset (|n| ≤ 1000)"),
        );
    }
}

#[test]
fn a_joint_stiffness_beyond_the_material_range_is_refused_with_the_material() {
    use continuumnize_runtime::cell_packing::AnyPacking;
    use continuumnize_runtime::packing::Material;
    // Validated with k = h = 1 these pass; with the paper's k = 5.12e11 N/m³ one is inf and
    // one 5e21 N/m³, which used to reach the models as "d is singular" or a p wave of 1e145 m/s.
    let weak = include_str!("../toml/running-bond-weak-head.toml");
    for (factor, rule) in [
        ("1e300", "must be positive and finite; it is [inf,"),
        (
            "1e10",
            "= [5.12e21, 4.44e10] N/m³ (k = 5.12e11, h = 2.22e11) is out of range",
        ),
    ] {
        let one = edit(weak, "\"0.2*k\"", &format!("\"{factor}*k\""));
        let cell = edit(
            FLEMISH,
            "half = [\"a3\", \"b\"]",
            &format!("half = [\"a3\", \"b\"]\nstiffness = [\"{factor}*k\", \"0.2*h\"]"),
        );
        for (text, contact) in [(one, "head"), (cell, "bed_sh")] {
            let packing = from_str_any(&text, Path::new("bond.toml")).expect("valid at k = h = 1");
            let err = match &packing {
                AnyPacking::Block(p) => p
                    .checked_discrete(&p.default_params(), &Material::PAPER)
                    .map(|_| ()),
                AnyPacking::Cell(c) => c.check(&c.default_params(), &Material::PAPER),
            }
            .expect_err("refused with the material")
            .to_string();
            assert!(
                err.contains(&format!("contact `{contact}`, field `stiffness`"))
                    && err.contains(rule),
                "{err}"
            );
        }
    }
}
