//! The one directory walk of the project.
//!
//! `ossos check` gathers the files it knows with it, and the replay header's
//! asset hash the files the simulation reads.

use std::path::{Path, PathBuf};

use crate::error::FileError;

/// Every file under `dir`, depth first, appended to `files`.
///
/// Each folder's entries come in sorted order (so output is deterministic).
/// Links to folders are not followed (a link cycle cannot hang the walk); links
/// to files are listed. A folder that cannot be read adds a `FOLDER:0: cannot read folder: ...`
/// error to `errors` and the walk goes on with the rest.
pub fn walk(dir: &Path, files: &mut Vec<PathBuf>, errors: &mut Vec<FileError>) {
    let entries = match engine::file::entries(dir) {
        Ok(entries) => entries,
        Err(e) => {
            errors.push(e);
            return;
        }
    };
    for (path, is_real_dir) in entries {
        if is_real_dir {
            walk(&path, files, errors);
        } else {
            files.push(path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn walks_depth_first_in_sorted_order_and_reports_missing_folders() {
        let root = std::env::temp_dir().join(format!("ossos-walk-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        std::fs::create_dir_all(root.join("b/c")).unwrap();
        for f in ["z.txt", "b/y.txt", "b/c/x.txt", "a.txt"] {
            std::fs::write(root.join(f), f).unwrap();
        }
        let (mut files, mut errors) = (Vec::new(), Vec::new());
        walk(&root, &mut files, &mut errors);
        walk(&root.join("missing"), &mut files, &mut errors);
        let rel: Vec<String> = files
            .iter()
            .map(|f| {
                f.strip_prefix(&root)
                    .unwrap()
                    .to_string_lossy()
                    .replace('\\', "/")
            })
            .collect();
        assert_eq!(rel, ["a.txt", "b/c/x.txt", "b/y.txt", "z.txt"]);
        assert_eq!(errors.len(), 1);
        let shown = errors[0].to_string();
        assert!(shown.contains("missing:0: cannot read folder:"), "{shown}");
        std::fs::remove_dir_all(&root).unwrap();
    }
}
