//! What the scene view shows (a still rendering or Play mode's frame), the receiver as it is
//! drawn, and what the user did in the view.

use crate::core::scene::{Scene, SceneMethod};
use crate::worker::{PlayFrame, SceneOutput};

use super::play::{PlayAction, Player};

/// What the view drew and what the user did in it.
#[derive(Debug, Clone, Default)]
pub struct SceneResponse {
    /// Screen rectangle of the plots.
    pub rect: Option<egui::Rect>,
    pub action: Option<SceneAction>,
    /// How the radiance plot maps receiver x (and radiance) to the screen.
    pub floor: Option<egui_plot::PlotTransform>,
    /// How the scene drawing maps the scene to the screen.
    pub drawing: Option<egui_plot::PlotTransform>,
    /// A Play mode action (a drag in the drawing).
    pub play: Option<PlayAction>,
    /// Whether a box holds a refused text (None: the boxes were folded away).
    pub refused: Option<bool>,
}

/// What the user did in the view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SceneAction {
    /// Open the 1-D problem at receiver point x in the distribution view.
    OpenPoint(f64),
}

/// What the view shows: the accumulated rendering, or Play mode's frame.
#[derive(Clone, Copy)]
pub(super) enum Shown<'a> {
    Still(&'a SceneOutput),
    Frame(&'a PlayFrame, &'a Player),
}

/// The receiver as the view draws it: the reference, each method's image and signed error.
pub(super) struct Picture<'a> {
    pub(super) scene: &'a Scene,
    pub(super) reference: &'a [f64],
    /// (method, M, radiance of each pixel).
    pub(super) images: Vec<(SceneMethod, u64, &'a [f64])>,
    /// (method, signed error of each pixel).
    pub(super) errors: Vec<(SceneMethod, &'a [f64])>,
    /// What the signed errors are.
    pub(super) errors_are: String,
}

impl<'a> Shown<'a> {
    pub(super) fn picture(self) -> Picture<'a> {
        match self {
            Shown::Still(o) => {
                let runs = o.runs.first().map_or(1, |r| r.scored.runs);
                Picture {
                    scene: &o.scene,
                    reference: &o.reference,
                    images: o
                        .runs
                        .iter()
                        .map(|r| {
                            let img = &r.scored.image;
                            (img.method, img.m, img.radiance.as_slice())
                        })
                        .collect(),
                    errors: o
                        .runs
                        .iter()
                        .map(|r| (r.scored.image.method, r.signed_error.as_slice()))
                        .collect(),
                    errors_are: format!(
                        "signed error (image − exact) averaged over {runs} run{}",
                        if runs == 1 { "" } else { "s" }
                    ),
                }
            }
            Shown::Frame(f, _) => Picture {
                scene: &f.scene,
                reference: &f.reference,
                images: f
                    .methods
                    .iter()
                    .map(|m| (m.method, m.m, m.image.radiance.as_slice()))
                    .collect(),
                errors: f
                    .methods
                    .iter()
                    .map(|m| (m.method, m.signed_error.as_slice()))
                    .collect(),
                errors_are: format!("signed error (image − exact) of frame {}", f.frame()),
            },
        }
    }
}
