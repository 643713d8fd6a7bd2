//! Loading the whole content at start-up (the paper's *leitura de arquivos*
//! and *criação de estruturas*): the skeleton and its poses, the index
//! table, a transition per table row, and each body with those
//! transitions' key frames handed to its joints.
//!
//! Layout under the assets folder: `skeleton/rest.pts`, `skeleton/*.pts`,
//! `skeleton/table.toml`, and `bodies/NAME/body.toml` per body.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use engine::animate::{Body, Keys};
use engine::model::Model;
use engine::{Pose, Skeleton, Transition};
use serde::Deserialize;
use toml::Spanned;

use crate::error::{FileError, line_of, parse_toml, read_text};
use crate::sim::machine::Machine;
use crate::table::IndexTable;

/// Largest TOML file read.
pub const MAX_TOML_BYTES: u64 = 1 << 20;

/// A body definition file, `body.toml`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BodyFile {
    /// The skeleton's reference point file whose poses drive the body.
    skeleton: Spanned<String>,
    /// The model's OBJ.
    model: Spanned<String>,
    /// The model's own point file (its proportions, D6).
    points: Spanned<String>,
    /// Labels worn by default.
    #[serde(default)]
    wears: Vec<Spanned<String>>,
}

/// A body ready to animate.
#[derive(Debug, Clone)]
pub struct BodyContent {
    /// The folder name.
    pub name: String,
    /// The model bound to the skeleton.
    pub body: Body,
    /// Key frames per table row, for this body's joints.
    pub keys: Vec<Keys>,
    /// Labels worn by default.
    pub wears: Vec<String>,
}

/// Loads and checks a `body.toml` (and the files it names) against nothing
/// but themselves and the skeleton it names.
pub fn load_body(path: &Path) -> Result<(String, Body, Vec<String>), FileError> {
    let shown = path.display().to_string();
    let text = read_text(path, MAX_TOML_BYTES)?;
    let file: BodyFile = parse_toml(&shown, &text)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let skeleton = Skeleton::load(&dir.join(file.skeleton.get_ref()))?;
    let model = Model::load(&dir.join(file.model.get_ref()), &dir.join(file.points.get_ref()))?;
    let body = Body::new(model, &skeleton)?;
    let labels = body.model.labels();
    let mut wears = Vec::new();
    for w in &file.wears {
        if !labels.contains(&w.get_ref().as_str()) {
            return Err(FileError::new(
                &shown,
                line_of(&text, w.span().start),
                format!(
                    "the model has no parts labelled '{}' (it has: {})",
                    w.get_ref(),
                    labels.join(", ")
                ),
            ));
        }
        wears.push(w.get_ref().clone());
    }
    let name = dir
        .file_name()
        .map_or_else(|| "body".to_owned(), |n| n.to_string_lossy().into_owned());
    Ok((name, body, wears))
}

/// Loads every `*.toml` of `dir` as a state machine checked against
/// `table`, sorted by name.
pub fn load_machines(dir: &Path, table: &IndexTable) -> Result<Vec<Machine>, FileError> {
    let shown = dir.display().to_string();
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| FileError::new(&shown, 0, format!("cannot read: {e}")))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files.iter().map(|p| load_machine(p, table)).collect()
}

/// Loads one state machine checked against `table`.
pub fn load_machine(path: &Path, table: &IndexTable) -> Result<Machine, FileError> {
    let text = read_text(path, MAX_TOML_BYTES)?;
    let name = path
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    Machine::parse(&path.display().to_string(), &name, &text, table)
}

/// Everything the game plays.
#[derive(Debug, Clone)]
pub struct Content {
    /// The assets folder.
    pub root: PathBuf,
    /// The biped skeleton (reference pose).
    pub skeleton: Skeleton,
    /// Canonical poses by file stem.
    pub poses: BTreeMap<String, Pose>,
    /// The transition index table.
    pub table: IndexTable,
    /// One transition per table row.
    pub transitions: Vec<Transition>,
    /// The bodies, sorted by name.
    pub bodies: Vec<BodyContent>,
    /// The state machines (`machines/*.toml`), sorted by name.
    pub machines: Vec<Machine>,
}

impl Content {
    /// Loads the content under `assets`. Every error names its file and
    /// line.
    pub fn load(assets: &Path) -> Result<Content, FileError> {
        let dir = assets.join("skeleton");
        let table = IndexTable::load(&dir.join("table.toml"), MAX_TOML_BYTES)?;
        let skeleton = Skeleton::load(&dir.join(format!("{}.pts", table.rest)))?;
        let mut poses = BTreeMap::new();
        for name in table.poses() {
            let pose = Skeleton::load(&dir.join(format!("{name}.pts")))?;
            poses.insert(name.to_owned(), Pose::from_skeleton(&skeleton, &pose)?);
        }
        let transitions: Vec<Transition> = table
            .rows
            .iter()
            .map(|r| Transition::between(&poses[&r.from], &poses[&r.to], r.ticks))
            .collect();
        let mut body_files: Vec<PathBuf> = std::fs::read_dir(assets.join("bodies"))
            .map_err(|e| {
                FileError::new(
                    assets.join("bodies").display().to_string(),
                    0,
                    format!("cannot read: {e}"),
                )
            })?
            .filter_map(|e| e.ok().map(|e| e.path().join("body.toml")))
            .filter(|p| p.is_file())
            .collect();
        body_files.sort();
        let mut bodies = Vec::new();
        for path in body_files {
            let (name, body, wears) = load_body(&path)?;
            let keys = transitions.iter().map(|t| body.keys(t)).collect();
            bodies.push(BodyContent {
                name,
                body,
                keys,
                wears,
            });
        }
        let machines = load_machines(&assets.join("machines"), &table)?;
        Ok(Content {
            root: assets.to_path_buf(),
            skeleton,
            poses,
            table,
            transitions,
            bodies,
            machines,
        })
    }

    /// The body named `name`.
    #[must_use]
    pub fn body(&self, name: &str) -> Option<&BodyContent> {
        self.bodies.iter().find(|b| b.name == name)
    }
}
