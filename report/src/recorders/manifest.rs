//! The list of files a command wrote into an output folder, so that the next run into the same
//! folder replaces that run completely (no stale mix of two runs) and touches nothing else.
//!
//! [`Manifest::begin`] reads `DIR/`[`MANIFEST`] left by the previous run, removes exactly the
//! files it lists (regular files under `DIR`, by relative paths without `..`) and then the
//! sub-folders it lists if they are left empty, and notes what `DIR` holds; after the run
//! [`Manifest::finish`] lists every file that is new or was rewritten since, and writes the
//! manifest. Files the previous run did not write — yours, or a run of another command — are
//! never removed.

use std::collections::BTreeMap;
use std::path::{Component, Path, PathBuf};
use std::time::SystemTime;

/// The manifest's file name in the output folder.
pub const MANIFEST: &str = "written-files.txt";

const HEADER: &str = "# Files written here by the last `continuumnize simulate` run (paths relative to this folder).\n# The next run into this folder removes exactly these before it writes; nothing else is touched.\n";

/// What a previous run left and what the next one replaced.
#[derive(Debug)]
pub struct Manifest {
    dir: PathBuf,
    before: BTreeMap<PathBuf, (SystemTime, u64)>,
    /// How many files of the previous run were removed.
    pub removed: usize,
}

/// A listed path, if it is a plain relative path inside the folder.
fn inside(line: &str) -> Option<PathBuf> {
    let p = Path::new(line);
    (!line.is_empty() && p.components().all(|c| matches!(c, Component::Normal(_))))
        .then(|| p.to_path_buf())
}

/// Every regular file under `dir` (following no symbolic links), relative to `dir`.
fn files(dir: &Path) -> BTreeMap<PathBuf, (SystemTime, u64)> {
    let mut out = BTreeMap::new();
    let mut stack = vec![PathBuf::new()];
    while let Some(rel) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(dir.join(&rel)) else {
            continue;
        };
        for e in entries.flatten() {
            let Ok(meta) = std::fs::symlink_metadata(e.path()) else {
                continue;
            };
            let r = rel.join(e.file_name());
            if meta.is_dir() {
                stack.push(r);
            } else if meta.is_file() {
                let t = meta.modified().unwrap_or(SystemTime::UNIX_EPOCH);
                out.insert(r, (t, meta.len()));
            }
        }
    }
    out
}

impl Manifest {
    /// Removes the files of the run recorded in `dir`'s manifest (if any) and notes what is
    /// left. `dir` need not exist.
    pub fn begin(dir: &Path) -> std::io::Result<Manifest> {
        let mut removed = 0;
        if let Ok(text) = std::fs::read_to_string(dir.join(MANIFEST)) {
            let listed: Vec<PathBuf> = text
                .lines()
                .filter(|l| !l.starts_with('#'))
                .filter_map(inside)
                .collect();
            for rel in &listed {
                let path = dir.join(rel);
                if std::fs::symlink_metadata(&path).is_ok_and(|m| m.is_file()) {
                    std::fs::remove_file(&path)?;
                    removed += 1;
                }
            }
            // Then the sub-folders that held them, deepest first, only if now empty.
            let mut parents: Vec<PathBuf> = listed
                .iter()
                .flat_map(|r| r.ancestors().skip(1).map(Path::to_path_buf))
                .filter(|p| !p.as_os_str().is_empty())
                .collect();
            parents.sort_by_key(|p| std::cmp::Reverse(p.components().count()));
            parents.dedup();
            for p in parents {
                let _ = std::fs::remove_dir(dir.join(p));
            }
            std::fs::remove_file(dir.join(MANIFEST))?;
        }
        Ok(Manifest {
            dir: dir.to_path_buf(),
            before: files(dir),
            removed,
        })
    }

    /// The files written since [`Manifest::begin`] (new, or changed in time or size).
    pub fn written(&self) -> Vec<PathBuf> {
        files(&self.dir)
            .into_iter()
            .filter(|(p, s)| p != Path::new(MANIFEST) && self.before.get(p) != Some(s))
            .map(|(p, _)| p)
            .collect()
    }

    /// Writes the manifest of the files written since [`Manifest::begin`] (none: no manifest)
    /// and returns how many there are.
    pub fn finish(&self) -> Result<usize, continuumnize_formats::output::OutputError> {
        let written = self.written();
        if written.is_empty() {
            return Ok(0);
        }
        let mut text = HEADER.to_string();
        for p in &written {
            // Forward slashes on every platform, one path a line.
            let parts: Vec<String> = p
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            text += &parts.join("/");
            text.push('\n');
        }
        continuumnize_formats::output::write_atomic(&self.dir.join(MANIFEST), text.as_bytes())?;
        Ok(written.len())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_run_removes_only_the_first_runs_files() {
        let tmp =
            std::env::temp_dir().join(format!("continuumnize-manifest-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&tmp);
        std::fs::create_dir_all(&tmp).unwrap();
        std::fs::write(tmp.join("mine.txt"), "keep").unwrap();
        let m = Manifest::begin(&tmp).unwrap();
        assert_eq!(m.removed, 0);
        std::fs::create_dir_all(tmp.join("zeta-0")).unwrap();
        std::fs::write(tmp.join("zeta-0/energy.csv"), "a").unwrap();
        std::fs::write(tmp.join("damping.md"), "b").unwrap();
        assert_eq!(m.finish().unwrap(), 2);
        let listed = std::fs::read_to_string(tmp.join(MANIFEST)).unwrap();
        assert!(listed.contains("zeta-0/energy.csv\n") && !listed.contains("mine.txt"));
        // Second run: the first run's files and its emptied folder go, mine stays.
        let m = Manifest::begin(&tmp).unwrap();
        assert_eq!(m.removed, 2);
        assert!(!tmp.join("zeta-0").exists() && !tmp.join("damping.md").exists());
        assert!(tmp.join("mine.txt").exists());
        std::fs::write(tmp.join("summary.json"), "c").unwrap();
        assert_eq!(m.finish().unwrap(), 1);
        // Paths that leave the folder are ignored.
        std::fs::write(tmp.join(MANIFEST), "../outside\n/abs\nsummary.json\n").unwrap();
        let m = Manifest::begin(&tmp).unwrap();
        assert_eq!(m.removed, 1);
        assert!(tmp.join("mine.txt").exists());
        std::fs::remove_dir_all(&tmp).unwrap();
    }
}
