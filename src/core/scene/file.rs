//! Scenes: the receiver, the emitters and the occluders, read from TOML files (the shipped
//! ones live in `assets/scenes/`) and checked before any work.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::geometry::{Point, Segment};
use super::motion::{Animation, Flicker, Motion, MovingEmitter, MovingOccluder};
use super::parts::{Emitter, emitter_problem, occluder_problem, radiance_problem, segment_problem};
use crate::core::error::{CoreError, Result};
use crate::core::files::{check_toml_nesting, read_text};
use crate::core::limits;

/// The shipped scenes: (name, TOML text), embedded at build time from `assets/scenes/`.
pub const BUILTIN_SCENES: [(&str, &str); 4] = [
    (
        "penumbra",
        include_str!("../../../assets/scenes/penumbra.toml"),
    ),
    (
        "many-lights",
        include_str!("../../../assets/scenes/many-lights.toml"),
    ),
    (
        "moving-blinds",
        include_str!("../../../assets/scenes/moving-blinds.toml"),
    ),
    (
        "swinging-lamp",
        include_str!("../../../assets/scenes/swinging-lamp.toml"),
    ),
];

/// Receiver pixels of a scene file that does not say.
pub const DEFAULT_PIXELS: usize = 256;

/// A flatland direct-lighting scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    /// Identifier (the built-in name, or the file's `name`).
    pub name: String,
    /// One line about what the scene shows.
    pub description: String,
    /// Albedo ρ ∈ [0, 1] of the receiver.
    pub albedo: f64,
    /// The light sources.
    pub emitters: Vec<Emitter>,
    /// Opaque segments that block light.
    pub occluders: Vec<Segment>,
    /// Default number of receiver pixels.
    pub pixels: usize,
    /// The parts that move or flicker (none: a still scene).
    #[serde(default)]
    pub animation: Animation,
    /// The frame of a moving scene this still scene is ([`Scene::at_frame`]), if it is one:
    /// its emitters may face away from the receiver (they then contribute 0).
    #[serde(default)]
    pub frame: Option<u64>,
}

// ---------------------------------------------------------------------------------------
// File format

fn default_pixels() -> usize {
    DEFAULT_PIXELS
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    name: Option<String>,
    #[serde(default)]
    description: String,
    albedo: f64,
    #[serde(default = "default_pixels")]
    pixels: usize,
    #[serde(default)]
    emitter: Vec<toml::Spanned<EmitterSpec>>,
    #[serde(default)]
    occluder: Vec<toml::Spanned<SegmentSpec>>,
    #[serde(default)]
    emitter_row: Vec<toml::Spanned<EmitterRowSpec>>,
    #[serde(default)]
    occluder_row: Vec<toml::Spanned<RowSpec>>,
}

/// A point of a scene file: exactly two numbers `[x, y]`.
fn point<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Point, D::Error> {
    let v = Vec::<f64>::deserialize(d)?;
    match v[..] {
        [x, y] => Ok([x, y]),
        _ => Err(serde::de::Error::custom(format!(
            "a point is [x, y], two numbers, not {}",
            v.len()
        ))),
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct EmitterSpec {
    #[serde(deserialize_with = "point")]
    a: Point,
    #[serde(deserialize_with = "point")]
    b: Point,
    radiance: f64,
    motion: Option<Motion>,
    flicker: Option<Flicker>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SegmentSpec {
    #[serde(deserialize_with = "point")]
    a: Point,
    #[serde(deserialize_with = "point")]
    b: Point,
    motion: Option<Motion>,
}

/// `count` copies of the segment a–b, the k-th translated by k · `step`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RowSpec {
    #[serde(deserialize_with = "point")]
    a: Point,
    #[serde(deserialize_with = "point")]
    b: Point,
    #[serde(deserialize_with = "point")]
    step: Point,
    count: u64,
    /// Every segment of the row moves so, each about its own midpoint.
    motion: Option<Motion>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct EmitterRowSpec {
    #[serde(deserialize_with = "point")]
    a: Point,
    #[serde(deserialize_with = "point")]
    b: Point,
    #[serde(deserialize_with = "point")]
    step: Point,
    count: u64,
    radiance: f64,
    motion: Option<Motion>,
    flicker: Option<Flicker>,
}

/// Most receiver pixels a scene or a rendering may ask for ([`limits::PIXELS`]).
pub const MAX_PIXELS: usize = limits::PIXELS.max as usize;

/// The text before byte offset `at` (rounded down to a character boundary).
fn before(text: &str, at: usize) -> &str {
    let mut at = at.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    &text[..at]
}

/// The 1-based line of byte offset `at` in `text`.
fn line_of(text: &str, at: usize) -> usize {
    before(text, at).matches('\n').count() + 1
}

fn spanned_line<T>(text: &str, s: &toml::Spanned<T>) -> usize {
    line_of(text, s.span().start)
}

fn scene_error(reason: String) -> CoreError {
    CoreError::Parameter {
        name: "scene".into(),
        reason,
    }
}

fn scene_problem(
    albedo: f64,
    pixels: usize,
    emitters: &[Emitter],
    animation: &Animation,
) -> Option<String> {
    if !(0.0..=1.0).contains(&albedo) {
        return Some(format!("albedo {albedo} is outside [0, 1]"));
    }
    if pixels == 0 {
        return Some("pixels = 0: at least one receiver pixel is needed".into());
    }
    if let Err(e) = limits::PIXELS.check(pixels as u64) {
        return Some(e.to_string());
    }
    if let Err(e) = limits::EMITTERS.check(emitters.len() as u64) {
        return Some(e.to_string());
    }
    let total: f64 = emitters.iter().map(Emitter::power).sum();
    if !(total > 0.0) {
        return Some(if emitters.is_empty() {
            "no emitters: add at least one [[emitter]]".into()
        } else {
            "every emitter has radiance 0: the scene is dark".into()
        });
    }
    if !total.is_finite() {
        return Some("the total emitted power overflows".into());
    }
    // A frame can only be dark if every emitter with power flickers down to 0.
    let dims_to_zero = |i: usize| {
        animation
            .emitters
            .iter()
            .any(|m| m.index == i && m.flicker.is_some_and(|f| f.low == 0.0))
    };
    let lit = (0..emitters.len()).filter(|&i| emitters[i].power() > 0.0);
    if lit.clone().all(dims_to_zero) {
        return Some(
            "every emitter flickers down to radiance 0, so some frames may be dark: give one a \
             flicker low above 0, or no flicker"
                .into(),
        );
    }
    None
}

/// "emitter 3 (line 14)" and similar.
fn located(kind: &str, index: usize, line: Option<usize>) -> String {
    match line {
        Some(l) => format!("{kind} {} (line {l})", index + 1),
        None => format!("{kind} {}", index + 1),
    }
}

impl Scene {
    /// Parses a scene file; `origin` (a path or a built-in's asset name) names it in errors.
    /// Every segment must have finite coordinates and positive length, every emitter a
    /// finite radiance ≥ 0 and a side facing the receiver, the albedo must lie in [0, 1].
    pub fn from_toml(text: &str, origin: &str) -> Result<Scene> {
        check_toml_nesting(text, origin).map_err(|e| scene_error(e.to_string()))?;
        let file: SceneFile = toml::from_str(text).map_err(|e| {
            let at = e
                .span()
                .map(|s| {
                    let head = before(text, s.start);
                    let line = head.matches('\n').count() + 1;
                    let col = head.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
                    format!(" at line {line}, column {col}")
                })
                .unwrap_or_default();
            scene_error(format!(
                "{origin}{at}: invalid TOML: {}",
                e.message().split_whitespace().collect::<Vec<_>>().join(" ")
            ))
        })?;
        // Rows are counted before they are expanded: a file of a few bytes may ask for
        // billions of segments.
        let emitters_asked = file
            .emitter_row
            .iter()
            .map(|r| r.get_ref().count)
            .fold(file.emitter.len() as u64, u64::saturating_add);
        let occluders_asked = file
            .occluder_row
            .iter()
            .map(|r| r.get_ref().count)
            .fold(file.occluder.len() as u64, u64::saturating_add);
        for (limit, n) in [
            (limits::EMITTERS, emitters_asked),
            (limits::OCCLUDERS, occluders_asked),
        ] {
            limit
                .check(n)
                .map_err(|e| scene_error(format!("{origin}: {e}")))?;
        }

        let src = Source { text, origin };
        let (emitters, moving_emitters) = src.emitters(&file)?;
        let (occluders, moving_occluders) = src.occluders(&file)?;
        let animation = Animation {
            emitters: moving_emitters,
            occluders: moving_occluders,
        };
        if let Some(p) = scene_problem(file.albedo, file.pixels, &emitters, &animation) {
            return Err(scene_error(format!("{origin}: {p}")));
        }
        let name = file.name.unwrap_or_else(|| {
            Path::new(origin)
                .file_stem()
                .map_or_else(|| origin.to_string(), |s| s.to_string_lossy().into_owned())
        });
        Ok(Scene {
            name,
            description: file.description,
            albedo: file.albedo,
            emitters,
            occluders,
            pixels: file.pixels,
            animation,
            frame: None,
        })
    }

    /// The shipped scene called `name` ("penumbra" or "many-lights").
    pub fn builtin(name: &str) -> Result<Scene> {
        let (_, text) = BUILTIN_SCENES
            .iter()
            .find(|(n, _)| *n == name)
            .ok_or_else(|| {
                scene_error(format!(
                    "unknown scene `{name}` (built-in: {})",
                    Scene::builtin_names().join(", ")
                ))
            })?;
        Scene::from_toml(text, &format!("assets/scenes/{name}.toml"))
    }

    /// Names of the shipped scenes.
    pub fn builtin_names() -> Vec<&'static str> {
        BUILTIN_SCENES.iter().map(|(n, _)| *n).collect()
    }

    /// A built-in scene by name, otherwise a scene file at the path `name_or_path`.
    pub fn load(name_or_path: &str) -> Result<Scene> {
        if BUILTIN_SCENES.iter().any(|(n, _)| *n == name_or_path) {
            return Scene::builtin(name_or_path);
        }
        let path = Path::new(name_or_path);
        if !path.exists() {
            return Err(scene_error(format!(
                "`{name_or_path}` is neither a built-in scene ({}) nor an existing file",
                Scene::builtin_names().join(", ")
            )));
        }
        let text = read_text(path).map_err(|e| scene_error(e.to_string()))?;
        Scene::from_toml(&text, &path.display().to_string())
    }

    /// The same scene with every occluder removed (V ≡ 1).
    pub fn without_occluders(&self) -> Scene {
        let mut animation = self.animation.clone();
        animation.occluders.clear();
        Scene {
            name: format!("{} (no occluders)", self.name),
            occluders: Vec::new(),
            animation,
            ..self.clone()
        }
    }

    /// Checks what [`Scene::from_toml`] checks, for a scene built in code.
    pub fn validate(&self) -> Result<()> {
        let fail =
            |what: String, p: String| scene_error(format!("scene `{}`: {what}: {p}", self.name));
        let a = &self.animation;
        if let Some(i) = a
            .emitters
            .iter()
            .map(|m| m.index)
            .find(|&i| i >= self.emitters.len())
        {
            return Err(fail(
                located("moving emitter", i, None),
                "no such emitter".into(),
            ));
        }
        if let Some(i) = a
            .occluders
            .iter()
            .map(|m| m.index)
            .find(|&i| i >= self.occluders.len())
        {
            return Err(fail(
                located("moving occluder", i, None),
                "no such occluder".into(),
            ));
        }
        for (i, e) in self.emitters.iter().enumerate() {
            let m = a.emitters.iter().find(|m| m.index == i);
            let (motion, flicker) = (m.and_then(|m| m.motion), m.and_then(|m| m.flicker));
            let problem = match self.frame {
                // A frame's emitter faced the receiver at some frame of its motion.
                Some(_) => segment_problem(&e.segment).or_else(|| radiance_problem(e)),
                None => emitter_problem(e, motion.as_ref(), flicker.as_ref()),
            };
            if let Some(p) = problem {
                return Err(fail(located("emitter", i, None), p));
            }
        }
        for (i, s) in self.occluders.iter().enumerate() {
            let motion = a.occluders.iter().find(|m| m.index == i).map(|m| m.motion);
            if let Some(p) = occluder_problem(s, motion.as_ref()) {
                return Err(fail(located("occluder", i, None), p));
            }
        }
        if let Some(p) = scene_problem(self.albedo, self.pixels, &self.emitters, a) {
            return Err(scene_error(format!("scene `{}`: {p}", self.name)));
        }
        Ok(())
    }

    /// Whether the scene moves.
    pub fn is_still(&self) -> bool {
        self.animation.is_still()
    }

    /// The still scene of frame `t`: every moving part where it is at that frame, every
    /// flickering emitter at that frame's radiance ([`super::motion`]). A still scene is its
    /// own frame at every t.
    pub fn at_frame(&self, t: u64) -> Scene {
        if self.is_still() {
            return self.clone();
        }
        let mut s = Scene {
            name: format!("{} at frame {t}", self.name),
            animation: Animation::default(),
            frame: Some(t),
            ..self.clone()
        };
        for m in &self.animation.emitters {
            let e = &mut s.emitters[m.index];
            if let Some(motion) = m.motion {
                e.segment = motion.apply(&e.segment, t);
            }
            if let Some(f) = m.flicker {
                e.radiance *= f.factor(t);
            }
        }
        for m in &self.animation.occluders {
            s.occluders[m.index] = m.motion.apply(&s.occluders[m.index], t);
        }
        s
    }

    /// Total emitted power Σ radiance × length.
    pub fn total_power(&self) -> f64 {
        self.emitters.iter().map(Emitter::power).sum()
    }

    /// The receiver point at the centre of pixel `i` of `pixels`: ((i + ½)/pixels, 0).
    pub fn pixel_centre(i: usize, pixels: usize) -> Point {
        [(i as f64 + 0.5) / pixels as f64, 0.0]
    }

    /// Whether the open segment from `x` to `y` passes no occluder (one shadow ray).
    pub fn visible(&self, x: Point, y: Point) -> bool {
        !self.occluders.iter().any(|o| o.blocks(x, y))
    }
}

/// A scene file's text and where it comes from, for its errors.
struct Source<'a> {
    text: &'a str,
    origin: &'a str,
}

impl Source<'_> {
    fn fail(&self, what: String, problem: String) -> CoreError {
        scene_error(format!("{}: {what}: {problem}", self.origin))
    }

    /// The file's emitters (rows expanded) and the moving ones among them, each checked.
    fn emitters(&self, file: &SceneFile) -> Result<(Vec<Emitter>, Vec<MovingEmitter>)> {
        let (text, fail) = (self.text, |w, p| self.fail(w, p));
        let mut moving = Vec::new();
        let mut moves = |index: usize, motion: Option<Motion>, flicker: Option<Flicker>| {
            if motion.is_some() || flicker.is_some() {
                moving.push(MovingEmitter {
                    index,
                    motion,
                    flicker,
                });
            }
        };
        let mut emitters = Vec::with_capacity(file.emitter.len());
        for (i, s) in file.emitter.iter().enumerate() {
            let spec = s.get_ref();
            let e = Emitter {
                segment: Segment::new(spec.a, spec.b),
                radiance: spec.radiance,
            };
            let problem = emitter_problem(&e, spec.motion.as_ref(), spec.flicker.as_ref());
            if let Some(p) = problem {
                return Err(fail(located("emitter", i, Some(spanned_line(text, s))), p));
            }
            moves(emitters.len(), spec.motion, spec.flicker);
            emitters.push(e);
        }
        for (i, s) in file.emitter_row.iter().enumerate() {
            let r = s.get_ref();
            let row = located("emitter_row", i, Some(spanned_line(text, s)));
            let segs = expand_row(r.a, r.b, r.step, r.count).map_err(|p| fail(row.clone(), p))?;
            for (k, seg) in segs.into_iter().enumerate() {
                let e = Emitter {
                    segment: seg,
                    radiance: r.radiance,
                };
                if let Some(p) = emitter_problem(&e, r.motion.as_ref(), r.flicker.as_ref()) {
                    return Err(fail(format!("{row}, segment {}", k + 1), p));
                }
                moves(emitters.len(), r.motion, r.flicker);
                emitters.push(e);
            }
        }

        Ok((emitters, moving))
    }

    /// The file's occluders (rows expanded) and the moving ones among them, each checked.
    fn occluders(&self, file: &SceneFile) -> Result<(Vec<Segment>, Vec<MovingOccluder>)> {
        let (text, fail) = (self.text, |w, p| self.fail(w, p));
        let mut occluders = Vec::with_capacity(file.occluder.len());
        let mut moving_occluders = Vec::new();
        let mut moves = |index: usize, motion: Option<Motion>| {
            if let Some(motion) = motion {
                moving_occluders.push(MovingOccluder { index, motion });
            }
        };
        for (i, s) in file.occluder.iter().enumerate() {
            let spec = s.get_ref();
            let seg = Segment::new(spec.a, spec.b);
            if let Some(p) = occluder_problem(&seg, spec.motion.as_ref()) {
                return Err(fail(located("occluder", i, Some(spanned_line(text, s))), p));
            }
            moves(occluders.len(), spec.motion);
            occluders.push(seg);
        }
        for (i, s) in file.occluder_row.iter().enumerate() {
            let r = s.get_ref();
            let row = located("occluder_row", i, Some(spanned_line(text, s)));
            let segs = expand_row(r.a, r.b, r.step, r.count).map_err(|p| fail(row.clone(), p))?;
            for (k, seg) in segs.into_iter().enumerate() {
                if let Some(p) = occluder_problem(&seg, r.motion.as_ref()) {
                    return Err(fail(format!("{row}, segment {}", k + 1), p));
                }
                moves(occluders.len(), r.motion);
                occluders.push(seg);
            }
        }
        Ok((occluders, moving_occluders))
    }
}

/// The segments of a row, checking the row's own parameters.
fn expand_row(
    a: Point,
    b: Point,
    step: Point,
    count: u64,
) -> std::result::Result<Vec<Segment>, String> {
    if count == 0 {
        return Err("count = 0 generates no segment".into());
    }
    for (axis, v) in ["x", "y"].into_iter().zip(step) {
        if !v.is_finite() {
            return Err(format!("step.{axis} is {v} (the step must be finite)"));
        }
    }
    Ok((0..count)
        .map(|k| {
            let o = [k as f64 * step[0], k as f64 * step[1]];
            Segment::new([a[0] + o[0], a[1] + o[1]], [b[0] + o[0], b[1] + o[1]])
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::scene::parts::RECEIVER;

    const MINIMAL: &str = r#"
name = "t"
albedo = 0.5
[[emitter]]
a = [0.0, 1.0]
b = [1.0, 1.0]
radiance = 1.0
"#;

    #[test]
    fn hostile_files_are_refused_before_work() {
        // A point needs exactly two coordinates.
        let three = MINIMAL.replace("a = [0.0, 1.0]", "a = [0.0, 1.0, 7.0]");
        let e = Scene::from_toml(&three, "t.toml").unwrap_err().to_string();
        assert!(e.contains("two numbers") && e.contains("line 5"), "{e}");
        // Rows are counted before they are expanded.
        let rows = format!(
            "{MINIMAL}{}",
            "[[occluder_row]]\na = [0.1, 0.5]\nb = [0.2, 0.5]\nstep = [0.0, 0.0]\ncount = 1000000000\n"
        );
        let e = Scene::from_toml(&rows, "t.toml").unwrap_err().to_string();
        assert!(e.contains("occluders") && e.contains("out of range"), "{e}");
        let deep = format!("{MINIMAL}x = {}{}", "[".repeat(10_000), "]".repeat(10_000));
        let e = Scene::from_toml(&deep, "t.toml").unwrap_err().to_string();
        assert!(e.contains("nest"), "{e}");
    }

    #[test]
    fn builtins_load() {
        for name in Scene::builtin_names() {
            let s = Scene::builtin(name).unwrap();
            assert_eq!(s.name, name);
            s.validate().unwrap();
            assert!(!s.description.is_empty());
        }
        let m = Scene::builtin("many-lights").unwrap();
        assert!(m.emitters.len() >= 64);
        assert!(m.occluders.len() >= 200);
        let powers: Vec<f64> = m.emitters.iter().map(Emitter::power).collect();
        let (lo, hi) = powers
            .iter()
            .fold((f64::MAX, 0.0f64), |(l, h), &p| (l.min(p), h.max(p)));
        assert!(hi / lo > 100.0, "{lo} .. {hi}");
        let p = Scene::builtin("penumbra").unwrap();
        assert_eq!((p.emitters.len(), p.occluders.len()), (1, 1));
        assert!(Scene::builtin("nope").is_err());
        assert_eq!(Scene::load("penumbra").unwrap(), p);
    }

    #[test]
    fn minimal_file_defaults() {
        let s = Scene::from_toml(MINIMAL, "x/y.toml").unwrap();
        assert_eq!(s.pixels, DEFAULT_PIXELS);
        assert!(s.occluders.is_empty());
        let unnamed = MINIMAL.replace("name = \"t\"", "");
        assert_eq!(Scene::from_toml(&unnamed, "x/y.toml").unwrap().name, "y");
        assert_eq!(s.without_occluders().emitters, s.emitters);
    }

    #[test]
    fn rows_expand() {
        let text = format!(
            "{MINIMAL}\n[[occluder_row]]\na = [0.0, 0.5]\nb = [0.1, 0.5]\nstep = [0.2, 0.0]\ncount = 3\n"
        );
        let s = Scene::from_toml(&text, "t").unwrap();
        assert_eq!(s.occluders.len(), 3);
        assert_eq!(s.occluders[2].a, [0.4, 0.5]);
        let bad = text.replace("count = 3", "count = 0");
        let e = Scene::from_toml(&bad, "t").unwrap_err().to_string();
        assert!(
            e.contains("occluder_row 1 (line 9)") && e.contains("count = 0"),
            "{e}"
        );
    }

    #[test]
    fn orientation_mistake_is_caught() {
        let text = MINIMAL.replace(
            "a = [0.0, 1.0]\nb = [1.0, 1.0]",
            "a = [1.0, 1.0]\nb = [0.0, 1.0]",
        );
        let e = Scene::from_toml(&text, "t").unwrap_err().to_string();
        assert!(
            e.contains("emitter 1 (line 4)") && e.contains("faces away"),
            "{e}"
        );
    }

    /// Moving parts: parsed with their motion, moved by `at_frame`, and refused with one line
    /// naming the part when a motion is unusable.
    #[test]
    fn moving_parts_load_and_bad_motions_are_refused() {
        let moving = format!(
            "{MINIMAL}motion = {{ offset = [0.5, 0.0], period = 10 }}\n\
             flicker = {{ low = 0.5, period = 4 }}\n\
             [[occluder_row]]\na = [0.1, 0.5]\nb = [0.2, 0.5]\nstep = [0.3, 0.0]\ncount = 2\n\
             motion = {{ rotate = 1.0, period = 6 }}\n"
        );
        let s = Scene::from_toml(&moving, "m.toml").unwrap();
        assert!(!s.is_still());
        assert_eq!(s.animation.emitters.len(), 1);
        assert_eq!(s.animation.occluders.len(), 2);
        assert_eq!(s.at_frame(0).emitters, s.emitters);
        let f5 = s.at_frame(5);
        assert!(f5.is_still() && f5.name.ends_with("at frame 5"));
        assert!((f5.emitters[0].segment.a[0] - 0.5).abs() < 1e-12);
        assert!((f5.emitters[0].radiance - 0.75).abs() < 1e-12);
        assert!((s.at_frame(2).emitters[0].radiance - 0.5).abs() < 1e-12);
        let r = f5.occluders[1];
        assert!((r.length() - 0.1).abs() < 1e-12 && r.a[1] != 0.5);
        let refusal = |text: String| Scene::from_toml(&text, "m.toml").unwrap_err().to_string();
        let e = refusal(moving.replace("period = 10", "period = 0"));
        assert!(
            e.contains("emitter 1 (line 4)") && e.contains("motion period"),
            "{e}"
        );
        let e = refusal(moving.replace("offset = [0.5, 0.0]", "offset = [nan, 0.0]"));
        assert!(e.contains("offset dx is NaN"), "{e}");
        let e = refusal(moving.replace("low = 0.5", "low = 2"));
        assert!(e.contains("flicker low = 2"), "{e}");
        let e = refusal(moving.replace("offset = [0.5, 0.0]", "offset = [0.0, -2.0]"));
        assert!(e.contains("through the receiver (near frame 3)"), "{e}");
        let e = refusal(moving.replace(
            "rotate = 1.0, period = 6",
            "offset = [0.0, -1.0], period = 6",
        ));
        assert!(
            e.contains("occluder_row 1") && e.contains("through the receiver"),
            "{e}"
        );
        // Facing away at some frames is allowed (that frame's scene renders, the emitter
        // giving 0); at every frame it is not.
        let tilting = moving.replace("offset = [0.5, 0.0]", "rotate = 3.14159");
        let t = Scene::from_toml(&tilting, "m.toml").unwrap();
        let away_at_5 = t.at_frame(5);
        assert!(
            !away_at_5.emitters[0].faces(RECEIVER.a) && !away_at_5.emitters[0].faces(RECEIVER.b)
        );
        away_at_5.validate().unwrap();
        let away = MINIMAL.replace(
            "a = [0.0, 1.0]\nb = [1.0, 1.0]",
            "a = [1.0, 1.0]\nb = [0.0, 1.0]",
        );
        let e = refusal(format!(
            "{away}motion = {{ offset = [0.1, 0.0], period = 10 }}\n"
        ));
        assert!(
            e.contains("faces away from the whole receiver at every frame"),
            "{e}"
        );
        let e = refusal(format!("{MINIMAL}flicker = {{ low = 0.0, period = 10 }}\n"));
        assert!(e.contains("may be dark"), "{e}");
        let e = refusal(format!("{MINIMAL}motion = {{ offset = [0.0, 0.0] }}\n"));
        assert!(e.contains("period"), "{e}");
    }

    #[test]
    fn code_built_scene_is_validated() {
        let mut s = Scene::from_toml(MINIMAL, "t").unwrap();
        s.occluders.push(Segment::new([0.1, f64::NAN], [0.2, 0.3]));
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("occluder 1") && e.contains("a.y is NaN"), "{e}");
        s.occluders.clear();
        s.albedo = 1.5;
        assert!(s.validate().unwrap_err().to_string().contains("albedo 1.5"));
    }
}
