//! Loading the content at start-up (the paper's *leitura de arquivos* and *criação de estruturas*).
//!
//! The skeleton and its poses, the index table, a transition per table row (its
//! key frames), the bodies' proportions and the state machines. Meshes and
//! fonts are the game's: it reads them for drawing, the simulation never does.
//!
//! Layout under the assets folder: `skeleton/rest.pts`, `skeleton/*.pts`,
//! `skeleton/table.toml`, and `bodies/NAME/body.toml` per body.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use engine::sequence::{End, Sequence};
use engine::transition::Baked;
use engine::{Pose, Skeleton, Transition};

use crate::body::BodyDef;
use crate::error::{FileError, MAX_TOML_BYTES, named_by, read_text};
use crate::machine::{Interp, Machine};
use crate::table::IndexTable;

/// The index table's file under the content's folder.
pub const TABLE: &str = "skeleton/table.toml";

/// Loads every `*.toml` of `dir` as a state machine checked against
/// `table`, sorted by name.
pub fn load_machines(dir: &Path, table: &IndexTable) -> Result<Vec<Machine>, FileError> {
    let files: Vec<PathBuf> = engine::file::entries(dir)?
        .into_iter()
        .map(|(p, _)| p)
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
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
    /// The bodies (`bodies/*/body.toml`), sorted by folder name.
    pub bodies: Vec<BodyDef>,
    /// The state machines (`machines/*.toml`), sorted by name.
    pub machines: Vec<Machine>,
    /// Per machine, per state: the smooth sequence through its poses (D9)
    /// for smooth states of two poses or more.
    pub sequences: Vec<Vec<Option<Sequence>>>,
    /// Per machine: which skeleton joints its upper layer drives (D11).
    pub uppers: Vec<Vec<bool>>,
    /// Every step of each table row and of each smooth segment, sampled
    /// once ([`Steps`]).
    pub steps: Steps,
}

/// Every step of the transitions the machines play, sampled once at load.
///
/// The table's rows and the smooth sequences' segments, as [`Baked`] (the bits
/// of sampling as they play), so stepping a crowd through them is a read. A
/// transition whose steps would pass [`Steps::EACH`] rotations, or what is left
/// of [`Steps::ALL`] at its turn (rows first, then segments, in order), is
/// sampled as it plays.
#[derive(Debug, Clone, Default)]
pub struct Steps {
    /// Per table row.
    pub rows: Vec<Option<Arc<Baked>>>,
    /// Per machine, per state, per segment of its smooth sequence (none
    /// for other states).
    pub segments: Vec<Vec<Vec<Option<Arc<Baked>>>>>,
}

impl Steps {
    /// The most rotations one transition's steps may hold (2 MiB).
    pub const EACH: usize = 1 << 16;
    /// The most rotations the content's steps may hold in all (32 MiB).
    pub const ALL: usize = 1 << 20;

    fn of(transitions: &[Transition], sequences: &[Vec<Option<Sequence>>]) -> Steps {
        let mut left = Steps::ALL;
        let mut bake = |tr: &Transition| {
            let baked = Baked::new(tr, Steps::EACH.min(left))?;
            left -= baked.len();
            Some(Arc::new(baked))
        };
        let rows = transitions.iter().map(&mut bake).collect();
        let segments = sequences
            .iter()
            .map(|states| {
                states
                    .iter()
                    .map(|seq| seq.iter().flat_map(|s| s.transitions()).map(&mut bake).collect())
                    .collect()
            })
            .collect();
        Steps { rows, segments }
    }
}

impl Content {
    /// Loads the content under `assets`. Every error names its file and
    /// line.
    pub fn load(assets: &Path) -> Result<Content, FileError> {
        let table_path = assets.join(TABLE);
        let dir = table_path.parent().unwrap_or(assets).to_path_buf();
        let table = IndexTable::load(&table_path, MAX_TOML_BYTES)?;
        let shown = table_path.display().to_string();
        if let Some(row) = table.rows.iter().find(|r| r.smooth) {
            return Err(FileError::new(
                &shown,
                row.line,
                "a smooth row is a pose library's (ossos import); the demo's machines make a state smooth (interp = \"smooth\" on the state)",
            ));
        }
        let load_pose = |stem: &str| {
            let file = format!("{stem}.pts");
            Skeleton::load(&dir.join(&file))
                .map_err(|e| named_by(e, &shown, table.line_of_pose(stem), "pose", &file))
        };
        let skeleton = load_pose(&table.rest)?;
        let mut poses = BTreeMap::new();
        for name in table.poses() {
            let pose = load_pose(name)?;
            poses.insert(name.to_owned(), Pose::from_skeleton(&skeleton, &pose)?);
        }
        let transitions: Vec<Transition> = table
            .rows
            .iter()
            .map(|r| Transition::between(&poses[&r.from], &poses[&r.to], r.ticks))
            .collect();
        let body_files: Vec<PathBuf> = engine::file::entries(&assets.join("bodies"))?
            .into_iter()
            .map(|(p, _)| p.join("body.toml"))
            .filter(|p| engine::file::is_file(p))
            .collect();
        let bodies = body_files
            .iter()
            .map(|p| BodyDef::load(p))
            .collect::<Result<Vec<_>, _>>()?;
        let machines = load_machines(&assets.join("machines"), &table)?;
        log::debug!(
            "content {}: {} joints, {} poses, {} table rows, bodies [{}], machines [{}]",
            assets.display(),
            skeleton.len(),
            poses.len(),
            table.rows.len(),
            bodies
                .iter()
                .map(|b| b.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            machines
                .iter()
                .map(|m| m.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
        );
        let dir = assets.join("machines");
        let sequences = machines
            .iter()
            .map(|m| state_sequences(&dir, m, &poses, &table))
            .collect::<Result<Vec<_>, _>>()?;
        let uppers = machines
            .iter()
            .map(|m| upper_joints(&dir, m, &skeleton))
            .collect::<Result<Vec<_>, _>>()?;
        let steps = Steps::of(&transitions, &sequences);
        Ok(Content {
            root: assets.to_path_buf(),
            skeleton,
            poses,
            table,
            transitions,
            bodies,
            machines,
            sequences,
            uppers,
            steps,
        })
    }

    /// The body named `name`.
    #[must_use]
    pub fn body(&self, name: &str) -> Option<&BodyDef> {
        self.bodies.iter().find(|b| b.name == name)
    }
}

/// The smooth sequence of every smooth state of `machine` with two poses or more.
///
/// Through its poses, closed when it loops, each segment lasting its table
/// row's divisor; a one-shot's ends at rest where it eases.
fn state_sequences(
    dir: &Path,
    machine: &Machine,
    poses: &BTreeMap<String, Pose>,
    table: &IndexTable,
) -> Result<Vec<Option<Sequence>>, FileError> {
    let path = dir.join(format!("{}.toml", machine.name)).display().to_string();
    machine
        .states
        .iter()
        .map(|s| {
            if s.interp != Interp::Smooth || s.poses.len() < 2 {
                return Ok(None);
            }
            let n = s.poses.len();
            let segments = if s.looping { n } else { n - 1 };
            let mut divisors = Vec::with_capacity(segments);
            for i in 0..segments {
                let (a, b) = (&s.poses[i], &s.poses[(i + 1) % n]);
                let row = table.index(a, b).ok_or_else(|| {
                    FileError::new(
                        &path,
                        s.line,
                        format!("asks for the transition {a} -> {b}, which the table lacks"),
                    )
                })?;
                divisors.push(table.rows[row].ticks);
            }
            let list: Vec<&Pose> = s.poses.iter().map(|p| &poses[&**p]).collect();
            let end = |ease: bool| if ease { End::Ease } else { End::Natural };
            Sequence::new(
                &list,
                &divisors,
                s.looping,
                end(s.ease.eases_in()),
                end(s.ease.eases_out()),
            )
            .map(Some)
            .map_err(|e| FileError::new(&path, s.line, format!("state '{}': {e}", s.name)))
        })
        .collect()
}

/// Which joints the upper layer of `machine` drives: its `upper` joint and
/// every joint below it.
fn upper_joints(dir: &Path, machine: &Machine, skeleton: &Skeleton) -> Result<Vec<bool>, FileError> {
    let (name, line) = &machine.upper;
    let root = skeleton.find(name).ok_or_else(|| {
        FileError::new(
            dir.join(format!("{}.toml", machine.name)).display().to_string(),
            *line,
            format!("the upper layer starts at '{name}', a joint the skeleton lacks"),
        )
    })?;
    Ok((0..skeleton.len())
        .map(|j| {
            let mut k = Some(j);
            while let Some(i) = k {
                if i == root {
                    return true;
                }
                k = skeleton.parent(i);
            }
            false
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_smooth_row_is_refused_with_its_file_and_line() {
        let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets");
        let table = std::fs::read_to_string(assets.join(TABLE)).unwrap();
        let (before, after) = table.split_once("ticks = ").unwrap();
        let smooth = format!("{before}interp = \"smooth\"\nticks = {after}");
        // A row is named by its first line, its `from`.
        let line = table.lines().position(|l| l.starts_with("from = ")).unwrap() + 1;
        let root = std::env::temp_dir().join(format!("ossos-smooth-row-{}", std::process::id()));
        std::fs::create_dir_all(root.join("skeleton")).unwrap();
        for file in std::fs::read_dir(assets.join("skeleton")).unwrap() {
            let file = file.unwrap().path();
            if file.extension().is_some_and(|e| e == "pts") {
                std::fs::copy(&file, root.join("skeleton").join(file.file_name().unwrap())).unwrap();
            }
        }
        std::fs::write(root.join(TABLE), smooth).unwrap();
        let Err(err) = Content::load(&root) else {
            panic!("a smooth row refused");
        };
        let _ = std::fs::remove_dir_all(&root);
        assert_eq!(
            err.to_string(),
            format!(
                "{}:{line}: a smooth row is a pose library's (ossos import); the demo's machines make a state smooth (interp = \"smooth\" on the state)",
                root.join(TABLE).display()
            )
        );
    }

    #[test]
    fn the_arena_plays_every_row_and_segment_from_its_steps() {
        let content = Content::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets")).unwrap();
        let steps = &content.steps;
        assert_eq!(steps.rows.len(), content.transitions.len());
        for (baked, tr) in steps.rows.iter().zip(&content.transitions) {
            assert_eq!(baked.as_ref().map(|b| b.divisor()), Some(tr.divisor().get()));
        }
        let mut segments = 0;
        for (m, states) in content.sequences.iter().enumerate() {
            for (s, seq) in states.iter().enumerate() {
                let baked = &steps.segments[m][s];
                let transitions = seq.as_ref().map_or(&[][..], Sequence::transitions);
                assert_eq!(baked.len(), transitions.len());
                assert!(baked.iter().all(Option::is_some));
                segments += baked.len();
            }
        }
        assert!(segments > 10, "{segments} smooth segments");
        let held: usize = steps
            .rows
            .iter()
            .chain(steps.segments.iter().flatten().flatten())
            .flatten()
            .map(|b| b.len())
            .sum();
        assert!(held <= Steps::ALL, "{held} rotations");
    }
}
