//! What jobs are made from, built on the worker's thread and kept for the next job: scenes
//! (a file is parsed again only when its content changes), receiver-point problems and
//! exact scene references (of still scenes, and of the play job's frames).

use std::collections::VecDeque;
use std::hash::{Hash, Hasher};
use std::sync::Arc;

use crate::core::files::read_text;
use crate::core::parallel::Control;
use crate::core::scene::{Scene, receiver_problem, reference};
use crate::core::{CoreError, Problem};

/// Where a job's problem comes from.
#[derive(Debug, Clone)]
pub enum ProblemSource {
    /// A problem built by the caller (compared by identity: the same `Arc` is the same
    /// problem).
    Built(Arc<Problem>),
    /// The 1-D problem of receiver point `x` of a scene, built by the worker.
    ScenePoint { scene: SceneSource, x: f64 },
}

impl PartialEq for ProblemSource {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (ProblemSource::Built(a), ProblemSource::Built(b)) => Arc::ptr_eq(a, b),
            (
                ProblemSource::ScenePoint { scene: s, x },
                ProblemSource::ScenePoint { scene: t, x: y },
            ) => s == t && x == y,
            _ => false,
        }
    }
}

/// Where a job's scene comes from.
#[derive(Debug, Clone)]
pub enum SceneSource {
    /// A built-in scene's name or a scene file's path, loaded by the worker (a file is
    /// parsed again only when its content changes).
    Named(String),
    /// A scene built by the caller (compared by identity).
    Built(Arc<Scene>),
}

impl PartialEq for SceneSource {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (SceneSource::Named(a), SceneSource::Named(b)) => a == b,
            (SceneSource::Built(a), SceneSource::Built(b)) => Arc::ptr_eq(a, b),
            _ => false,
        }
    }
}

/// Entries kept in each cache.
const KEEP: usize = 4;

/// The worker's caches.
#[derive(Default)]
pub struct Sources {
    /// (name or path, file content or "" for a built-in, the scene).
    scenes: Vec<(String, String, Arc<Scene>)>,
    /// (scene, x, the receiver problem).
    points: Vec<(Arc<Scene>, f64, Arc<Problem>)>,
    /// (scene, pixels, the exact reference).
    references: Vec<(Arc<Scene>, usize, Arc<Vec<f64>>)>,
    /// The exact references of the play job's recent frames.
    pub(crate) frames: FrameReferences,
}

/// Puts `entry` first in `list`, keeping at most [`KEEP`].
fn keep<T>(list: &mut Vec<T>, entry: T) {
    list.insert(0, entry);
    list.truncate(KEEP);
}

impl Sources {
    /// The scene of `source`.
    pub fn scene(&mut self, source: &SceneSource) -> Result<Arc<Scene>, CoreError> {
        let name = match source {
            SceneSource::Built(s) => return Ok(s.clone()),
            SceneSource::Named(n) => n.trim(),
        };
        let builtin = Scene::builtin_names().contains(&name);
        // A file is read (size-limited) each time, and parsed only when it changed.
        let content = if builtin {
            String::new()
        } else {
            let path = std::path::Path::new(name);
            if !path.exists() {
                // Scene::load says what is known.
                return Scene::load(name).map(Arc::new);
            }
            read_text(path).map_err(|e| CoreError::parameter("scene", e.to_string()))?
        };
        if let Some((_, _, s)) = self
            .scenes
            .iter()
            .find(|(n, c, _)| n == name && *c == content)
        {
            return Ok(s.clone());
        }
        let scene = Arc::new(if builtin {
            Scene::builtin(name)?
        } else {
            Scene::from_toml(&content, name)?
        });
        self.scenes.retain(|(n, _, _)| n != name);
        keep(&mut self.scenes, (name.to_string(), content, scene.clone()));
        Ok(scene)
    }

    /// The problem of `source`; `fresh` is set when the worker built it (the app is sent it).
    pub fn problem(
        &mut self,
        source: &ProblemSource,
        fresh: &mut bool,
        control: &Control,
    ) -> Result<Arc<Problem>, CoreError> {
        *fresh = false;
        match source {
            ProblemSource::Built(p) => Ok(p.clone()),
            ProblemSource::ScenePoint { scene, x } => {
                let scene = self.scene(scene)?;
                *fresh = true;
                if let Some((_, _, p)) = self
                    .points
                    .iter()
                    .find(|(s, px, _)| Arc::ptr_eq(s, &scene) && px == x)
                {
                    return Ok(p.clone());
                }
                let p = Arc::new(receiver_problem(&scene, *x, control)?);
                keep(&mut self.points, (scene, *x, p.clone()));
                Ok(p)
            }
        }
    }

    /// The exact reference of `scene` at `pixels` pixels (a change of M, method or budget
    /// reuses it, so the first pass shows at once).
    pub fn reference(
        &mut self,
        scene: &Arc<Scene>,
        pixels: usize,
        control: &Control,
    ) -> Result<Arc<Vec<f64>>, CoreError> {
        if let Some((_, _, r)) = self
            .references
            .iter()
            .find(|(s, p, _)| *p == pixels && (Arc::ptr_eq(s, scene) || **s == **scene))
        {
            return Ok(r.clone());
        }
        let r = Arc::new(reference(scene, pixels, control)?);
        keep(&mut self.references, (scene.clone(), pixels, r.clone()));
        Ok(r)
    }
}

/// Frames whose exact references are kept (a moving scene repeats its frames each period:
/// `moving-blinds` has 120 of them).
const KEEP_FRAMES: usize = 256;

/// The geometry a frame's reference depends on.
#[derive(Debug, Clone, PartialEq)]
struct Geometry {
    pixels: usize,
    albedo: f64,
    /// (a, b, radiance) of every emitter, then (a, b, 0) of every occluder, as bits.
    parts: Vec<[u64; 5]>,
}

impl Geometry {
    fn of(scene: &Scene, pixels: usize) -> Geometry {
        let seg = |a: [f64; 2], b: [f64; 2], v: f64| [a[0], a[1], b[0], b[1], v].map(f64::to_bits);
        let parts = scene
            .emitters
            .iter()
            .map(|e| seg(e.segment.a, e.segment.b, e.radiance))
            .chain(scene.occluders.iter().map(|o| seg(o.a, o.b, 0.0)))
            .collect();
        Geometry {
            pixels,
            albedo: scene.albedo,
            parts,
        }
    }

    fn key(&self) -> u64 {
        let mut h = std::hash::DefaultHasher::new();
        self.pixels.hash(&mut h);
        self.albedo.to_bits().hash(&mut h);
        self.parts.hash(&mut h);
        h.finish()
    }
}

/// The exact references of recent frames, by their geometry: a frame whose parts are
/// where an earlier one's were (bit for bit) has that frame's reference.
#[derive(Debug, Default)]
pub struct FrameReferences {
    kept: VecDeque<(u64, Geometry, Arc<Vec<f64>>)>,
}

impl FrameReferences {
    /// The exact reference of `at` (a frame's still scene) at `pixels` pixels, and whether it
    /// was kept.
    pub fn get(
        &mut self,
        at: &Scene,
        pixels: usize,
        control: &Control,
    ) -> Result<(Arc<Vec<f64>>, bool), CoreError> {
        let g = Geometry::of(at, pixels);
        let key = g.key();
        if let Some((_, _, r)) = self.kept.iter().find(|(k, kg, _)| *k == key && *kg == g) {
            return Ok((r.clone(), true));
        }
        let r = Arc::new(reference(at, pixels, control)?);
        if self.kept.len() >= KEEP_FRAMES {
            self.kept.pop_front();
        }
        self.kept.push_back((key, g, r.clone()));
        Ok((r, false))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A frame of the same geometry (one period on) has the kept reference, which is the
    /// exact reference of that frame.
    #[test]
    fn references_are_kept_by_geometry() {
        let scene = Scene::builtin("moving-blinds").unwrap();
        let mut refs = FrameReferences::default();
        let c = Control::new();
        let (a, kept) = refs.get(&scene.at_frame(3), 32, &c).unwrap();
        assert!(!kept);
        let (b, kept) = refs.get(&scene.at_frame(123), 32, &c).unwrap();
        assert!(kept);
        assert_eq!(*b, reference(&scene.at_frame(123), 32, &c).unwrap());
        assert!(Arc::ptr_eq(&a, &b));
        let (_, kept) = refs.get(&scene.at_frame(4), 32, &c).unwrap();
        assert!(!kept);
    }
}
