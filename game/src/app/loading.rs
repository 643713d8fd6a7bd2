//! Start-up: the simulation's content, the bodies' meshes and the world, timed and logged.

use std::path::Path;
use web_time::Instant;

use engine::animate::Body;
use engine::model::Model;
use engine::render::RenderError;
#[cfg(not(target_arch = "wasm32"))]
use engine::render::{Offscreen, Renderer, device, instance};
use sim::{Content, World};

use crate::meshes::{load_bodies, load_far};
use crate::output::Messages;

/// What the game plays: the content and, per body, its meshes.
pub struct Loaded {
    /// The simulation's content.
    pub content: Content,
    /// The bodies' meshes, in the content's body order.
    pub bodies: Vec<Body>,
    /// Each body's far-away models, coarser and coarser, as its
    /// `body.toml` names them.
    pub far: Vec<Vec<Model>>,
    /// The terrain's mesh (drawn as the body after the last one).
    pub terrain: Model,
}

impl Loaded {
    /// Loads the content under `assets` and its bodies' meshes; logs what
    /// was loaded and in how long.
    pub fn load(assets: &Path) -> Result<Loaded, Messages> {
        let start = Instant::now();
        let content = Content::load(assets).map_err(|e| vec![e.to_string()])?;
        let bodies = load_bodies(&content).map_err(|e| vec![e.to_string()])?;
        let far = content
            .bodies
            .iter()
            .zip(&bodies)
            .map(|(def, near)| load_far(def, near))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| vec![e.to_string()])?;
        log::info!(
            "loaded {}: {} poses, {} transitions, {} machines, {} bodies ({} triangles) in {:.1} ms",
            assets.display(),
            content.poses.len(),
            content.transitions.len(),
            content.machines.len(),
            bodies.len(),
            bodies.iter().map(|b| b.model.triangle_count()).sum::<usize>(),
            start.elapsed().as_secs_f64() * 1e3
        );
        Ok(Loaded {
            content,
            bodies,
            far,
            terrain: super::terrain::model(),
        })
    }

    /// The arena at tick 0 for `seed`.
    pub fn world(&self, seed: u64) -> Result<World, Messages> {
        World::new(&self.content, seed).map_err(|e| vec![e.to_string()])
    }

    /// The bodies' models for the renderer, then the terrain's, then the far-away models.
    ///
    /// The terrain's body index is the number of bodies; [`Loaded::far_bodies`]
    /// gives the far-away models' indices.
    #[must_use]
    pub fn models(&self) -> Vec<&Model> {
        self.bodies
            .iter()
            .map(|b| &b.model)
            .chain([&self.terrain])
            .chain(self.far.iter().flatten())
            .collect()
    }

    /// For each body, the renderer's indices of its far-away models in
    /// [`Loaded::models`], coarser and coarser.
    #[must_use]
    pub fn far_bodies(&self) -> Vec<Vec<usize>> {
        let mut next = self.bodies.len() + 1;
        self.far
            .iter()
            .map(|f| {
                let tiers = (next..next + f.len()).collect();
                next += f.len();
                tiers
            })
            .collect()
    }

    /// For each of [`Loaded::models`], the model casting its shadow.
    ///
    /// See [`engine::render::Renderer::cast_shadows_with`]. Each far-away model
    /// casts with the next coarser; a body's own model with its second far-away
    /// one (skipping the mid one, whose triangles would make no finer shadow on
    /// screen), or its first when it has only one; the coarsest, and a body
    /// without any, cast their own.
    #[must_use]
    pub fn shadow_casters(&self) -> Vec<Option<usize>> {
        let mut casters = vec![None; self.bodies.len() + 1 + self.far.iter().map(Vec::len).sum::<usize>()];
        for (b, tiers) in self.far_bodies().iter().enumerate() {
            casters[b] = tiers.get(1).or(tiers.first()).copied();
            for pair in tiers.windows(2) {
                casters[pair[0]] = Some(pair[1]);
            }
        }
        casters
    }
}

/// A renderer's error as the command line prints it.
#[must_use]
pub fn render_error(e: RenderError) -> Messages {
    vec![format!("ossos: {e}")]
}

/// A renderer of `models` (the content's bodies: [`Loaded::models`]) and
/// an offscreen target of `size`.
#[cfg(not(target_arch = "wasm32"))]
pub fn offscreen_renderer(models: &[&Model], size: (u32, u32)) -> Result<(Renderer, Offscreen), Messages> {
    let inst = instance();
    let (_adapter, dev, queue) = device(&inst, None).map_err(render_error)?;
    let most = dev.limits().max_texture_dimension_2d;
    if size.0 > most || size.1 > most {
        return Err(vec![format!(
            "ossos: --size {}x{} is larger than this graphics adapter draws ({most} pixels a side at most)",
            size.0, size.1
        )]);
    }
    let target = Offscreen::new(&dev, size.0, size.1);
    let renderer = Renderer::new(dev, queue, engine::render::COLOR_FORMAT, size, models);
    Ok((renderer, target))
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    /// The demo's assets, loaded (for the app's tests).
    pub(in crate::app) fn loaded() -> Loaded {
        Loaded::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets")).unwrap()
    }

    /// The full and mid models cast the far one's shadow, the far one the distant one's.
    ///
    /// The distant ones and the terrain cast their own.
    #[test]
    fn each_model_casts_the_shadow_of_a_coarser_one() {
        let loaded = loaded();
        let casters = loaded.shadow_casters();
        assert_eq!(casters.len(), loaded.models().len());
        assert_eq!(casters[loaded.bodies.len()], None, "the terrain");
        for (b, tiers) in loaded.far_bodies().iter().enumerate() {
            let [mid, far, distant] = tiers[..] else {
                panic!("three far-away models: {tiers:?}")
            };
            assert_eq!(casters[b], Some(far));
            assert_eq!(casters[mid], Some(far));
            assert_eq!(casters[far], Some(distant));
            assert_eq!(casters[distant], None);
        }
    }
}
