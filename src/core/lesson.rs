//! The lesson: an ordered sequence of presets shown in given views, each with what to look
//! at, from uniform Monte Carlo to where resampling fails. Shipped in `assets/lesson.toml`.

use serde::{Deserialize, Serialize};

use super::error::{CoreError, Result};
use super::limits;
use super::preset::Presets;
use super::scene::{Scene, TemporalMis};
use super::sir::Method;

/// The shipped lesson file.
pub const BUILTIN_LESSON: &str = include_str!("../../assets/lesson.toml");

/// Views a lesson step may name.
pub const LESSON_VIEWS: [&str; 6] = [
    "distribution",
    "figure1",
    "integrate",
    "tradeoff",
    "explainer",
    "scene",
];

/// One step of a lesson.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LessonStep {
    /// Heading shown above the plot.
    pub title: String,
    /// The preset loaded.
    pub preset: String,
    /// The view shown (one of [`LESSON_VIEWS`]).
    pub view: String,
    /// Number of candidates (default: the preset's).
    #[serde(default)]
    pub m: Option<u64>,
    /// Batch or streaming resampling (default: unchanged).
    #[serde(default)]
    pub method: Option<Method>,
    /// The explainer shows the merge step of reservoir reuse (default: one draw).
    #[serde(default)]
    pub merge: bool,
    /// The merge step's bug switches (default: none).
    #[serde(default)]
    pub bugs: crate::core::merge::MergeBugs,
    /// The scene view's scene, a built-in scene's name (default: the preset's).
    #[serde(default)]
    pub scene: Option<String>,
    /// The scene view in Play mode, frame by frame (default: the accumulated rendering).
    #[serde(default)]
    pub play: bool,
    /// ReSTIR's temporal reuse with this confidence cap, × M (default: the mode's: 1 in Play
    /// mode, off in the accumulated rendering); in the mode `play` chooses.
    #[serde(default)]
    pub confidence_cap: Option<f64>,
    /// The MIS weights of ReSTIR's temporal reuse (default: `prior`), in the mode `play`
    /// chooses.
    #[serde(default)]
    pub temporal_mis: Option<TemporalMis>,
    /// Two or three sentences of what to look at.
    pub text: String,
}

impl LessonStep {
    /// Whether the step sets one of the scene view's options.
    fn sets_scene_options(&self) -> bool {
        self.scene.is_some()
            || self.play
            || self.confidence_cap.is_some()
            || self.temporal_mis.is_some()
    }

    /// Why the step cannot be shown (its preset and view known to exist), if it cannot.
    fn refusal(&self) -> Option<String> {
        if self.m == Some(0) {
            return Some("m must be at least 1".into());
        }
        if self.sets_scene_options() && self.view != "scene" {
            return Some(format!(
                "scene, play, confidence_cap and temporal_mis are the scene view's options, \
                 not the {} view's",
                self.view
            ));
        }
        if let Some(name) = &self.scene
            && !Scene::builtin_names().contains(&name.as_str())
        {
            return Some(format!(
                "unknown scene `{name}` (one of {})",
                Scene::builtin_names().join(", ")
            ));
        }
        if let Some(cap) = self.confidence_cap {
            return limits::CONFIDENCE_CAP
                .check(cap)
                .err()
                .map(|e| e.to_string());
        }
        None
    }
}

#[derive(Debug, Deserialize)]
struct LessonFile {
    step: Vec<LessonStep>,
}

/// A sequence of lesson steps whose presets and views exist.
#[derive(Debug, Clone, PartialEq)]
pub struct Lesson {
    steps: Vec<LessonStep>,
}

impl Lesson {
    /// The shipped lesson, checked against the shipped presets.
    pub fn builtin() -> Result<Lesson> {
        Lesson::parse(BUILTIN_LESSON, &Presets::builtin()?)
    }

    /// Parses a lesson file whose steps name presets of `presets`.
    pub fn parse(text: &str, presets: &Presets) -> Result<Lesson> {
        let file: LessonFile = toml::from_str(text)
            .map_err(|e| CoreError::Preset(format!("lesson: {}", e.message())))?;
        if file.step.is_empty() {
            return Err(CoreError::Preset("lesson: it has no [[step]]".into()));
        }
        for (i, s) in file.step.iter().enumerate() {
            presets.get(&s.preset).map_err(|e| {
                CoreError::Preset(format!("lesson step {} ({}): {e}", i + 1, s.title))
            })?;
            if !LESSON_VIEWS.contains(&s.view.as_str()) {
                return Err(CoreError::Preset(format!(
                    "lesson step {} ({}): unknown view `{}` (one of {})",
                    i + 1,
                    s.title,
                    s.view,
                    LESSON_VIEWS.join(", ")
                )));
            }
            if let Some(why) = s.refusal() {
                return Err(CoreError::Preset(format!(
                    "lesson step {} ({}): {why}",
                    i + 1,
                    s.title
                )));
            }
        }
        Ok(Lesson { steps: file.step })
    }

    /// A lesson without steps (when the shipped one cannot be read).
    pub fn empty() -> Lesson {
        Lesson { steps: Vec::new() }
    }

    /// The steps in order.
    pub fn steps(&self) -> &[LessonStep] {
        &self.steps
    }

    /// Number of steps.
    pub fn len(&self) -> usize {
        self.steps.len()
    }

    /// Whether there are no steps (never true for a parsed lesson).
    pub fn is_empty(&self) -> bool {
        self.steps.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_lesson_goes_from_monte_carlo_to_reuse_and_its_bias() {
        let l = Lesson::builtin().unwrap();
        assert!(l.len() >= 8);
        let first = &l.steps()[0];
        assert_eq!(first.preset, "x2sinx-uniform");
        // Step 11 is where RIS pays (rendering); reuse and its bias come after it.
        assert_eq!(l.steps()[10].view, "scene");
        assert!(l.steps()[11..].iter().any(|s| s.view == "scene"));
        assert!(
            l.steps()[11..]
                .iter()
                .any(|s| s.merge && s.bugs == Default::default())
        );
        let last = l.steps().last().unwrap();
        assert!(
            last.merge && last.bugs.count_unsupported,
            "the lesson ends with reuse's bias"
        );
        assert!(l.steps().iter().any(|s| s.preset == "too-few-candidates"));
        assert!(l.steps().iter().any(|s| s.preset == "missing-support"));
        assert!(
            l.steps()
                .iter()
                .any(|s| s.method == Some(Method::Streaming))
        );
    }

    /// The two dynamic-lighting steps follow the ReSTIR step: moving-blinds in Play mode, a
    /// high confidence cap with prior weights (lag), then the same cap with current weights
    /// (bias).
    #[test]
    fn shipped_lesson_shows_lag_and_the_bias_of_current_weights() {
        let l = Lesson::builtin().unwrap();
        let k = l
            .steps()
            .iter()
            .position(|s| s.title == "Reusing reservoirs (ReSTIR)")
            .unwrap();
        let (lag, bias) = (&l.steps()[k + 1], &l.steps()[k + 2]);
        for s in [lag, bias] {
            assert_eq!(s.view, "scene");
            assert_eq!(s.scene.as_deref(), Some("moving-blinds"));
            assert!(s.play, "{}", s.title);
        }
        assert!(lag.confidence_cap.unwrap() >= 20.0);
        assert_eq!(lag.temporal_mis, Some(TemporalMis::Prior));
        // The bias step changes the weights alone.
        assert_eq!(bias.confidence_cap, lag.confidence_cap);
        assert_eq!(bias.temporal_mis, Some(TemporalMis::Current));
    }

    /// The scene fields parse; a step without them (an older lesson file) still loads, with
    /// the accumulated rendering and the mode's own temporal reuse.
    #[test]
    fn scene_fields_parse_and_old_steps_load_without_them() {
        let p = Presets::builtin().unwrap();
        let l = Lesson::parse(
            "[[step]]\ntitle='a'\npreset='x2sinx'\nview='scene'\nscene='swinging-lamp'\n\
             play=true\nconfidence_cap=100\ntemporal_mis='uniform'\ntext='t'\n\
             [[step]]\ntitle='b'\npreset='x2sinx'\nview='scene'\ntext='t'\n",
            &p,
        )
        .unwrap();
        let (a, b) = (&l.steps()[0], &l.steps()[1]);
        assert_eq!(a.scene.as_deref(), Some("swinging-lamp"));
        assert!(a.play);
        assert_eq!(a.confidence_cap, Some(100.0));
        assert_eq!(a.temporal_mis, Some(TemporalMis::Uniform));
        assert_eq!(
            (&b.scene, b.play, b.confidence_cap, b.temporal_mis),
            (&None, false, None, None)
        );
    }

    /// An unknown scene or MIS name, a cap outside the limits, or a scene field on another
    /// view is refused, with the step.
    #[test]
    fn bad_scene_fields_are_rejected_with_the_step() {
        let p = Presets::builtin().unwrap();
        let step = |view: &str, field: &str| {
            Lesson::parse(
                &format!(
                    "[[step]]\ntitle='a'\npreset='x2sinx'\nview='{view}'\n{field}\ntext='t'\n"
                ),
                &p,
            )
            .map_err(|e| e.to_string())
        };
        let e = step("scene", "scene='moving-curtains'").unwrap_err();
        assert!(e.contains("step 1") && e.contains("moving-curtains"), "{e}");
        assert!(e.contains("moving-blinds"), "names the known scenes: {e}");
        for cap in ["0", "-1", "nan", "1e7"] {
            let e = step("scene", &format!("confidence_cap={cap}")).unwrap_err();
            assert!(e.contains("confidence cap"), "{cap}: {e}");
        }
        assert!(step("scene", "temporal_mis='newest'").is_err());
        assert!(step("scene", "play='yes'").is_err());
        let e = step("explainer", "play=true").unwrap_err();
        assert!(e.contains("scene view"), "{e}");
        assert!(step("scene", "confidence_cap=1e6").is_ok());
    }

    #[test]
    fn bad_lessons_are_rejected_with_the_step() {
        let p = Presets::builtin().unwrap();
        let e = Lesson::parse(
            "[[step]]\ntitle='a'\npreset='nope'\nview='explainer'\ntext='t'\n",
            &p,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("step 1") && e.contains("nope"), "{e}");
        let e = Lesson::parse(
            "[[step]]\ntitle='a'\npreset='x2sinx'\nview='movie'\ntext='t'\n",
            &p,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("movie"), "{e}");
        assert!(Lesson::parse("", &p).is_err());
        assert!(Lesson::parse("[[step]]\ntitle=1", &p).is_err());
    }
}
