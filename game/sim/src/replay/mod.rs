//! Deterministic replays: recording, replaying and verifying runs, and naming the first divergence.
//!
//! A recording holds a run's inputs with its state hashes.

pub mod format;

use std::io::Write;
use std::path::Path;

use engine::error::FileError;

use crate::content::Content;
use crate::files::walk;
use crate::fnv::Fnv1a;
use crate::hash::{character, feed};
use crate::input::TickInput;
use crate::world::{Character, TICK_HZ, World};
pub use format::{Checkpoint, FIELDS, InputRecord, Replay};

/// Largest asset file hashed for a replay's header (64 MiB, the cap of the
/// largest format the simulation reads).
pub const MAX_ASSET_BYTES: u64 = 64 << 20;

/// Ticks between checkpoints in recorded replays.
pub const HASH_EVERY: u64 = 60;

/// The hash of the asset files the simulation reads.
///
/// Their paths relative to the assets folder and their bytes, in sorted order:
/// the skeleton, poses and table, the bodies, the machines. A replay recorded
/// with other assets cannot be replayed.
pub fn assets_hash(assets: &Path) -> Result<u64, FileError> {
    let (mut files, mut errors) = (Vec::new(), Vec::new());
    for dir in ["skeleton", "bodies", "machines"] {
        walk(&assets.join(dir), &mut files, &mut errors);
    }
    if let Some(e) = errors.into_iter().next() {
        return Err(e);
    }
    files.sort();
    let mut h = Fnv1a::default();
    for f in &files {
        let rel = f
            .strip_prefix(assets)
            .unwrap_or(f)
            .to_string_lossy()
            .replace('\\', "/");
        let bytes = engine::file::read_bytes(f, MAX_ASSET_BYTES)?;
        h.str(&rel);
        h.u64(bytes.len() as u64);
        h.bytes(&bytes);
    }
    Ok(h.finish())
}

/// The field fingerprints of one character, in the order of [`FIELDS`].
///
/// Each is the fold of its group's hash ([`crate::hash::feed`]).
#[must_use]
pub fn field_prints(c: &Character) -> [u16; 7] {
    std::array::from_fn(|group| {
        let mut h = Fnv1a::default();
        feed(&mut h, c, group);
        format::fold16(h.finish())
    })
}

/// Records a run: call [`Recorder::tick`] after every step.
#[derive(Debug, Clone)]
pub struct Recorder {
    replay: Replay,
    last: Option<TickInput>,
}

impl Recorder {
    /// A recorder for a world starting now with `seed` on these assets.
    #[must_use]
    pub fn new(seed: u64, assets: u64, characters: usize) -> Recorder {
        Recorder {
            replay: Replay {
                tick_hz: TICK_HZ,
                seed,
                assets,
                characters,
                hash_every: HASH_EVERY,
                ticks: 0,
                inputs: Vec::new(),
                prints: Vec::new(),
                checks: Vec::new(),
                end_hash: 0,
                complete: true,
            },
            last: None,
        }
    }

    /// Notes the step that produced `world`'s current tick with `input`.
    pub fn tick(&mut self, world: &World, input: TickInput) {
        if self.last != Some(input) {
            self.replay.inputs.push(InputRecord {
                tick: world.tick,
                move_x: input.move_x,
                move_y: input.move_y,
                yaw: input.yaw,
                buttons: input.buttons,
            });
            self.last = Some(input);
        }
        let hash = world.state_hash();
        self.replay.prints.push(format::fold16(hash));
        self.replay.ticks = world.tick;
        self.replay.end_hash = hash;
        if world.tick.is_multiple_of(HASH_EVERY) {
            self.replay.checks.push(Checkpoint {
                tick: world.tick,
                hash,
                fields: world.characters.iter().map(field_prints).collect(),
            });
        }
    }

    /// The replay so far.
    #[must_use]
    pub fn replay(&self) -> &Replay {
        &self.replay
    }
}

/// `replay`, read from `path`, if it holds its end.
///
/// A recording cut short (killed before its end, [`Replay::complete`] false) is
/// an error at line 0 saying how many ticks it holds up to its last checkpoint.
pub fn complete(path: &Path, replay: &Replay) -> Result<(), FileError> {
    if replay.complete {
        return Ok(());
    }
    Err(FileError::new(
        path.display().to_string(),
        0,
        format!(
            "the recording was cut short (it has no end): it holds {} ticks up to its last checkpoint",
            replay.ticks
        ),
    ))
}

/// A recording written to its file as it runs.
///
/// The header at once, each block of [`HASH_EVERY`] ticks written and flushed
/// as its checkpoint is taken, the end and the checksum by [`finish`](Self::finish).
/// A run killed midway leaves a file that reads up to its last checkpoint
/// ([`Replay::parse`], `complete == false`).
#[derive(Debug)]
pub struct RecordFile {
    recorder: Recorder,
    out: std::io::BufWriter<std::fs::File>,
    path: String,
    checksum: Fnv1a,
    blocks: usize,
}

impl RecordFile {
    /// Creates (or truncates) `path` and writes the header. Errors (it
    /// cannot be created or written) are at line 0 of `path`.
    pub fn create(path: &Path, recorder: Recorder) -> Result<RecordFile, FileError> {
        let shown = path.display().to_string();
        let file = std::fs::File::create(path)
            .map_err(|e| FileError::new(&shown, 0, format!("cannot write: {e}")))?;
        let mut rec = RecordFile {
            out: std::io::BufWriter::new(file),
            path: shown,
            checksum: Fnv1a::default(),
            blocks: 0,
            recorder,
        };
        let header = rec.recorder.replay.header_text();
        rec.write(&header)?;
        rec.flush()?;
        Ok(rec)
    }

    /// [`Recorder::tick`], then writes and flushes the block a checkpoint
    /// just closed.
    pub fn tick(&mut self, world: &World, input: TickInput) -> Result<(), FileError> {
        self.recorder.tick(world, input);
        if world.tick.is_multiple_of(HASH_EVERY) {
            self.write_blocks(self.recorder.replay.prints.len() / HASH_EVERY as usize)?;
            self.flush()?;
        }
        Ok(())
    }

    /// Writes what is left (the last, short block), the end and the
    /// checksum; returns the replay recorded.
    pub fn finish(mut self) -> Result<Replay, FileError> {
        self.write_blocks(self.recorder.replay.blocks())?;
        let end = self.recorder.replay.end_text();
        self.write(&end)?;
        let checksum = format!("checksum {:016x}\n", self.checksum.finish());
        self.out
            .write_all(checksum.as_bytes())
            .map_err(|e| self.cannot(&e))?;
        self.flush()?;
        Ok(self.recorder.replay)
    }

    fn write_blocks(&mut self, upto: usize) -> Result<(), FileError> {
        while self.blocks < upto {
            let text = self.recorder.replay.block_text(self.blocks);
            self.write(&text)?;
            self.blocks += 1;
        }
        Ok(())
    }

    fn write(&mut self, text: &str) -> Result<(), FileError> {
        self.checksum.bytes(text.as_bytes());
        self.out.write_all(text.as_bytes()).map_err(|e| self.cannot(&e))
    }

    fn flush(&mut self) -> Result<(), FileError> {
        self.out.flush().map_err(|e| self.cannot(&e))
    }

    fn cannot(&self, e: &std::io::Error) -> FileError {
        FileError::new(&self.path, 0, format!("cannot write: {e}"))
    }
}

/// Where a replay stopped agreeing with its recording.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Divergence {
    /// The first tick whose state differs.
    pub tick: u64,
    /// What differs, readable.
    ///
    /// The first checkpoint at or after it, which characters and which fields,
    /// then the replayed state at `tick`.
    pub report: String,
}

/// The input of the step producing `tick` (records apply from their tick).
fn input_at(inputs: &[InputRecord], cursor: &mut usize, tick: u64, current: &mut TickInput) {
    while let Some(r) = inputs.get(*cursor).filter(|r| r.tick <= tick) {
        *current = TickInput {
            move_x: r.move_x,
            move_y: r.move_y,
            yaw: r.yaw,
            buttons: r.buttons,
        };
        *cursor += 1;
    }
}

/// Replays `replay` on `content` (whose assets hash must match), checking
/// every stored fingerprint and hash. `Ok` gives the ticks and final hash.
pub fn verify(
    content: &Content,
    replay: &Replay,
    assets: u64,
) -> Result<Result<(u64, u64), Divergence>, String> {
    if replay.assets != assets {
        return Err(format!(
            "the assets changed since this replay was recorded (recorded {:016x}, now {assets:016x})",
            replay.assets
        ));
    }
    if replay.tick_hz != TICK_HZ {
        return Err(format!(
            "recorded at {} ticks per second; this build simulates {TICK_HZ}",
            replay.tick_hz
        ));
    }
    let mut world = World::new(content, replay.seed).map_err(|e| e.to_string())?;
    if world.characters.len() != replay.characters {
        return Err(format!(
            "the replay has {} characters, the world {}",
            replay.characters,
            world.characters.len()
        ));
    }
    let (mut cursor, mut input) = (0, TickInput::default());
    let mut checks = replay.checks.iter().peekable();
    let mut diverged: Option<(u64, String)> = None;
    for tick in 1..=replay.ticks {
        input_at(&replay.inputs, &mut cursor, tick, &mut input);
        world.step(content, input);
        let hash = world.state_hash();
        if diverged.is_none() && format::fold16(hash) != replay.prints[(tick - 1) as usize] {
            diverged = Some((tick, dump(&world, content)));
        }
        if let Some(c) = checks.next_if(|c| c.tick == tick)
            && (c.hash != hash || diverged.is_some())
        {
            let first = diverged.as_ref().map_or(tick, |d| d.0);
            let state = diverged.map_or_else(|| dump(&world, content), |d| d.1);
            return Ok(Err(Divergence {
                tick: first,
                report: difference(&world, c, first, &state),
            }));
        }
    }
    if let Some((tick, state)) = diverged {
        let report = format!(
            "diverged at tick {tick} (no checkpoint after it)\nreplayed state at tick {tick}:\n{state}"
        );
        return Ok(Err(Divergence { tick, report }));
    }
    if world.state_hash() != replay.end_hash {
        return Ok(Err(Divergence {
            tick: replay.ticks,
            report: format!("final hash differs\n{}", dump(&world, content)),
        }));
    }
    Ok(Ok((replay.ticks, world.state_hash())))
}

/// The characters and fields that differ from checkpoint `c`.
fn difference(world: &World, c: &Checkpoint, first: u64, state: &str) -> String {
    let mut s = format!(
        "first diverging tick: {first}\nat the checkpoint of tick {}:\n",
        c.tick
    );
    for (i, (ch, want)) in world.characters.iter().zip(&c.fields).enumerate() {
        let got = field_prints(ch);
        let fields: Vec<&str> = FIELDS
            .iter()
            .zip(got.iter().zip(want))
            .filter(|(_, (g, w))| g != w)
            .map(|(f, _)| *f)
            .collect();
        if !fields.is_empty() {
            s.push_str(&format!(
                "  character {i} ({}): {} differ\n",
                ch.name,
                fields.join(", ")
            ));
        }
    }
    if !s.contains("  character ") {
        s.push_str(if c.hash == world.state_hash() {
            "  the state agrees with the checkpoint: only the fingerprint stored for the first diverging tick differs (the file was altered there, or the state differed and came back)\n"
        } else {
            "  no character's fields differ: the world's own state (tick, input) does\n"
        });
    }
    s.push_str(&format!("replayed state at tick {first}:\n{state}"));
    s
}

/// A readable dump of the whole state (every hashed field).
#[must_use]
pub fn dump(world: &World, content: &Content) -> String {
    let mut s = format!("tick {} input {:?}\n", world.tick, world.input);
    for (i, c) in world.characters.iter().enumerate() {
        let mut h = Fnv1a::default();
        character(&mut h, c);
        s.push_str(&format!(
            "character {i} {}: position {:?} heading {} state {} pose {} motion {} -> {} {}/{} upper {} equipment {:?} hash {:016x}\n",
            c.name,
            c.position.to_array(),
            c.heading(),
            world.state_name(i, content),
            c.base.seq,
            c.base.motion.from,
            c.base.motion.to,
            c.base.motion.step,
            c.base.motion.divisor,
            c.upper.as_ref().map_or_else(
                || "-".to_owned(),
                |u| format!(
                    "{} pose {} motion {} -> {} {}/{}",
                    world.upper_state_name(i, content).unwrap_or("-"),
                    u.seq,
                    u.motion.from,
                    u.motion.to,
                    u.motion.step,
                    u.motion.divisor
                )
            ),
            c.wears(),
            h.finish()
        ));
    }
    s
}

/// Reads and parses a replay file.
pub fn load(path: &Path) -> Result<Replay, FileError> {
    let bytes = engine::file::read_bytes(path, format::MAX_BYTES)?;
    Replay::parse(&path.display().to_string(), &bytes)
}
