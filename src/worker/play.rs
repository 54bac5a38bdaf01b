//! The play job: a scene rendered frame by frame for the scene view's Play mode.
//!
//! The view asks for one frame at a time through a [`PlayClock`]: the next frame as soon as
//! it has the last one (so the job renders frame t + 1 while the UI shows frame t, and never
//! runs ahead of what is shown), a single frame when stepping, any frame when scrubbing. The
//! job renders the frame asked for with every method's [`Animator`] — whose reservoirs and
//! guide carry over from the frames rendered before, whatever their numbers: a scrubbed jump
//! is a sudden motion to the reuse — and computes that frame's exact reference, and sends
//! both. The view may also hand the clock an edited scene (an emitter or occluder dragged
//! while it plays): from the next frame on the job renders that scene instead, with the same
//! animators (the reuse adapts, as to any motion), once it passes the scene checks. The job
//! ends only when it is cancelled (a new job, or another view).

use std::sync::{Arc, Condvar, Mutex, PoisonError};
use std::time::{Duration, Instant};

use crate::core::CoreError;
use crate::core::limits;
use crate::core::parallel::Control;
use crate::core::scene::{
    Animator, FrameImage, MethodSettings, PerFrame, Prepared, Scene, SceneMethod, mse,
};

use super::sources::{SceneSource, Sources};
use super::{JobContext, JobError, JobKind, Output, Sink, Stats};

/// The scene view's Play mode: every method renders the frames the view asks for through
/// `clock`, one at a time, each against its exact reference; runs until cancelled. Its
/// results are [`PlayFrame`]s.
#[derive(Debug, Clone, PartialEq)]
pub struct PlayJob {
    pub scene: SceneSource,
    /// The methods, in the order of [`PlayFrame::methods`].
    pub methods: Vec<SceneMethod>,
    pub settings: MethodSettings,
    pub pixels: usize,
    pub seed: u64,
    /// Samples per pixel of each method and frame.
    pub spp_per_frame: u64,
    pub clock: PlayClock,
}

impl JobKind for PlayJob {
    fn label(&self) -> &'static str {
        "play"
    }
    // The play job renders one scene frame by frame: any failure is the scene's (as the
    // app showed it before jobs had typed errors).
    fn run(&self, cx: &mut JobContext<'_, '_>) -> Result<(), JobError> {
        run(self, cx.sources, cx.sink).map_err(JobError::Scene)
    }
}

/// The latest frame the view asked for: `seq` counts the requests (0: none yet).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FrameRequest {
    pub seq: u64,
    pub frame: u64,
}

/// What the view asks for.
#[derive(Debug, Default)]
struct Want {
    request: FrameRequest,
    /// The scene edited by the user, rendered instead of the job's (None: the job's).
    edit: Option<Arc<Scene>>,
}

#[derive(Debug, Default)]
struct ClockState {
    want: Mutex<Want>,
    wake: Condvar,
}

/// How the scene view asks the play job for frames. Clones share one clock; jobs compare
/// their clocks by identity.
#[derive(Debug, Clone, Default)]
pub struct PlayClock(Arc<ClockState>);

impl PartialEq for PlayClock {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

/// How often a job waiting for a request looks at its control.
const WAIT_SLICE: Duration = Duration::from_millis(20);

impl PlayClock {
    /// Asks for `frame` (replacing any request not yet served); returns the request.
    pub fn request(&self, frame: u64) -> FrameRequest {
        let mut want = self.lock();
        want.request.seq += 1;
        want.request.frame = frame;
        let r = want.request;
        drop(want);
        self.0.wake.notify_all();
        r
    }

    /// The latest request (seq 0: none yet).
    pub fn latest(&self) -> FrameRequest {
        self.lock().request
    }

    /// Renders `scene` (edited by the user; None: the job's own) from the next frame on.
    pub fn edit(&self, scene: Option<Arc<Scene>>) {
        self.lock().edit = scene;
    }

    /// The edited scene, if any.
    pub fn edited(&self) -> Option<Arc<Scene>> {
        self.lock().edit.clone()
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Want> {
        self.0.want.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Waits for a request newer than `served`, looking at `control` every [`WAIT_SLICE`].
    /// A new job (served = 0) serves the latest request at once, so a change of settings
    /// shows the current frame rendered anew.
    fn next(
        &self,
        served: u64,
        control: &Control,
    ) -> Result<(FrameRequest, Option<Arc<Scene>>), CoreError> {
        let mut want = self.lock();
        loop {
            if control.is_cancelled() {
                return Err(CoreError::Cancelled);
            }
            if want.request.seq > served {
                return Ok((want.request, want.edit.clone()));
            }
            want = self
                .0
                .wake
                .wait_timeout(want, WAIT_SLICE)
                .unwrap_or_else(PoisonError::into_inner)
                .0;
        }
    }
}

/// One method's rendering of one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct PlayMethod {
    pub method: SceneMethod,
    pub m: u64,
    pub image: FrameImage,
    /// The frame's MSE against the frame's reference.
    pub mse: f64,
    /// Each pixel's signed error (image − reference).
    pub signed_error: Vec<f64>,
    /// The mean signed error over the pixels.
    pub bias: f64,
}

/// A frame of the play job.
#[derive(Debug, Clone)]
pub struct PlayFrame {
    /// The request it answers.
    pub request: FrameRequest,
    /// The still scene of the frame ([`Scene::at_frame`]).
    pub scene: Arc<Scene>,
    /// The frame's exact radiance of each pixel.
    pub reference: Arc<Vec<f64>>,
    /// One per method, in the job's order.
    pub methods: Vec<PlayMethod>,
    /// What the methods read.
    pub settings: MethodSettings,
    /// The worker's time for the frame (the methods, and the reference unless it was kept
    /// from an earlier frame of the same geometry).
    pub seconds: f64,
    /// Of which the reference took (0 when it was kept).
    pub reference_seconds: f64,
    /// Why the scene edited last was refused (the frame shows the last scene that passed).
    pub refused: Option<String>,
}

impl PlayFrame {
    /// The frame number.
    pub fn frame(&self) -> u64 {
        self.request.frame
    }
}

/// Runs a [`PlayJob`].
fn run(job: &PlayJob, sources: &mut Sources, sink: &Sink) -> Result<(), CoreError> {
    let PlayJob {
        scene,
        methods,
        settings,
        pixels,
        seed,
        spp_per_frame,
        clock,
    } = job;
    if methods.is_empty() {
        return Err(CoreError::parameter(
            "methods",
            "choose at least one method",
        ));
    }
    let per = PerFrame::Samples(limits::SPP.check(*spp_per_frame)?);
    limits::PIXELS.check(*pixels as u64)?;
    for &method in methods {
        settings.check(method)?;
    }
    let scene = sources.scene(scene)?;
    sink.send(Output::Scene(scene.clone()), 0.0, false, Stats::default());
    scene.validate()?;
    let lights = scene.emitters.len();
    let mut edits = Edits {
        current: scene.clone(),
        refused: None,
    };
    let mut animators = methods
        .iter()
        .map(|&m| Animator::new(m, settings, *pixels, lights, *seed))
        .collect::<Result<Vec<_>, _>>()?;
    let begun = Instant::now();
    let mut served = 0;
    let mut samples = 0u64;
    loop {
        let (request, edit) = clock.next(served, sink.control)?;
        served = request.seq;
        let t = limits::AT_FRAME.check(request.frame)?;
        let started = Instant::now();
        // An edit of another scene (made before the view heard of a new one) is not this one's.
        let edit = edit.filter(|e| e.name == scene.name);
        edits.take(edit.unwrap_or_else(|| scene.clone()));
        let at = Arc::new(edits.current.at_frame(t));
        let (reference, kept) = sources.frames.get(&at, *pixels, sink.control)?;
        let reference_seconds = if kept {
            0.0
        } else {
            started.elapsed().as_secs_f64()
        };
        let prepared = Prepared::new(&at)?;
        let mut rendered = Vec::with_capacity(animators.len());
        for a in &mut animators {
            let image = a.frame(&prepared, per, sink.control)?;
            samples += image.spp * *pixels as u64;
            rendered.push(scored(a, image, &reference)?);
        }
        let nulls = rendered.iter().map(|r| r.image.null_samples).sum();
        sink.send(
            Output::of(PlayFrame {
                request,
                scene: at,
                reference,
                methods: rendered,
                settings: *settings,
                seconds: started.elapsed().as_secs_f64(),
                reference_seconds,
                refused: edits.refused.as_ref().map(|(_, why)| why.clone()),
            }),
            1.0,
            true,
            Stats {
                samples,
                samples_per_second: samples as f64 / begun.elapsed().as_secs_f64().max(1e-9),
                nulls,
                warnings: Vec::new(),
            },
        );
    }
}

/// The scene the play job renders: the job's, or the last edit that passed the checks.
struct Edits {
    current: Arc<Scene>,
    /// The edit refused last, and why.
    refused: Option<(Arc<Scene>, String)>,
}

impl Edits {
    /// Renders `wanted` from now on if it passes the scene checks and has as many emitters
    /// as the animators were made for (an edit moves parts, it adds none).
    fn take(&mut self, wanted: Arc<Scene>) {
        let seen = |s: &Arc<Scene>| Arc::ptr_eq(s, &wanted);
        if seen(&self.current) || self.refused.as_ref().is_some_and(|(s, _)| seen(s)) {
            return;
        }
        let check = if wanted.emitters.len() != self.current.emitters.len() {
            Err(CoreError::parameter(
                "edit",
                "an edit may move emitters, not add or remove them",
            ))
        } else {
            wanted.validate()
        };
        match check {
            Ok(()) => {
                self.current = wanted;
                self.refused = None;
            }
            Err(e) => self.refused = Some((wanted, e.to_string())),
        }
    }
}

/// `image` of `a`'s method against the frame's `reference`.
fn scored(a: &Animator, image: FrameImage, reference: &[f64]) -> Result<PlayMethod, CoreError> {
    let signed_error: Vec<f64> = image
        .radiance
        .iter()
        .zip(reference)
        .map(|(v, r)| v - r)
        .collect();
    let bias = signed_error.iter().sum::<f64>() / signed_error.len().max(1) as f64;
    Ok(PlayMethod {
        method: a.method(),
        m: a.m(),
        mse: mse(&image.radiance, reference)?,
        image,
        signed_error,
        bias,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A request wakes a waiting job; a cancelled control ends the wait; a new job serves
    /// the latest request at once.
    #[test]
    fn the_clock_serves_the_latest_request() {
        let clock = PlayClock::default();
        assert_eq!(clock.latest().seq, 0);
        let c = clock.clone();
        let waiter = std::thread::spawn(move || c.next(0, &Control::new()));
        clock.request(7);
        assert_eq!(
            waiter.join().unwrap().unwrap().0,
            FrameRequest { seq: 1, frame: 7 }
        );
        clock.request(9);
        assert_eq!(clock.next(0, &Control::new()).unwrap().0.frame, 9);
        let control = Control::new();
        control.cancel();
        assert!(matches!(clock.next(2, &control), Err(CoreError::Cancelled)));
    }
}
