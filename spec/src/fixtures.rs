//! Test fixtures shared by the unit tests of several modules.

use crate::model::{RawBlock, RawContact, RawDescription, RawShape};

/// The expressions as strings.
pub fn v(xs: &[&str]) -> Vec<String> {
    xs.iter().map(|s| s.to_string()).collect()
}

/// A contact of half-sizes (a, b) from `from` to `to` with frame n, t.
pub fn contact(name: &str, from: &str, to: &str, n: &[&str], t: &[&str]) -> RawContact {
    RawContact {
        name: name.into(),
        from: Some(from.into()),
        to: Some(to.into()),
        n: v(n),
        t: v(t),
        half: v(&["a", "b"]),
        ..Default::default()
    }
}

/// Two squares stacked in a cell of 2a × 4a.
pub fn squares() -> RawDescription {
    let cuboid = |name: &str, at: &[&str]| RawBlock {
        name: name.into(),
        shape: RawShape::Cuboid(v(&["a", "a", "b"])),
        at: Some(v(at)),
        rho: None,
    };
    RawDescription {
        name: "squares".into(),
        dim: 2,
        params: vec![("a".into(), "0.05".into()), ("b".into(), "0.02".into())],
        blocks: vec![cuboid("lower", &["0", "0"]), cuboid("upper", &["0", "2*a"])],
        lattice: Some(vec![v(&["2*a", "0"]), v(&["0", "4*a"])]),
        contacts: vec![
            contact("bed", "lower", "upper", &["0", "1"], &["-1", "0"]),
            RawContact {
                cell: Some(v(&["0", "1"])),
                ..contact("bed_up", "upper", "lower", &["0", "1"], &["-1", "0"])
            },
            RawContact {
                cell: Some(v(&["1", "0"])),
                ..contact("head_lo", "lower", "lower", &["1", "0"], &["0", "1"])
            },
            RawContact {
                d: Some(v(&["2*a", "0"])),
                ..contact("head_up", "upper", "upper", &["1", "0"], &["0", "1"])
            },
        ],
        ..Default::default()
    }
}
