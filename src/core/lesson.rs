//! The lesson: an ordered sequence of presets shown in given views, each with what to look
//! at, from uniform Monte Carlo to where resampling fails. Shipped in `assets/lesson.toml`.

use serde::{Deserialize, Serialize};

use super::error::{CoreError, Result};
use super::preset::Presets;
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
    /// Two or three sentences of what to look at.
    pub text: String,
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
            if s.m == Some(0) {
                return Err(CoreError::Preset(format!(
                    "lesson step {} ({}): m must be at least 1",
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
