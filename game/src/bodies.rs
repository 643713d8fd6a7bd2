//! The bodies' meshes: each body of the content with its model (OBJ, MTL
//! and its own point file) read and bound to the skeleton, for drawing.
//! The simulation knows bodies only by their proportions; this is where
//! their parts are read, and where a worn label the model lacks is refused
//! at its line of `body.toml`.

use engine::Skeleton;
use engine::animate::Body;
use engine::error::FileError;
use engine::model::Model;
use sim::Content;
use sim::content::BodyDef;

/// Reads the model of `def` and binds it to the skeleton its `body.toml`
/// names. Fails, naming the file and line, on a bad model or a worn label
/// the model has no parts for.
pub fn load_body(def: &BodyDef) -> Result<Body, FileError> {
    let skeleton = Skeleton::load(&def.skeleton)?;
    let model = Model::load(&def.model, &def.points).map_err(|e| named(def, e))?;
    let body = Body::new(model, &skeleton)?;
    let labels = body.model.labels();
    if let Some(w) = def.wears.iter().find(|w| !labels.contains(&w.label.as_str())) {
        return Err(FileError::new(
            def.path.display().to_string(),
            w.line,
            format!(
                "the model has no parts labelled '{}' (it has: {})",
                w.label,
                labels.join(", ")
            ),
        ));
    }
    Ok(body)
}

/// `e` at the line of `body.toml` naming the model or its points when it
/// says that file could not be read at all ([`sim::error::named_by`]).
fn named(def: &BodyDef, e: FileError) -> FileError {
    let dir = def.path.parent().unwrap_or(std::path::Path::new("."));
    let by = def.path.display().to_string();
    for (key, file, line) in [
        ("model", &def.model, def.lines[0]),
        ("points", &def.points, def.lines[1]),
    ] {
        if e.path == file.display().to_string() {
            let name = file.strip_prefix(dir).unwrap_or(file).display().to_string();
            return sim::error::named_by(e, &by, line, key, &name);
        }
    }
    e
}

/// Every body of `content`, in its order (the simulation's body indices).
pub fn load_bodies(content: &Content) -> Result<Vec<Body>, FileError> {
    content.bodies.iter().map(load_body).collect()
}
