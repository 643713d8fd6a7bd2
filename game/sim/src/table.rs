//! The transition index table (the paper's figure 9(b)): the pose pairs a character may ask for.
//!
//! Each (from pose, to pose) pair has its divisor in ticks. A TOML file,
//! documented in `assets/README.md`:
//!
//! ```toml
//! rest = "rest"          # the reference pose's file stem
//! [[transition]]         # row 0
//! from = "idle_a"        # pose file stems, in the table's folder
//! to = "idle_b"
//! ticks = 60             # the divisor: steps at the simulation tick
//! interp = "linear"      # or "smooth" (D9): a pose library's rows say it
//! ```

use std::collections::BTreeMap;
use std::num::NonZeroU32;

use serde::Deserialize;
use toml::Spanned;

use crate::error::{FileError, Int, in_range, line_of, parse_toml, read_text};

/// The most ticks one transition may take (10 minutes at 60 Hz).
pub const MAX_TICKS: u32 = 36_000;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TableFile {
    rest: Spanned<String>,
    #[serde(default)]
    transition: Vec<RowFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RowFile {
    from: Spanned<String>,
    to: Spanned<String>,
    ticks: Spanned<Int>,
    #[serde(default)]
    interp: Option<Spanned<String>>,
}

/// One row: a transition a character may ask for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Row {
    /// Start pose (file stem).
    pub from: String,
    /// End pose (file stem).
    pub to: String,
    /// Steps at the simulation tick: the paper's divisor.
    pub ticks: NonZeroU32,
    /// Whether its in-between is smooth (`interp = "smooth"`, D9) rather
    /// than the paper's linear one (the default). A pose library's rows say
    /// it (`ossos import`); the demo's machines choose by state.
    pub smooth: bool,
    /// The line of the row's `from`.
    pub line: usize,
}

/// A parsed, checked index table.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IndexTable {
    /// The reference pose's stem.
    pub rest: String,
    /// The line of `rest`.
    pub rest_line: usize,
    /// Rows in file order; a row's index is its position.
    pub rows: Vec<Row>,
    /// Row index by from pose, then to pose: looked up by `&str`, no key
    /// built.
    by_pair: BTreeMap<String, BTreeMap<String, usize>>,
}

impl IndexTable {
    /// Parses a table; `pose_exists` says whether a pose stem names a file.
    ///
    /// Errors (file and line): TOML syntax, unknown or missing keys, a pose
    /// that does not exist, ticks outside 1..=[`MAX_TICKS`], a row that
    /// repeats an earlier (from, to) pair.
    pub fn parse(
        path: &str,
        text: &str,
        pose_exists: &dyn Fn(&str) -> bool,
    ) -> Result<IndexTable, FileError> {
        let at = |offset: usize, message: String| FileError::new(path, line_of(text, offset), message);
        let file: TableFile = parse_toml(path, text)?;
        if !pose_exists(file.rest.get_ref()) {
            return Err(at(
                file.rest.span().start,
                format!("rest pose '{}' has no file", file.rest.get_ref()),
            ));
        }
        let mut rows = Vec::with_capacity(file.transition.len());
        let mut by_pair: BTreeMap<String, BTreeMap<String, usize>> = BTreeMap::new();
        for r in file.transition {
            for pose in [&r.from, &r.to] {
                if !pose_exists(pose.get_ref()) {
                    return Err(at(
                        pose.span().start,
                        format!("pose '{}' has no file", pose.get_ref()),
                    ));
                }
            }
            let ticks = in_range(path, text, "ticks", &r.ticks, (1, MAX_TICKS))?;
            let smooth = match r.interp.as_ref().map(|i| (i.get_ref().as_str(), i.span().start)) {
                None | Some(("linear", _)) => false,
                Some(("smooth", _)) => true,
                Some((other, at_)) => {
                    return Err(at(
                        at_,
                        format!(
                            "interp is 'linear' or 'smooth', not '{}'",
                            engine::escape::escape(other)
                        ),
                    ));
                }
            };
            let ticks = NonZeroU32::new(ticks).unwrap_or(NonZeroU32::MIN);
            let line = line_of(text, r.from.span().start);
            let pair = (r.from.into_inner(), r.to.into_inner());
            if let Some(&first) = by_pair.get(&pair.0).and_then(|to| to.get(&pair.1)) {
                let first: &Row = &rows[first];
                return Err(FileError::new(
                    path,
                    line,
                    format!(
                        "transition {} -> {} repeats the row at line {}",
                        pair.0, pair.1, first.line
                    ),
                ));
            }
            by_pair
                .entry(pair.0.clone())
                .or_default()
                .insert(pair.1.clone(), rows.len());
            rows.push(Row {
                from: pair.0,
                to: pair.1,
                ticks,
                smooth,
                line,
            });
        }
        Ok(IndexTable {
            rest_line: line_of(text, file.rest.span().start),
            rest: file.rest.into_inner(),
            rows,
            by_pair,
        })
    }

    /// Reads the table at `path` (at most `max_bytes`); its poses are the
    /// point files of its folder (`STEM.pts`).
    pub fn load(path: &std::path::Path, max_bytes: u64) -> Result<IndexTable, FileError> {
        let text = read_text(path, max_bytes)?;
        let dir = path.parent().unwrap_or(std::path::Path::new("."));
        let exists = |pose: &str| {
            engine::skeleton::is_valid_name(pose) && engine::file::is_file(&dir.join(format!("{pose}.pts")))
        };
        IndexTable::parse(&path.display().to_string(), &text, &exists)
    }

    /// The first line naming pose `stem`: `rest`'s, or the first row's
    /// with it; 0 for a pose the table does not name.
    #[must_use]
    pub fn line_of_pose(&self, stem: &str) -> usize {
        if stem == self.rest {
            return self.rest_line;
        }
        self.rows
            .iter()
            .find(|r| r.from == stem || r.to == stem)
            .map_or(0, |r| r.line)
    }

    /// The row index of (from, to): the paper's table lookup.
    #[must_use]
    pub fn index(&self, from: &str, to: &str) -> Option<usize> {
        self.by_pair.get(from)?.get(to).copied()
    }

    /// Every pose stem the table names, the rest pose included, sorted.
    #[must_use]
    pub fn poses(&self) -> Vec<&str> {
        let mut v: Vec<&str> = std::iter::once(self.rest.as_str())
            .chain(self.rows.iter().flat_map(|r| [r.from.as_str(), r.to.as_str()]))
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<IndexTable, FileError> {
        IndexTable::parse("t.toml", text, &|p| ["rest", "a", "b"].contains(&p))
    }

    const GOOD: &str = "rest = \"rest\"\n\n[[transition]]\nfrom = \"a\"\nto = \"b\"\nticks = 10\n\n[[transition]]\nfrom = \"b\"\nto = \"a\"\nticks = 12\n";

    #[test]
    fn rows_are_indexed_in_file_order() {
        let t = parse(GOOD).unwrap();
        assert_eq!(t.index("a", "b"), Some(0));
        assert_eq!(t.index("b", "a"), Some(1));
        assert_eq!(t.index("a", "a"), None);
        assert_eq!(t.rows[1].ticks.get(), 12);
        assert_eq!(t.rows[1].line, 9);
        assert_eq!(t.poses(), vec!["a", "b", "rest"]);
        assert!(!t.rows[0].smooth, "linear unless the row says");
    }

    #[test]
    fn a_row_may_say_its_in_between() {
        let t = parse(&GOOD.replace("ticks = 12", "ticks = 12\ninterp = \"smooth\"")).unwrap();
        assert!(t.rows[1].smooth && !t.rows[0].smooth);
        let t = parse(&GOOD.replace("ticks = 12", "ticks = 12\ninterp = \"linear\"")).unwrap();
        assert!(!t.rows[1].smooth);
        let e = parse(&GOOD.replace("ticks = 12", "ticks = 12\ninterp = \"cubic\"")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.toml:12: interp is 'linear' or 'smooth', not 'cubic'"
        );
    }

    #[test]
    fn errors_name_the_line() {
        let e = parse(&GOOD.replace("to = \"b\"", "to = \"c\"")).unwrap_err();
        assert_eq!((e.line, e.message.as_str()), (5, "pose 'c' has no file"));
        let e = parse(&GOOD.replace("ticks = 12", "ticks = 0")).unwrap_err();
        assert_eq!(e.line, 11);
        let e = parse(&GOOD.replace("ticks = 12", "ticks = 99999999999")).unwrap_err();
        assert_eq!(e.line, 11);
        let e = parse(&GOOD.replace("from = \"b\"\nto = \"a\"", "from = \"a\"\nto = \"b\"")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.toml:9: transition a -> b repeats the row at line 4"
        );
        let e = parse(&GOOD.replace("ticks = 10", "ticks = 10\nspeed = 2")).unwrap_err();
        assert_eq!(e.line, 7, "{e}");
        let e = parse("rest = \"rest\"\n[[transition]]\nfrom = \"a\"\n").unwrap_err();
        assert!(e.message.contains("missing field"), "{e}");
        let e = parse("rest = \n").unwrap_err();
        assert_eq!(e.line, 1);
        let e = parse("rest = \"nope\"\n").unwrap_err();
        assert_eq!(e.line, 1);
    }
}
