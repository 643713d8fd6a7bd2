//! Golden images: headless renders of fixed scenes compared with committed
//! references (`tests/golden/*.png`) within a tolerance, and GPU skinning
//! compared with the CPU fast path. Needs a Vulkan or GL adapter (lavapipe
//! in CI).
//!
//! A missing reference fails. On a mismatch the test writes the actual
//! image and a difference image under `target/golden/`. To accept new
//! references after a deliberate change, run with `OSSOS_BLESS=1`: every
//! reference that is missing or differs is written anew, and the run still
//! fails, naming them ("blessed N references ...; rerun without
//! OSSOS_BLESS"), so a blessing never passes for a comparison. Look at every
//! image it wrote, then rerun without it. Blessing is refused where the `CI`
//! variable is set (to anything but the empty string).

use std::ffi::OsStr;
use std::path::{Path, PathBuf};

use engine::Skeleton;
use engine::animate::skin::{SkinVertices, Streams, skin_linear};
use engine::animate::{Body, BodyState};
use engine::model::{Model, SKIN_OBJECT, read_obj};
use engine::render::{
    Camera, DrawCharacter, FrameDesc, FrameStats, Look, Offscreen, Renderer, SkeletonLines, device, instance,
};
use game::app::Loaded;
use glam::Vec3;

const SIZE: (u32, u32) = (320, 240);
/// The direction the light travels in every frame drawn here.
const LIGHT: Vec3 = Vec3::new(-0.45, -1.0, -0.35);
/// A pixel differs when a channel differs by more than this (of 255).
const CHANNEL_TOLERANCE: u8 = 24;
/// At most this fraction of pixels may differ.
const PIXEL_FRACTION: f64 = 0.005;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

struct Rig {
    loaded: Loaded,
    renderer: Renderer,
    target: Offscreen,
}

fn rig() -> Rig {
    rig_on(instance())
}

/// A rig on `inst`'s adapter.
fn rig_on(inst: engine::render::wgpu::Instance) -> Rig {
    let loaded = Loaded::load(&root().join("assets")).unwrap();
    let (_adapter, dev, queue) =
        device(&inst, None).expect("a Vulkan or GL adapter (install mesa-vulkan-drivers)");
    let target = Offscreen::new(&dev, SIZE.0, SIZE.1);
    let renderer = Renderer::new(dev, queue, engine::render::COLOR_FORMAT, SIZE, &loaded.models());
    Rig {
        loaded,
        renderer,
        target,
    }
}

/// One body at the origin, at fraction `t` of table row (from, to), wearing
/// its default parts; drawn GPU-skinned or CPU-skinned, with or without the
/// overlay.
fn render(rig: &mut Rig, body: &str, pair: (&str, &str), t: f32, overlay: bool, cpu: bool) -> Vec<u8> {
    render_lit(rig, body, pair, (t, overlay, cpu), None).0
}

/// [`render`], the light's box (centre, half size in the body's heights)
/// given or four heights about the body, with the frame's statistics
/// ([`draw`]).
fn render_lit(
    rig: &mut Rig,
    body: &str,
    pair: (&str, &str),
    (t, overlay, cpu): (f32, bool, bool),
    light_box: Option<(Vec3, f32)>,
) -> (Vec<u8>, FrameStats) {
    let content = &rig.loaded.content;
    let b = content.bodies.iter().position(|x| x.name == body).unwrap();
    let fig = posed(&rig.loaded, b, &rig.loaded.bodies[b], pair, t);
    draw(
        (&mut rig.renderer, &rig.target),
        (b, &rig.loaded.bodies[b], &fig),
        (overlay, cpu, None),
        light_box,
    )
}

/// `body`, wearing the default parts of `loaded`'s body `b`, at
/// fraction `t` of table row (from, to), skinned on the CPU too.
fn posed(loaded: &Loaded, b: usize, body: &Body, pair: (&str, &str), t: f32) -> BodyState {
    let content = &loaded.content;
    let row = content.table.index(pair.0, pair.1).unwrap();
    let mut fig = BodyState::new(body);
    for w in &content.bodies[b].wears {
        fig.wear(body, &w.label, true);
    }
    fig.pose(body, &body.keys(&content.transitions[row]), t).unwrap();
    fig.skin(body).unwrap();
    fig
}

/// `fig` of `body` (the renderer's body `b`) at the origin, drawn
/// GPU-skinned or CPU-skinned, with or without the overlay, the light's box
/// (centre, half size in the body's heights) given or four heights about
/// the body; seen whole from its left, or from near: `near` = (the point
/// looked at, the eye's offset from it); the pixels and the frame's
/// statistics.
fn draw(
    (renderer, target): (&mut Renderer, &Offscreen),
    (b, body, fig): (usize, &Body, &BodyState),
    (overlay, cpu, near): (bool, bool, Option<(Vec3, Vec3)>),
    light_box: Option<(Vec3, f32)>,
) -> (Vec<u8>, FrameStats) {
    let height = body.model.skeleton.joints()[body.model.skeleton.find("head").unwrap()]
        .rest
        .y as f32;
    let camera = match near {
        None => Camera {
            eye: Vec3::new(1.3, 0.95, 2.3) * height,
            target: Vec3::new(0.0, 0.52, 0.0) * height,
            fov_y: 40f32.to_radians(),
        },
        Some((at, offset)) => Camera {
            eye: at + offset,
            target: at,
            fov_y: 40f32.to_radians(),
        },
    };
    let parents = body.rig.parents().to_vec();
    let draws = [DrawCharacter {
        body: b,
        palette: &fig.matrices,
        visible: &fig.visible,
        look: Look::default(),
        cpu_skinned: cpu.then_some([&fig.skinned, &fig.skinned_skin]),
    }];
    let skeletons = [SkeletonLines {
        positions: &fig.positions,
        parents: &parents,
        ghost: false,
    }];
    let frame = FrameDesc {
        camera,
        light_dir: LIGHT,
        shadow_focus: light_box.map_or((Vec3::ZERO, 4.0 * height), |(c, half)| (c, half * height)),
        characters: &draws,
        meshes: true,
        skeletons: if overlay { &skeletons } else { &[] },
        labels: &[],
        texts: &[],
        marker: None,
    };
    let stats = renderer.render(&frame, &target.view);
    let pixels = target.read(renderer.device(), renderer.queue()).unwrap();
    (pixels, stats)
}

fn read_png(path: &Path) -> Option<(u32, u32, Vec<u8>)> {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).ok()?));
    let mut reader = decoder.read_info().ok()?;
    let mut buf = vec![0; reader.output_buffer_size()?];
    let info = reader.next_frame(&mut buf).ok()?;
    buf.truncate(info.buffer_size());
    (info.color_type == png::ColorType::Rgba).then_some((info.width, info.height, buf))
}

/// (pixels differing, difference image).
fn compare(a: &[u8], b: &[u8]) -> (usize, Vec<u8>) {
    let mut bad = 0;
    let mut diff = Vec::with_capacity(a.len());
    for (pa, pb) in a.chunks_exact(4).zip(b.chunks_exact(4)) {
        let d = (0..3).map(|k| pa[k].abs_diff(pb[k])).max().unwrap_or(0);
        if d > CHANNEL_TOLERANCE {
            bad += 1;
        }
        let v = d.saturating_mul(4);
        diff.extend_from_slice(&[v, v, v, 255]);
    }
    (bad, diff)
}

/// Whether blessing is asked for (`OSSOS_BLESS` set) and allowed: never
/// where `CI` is set to anything but the empty string, for there nobody looks
/// at the images written.
fn blessing(bless: Option<&OsStr>, ci: Option<&OsStr>) -> Result<bool, String> {
    match (bless, ci) {
        (None, _) => Ok(false),
        (Some(_), Some(ci)) if !ci.is_empty() => Err(format!(
            "OSSOS_BLESS is refused under CI (CI={}): bless references on a machine where \
             someone looks at every image, and commit them",
            ci.display()
        )),
        (Some(_), _) => Ok(true),
    }
}

/// The golden images of one test: each [`check`](Self::check) compares an
/// image with its reference (a missing one fails) or, when blessing, writes
/// the references that are missing or differ. Dropped after a blessing, it
/// fails the test, naming what it wrote: a blessed run never passes.
struct Golden {
    /// The references, `NAME.png`.
    references: PathBuf,
    /// Where actual and difference images go on a mismatch.
    out: PathBuf,
    bless: bool,
    /// What a blessing wrote, and how many references it found matching.
    blessed: Vec<String>,
    matched: usize,
}

impl Golden {
    /// The repository's references (`tests/golden/`), blessing as
    /// [`blessing`] says from the environment. Panics where blessing is
    /// refused.
    fn from_env() -> Golden {
        let bless = blessing(
            std::env::var_os("OSSOS_BLESS").as_deref(),
            std::env::var_os("CI").as_deref(),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        Golden::new(root().join("tests/golden"), root().join("target/golden"), bless)
    }

    fn new(references: PathBuf, out: PathBuf, bless: bool) -> Golden {
        Golden {
            references,
            out,
            bless,
            blessed: Vec::new(),
            matched: 0,
        }
    }

    fn check(&mut self, name: &str, actual: &[u8]) {
        let reference = self.references.join(format!("{name}.png"));
        std::fs::create_dir_all(&self.out).unwrap();
        let write =
            |path: &Path, pixels: &[u8]| engine::render::write_png(path, SIZE.0, SIZE.1, pixels).unwrap();
        let expected = read_png(&reference).filter(|&(w, h, _)| (w, h) == SIZE || !self.bless);
        let Some((w, h, expected)) = expected else {
            if self.bless {
                write(&reference, actual);
                self.blessed.push(name.to_owned());
                return;
            }
            write(&self.out.join(format!("{name}.actual.png")), actual);
            panic!(
                "missing reference {} (actual image in {}; OSSOS_BLESS=1 to accept)",
                reference.display(),
                self.out.display()
            );
        };
        assert_eq!((w, h), SIZE, "{name}: reference of another size");
        let (bad, diff) = compare(&expected, actual);
        let limit = (f64::from(SIZE.0 * SIZE.1) * PIXEL_FRACTION) as usize;
        if bad <= limit {
            self.matched += 1;
        } else if self.bless {
            write(&reference, actual);
            self.blessed.push(name.to_owned());
        } else {
            write(&self.out.join(format!("{name}.actual.png")), actual);
            write(&self.out.join(format!("{name}.diff.png")), &diff);
            panic!(
                "{name}: {bad} pixels differ (at most {limit}); see {}",
                self.out.display()
            );
        }
    }
}

impl Drop for Golden {
    fn drop(&mut self) {
        // A failure already on its way stands; a second panic would abort.
        if self.bless && !std::thread::panicking() {
            let names = if self.blessed.is_empty() {
                String::new()
            } else {
                format!(" ({})", self.blessed.join(", "))
            };
            panic!(
                "blessed {} references{names} in {}, {} already matched; look at them, then \
                 rerun without OSSOS_BLESS",
                self.blessed.len(),
                self.references.display(),
                self.matched
            );
        }
    }
}

/// Checks every body at rest and mid-transition, and the knight's overlay,
/// drawn by `rig`, against `golden`'s references.
fn check_bodies(golden: &mut Golden, rig: &mut Rig) {
    for body in ["knight", "giant", "dwarf", "robot"] {
        let rest = render(rig, body, ("rest", "idle_a"), 0.0, false, false);
        golden.check(&format!("{body}_rest"), &rest);
        let mid = render(rig, body, ("idle_a", "attack_windup"), 0.5, false, false);
        golden.check(&format!("{body}_windup_half"), &mid);
        // The two are different pictures: the test can tell poses apart.
        let (bad, _) = compare(&rest, &mid);
        assert!(
            bad > 200,
            "{body}: rest and mid-transition look alike ({bad} pixels)"
        );
    }
    let overlay = render(rig, "knight", ("walk_contact_l", "walk_pass_l"), 0.5, true, false);
    golden.check("knight_walk_overlay", &overlay);
}

#[test]
fn golden_images_of_every_body_at_rest_and_mid_transition_and_with_the_overlay() {
    let mut golden = Golden::from_env();
    check_bodies(&mut golden, &mut rig());
}

/// The GL backend (Mesa's llvmpipe here, through EGL) draws the same
/// golden images as Vulkan, shadows included (the ground reads the shadow
/// map through comparison samplers only: GL has no `textureLoad` of depth).
#[test]
fn the_gl_backend_draws_the_same_golden_images() {
    use engine::render::wgpu;
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
    desc.backends = wgpu::Backends::GL;
    let inst = wgpu::Instance::new(desc);
    let adapter = pollster::block_on(inst.request_adapter(&wgpu::RequestAdapterOptions::default()))
        .expect("a GL adapter (install libegl1 libegl-mesa0 libgl1-mesa-dri)");
    assert_eq!(adapter.get_info().backend, wgpu::Backend::Gl);
    drop(adapter);
    // Compared, never blessed: the references are Vulkan's.
    let mut golden = Golden::new(
        root().join("tests/golden"),
        root().join("target/golden/gl"),
        false,
    );
    check_bodies(&mut golden, &mut rig_on(inst));
    assert_eq!(golden.matched, 9);
}

#[test]
fn gpu_skinning_matches_the_cpu_fast_path() {
    let mut rig = rig();
    for body in ["knight", "giant", "dwarf", "robot"] {
        let gpu = render(&mut rig, body, ("idle_a", "attack_windup"), 0.5, false, false);
        let cpu = render(&mut rig, body, ("idle_a", "attack_windup"), 0.5, false, true);
        let (bad, _) = compare(&gpu, &cpu);
        let limit = (f64::from(SIZE.0 * SIZE.1) * PIXEL_FRACTION) as usize;
        assert!(
            bad <= limit,
            "{body}: GPU and CPU skinning differ in {bad} pixels"
        );
    }
}

/// A soft skin (its own pipelines, four joints a vertex) drawn by the GPU
/// where the CPU's linear blend puts it, and its shadow cast likewise: the
/// knight with its right upper arm and forearm one soft skin, the elbow
/// bent at the end of the attack's wind-up, seen from near (the elbow from
/// its right front, the elbow's shadow on the ground from above), drawn
/// GPU-skinned and CPU-skinned; and not where the rigid parts' one joint a
/// vertex would put it.
#[test]
fn a_soft_skin_is_drawn_where_the_cpu_blends_it() {
    let loaded = Loaded::load(&root().join("assets")).unwrap();
    let b = loaded
        .content
        .bodies
        .iter()
        .position(|x| x.name == "knight")
        .unwrap();
    let dir = root().join("assets/bodies/knight");
    let mut objects = read_obj(&dir.join("knight.obj")).unwrap();
    for o in &mut objects {
        if o.name == "ruparm" || o.name == "rforearm" {
            o.name = SKIN_OBJECT.to_owned();
        }
    }
    let skeleton = Skeleton::load(&dir.join("knight.pts")).unwrap();
    let model = Model::from_objects("knight.obj", skeleton, objects).unwrap();
    let body = Body::new(model, &loaded.content.skeleton).unwrap();
    let skin = body.skin.as_ref().expect("the arm is a soft skin");
    let blended = skin
        .weights()
        .iter()
        .filter(|w| w.iter().filter(|&&x| x > 0.0).count() >= 2);
    assert!(blended.count() >= 20, "the skin blends joints about the elbow");
    let inst = instance();
    let (_adapter, dev, queue) = device(&inst, None).expect("an adapter");
    let target = Offscreen::new(&dev, SIZE.0, SIZE.1);
    // The sleeved knight is the renderer's only body: body 0.
    let mut renderer = Renderer::new(dev, queue, engine::render::COLOR_FORMAT, SIZE, &[&body.model]);
    // Reaching back: the elbow bent furthest of the library's poses.
    let mut fig = posed(&loaded, b, &body, ("idle_a", "reach_back"), 1.0);
    let elbow = fig.positions[body.model.skeleton.find("ruparm").unwrap()];
    // Where the light (the frame's direction) casts the elbow on the ground.
    let light = LIGHT.normalize();
    let shadow = elbow + light * (elbow.y / -light.y);
    let views = [
        (elbow, Vec3::new(-1.0, 0.3, 1.5).normalize() * 0.5),
        (shadow, Vec3::new(0.0, 1.0, 0.3).normalize() * 0.4),
    ];
    let mut picture = |fig: &BodyState, cpu, view| {
        draw(
            (&mut renderer, &target),
            (0, &body, fig),
            (false, cpu, Some(view)),
            None,
        )
        .0
    };
    let limit = (f64::from(SIZE.0 * SIZE.1) * PIXEL_FRACTION) as usize;
    let blended: Vec<_> = views
        .iter()
        .map(|&view| {
            let (gpu, cpu) = (picture(&fig, false, view), picture(&fig, true, view));
            let (bad, _) = compare(&gpu, &cpu);
            assert!(bad <= limit, "GPU and CPU skinning differ in {bad} pixels");
            cpu
        })
        .collect();
    // The CPU's skin posed by each vertex's first joint alone, as a rigid
    // part would be: the arm, and its shadow, drawn elsewhere.
    let vectors = |s: &Streams| (0..s.len()).map(|i| s.get(i)).collect::<Vec<_>>();
    let rigidly = SkinVertices::new(
        &vectors(&skin.positions),
        &vectors(&skin.normals),
        skin.joints().to_vec(),
        vec![[1.0, 0.0, 0.0, 0.0]; skin.len()],
    );
    skin_linear(&rigidly, &fig.matrices, &mut fig.skinned_skin).unwrap();
    for (&view, blended) in views.iter().zip(&blended) {
        let (rigid_bad, _) = compare(blended, &picture(&fig, true, view));
        assert!(
            rigid_bad > 2 * limit,
            "the blend shows: {rigid_bad} pixels differ from the arm posed rigidly"
        );
    }
}

/// Each of the shadow map's sides (the light's box wider and narrower, so
/// that its texels are finer or coarser than the pixels) is drawn and read
/// back: the knight darkens the same pixels at 2048, 1024 and 512 texels,
/// against the same frame with the box 500 m away (no shadow at all).
#[test]
fn every_side_of_the_shadow_map_casts_the_same_shadow() {
    let mut rig = rig();
    let pose = ("idle_a", "attack_windup");
    let mut shadows = Vec::new();
    for (half, side) in [(6.0, 2048), (3.0, 1024), (1.5, 512)] {
        let (lit, stats) = render_lit(
            &mut rig,
            "knight",
            pose,
            (0.5, false, false),
            Some((Vec3::ZERO, half)),
        );
        assert_eq!(stats.shadow_side, side, "a box of half size {half}");
        let away = Some((Vec3::new(500.0, 0.0, 500.0), half));
        let (unshadowed, stats) = render_lit(&mut rig, "knight", pose, (0.5, false, false), away);
        assert_eq!(stats.shadow_side, side);
        let luma = |p: &[u8]| u32::from(p[0]) + u32::from(p[1]) + u32::from(p[2]);
        let dark: Vec<bool> = lit
            .chunks(4)
            .zip(unshadowed.chunks(4))
            .map(|(a, b)| luma(a) + 30 < luma(b))
            .collect();
        let count = dark.iter().filter(|&&d| d).count();
        assert!(count > 300, "{side}: {count} pixels in shadow");
        shadows.push((side, dark, count));
    }
    let (_, sharpest, _) = &shadows[0];
    for (side, dark, count) in &shadows[1..] {
        let both = dark.iter().zip(sharpest).filter(|(a, b)| **a && **b).count();
        let either = dark.iter().zip(sharpest).filter(|(a, b)| **a || **b).count();
        assert!(
            both * 10 >= either * 8,
            "{side}: {both} of {either} shadowed pixels shared with 2048 ({count} in shadow)"
        );
    }
}

/// A fresh folder under the system's temporary one for a test's references.
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ossos-golden-{test}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The message of a panic.
fn message(panic: Box<dyn std::any::Any + Send>) -> String {
    panic
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| panic.downcast_ref::<&str>().map(|s| (*s).to_owned()))
        .unwrap_or_default()
}

fn blank() -> Vec<u8> {
    vec![0u8; (SIZE.0 * SIZE.1 * 4) as usize]
}

#[test]
fn a_missing_reference_fails() {
    let dir = scratch("missing");
    let result = std::panic::catch_unwind(|| {
        Golden::new(dir.join("refs"), dir.join("out"), false).check("no_such_reference", &blank());
    });
    assert!(message(result.unwrap_err()).contains("missing reference"));
    assert!(dir.join("out/no_such_reference.actual.png").is_file());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A blessing writes what is missing or differs, leaves what matches, and
/// fails the run; the references it wrote then pass a comparison.
#[test]
fn blessing_writes_the_references_and_still_fails() {
    let dir = scratch("bless");
    let (refs, out) = (dir.join("refs"), dir.join("out"));
    std::fs::create_dir(&refs).unwrap();
    let mut white = blank();
    white.iter_mut().for_each(|b| *b = 255);
    engine::render::write_png(&refs.join("same.png"), SIZE.0, SIZE.1, &blank()).unwrap();
    engine::render::write_png(&refs.join("changed.png"), SIZE.0, SIZE.1, &blank()).unwrap();
    let same_before = std::fs::metadata(refs.join("same.png"))
        .unwrap()
        .modified()
        .unwrap();
    let result = std::panic::catch_unwind(|| {
        let mut golden = Golden::new(refs.clone(), out.clone(), true);
        golden.check("new", &white);
        golden.check("same", &blank());
        golden.check("changed", &white);
    });
    let message = message(result.expect_err("a blessing passed"));
    assert!(
        message.contains("blessed 2 references (new, changed)")
            && message.contains("1 already matched")
            && message.contains("rerun without OSSOS_BLESS"),
        "{message}"
    );
    let same_after = std::fs::metadata(refs.join("same.png"))
        .unwrap()
        .modified()
        .unwrap();
    assert_eq!(same_before, same_after, "a matching reference was rewritten");
    let mut golden = Golden::new(refs, out, false);
    for name in ["new", "changed"] {
        golden.check(name, &white);
    }
    golden.check("same", &blank());
    drop(golden);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn blessing_is_refused_under_ci() {
    let one = Some(OsStr::new("1"));
    let e = blessing(one, Some(OsStr::new("true"))).unwrap_err();
    assert!(e.contains("OSSOS_BLESS is refused under CI (CI=true)"), "{e}");
    assert_eq!(blessing(one, None), Ok(true));
    assert_eq!(blessing(one, Some(OsStr::new(""))), Ok(true));
    assert_eq!(blessing(None, Some(OsStr::new("true"))), Ok(false));
}

#[test]
fn no_adapter_is_a_clear_error_with_status_1() {
    // Metal is not compiled in on Linux: asking for it finds no adapter.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ossos"))
        .args([
            "shot",
            "--out",
            &std::env::temp_dir().join("ossos-none.png").display().to_string(),
        ])
        .env("WGPU_BACKEND", "metal")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("no graphics adapter found (tried backends metal)"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

/// Runs `ossos shot ARGS`.
fn shot(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_ossos"))
        .arg("shot")
        .args(args)
        .output()
        .unwrap()
}

/// A picture larger than the downlevel default texture size (2048), as a
/// 1440p screen is, renders; one larger than the adapter draws is a clear
/// error, never a wgpu panic.
#[test]
fn large_shots_render_and_too_large_ones_are_refused() {
    let png = std::env::temp_dir().join(format!("ossos-large-{}.png", std::process::id()));
    let shot = |size: &str| shot(&["--tick", "1", "--size", size, "--out", &png.display().to_string()]);
    let out = shot("2560x1440");
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&png).unwrap();
    // The PNG header's width and height.
    assert_eq!(&bytes[16..24], &[0, 0, 10, 0, 0, 0, 5, 160]);
    std::fs::remove_file(&png).unwrap();
    // lavapipe draws up to 16384 a side; `--size` allows 8192: within both.
    // The largest `--size` of all renders or is refused, never a panic.
    for size in ["8192x16", "8192x8192"] {
        let out = shot(size);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            out.status.code() == Some(0)
                || (out.status.code() == Some(1) && err.contains("larger than this graphics adapter draws")),
            "{size}: {:?} {err}",
            out.status.code()
        );
        assert!(!err.contains("panicked"), "{err}");
        let _ = std::fs::remove_file(&png);
    }
}

/// `ossos shot KIND --size 96x54`, which must succeed and write an
/// animated PNG: its frame count (the acTL chunk's).
fn animated_shot(kind: &str) -> u32 {
    let png = std::env::temp_dir().join(format!("ossos-{kind}-{}.png", std::process::id()));
    let out = shot(&[kind, "--size", "96x54", "--out", &png.display().to_string()]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&png).unwrap();
    std::fs::remove_file(&png).unwrap();
    let at = bytes
        .windows(4)
        .position(|w| w == b"acTL")
        .expect("an animated PNG");
    u32::from_be_bytes(bytes[at + 4..at + 8].try_into().unwrap())
}

/// `ossos shot bout`: the scripted bout from the challenge to after the
/// win, a frame every fourth tick: three clean hits and the victory take
/// well over a hundred ticks.
#[test]
fn the_bout_is_an_animated_png_from_the_challenge_to_the_victory() {
    let frames = animated_shot("bout");
    // The margins alone (20 + 120 ticks) are 35 frames; the bout is more.
    assert!(frames >= 60, "{frames} frames");
}

/// `ossos shot --view`: the window's camera, and a clear error for a view
/// that is not three numbers.
#[test]
fn shots_take_the_windows_view_and_refuse_a_bad_one() {
    let png = std::env::temp_dir().join(format!("ossos-view-{}.png", std::process::id()));
    let at = png.display().to_string();
    let out = shot(&[
        "--tick",
        "1",
        "--size",
        "64x36",
        "--view",
        "158.7,8,12",
        "--out",
        &at,
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::remove_file(&png).unwrap();
    let out = shot(&["--tick", "1", "--view", "1,2", "--out", &at]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("'1,2' is not a view YAW,PITCH,DISTANCE"));
    assert!(!png.exists());
}

/// `ossos shot climb`: an animated PNG of the patrol crossing the ramp and
/// the steps, one frame every third tick of the crossing and its margins.
#[test]
fn the_climb_is_an_animated_png_of_the_crossing() {
    let frames = animated_shot("climb");
    // At least the crossing (120 ticks) and its margins (2 x 40), a frame every 3.
    assert!(frames >= 66, "{frames} frames");
}

/// The viewer (`ossos view`, `ossos shot library`): the CMU walk's library
/// (imported at 2 cm, its glitching thumb left out of the criterion) at
/// frame 300, the capture beside it in blue.
#[test]
fn golden_image_of_the_viewer_with_its_capture_beside() {
    let mut golden = Golden::from_env();
    let dir = scratch("viewer").join("walk");
    let clip = root().join("tests/data/mocap/cmu_131_02_walk.bvh");
    let args = game::command::import::Import {
        clip: clip.clone(),
        out: dir.clone(),
        tolerance: 0.02,
        scale: None,
        up: None,
        form: game::command::import::Form::PerSegment,
        ignore: vec!["RThumb_tip".to_owned()],
        force: false,
    };
    game::command::import::import(&args, None, &mut Vec::new()).unwrap();
    let mut scene = game::viewer::load_scene(game::viewer::ViewFiles {
        library: &dir,
        bvh: Some((&clip, None)),
        map: None,
    })
    .unwrap();
    let pixels = game::viewer::view_pixels(&mut scene, Some(300.0), None, SIZE).unwrap();
    let _ = std::fs::remove_dir_all(dir.parent().unwrap());
    golden.check("viewer_walk", &pixels);
}
