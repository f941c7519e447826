//! Resolving what a user names — a built-in packing or a packing TOML file — to a packing.

use continuumnize_runtime::AnyPacking;
use continuumnize_runtime::packing_file::{self, PackingFileError};
use std::path::{Path, PathBuf};

/// Why a name does not resolve to a packing.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ResolveError {
    /// Neither a built-in name nor a `.toml` file or an existing path.
    #[error(
        "unknown packing `{name}` (built-in: {}; or give a .toml file)",
        crate::names().join(", ")
    )]
    Unknown {
        /// The name as given.
        name: String,
    },
    /// The packing file cannot be read or is invalid (one line per problem).
    #[error(transparent)]
    File(#[from] PackingFileError),
}

/// A built-in packing of either kind by `name`, else the packing TOML file `name` (relative to
/// `base_dir` unless absolute; `Path::new("")` leaves it as given, i.e. relative to the working
/// directory).
///
/// A name is taken as a file when it ends in `.toml` or names an existing path.
pub fn resolve_any(name: &str, base_dir: &Path) -> Result<AnyPacking, ResolveError> {
    if let Some(p) = crate::builtin_any(name) {
        return Ok(p);
    }
    let path = if Path::new(name).is_absolute() {
        PathBuf::from(name)
    } else {
        base_dir.join(name)
    };
    if name.ends_with(".toml") || path.exists() {
        return Ok(packing_file::load_any(&path)?);
    }
    Err(ResolveError::Unknown {
        name: name.to_string(),
    })
}

/// [`resolve_any`] in the shape of the simulator's scene resolver (`rbsm::check::Resolver`):
/// packings of either kind, files relative to the scene's directory, and the problems one line
/// joined by `; `.
pub fn resolve_for_scene(name: &str, scene_dir: &Path) -> Result<AnyPacking, String> {
    resolve_any(name, scene_dir).map_err(|e| match e {
        ResolveError::Unknown { name } => format!(
            "unknown packing `{name}` (built-in: {}; or a packing .toml file relative to the scene)",
            crate::names().join(", ")
        ),
        ResolveError::File(f) => f.to_string().replace('\n', "; "),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_in_names_then_files() {
        let p = resolve_any("stack-bond", Path::new("/nowhere")).unwrap();
        assert_eq!(p.name(), "stack-bond");

        let dir = tempfile::TempDir::new().unwrap();
        let twin = crate::TOML_TWINS[0].1;
        std::fs::write(dir.path().join("mine.toml"), twin).unwrap();
        let p = resolve_any("mine.toml", dir.path()).unwrap();
        assert_eq!(p.name(), "running-bond");
        let abs = dir.path().join("mine.toml");
        let p = resolve_any(abs.to_str().unwrap(), Path::new("/elsewhere")).unwrap();
        assert_eq!(p.name(), "running-bond");
        // A path without the extension is a file when it exists.
        std::fs::write(dir.path().join("bond"), twin).unwrap();
        assert!(resolve_any("bond", dir.path()).is_ok());
    }

    #[test]
    fn errors_name_the_packing_or_the_file() {
        let e = resolve_any("nope", Path::new("")).err().unwrap();
        assert_eq!(
            e.to_string(),
            "unknown packing `nope` (built-in: running-bond, stack-bond, running-bond-wall, \
             multi-leaf-wall, running-bond-weak-head, flemish-bond, english-bond, basket-weave, \
             hexagonal, herringbone, flemish-wall; or give a .toml file)"
        );
        let e = resolve_any("nope.toml", Path::new("")).err().unwrap();
        assert!(matches!(e, ResolveError::File(_)));
        assert!(e.to_string().starts_with("nope.toml: cannot read: "), "{e}");

        let dir = tempfile::TempDir::new().unwrap();
        std::fs::write(dir.path().join("bad.toml"), "name = 3\n").unwrap();
        let e = resolve_for_scene("bad.toml", dir.path()).err().unwrap();
        assert!(
            e.contains("bad.toml: invalid TOML at line 1, column 8"),
            "{e}"
        );
        let e = resolve_for_scene("nope", dir.path()).err().unwrap();
        assert!(
            e.ends_with("or a packing .toml file relative to the scene)"),
            "{e}"
        );
        // The adapter has the simulator's resolver type (`rbsm::check::Resolver`).
        type SceneResolver<'a> = &'a dyn Fn(&str, &Path) -> Result<AnyPacking, String>;
        let _: SceneResolver<'_> = &resolve_for_scene;
    }
}
