//! Every packing file of `packings/toml/` validates, and the several-block bonds are of the
//! several-block kind (the one-block ones keep the one-block engine).

use continuumnize_runtime::AnyPacking;
use continuumnize_runtime::packing_file::load_any;
use std::path::Path;

fn load(name: &str) -> AnyPacking {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("toml")
        .join(format!("{name}.toml"));
    match load_any(&path) {
        Ok(p) => p,
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn the_several_block_bonds_validate_as_cells() {
    for name in [
        "flemish-bond",
        "english-bond",
        "basket-weave",
        "hexagonal",
        "herringbone",
        "flemish-wall",
    ] {
        let p = load(name);
        assert!(matches!(p, AnyPacking::Cell(_)), "{name}");
        assert_eq!(p.name(), name);
    }
}

#[test]
fn the_one_block_files_keep_the_one_block_engine() {
    for name in [
        "running-bond",
        "stack-bond",
        "running-bond-wall",
        "multi-leaf-wall",
        "running-bond-weak-head",
    ] {
        assert!(matches!(load(name), AnyPacking::Block(_)), "{name}");
    }
}
