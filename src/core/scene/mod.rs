//! Flatland direct lighting: a receiver segment lit by emitter segments past opaque
//! occluder segments, rendered per receiver pixel by importance sampling, RIS, guided
//! sampling and ReSTIR, against an exact reference.
//!
//! The receiver is the floor y = 0, x ∈ [0, 1], facing up, Lambertian with albedo ρ (2D
//! BRDF ρ/2). Its outgoing radiance at x is
//!
//! L_o(x) = ρ/2 ∫ L_e(y) G(x, y) V(x, y) dy
//!
//! over emitter points y, with G = cos θ_x cos θ_y / |x − y| ([`geometry`]) and V the
//! binary visibility through the occluders. Emitters emit on the right of a → b only
//! ([`Segment::normal`]); they do not block light, only occluders do.
//!
//! # The rooms
//! - [`file`]: the scene as data and its TOML file; [`parts`]: the receiver, emitters and
//!   occluders, and the checks every part passes;
//!   [`motion`]: how the parts of a moving scene move and flicker, frame by frame;
//!   [`geometry`]: points, segments, G and shadow rays; [`occluders`]: the occluders' tree
//!   that shadow rays and the reference query.
//! - [`reference`]: the exact L_o, without sampling; [`problem`]: one receiver point as a
//!   1-D resampling problem.
//! - [`lights`]: the scene prepared for sampling — the one model of a light, the power
//!   proposal, the occluders.
//! - [`render`]: the one progressive renderer (frames and passes are defined there), with
//!   independent samples (IS, RIS) and frames (guided sampling, ReSTIR).
//! - [`reuse`]: ReSTIR's reservoirs, their temporal and spatial reuse and MIS weights.
//! - [`guide`]: the visibility cache and the proposal learned from it.
//! - [`score`], [`sweep`]: renderings judged against the reference; equal-time sweeps;
//!   [`animate`]: moving scenes rendered frame by frame, each frame judged against its own
//!   reference.
//! - [`method`]: the list of methods and the settings they read.
//!
//! # Glossary
//! One meaning per symbol, in the documentation and in the code:
//! - x — a receiver point (a pixel's centre); y — an emitter point; t ∈ [0, 1) — y's place
//!   along its light; u — arc length along the emitters laid end to end ([`problem`]).
//! - g — the unshadowed contribution ρ/2 · L_e(y) · G(x, y) (p̂ in the ReSTIR papers): the
//!   RIS target. `target` in the code.
//! - V — binary visibility; Ṽ — the guide's estimate of it, in [0.05, 1] (`visibility`).
//! - f = g · V — the integrand; L_o(x) = ∫ f dy.
//! - T — a resampling target: g, or g · Ṽ with a guide (· V in ReSTIR's visible targets).
//! - p — a candidate's density in the length measure: the power proposal's L_e / Φ, or a
//!   guided mixture's.
//! - w = T / p — a candidate's resampling weight (`ws`); (1/M) Σw is the mean weight.
//! - W — a sample's unbiased contribution weight, E[f(y) W] = ∫ f: (1/M) Σw / T(y) after
//!   RIS, Σ_q w_q / T_i(y) after a combination (`ucw`).
//! - M — candidates per sample (per initial reservoir); c — a reservoir's confidence, the
//!   candidates it stands for; m_q — input q's MIS weight in a combination.
//! - Φ — the total emitted power Σ L_e · length.

pub mod animate;
pub mod file;
pub mod geometry;
pub mod guide;
pub mod lights;
pub mod method;
pub mod motion;
pub mod occluders;
pub mod parts;
pub mod problem;
pub mod reference;
pub mod render;
pub mod reuse;
pub mod score;
pub mod sweep;

pub use animate::{Animated, AnimatedMethod, AnimationConfig, FrameScore, animate};
pub use file::{BUILTIN_SCENES, DEFAULT_PIXELS, MAX_PIXELS, Scene};
pub use geometry::{Point, RECEIVER_NORMAL, Segment};
pub use guide::GuideSettings;
pub use lights::Prepared;
pub use method::{MethodSettings, SceneMethod};
pub use motion::{Animation, Flicker, Motion};
pub use parts::{Emitter, RECEIVER};
pub use problem::{emitter_offset, receiver_problem, receiver_problem_label};
pub use reference::{reference, reference_at, reference_at_within};
pub use render::{Animator, FrameImage, Goal, PerFrame, Renderer, SceneImage, render};
pub use reuse::{DEFAULT_CONFIDENCE_CAP, MOVING_CONFIDENCE_CAP, Mis, Reuse, Spatial, TemporalMis};
pub use score::{Scored, efficiency, mse};
pub use sweep::{MSweep, SweepConfig, SweepPoint, m_sweep, occluder_sweep, with_occluders};
