use continuumnize::packing_file;
use std::path::Path;

const BOND: &str = include_str!("../packings/toml/running-bond.toml");

fn show(label: &str, text: &str) {
    match packing_file::from_str(text, Path::new("bond.toml")) {
        Ok(p) => {
            use continuumnize::Packing;
            println!("{label}: OK {:?}", p.default_params())
        }
        Err(e) => println!("{label}:\n{e}\n--- problems {:?}", e.problems),
    }
}

#[test]
fn explore() {
    let cases: Vec<(&str, String)> = vec![
        ("base", BOND.to_string()),
        (
            "colour",
            BOND.replacen("name = \"head\"", "name = \"head\"\ncolour = 1", 1),
        ),
        (
            "top unknown",
            BOND.replacen("dim = 2", "dim = 2\nshape = 1", 1),
        ),
        (
            "block unknown",
            BOND.replacen("[block]", "[block]\nsphere = 1", 1),
        ),
        ("dim str", BOND.replacen("dim = 2 ", "dim = \"2\"", 1)),
        ("dim float", BOND.replacen("dim = 2 ", "dim = 2.0", 1)),
        (
            "open str",
            BOND.replacen("dim = 2 ", "dim = 2\nopen = \"yes\"", 1),
        ),
        (
            "r str",
            BOND.replacen("r = [\"a1\", \"0\"]", "r = \"a1\"", 1),
        ),
        (
            "r bool",
            BOND.replacen("r = [\"a1\", \"0\"]", "r = [true, \"0\"]", 1),
        ),
        (
            "r table",
            BOND.replacen("r = [\"a1\", \"0\"]", "r = [{x = 1}, \"0\"]", 1),
        ),
        ("param bool", BOND.replacen("b = 0.02", "b = true", 1)),
        ("param arr", BOND.replacen("b = 0.02", "b = [1]", 1)),
        ("param inf", BOND.replacen("b = 0.02", "b = inf", 1)),
        ("param nan", BOND.replacen("b = 0.02", "b = nan", 1)),
        (
            "r inf",
            BOND.replacen("r = [\"a1\", \"0\"]", "r = [inf, \"0\"]", 1),
        ),
        ("syntax", BOND.replacen("dim = 2 ", "dim = = 2", 1)),
        (
            "unterminated",
            BOND.replacen("name = \"head\"", "name = \"head", 1),
        ),
        ("dup key", BOND.replacen("dim = 2 ", "dim = 2\ndim = 3", 1)),
        (
            "missing name",
            BOND.replacen("name = \"running-bond\"", "", 1),
        ),
        (
            "missing contact half",
            BOND.replacen("half = [\"a2\", \"b\"]           # b_t, b_s", "", 1),
        ),
        (
            "no contact",
            BOND.split("[[contact]]").next().unwrap().to_string(),
        ),
        (
            "no params",
            BOND.replacen("a1 = 0.03", "", 1)
                .replacen("a2 = 0.015", "", 1)
                .replacen("b = 0.02", "", 1),
        ),
        (
            "orders",
            BOND.replacen("dim = 2 ", "dim = 2\norders = [2, 3, -4, 202]", 1),
        ),
        (
            "orders str",
            BOND.replacen("dim = 2 ", "dim = 2\norders = [\"2\"]", 1),
        ),
        (
            "sqrt param",
            BOND.replacen("b = 0.02", "b = 0.02\nsqrt = 1", 1),
        ),
        (
            "bad param name",
            BOND.replacen("b = 0.02", "b = 0.02\n\"a b\" = 1", 1),
        ),
        (
            "param order",
            BOND.replacen("a1 = 0.03", "z = 1\na1 = 0.03", 1),
        ),
        (
            "hex",
            BOND.replacen("n = [\"1\", \"0\"]", "n = [0x1, 0]", 1),
        ),
        (
            "float",
            BOND.replacen("n = [\"1\", \"0\"]", "n = [1.0, 0e0]", 1),
        ),
        ("float exp", BOND.replacen("a1 = 0.03", "a1 = 3e-2", 1)),
        (
            "big exp",
            BOND.replacen("a1 = 0.03", "a1 = \"1e-2147483648\"", 1),
        ),
        (
            "dim big",
            BOND.replacen("dim = 2 ", "dim = 99999999999999999999", 1),
        ),
        ("empty", String::new()),
        ("huge float", BOND.replacen("a1 = 0.03", "a1 = 1e400", 1)),
        ("tiny float", BOND.replacen("a1 = 0.03", "a1 = 1e-400", 1)),
        (
            "orders empty",
            BOND.replacen("dim = 2 ", "dim = 2\norders = []", 1),
        ),
        (
            "big exponent int",
            BOND.replacen("a1 = 0.03", "a1 = \"3e-2147483647\"", 1),
        ),
        (
            "bad number",
            BOND.replacen("a1 = 0.03", "a1 = \"0.0.3\"", 1),
        ),
        (
            "mid exp",
            BOND.replacen("a1 = 0.03", "a1 = \"3e-20000\"", 1),
        ),
        ("garbage", "\u{0}\u{1}".to_string()),
        (
            "name empty",
            BOND.replacen("name = \"running-bond\"", "name = \"\"", 1),
        ),
        (
            "contact name bad",
            BOND.replacen("name = \"head\"", "name = \"he ad\"", 1),
        ),
    ];
    for (l, t) in cases {
        let r = std::panic::catch_unwind(|| show(l, &t));
        if r.is_err() {
            println!("{l}: PANIC");
        }
    }
}
