//! Files held in memory in place of a filesystem: the assets a browser build
//! carries inside its module ([`crate::file::mount`]).
//!
//! Paths are relative, `/`-separated, as the game names them
//! (`assets/skeleton/table.toml`); a folder is any proper prefix of a file's
//! path, so an empty folder cannot be held.

use std::collections::BTreeMap;
use std::path::{Component, Path, PathBuf};

/// A set of files by path.
#[derive(Debug, Default, Clone)]
pub struct Bundle {
    files: BTreeMap<String, &'static [u8]>,
}

/// `path` as the bundle keys it: its normal components joined by `/`, `.`
/// dropped and `..` taking back the component before it (a bundle has no
/// links, so `a/b/../c` is `a/c`); `None` for one that climbs above the
/// root or is absolute.
fn key(path: &Path) -> Option<String> {
    let mut parts = Vec::new();
    for c in path.components() {
        match c {
            Component::Normal(p) => parts.push(p.to_str()?),
            Component::CurDir => {}
            Component::ParentDir => {
                parts.pop()?;
            }
            Component::RootDir | Component::Prefix(_) => return None,
        }
    }
    Some(parts.join("/"))
}

impl Bundle {
    /// Holds `bytes` as the file `path` (a later one replaces it).
    pub fn insert(&mut self, path: &str, bytes: &'static [u8]) {
        if let Some(k) = key(Path::new(path)) {
            self.files.insert(k, bytes);
        }
    }

    /// The bytes of the file `path`, if held.
    #[must_use]
    pub fn get(&self, path: &Path) -> Option<&'static [u8]> {
        self.files.get(&key(path)?).copied()
    }

    /// Whether `path` is a folder of the bundle (the root `""` is one).
    #[must_use]
    pub fn is_dir(&self, path: &Path) -> bool {
        key(path).is_some_and(|k| {
            let prefix = if k.is_empty() { k } else { k + "/" };
            self.files
                .range(prefix.clone()..)
                .next()
                .is_some_and(|(f, _)| f.starts_with(&prefix))
        })
    }

    /// The entries of folder `dir`, sorted: each path (`dir` joined with the
    /// name) and whether it is a folder. `None` when `dir` is not a folder.
    #[must_use]
    pub fn entries(&self, dir: &Path) -> Option<Vec<(PathBuf, bool)>> {
        if !self.is_dir(dir) {
            return None;
        }
        let k = key(dir)?;
        let prefix = if k.is_empty() { k } else { k + "/" };
        let mut out: Vec<(PathBuf, bool)> = Vec::new();
        for f in self.files.range(prefix.clone()..).map(|(f, _)| f) {
            let Some(rest) = f.strip_prefix(&prefix) else {
                break;
            };
            let (name, is_dir) = rest.split_once('/').map_or((rest, false), |(n, _)| (n, true));
            if out
                .last()
                .is_none_or(|(p, _)| p.file_name() != Some(name.as_ref()))
            {
                out.push((dir.join(name), is_dir));
            }
        }
        Some(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bundle() -> Bundle {
        let mut b = Bundle::default();
        for f in [
            "assets/a.toml",
            "assets/sub/b.pts",
            "assets/sub/c.pts",
            "assets/z",
            "other/x",
        ] {
            b.insert(f, f.as_bytes());
        }
        b
    }

    #[test]
    fn files_are_found_by_any_spelling_of_their_path() {
        let b = bundle();
        assert_eq!(
            b.get(Path::new("assets/sub/b.pts")),
            Some(&b"assets/sub/b.pts"[..])
        );
        assert_eq!(
            b.get(Path::new("./assets//sub/b.pts")),
            Some(&b"assets/sub/b.pts"[..])
        );
        assert_eq!(b.get(Path::new("assets/sub")), None);
        assert_eq!(
            b.get(Path::new("assets/sub/../a.toml")),
            Some(&b"assets/a.toml"[..])
        );
        assert_eq!(b.get(Path::new("../assets/a.toml")), None);
        assert_eq!(b.get(Path::new("/assets/a.toml")), None);
    }

    #[test]
    fn folders_list_their_entries_once_in_order() {
        let b = bundle();
        let names = |d: &str| {
            b.entries(Path::new(d)).map(|e| {
                e.into_iter()
                    .map(|(p, dir)| format!("{}{}", p.display(), if dir { "/" } else { "" }))
                    .collect::<Vec<_>>()
            })
        };
        assert_eq!(
            names("assets").unwrap(),
            ["assets/a.toml", "assets/sub/", "assets/z"]
        );
        assert_eq!(
            names("assets/sub").unwrap(),
            ["assets/sub/b.pts", "assets/sub/c.pts"]
        );
        assert_eq!(names("").unwrap(), ["assets/", "other/"]);
        assert_eq!(names("assets/a.toml"), None);
        assert_eq!(names("asset"), None);
        assert!(b.is_dir(Path::new("assets/sub")) && !b.is_dir(Path::new("assets/su")));
    }
}
