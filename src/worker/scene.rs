//! The scene job: every method renders the receiver with the core's [`Renderer`], the
//! methods (and each method's independent runs) taking turns pass by pass (so all of them
//! show early), towards equal samples or equal time, against the exact reference.

use std::sync::Arc;
use std::time::Instant;

use crate::core::CoreError;
use crate::core::limits;
use crate::core::sampling::run_seed;
use crate::core::scene::{
    Goal, MethodSettings, Prepared, Renderer, Scene, SceneMethod, Scored, mse,
};

use super::sources::{SceneSource, Sources};
use super::{JobContext, JobError, JobKind, Output, Sink, Stats};

/// Flatland direct lighting: every method renders the receiver progressively (the methods
/// taking turns, pass by pass), against the exact reference; its results are
/// [`SceneOutput`]s.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneJob {
    pub scene: SceneSource,
    /// The methods, in the order of [`SceneOutput::runs`].
    pub methods: Vec<SceneMethod>,
    /// What the methods read: M, the guide, ReSTIR's reuse.
    pub settings: MethodSettings,
    /// Samples per pixel of each method (equal samples; ignored with `equal_time`).
    pub spp: u64,
    pub pixels: usize,
    pub seed: u64,
    /// Seconds per method (equal time); `None` = equal samples (`spp`).
    pub equal_time: Option<f64>,
    /// Independent renderings of every method (their signed errors averaged: the bias).
    pub runs: u64,
}

impl JobKind for SceneJob {
    fn label(&self) -> &'static str {
        "scene"
    }
    fn run(&self, cx: &mut JobContext<'_, '_>) -> Result<(), JobError> {
        run(self, cx.sources, cx.sink)
    }
}

/// One method's rendering of the receiver in a scene job, as far as it got.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneRun {
    /// The images so far (one per run) with their error, bias and efficiency.
    pub scored: Scored,
    /// (seconds, mse) of the first run after each progressive pass.
    pub curve: Vec<(f64, f64)>,
    /// Each pixel's signed error (image − reference), averaged over the runs so far.
    pub signed_error: Vec<f64>,
}

/// What a scene job shows.
#[derive(Debug, Clone)]
pub struct SceneOutput {
    pub scene: Arc<Scene>,
    pub pixels: usize,
    /// The exact radiance of each pixel.
    pub reference: Arc<Vec<f64>>,
    /// One per method that has rendered at least one pass, in the job's method order.
    pub runs: Vec<SceneRun>,
    /// What the methods read (M, the guide, ReSTIR's reuse).
    pub settings: MethodSettings,
    /// The methods that could not render, and why (the others render on).
    pub failed: Vec<(SceneMethod, CoreError)>,
}

/// Runs a [`SceneJob`].
fn run(job: &SceneJob, sources: &mut Sources, sink: &Sink) -> Result<(), JobError> {
    let SceneJob {
        scene,
        methods,
        settings,
        spp,
        pixels,
        seed,
        equal_time,
        runs,
    } = job;
    if methods.is_empty() {
        return Err(CoreError::parameter("methods", "choose at least one method").into());
    }
    let goal = match equal_time {
        Some(t) => Goal::Seconds(limits::SECONDS.check(*t)?),
        None => Goal::Samples(limits::SPP.check(*spp)?),
    };
    let runs = limits::RUNS.check(*runs)?;
    // A method whose settings are refused fails alone; with none left, the job fails.
    let mut failed = Vec::new();
    for &method in methods {
        if let Err(error) = settings.check(method) {
            failed.push((method, error));
        }
    }
    let scene = sources.scene(scene).map_err(JobError::Scene)?;
    sink.send(Output::Scene(scene.clone()), 0.0, false, Stats::default());
    let prepared = Prepared::new(&scene).map_err(JobError::Scene)?;
    // renderers[method][run], none for a method that failed
    let mut renderers: Vec<Vec<Renderer>> = methods
        .iter()
        .map(|&method| {
            if failed.iter().any(|(m, _)| *m == method) {
                return Vec::new();
            }
            (0..runs)
                .map(|r| {
                    Renderer::new(
                        prepared.clone(),
                        method,
                        settings,
                        *pixels,
                        run_seed(*seed, r),
                    )
                })
                .collect::<Result<Vec<_>, _>>()
                .unwrap_or_else(|error| {
                    failed.push((method, error));
                    Vec::new()
                })
        })
        .collect();
    if renderers.iter().all(Vec::is_empty)
        && let Some((method, error)) = failed.first().cloned()
    {
        return Err(JobError::Method { method, error });
    }
    let reference = sources
        .reference(&scene, *pixels, sink.control)
        .map_err(JobError::Reference)?;
    let mut curves: Vec<Vec<(f64, f64)>> = vec![Vec::new(); renderers.len()];
    let begun = Instant::now();
    let out = Out {
        scene: &scene,
        reference: &reference,
        settings: *settings,
        goal,
        begun,
    };
    // Methods take turns pass by pass; within a method, its runs take turns too.
    loop {
        let mut any = false;
        for i in 0..renderers.len() {
            for r in 0..renderers[i].len() {
                if renderers[i][r].next_pass(goal).is_none() {
                    continue;
                }
                sink.check()?;
                any = true;
                // False when the time budget cut the pass: the renderer is done as it was.
                match renderers[i][r].step(goal, sink.control) {
                    Ok(true) if r == 0 => {
                        let img = renderers[i][0].image();
                        curves[i].push((img.seconds, mse(&img.radiance, &reference)?));
                    }
                    Ok(_) => {}
                    Err(CoreError::Cancelled) => return Err(CoreError::Cancelled.into()),
                    // The method stops; the others render on.
                    Err(error) => {
                        failed.push((methods[i], error));
                        renderers[i].clear();
                    }
                }
                let done = renderers
                    .iter()
                    .flatten()
                    .all(|x| x.next_pass(goal).is_none());
                out.send(&renderers, &curves, &failed, done, sink)?;
                if renderers[i].is_empty() {
                    break;
                }
            }
        }
        if !any {
            return Ok(());
        }
    }
}

/// What every send of a job shares.
struct Out<'a> {
    scene: &'a Arc<Scene>,
    reference: &'a Arc<Vec<f64>>,
    settings: MethodSettings,
    goal: Goal,
    begun: Instant,
}

impl Out<'_> {
    /// Sends what every method has so far (the runs that have rendered a pass).
    fn send(
        &self,
        renderers: &[Vec<Renderer>],
        curves: &[Vec<(f64, f64)>],
        failed: &[(SceneMethod, CoreError)],
        done: bool,
        sink: &Sink,
    ) -> Result<(), CoreError> {
        let reference = self.reference;
        let mut runs = Vec::new();
        for (i, method) in renderers.iter().enumerate() {
            let images: Vec<_> = method
                .iter()
                .filter(|r| r.spp() > 0)
                .map(Renderer::image)
                .collect();
            if images.is_empty() {
                continue;
            }
            let mut signed_error = vec![0.0; reference.len()];
            for img in &images {
                for ((e, v), r) in signed_error
                    .iter_mut()
                    .zip(&img.radiance)
                    .zip(reference.iter())
                {
                    *e += (v - r) / images.len() as f64;
                }
            }
            runs.push(SceneRun {
                scored: Scored::of_runs(images, reference)?,
                curve: curves[i].clone(),
                signed_error,
            });
        }
        let warnings = Scored::warnings(reference, runs.iter().map(|r| &r.scored));
        let all: Vec<&Renderer> = renderers.iter().flatten().collect();
        let progress = match self.goal {
            Goal::Samples(total) => {
                all.iter().map(|r| r.spp() as f64).sum::<f64>() / (total as f64 * all.len() as f64)
            }
            Goal::Seconds(budget) => {
                all.iter()
                    .map(|r| {
                        if r.next_pass(self.goal).is_none() {
                            budget
                        } else {
                            r.seconds().min(budget)
                        }
                    })
                    .sum::<f64>()
                    / (budget * all.len() as f64)
            }
        };
        let samples: u64 = all.iter().map(|r| r.spp() * reference.len() as u64).sum();
        let nulls = all.iter().map(|r| r.null_samples()).sum();
        sink.send(
            Output::of(SceneOutput {
                scene: self.scene.clone(),
                pixels: reference.len(),
                reference: reference.clone(),
                runs,
                settings: self.settings,
                failed: failed.to_vec(),
            }),
            (progress as f32).clamp(0.0, 1.0),
            done,
            Stats {
                samples,
                samples_per_second: samples as f64 / self.begun.elapsed().as_secs_f64().max(1e-9),
                nulls,
                warnings,
            },
        );
        Ok(())
    }
}
