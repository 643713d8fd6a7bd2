//! The Ossos engine: hierarchical skeletal animation for 3D games.
//!
//! After Camilo, Hodge, Martins and Sztajnberg, *Considerações sobre técnicas
//! para a implementação de skeletal animation em Jogos 3D* (UERJ), with the
//! decisions D1-D11 of the repository's `docs/technique.md` (and the map from
//! the paper's terms to this crate's items in `docs/paper-map.md`).
//!
//! - [`skeleton`]: point files (D2) and the joint arena (the paper's *junta*).
//! - [`rotation`]: swings between bones and axis-angle pairs (D4's degenerate
//!   cases included).
//! - [`pose`]: canonical pose rotations against the reference pose (D3) and
//!   quaternion forward kinematics of the joints.
//! - [`transition`]: key frames (the paper's *quadro_chave*), in-betweens and
//!   composition (D4, D7); smooth Hermite in-betweens (D9).
//! - [`sequence`]: smooth in-betweens through a sequence of poses (D9):
//!   Catmull-Rom key velocities, cubic Hermite segments.
//! - [`reference`](mod@reference): the paper's recursive algorithm followed literally
//!   (*RenderizaModelo*, *PropagaRotação*), the oracle of every fast path (D8).
//! - [`model`]: models of rigid parts on joints (D5), their own proportions
//!   (D6) and optional soft skins, read from OBJ + MTL + point files.
//! - [`ik`]: analytic two-bone inverse kinematics for planted feet (D10).
//! - [`pair`]: two f64 lanes side by side and glam's vector and quaternion
//!   arithmetic over them, to the bit (two legs solved at once).
//! - [`file`](mod@file): the rules of every file read: regular files only, a size
//!   cap per format, UTF-8 with any line ending.
//!   [`bundle`]: files held in memory where there is no filesystem (the browser).
//! - [`escape`]: hidden characters made visible in messages.
//! - [`bvh`]: BVH motion capture read into rest and frame skeletons.
//! - [`retarget`]: a skeleton's poses on a model of other proportions (D6,
//!   the paper's *proporções*): joints by name, root offsets scaled.
//! - [`animate`]: the fast path (D8): f32 key frames, local-to-model, the
//!   matrix palette, rigid, linear-blend and dual-quaternion skinning.
//! - `render` (feature `render`): the wgpu renderer, windowed or headless,
//!   with GPU skinning.
//!
//! Coordinates (D1): right-handed, Y up, metres; a character in its
//! reference pose faces +Z. The data path is f64; the per-frame fast path
//! is f32.

pub mod animate;
pub mod bundle;
pub mod bvh;
pub mod cache;
pub mod error;
pub mod escape;
pub mod file;
pub mod ik;
pub mod model;
pub mod pair;
pub mod pose;
pub mod reference;
#[cfg(feature = "render")]
pub mod render;
pub mod retarget;
pub mod rotation;
pub mod sequence;
pub mod skeleton;
pub mod transition;

pub use error::FileError;
pub use pose::Pose;
pub use retarget::Retarget;
pub use sequence::{End, Sequence, SequenceError};
pub use skeleton::{Joint, JointId, PointErrorKind, PointFileError, Skeleton};
pub use transition::{Cubic, KeyFrame, Transition, Velocity};
