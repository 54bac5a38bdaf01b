//! The scene job: every method renders the receiver with the core's [`Renderer`], the
//! methods taking turns pass by pass (so all of them show early), towards equal samples or
//! equal time, against the exact reference.

use std::sync::Arc;
use std::time::Instant;

use crate::core::CoreError;
use crate::core::limits;
use crate::core::scene::{Goal, Prepared, Renderer, Scene, Scored, mse};

use super::sources::Sources;
use super::{Job, Output, Sink, Stats};

/// One method's rendering of the receiver in a scene job, as far as it got.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneRun {
    /// The image so far with its error and efficiency.
    pub scored: Scored,
    /// (seconds, mse) after each progressive pass.
    pub curve: Vec<(f64, f64)>,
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
}

/// Runs a [`Job::Scene`].
pub(crate) fn run(job: &Job, sources: &mut Sources, sink: &Sink) -> Result<(), CoreError> {
    let Job::Scene {
        scene,
        methods,
        m,
        spp,
        pixels,
        seed,
        equal_time,
    } = job
    else {
        return Err(CoreError::parameter("job", "not a scene job"));
    };
    if methods.is_empty() {
        return Err(CoreError::parameter(
            "methods",
            "choose at least one method",
        ));
    }
    let goal = match equal_time {
        Some(t) => Goal::Seconds(limits::SECONDS.check(*t)?),
        None => Goal::Samples(limits::SPP.check(*spp)?),
    };
    let scene = sources.scene(scene)?;
    sink.send(Output::Scene(scene.clone()), 0.0, false, Stats::default());
    let prepared = Prepared::new(&scene)?;
    let mut renderers = methods
        .iter()
        .map(|&method| Renderer::new(prepared.clone(), method, *m, *pixels, *seed))
        .collect::<Result<Vec<_>, _>>()?;
    let reference = sources.reference(&scene, *pixels, sink.control)?;
    let mut curves: Vec<Vec<(f64, f64)>> = vec![Vec::new(); renderers.len()];
    let mut started: Vec<bool> = vec![false; renderers.len()];
    let begun = Instant::now();
    loop {
        let mut any = false;
        for i in 0..renderers.len() {
            if renderers[i].next_pass(goal).is_none() {
                continue;
            }
            sink.check()?;
            any = true;
            // False when the time budget cut the pass: the renderer is done as it was.
            if renderers[i].step(goal, sink.control)? {
                started[i] = true;
                let img = renderers[i].image();
                curves[i].push((img.seconds, mse(&img.radiance, &reference)?));
            }
            let done = renderers.iter().all(|r| r.next_pass(goal).is_none());
            send(
                &renderers, &started, &curves, &scene, &reference, goal, done, begun, sink,
            )?;
        }
        if !any {
            return Ok(());
        }
    }
}

/// Sends what every started renderer has so far.
#[allow(clippy::too_many_arguments)]
fn send(
    renderers: &[Renderer],
    started: &[bool],
    curves: &[Vec<(f64, f64)>],
    scene: &Arc<Scene>,
    reference: &Arc<Vec<f64>>,
    goal: Goal,
    done: bool,
    begun: Instant,
    sink: &Sink,
) -> Result<(), CoreError> {
    let mut runs = Vec::new();
    for (i, r) in renderers.iter().enumerate().filter(|(i, _)| started[*i]) {
        runs.push(SceneRun {
            scored: Scored::new(r.image(), reference)?,
            curve: curves[i].clone(),
        });
    }
    let warnings = Scored::warnings(reference, runs.iter().map(|r| &r.scored));
    let progress = match goal {
        Goal::Samples(total) => {
            runs.iter().map(|r| r.scored.image.spp as f64).sum::<f64>()
                / (total as f64 * renderers.len() as f64)
        }
        Goal::Seconds(budget) => {
            renderers
                .iter()
                .map(|r| {
                    if r.next_pass(goal).is_none() {
                        budget
                    } else {
                        r.seconds().min(budget)
                    }
                })
                .sum::<f64>()
                / (budget * renderers.len() as f64)
        }
    };
    let samples: u64 = runs
        .iter()
        .map(|r| r.scored.image.spp * r.scored.image.radiance.len() as u64)
        .sum();
    let nulls = renderers.iter().map(Renderer::null_samples).sum();
    sink.send(
        Output::Render(Box::new(SceneOutput {
            scene: scene.clone(),
            pixels: reference.len(),
            reference: reference.clone(),
            runs,
        })),
        (progress as f32).clamp(0.0, 1.0),
        done,
        Stats {
            samples,
            samples_per_second: samples as f64 / begun.elapsed().as_secs_f64().max(1e-9),
            nulls,
            warnings,
        },
    );
    Ok(())
}
