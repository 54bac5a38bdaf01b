//! Every view fits the projectors of a classroom: each view and mode (the merge step, every
//! lesson step, the scene with every option) at 1024×768, 1280×720, 1280×800 and 1920×1080
//! pixels, at zoom 1, 1.5 and 2, with and without the side panel, in and out of presentation
//! mode. The window's pixels are `size / zoom` points.
//!
//! What "fits" means is checked on the frame's AccessKit tree, the plots, tables and pick rows
//! the views record ([`ris_lab::app::style::frame_layout`]) and the text shapes egui paints:
//! * the header and the view take no more than the central area's room (nothing runs off
//!   the right edge or under the status bar), and no control passes the window's right edge
//!   or (in the central area) its bottom;
//! * every plot and table lies inside the central area (or continues below in a scroll
//!   area, down, never sideways), each plot at a usable size, no two plots overlap;
//! * every plot and table the view draws when it has room is drawn, or one click away in its
//!   pick row: none is dropped with no way back;
//! * no text is smaller than 11 points (11 pixels at zoom 1); no text is cut at the side by
//!   its clip rectangle (tick labels at a plot's edge, a table's columns); in the central
//!   area no text is cut at all (but at the top and bottom of a scroll area); no rotated
//!   axis label runs onto a control.

use std::collections::BTreeSet;

use egui::Rect;
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use ris_lab::app::RisLabApp;
use ris_lab::app::ViewKind;
use ris_lab::app::lesson::LessonNav;
use ris_lab::app::style::{self, MIN_TEXT_SIZE};

use super::{layout_settings, logic_harness, scene_settings, settle};

/// Records a failure (all of a frame's are reported together).
macro_rules! check {
    ($fails:expr, $cond:expr, $($msg:tt)*) => {
        if !$cond {
            $fails.push(format!($($msg)*));
        }
    };
}

/// The window sizes of a classroom's projectors, in pixels.
const PROJECTORS: [(f32, f32); 4] = [
    (1024.0, 768.0),
    (1280.0, 720.0),
    (1280.0, 800.0),
    (1920.0, 1080.0),
];

/// (presentation, zoom, side panel shown); out of presentation mode the zoom is 1.
const MODES: [(bool, f32, bool); 8] = [
    (false, 1.0, true),
    (false, 1.0, false),
    (true, 1.0, false),
    (true, 1.0, true),
    (true, 1.5, false),
    (true, 1.5, true),
    (true, 2.0, false),
    (true, 2.0, true),
];

/// The controls a user must be able to reach.
const CONTROLS: [Role; 6] = [
    Role::Button,
    Role::Slider,
    Role::CheckBox,
    Role::RadioButton,
    Role::TextInput,
    Role::ComboBox,
];

/// The plots and tables a view draws when it has room for all (by the names it records
/// them under): in a smaller window each must be drawn or one click away.
fn expected_parts(view: ViewKind, merge: bool, play: bool, timed: bool) -> Vec<&'static str> {
    let mut parts = match view {
        ViewKind::Distribution => vec!["distribution"],
        ViewKind::Figure1 => vec!["figure1"],
        ViewKind::Integrate => vec!["estimates", "convergence"],
        ViewKind::Tradeoff => vec!["variance", "cost", "efficiency", "error vs time"],
        ViewKind::Explainer if merge => vec!["merge inputs", "merge plot"],
        ViewKind::Explainer => vec![
            "explainer stems",
            "explainer histogram",
            "explainer estimate",
        ],
        // Play mode: the frame's table, its MSE against the frame number.
        ViewKind::Scene if play => vec![
            "scene numbers",
            "scene drawing",
            "play mse vs frame",
            "scene radiance",
            "scene strips",
        ],
        ViewKind::Scene => vec![
            "scene numbers",
            "scene drawing",
            "scene radiance",
            "scene strips",
        ],
    };
    if view == ViewKind::Scene && !play && timed {
        parts.push("scene mse vs time");
    }
    parts
}

/// The parts the app's current view must show (see [`expected_parts`]).
fn expected_now(h: &Harness<'static, RisLabApp>) -> Vec<&'static str> {
    let s = &h.state().settings;
    expected_parts(
        s.view,
        s.views.explainer.merge,
        s.views.scene.play.on,
        !s.reproducible_display,
    )
}

/// Checks the app's current state in every mode at every projector's size.
fn check_every_projector(h: &mut Harness<'static, RisLabApp>, name: &str, fails: &mut Vec<String>) {
    let expected = expected_now(h);
    for (w, ht) in PROJECTORS {
        for (on, zoom, panel) in MODES {
            {
                let s = &mut h.state_mut().settings;
                s.presentation.on = on;
                s.presentation.zoom = zoom;
                s.presentation.show_panel = panel;
                s.panel_hidden = !panel;
            }
            // The zoom first: egui rescales the window once when the zoom changes.
            h.run_steps(2);
            assert_eq!(h.ctx.zoom_factor(), zoom);
            h.set_size(egui::vec2(w / zoom, ht / zoom));
            h.run_steps(3);
            let case = format!("{name} at {w}×{ht}, zoom {zoom}, presentation {on}, panel {panel}");
            check_fits(h, &case, &expected, fails);
        }
    }
}

/// Fails with the failures found (the first of them: one cause often fails many cases).
fn assert_none(fails: &[String]) {
    assert!(
        fails.is_empty(),
        "{} failures, the first:\n{}",
        fails.len(),
        fails[..fails.len().min(80)].join("\n")
    );
}

/// Checks the frame, then every choice of its pick rows; every expected part must have been
/// drawn in one of them.
fn check_fits(
    h: &mut Harness<'static, RisLabApp>,
    case: &str,
    expected: &[&str],
    fails: &mut Vec<String>,
) {
    let mut seen = assert_frame_fits(h, case, fails);
    for choices in style::frame_layout(&h.ctx).picks {
        for choice in choices {
            h.query_all_by_label(&choice)
                .next()
                .unwrap_or_else(|| panic!("{case}: no choice {choice}"))
                .click();
            h.run_steps(2);
            seen.extend(assert_frame_fits(
                h,
                &format!("{case}, showing {choice}"),
                fails,
            ));
        }
    }
    for part in expected {
        check!(
            fails,
            seen.contains(*part),
            "{case}: {part} is neither drawn nor a click away; drawn: {seen:?}"
        );
    }
}

/// A text shape of the last frame.
#[derive(Debug)]
struct PaintedText {
    text: String,
    /// Its screen rectangle (around it, when rotated).
    rect: Rect,
    clip: Rect,
    /// Its smallest font, in points.
    size: f32,
    rotated: bool,
}

fn painted_texts(h: &Harness<'static, RisLabApp>) -> Vec<PaintedText> {
    fn walk(shape: &egui::Shape, clip: Rect, out: &mut Vec<PaintedText>) {
        match shape {
            egui::Shape::Vec(v) => v.iter().for_each(|s| walk(s, clip, out)),
            egui::Shape::Text(t) if !t.galley.text().trim().is_empty() => {
                let size = t
                    .galley
                    .job
                    .sections
                    .iter()
                    .map(|s| s.format.font_id.size)
                    .fold(f32::INFINITY, f32::min);
                out.push(PaintedText {
                    text: t.galley.text().to_string(),
                    rect: t.visual_bounding_rect(),
                    clip,
                    size,
                    rotated: t.angle != 0.0,
                });
            }
            _ => {}
        }
    }
    let mut out = Vec::new();
    for s in &h.output().shapes {
        walk(&s.shape, s.clip_rect, &mut out);
    }
    out
}

/// Checks one frame (see the module's list); returns the names of the plots and tables
/// drawn.
fn assert_frame_fits(
    h: &Harness<'static, RisLabApp>,
    case: &str,
    fails: &mut Vec<String>,
) -> BTreeSet<String> {
    let screen = h.ctx.content_rect();
    let area = h
        .state()
        .view_area
        .unwrap_or_else(|| panic!("{case}: no central area drawn"));
    // Half a pixel at zoom 2 (egui rounds layouts to pixels).
    let room = area.room.expand(1.0);
    check!(
        fails,
        room.contains_rect(area.used),
        "{case}: the header and the view take {:?}, more than their room {:?}",
        area.used,
        area.room
    );
    let layout = style::frame_layout(&h.ctx);
    // Inside a scroll area (down, never sideways), what continues below is a scroll away.
    let scrolled = |r: &Rect| {
        layout.scrolls.iter().any(|v| {
            r.min.y >= v.min.y - 0.5 && r.min.x >= v.min.x - 0.5 && r.max.x <= v.max.x + 0.5
        })
    };
    let mut controls = Vec::new();
    for role in CONTROLS {
        for node in h.query_all_by_role(role) {
            let r = node.rect();
            check!(
                fails,
                r.max.x <= screen.max.x + 0.5,
                "{case}: a {role:?} at {r:?} passes the window's right edge {screen:?}: {node:?}"
            );
            if r.min.x >= area.room.min.x - 0.5 && !scrolled(&r) {
                check!(
                    fails,
                    r.max.y <= area.room.max.y + 0.5,
                    "{case}: a {role:?} at {r:?} lies below the central area {:?}: {node:?}",
                    area.room
                );
            }
            controls.push(r);
        }
    }
    let mut drawn = BTreeSet::new();
    for p in &layout.plots {
        check!(
            fails,
            room.contains_rect(p.plot) || scrolled(&p.plot),
            "{case}: plot {} at {:?} is not inside the central area {:?}",
            p.name,
            p.plot,
            area.room
        );
        check!(
            fails,
            p.plot.width() >= 140.0 && p.plot.height() >= 60.0,
            "{case}: plot {} is too small to use: {:?} in the window {screen:?}",
            p.name,
            p.plot
        );
        for q in &layout.plots {
            let o = p.plot.intersect(q.plot);
            check!(
                fails,
                p.name == q.name || o.width() <= 0.5 || o.height() <= 0.5,
                "{case}: plots {} and {} overlap",
                p.name,
                q.name
            );
        }
        drawn.insert(p.name.clone());
    }
    for v in &layout.scrolls {
        // A scroll area inside another (the view's, in a very small room) is a scroll away.
        let nested = layout
            .scrolls
            .iter()
            .any(|o| o != v && o.min.y <= v.min.y && o.x_range().contains(v.center().x));
        check!(
            fails,
            room.contains_rect(*v) || nested,
            "{case}: a scroll area at {v:?} is not inside the central area {:?}",
            area.room
        );
    }
    for (name, r) in &layout.tables {
        check!(
            fails,
            room.contains_rect(*r) || scrolled(r),
            "{case}: table {name} at {r:?} is not inside the central area {:?}",
            area.room
        );
        drawn.insert(name.clone());
    }
    // A text box shows a long text in part (it scrolls inside as the cursor moves).
    let boxes: Vec<Rect> = h
        .query_all_by_role(Role::TextInput)
        .map(|n| n.rect().expand(4.0))
        .collect();
    for t in painted_texts(h) {
        if boxes.iter().any(|b| b.contains_rect(t.clip)) {
            continue;
        }
        check!(
            fails,
            t.size >= MIN_TEXT_SIZE - 1e-3,
            "{case}: {:?} is {} points high",
            t.text,
            t.size
        );
        let seen = t.rect.intersect(t.clip);
        let central = area.room.contains(t.rect.center());
        let in_scroll = layout
            .scrolls
            .iter()
            .any(|v| v.expand(10.0).contains_rect(t.clip));
        if in_scroll {
            check!(
                fails,
                t.rect.min.x >= t.clip.min.x - 1.0 && t.rect.max.x <= t.clip.max.x + 1.0,
                "{case}: {:?} at {:?} is cut at the side by its scroll area {:?}",
                t.text,
                t.rect,
                t.clip
            );
        } else if t.rotated || central {
            check!(
                fails,
                t.clip.expand(1.0).contains_rect(t.rect),
                "{case}: {:?} at {:?} is cut by its clip rectangle {:?}",
                t.text,
                t.rect,
                t.clip
            );
        } else if seen.height() > 0.0 {
            check!(
                fails,
                seen.width() >= t.rect.width() - 1.0,
                "{case}: {:?} at {:?} is cut at the side by its clip rectangle {:?}",
                t.text,
                t.rect,
                t.clip
            );
        }
        if t.rotated {
            for c in &controls {
                let o = c.intersect(t.rect);
                check!(
                    fails,
                    o.width() <= 0.5 || o.height() <= 0.5,
                    "{case}: the axis label {:?} at {:?} runs onto a control at {c:?}",
                    t.text,
                    t.rect
                );
            }
        }
    }
    drawn
}

/// The six views as they open on a preset.
#[test]
fn every_view_fits_every_projector() {
    let mut fails = Vec::new();
    for view in ViewKind::ALL.iter().copied() {
        let mut h = logic_harness(layout_settings(view, "x2sinx"));
        settle(&mut h);
        assert_eq!(h.state().shown_status().error, None, "{view:?}");
        check_every_projector(&mut h, &format!("{view:?}"), &mut fails);
    }
    assert_none(&fails);
}

/// The explainer's merge step after 50 merges (the table, the numbers and the plot), and the
/// scene with every option shown: guided sampling, ReSTIR with spatial and temporal reuse,
/// its timings (the MSE against time plot), five methods' rows and strips.
///
/// Meant to fail on the merge view as it was (its seven-column table wider than the room at
/// 1024×768 with the panel, its plot half the window tall under it): not yet run against
/// that version (the test and the fix were written together).
#[test]
fn the_merge_step_and_every_scene_option_fit_every_projector() {
    let mut fails = Vec::new();
    let mut s = layout_settings(ViewKind::Explainer, "egsr2005-fig1");
    s.views.explainer.merge = true;
    let mut h = logic_harness(s);
    settle(&mut h);
    assert_eq!(h.state().shown_status().error, None, "merge");
    check_every_projector(&mut h, "the merge step", &mut fails);

    let mut s = layout_settings(ViewKind::Scene, "egsr2005-fig1");
    s.reproducible_display = false;
    let sc = &mut s.views.scene;
    sc.guided = true;
    sc.restir = true;
    sc.reuse.temporal = Some(ris_lab::core::scene::DEFAULT_CONFIDENCE_CAP);
    sc.reuse.spatial = Some(ris_lab::core::scene::Spatial {
        k: 2,
        radius: 8,
        iterations: 1,
    });
    let mut h = logic_harness(s);
    settle(&mut h);
    assert_eq!(h.state().shown_status().error, None, "scene");
    check_every_projector(&mut h, "the scene with every option", &mut fails);
    assert_none(&fails);
}

/// The scene's Play mode with every method on (guided sampling, ReSTIR with spatial and
/// temporal reuse) and its timings shown (the rate beside the frame slider): the frame's table,
/// the drawing, the MSE against the frame, the radiance and the strips.
#[test]
fn play_mode_with_every_method_fits_every_projector() {
    let mut s = super::play_settings("swinging-lamp");
    s.reproducible_display = false;
    let sc = &mut s.views.scene;
    sc.guided = true;
    sc.restir = true;
    sc.play.reuse.temporal = Some(ris_lab::core::scene::DEFAULT_CONFIDENCE_CAP);
    sc.play.reuse.spatial = Some(ris_lab::core::scene::Spatial {
        k: 2,
        radius: 8,
        iterations: 1,
    });
    let mut h = logic_harness(s);
    super::until_shown(&mut h);
    let methods = h
        .state()
        .views
        .scene
        .player
        .frame
        .as_ref()
        .unwrap()
        .methods
        .len();
    assert_eq!(methods, 5, "every method renders the frame");
    let mut fails = Vec::new();
    check_every_projector(&mut h, "Play mode with every method", &mut fails);
    h.state_mut().worker_cancel();
    assert_none(&fails);
}

/// Every step of the shipped lesson, with its title and text above the view.
#[test]
fn every_lesson_step_fits_every_projector() {
    let mut fails = Vec::new();
    let mut s = layout_settings(ViewKind::Explainer, "x2sinx");
    // The scene's steps render the small test scene.
    s.views.scene = scene_settings().views.scene;
    let mut h = logic_harness(s);
    let steps = h.state().lesson.len();
    assert!(steps > 10, "{steps} lesson steps");
    for k in 0..steps {
        let nav = if k == 0 {
            LessonNav::Start
        } else {
            LessonNav::Next
        };
        h.state_mut().navigate(nav);
        assert_eq!(h.state().settings.lesson_step, Some(k));
        settle(&mut h);
        let name = format!("lesson step {}", k + 1);
        check_every_projector(&mut h, &name, &mut fails);
    }
    assert_none(&fails);
}

/// One picture of [`export_fit_screenshots`]: file, view, merge step, window pixels,
/// presentation, zoom and side panel.
type Shot = (&'static str, ViewKind, bool, (u32, u32), bool, f32, bool);

/// Writes the pictures of the fit (issue 26) into `RIS_LAB_SHOTS` (by default a folder in
/// the temporary directory): the merge step at 1024×768 with the panel, the explainer in
/// presentation mode at zoom 1.5, the scene's table at zoom 2, and more. Run by hand:
/// `cargo test --test it ui::fit::export -- --ignored`.
#[test]
#[ignore = "writes pictures for a report"]
fn export_fit_screenshots() {
    if !super::have_adapter() {
        return;
    }
    let dir = std::env::var_os("RIS_LAB_SHOTS")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("ris-lab-fit"));
    std::fs::create_dir_all(&dir).unwrap();
    let shots: [Shot; 9] = [
        (
            "merge-1024x768-panel.png",
            ViewKind::Explainer,
            true,
            (1024, 768),
            false,
            1.0,
            true,
        ),
        (
            "explainer-1024x768-presentation-zoom1.5.png",
            ViewKind::Explainer,
            false,
            (1024, 768),
            true,
            1.5,
            false,
        ),
        (
            "scene-table-1024x768-zoom2.png",
            ViewKind::Scene,
            false,
            (1024, 768),
            true,
            2.0,
            false,
        ),
        (
            "scene-1280x800.png",
            ViewKind::Scene,
            false,
            (1280, 800),
            false,
            1.0,
            true,
        ),
        (
            "merge-1024x768-zoom2-panel.png",
            ViewKind::Explainer,
            true,
            (1024, 768),
            true,
            2.0,
            true,
        ),
        (
            "distribution-1024x768-zoom2-panel.png",
            ViewKind::Distribution,
            false,
            (1024, 768),
            true,
            2.0,
            true,
        ),
        (
            "tradeoff-1024x768-panel.png",
            ViewKind::Tradeoff,
            false,
            (1024, 768),
            false,
            1.0,
            true,
        ),
        (
            "tradeoff-1024x768-zoom2.png",
            ViewKind::Tradeoff,
            false,
            (1024, 768),
            true,
            2.0,
            false,
        ),
        (
            "figure1-1024x768-zoom1.5.png",
            ViewKind::Figure1,
            false,
            (1024, 768),
            true,
            1.5,
            false,
        ),
    ];
    for (file, view, merge, (w, ht), on, zoom, panel) in shots {
        let mut s = layout_settings(view, "egsr2005-fig1");
        s.views.explainer.merge = merge;
        s.presentation.on = on;
        s.presentation.zoom = zoom;
        s.presentation.show_panel = panel;
        s.panel_hidden = !panel;
        let out = dir.join(file);
        ris_lab::app::headless::export_png(
            s,
            w,
            ht,
            super::WAIT,
            &out,
            &ris_lab::core::parallel::Control::new(),
        )
        .unwrap();
        println!("wrote {}", out.display());
    }
}

// Controls that move or mislead (issue 26, item 5).

/// The M slider spans the panel (six decades, not 100 points) and its hint opens beside it,
/// over the plot, so that it covers no row of the panel below.
#[test]
fn the_m_slider_spans_the_panel_and_its_hint_covers_no_control() {
    let mut h = logic_harness(layout_settings(ViewKind::Distribution, "x2sinx"));
    h.run_steps(3);
    let slider = h.get_by_role_and_label(Role::Slider, "M").rect();
    assert!(slider.width() >= 180.0, "the M slider is {slider:?}");
    h.get_by_role_and_label(Role::Slider, "M").hover();
    h.run_steps(4);
    let hint = painted_texts(&h)
        .into_iter()
        .find(|t| t.text.starts_with("Candidates drawn per output sample"))
        .expect("the M slider's hint is shown on hover");
    assert!(
        hint.rect.min.x >= slider.max.x - 1.0,
        "the hint at {:?} is not beside the slider {slider:?}",
        hint.rect
    );
    for role in CONTROLS {
        for node in h.query_all_by_role(role) {
            let o = node.rect().intersect(hint.rect);
            assert!(
                o.width() <= 0.5 || o.height() <= 0.5,
                "the hint at {:?} covers {node:?}",
                hint.rect
            );
        }
    }
}

/// Ticking ReSTIR's temporal reuse moves none of the controls of the scene's rows (its cap
/// is always there, greyed out while temporal reuse is off).
#[test]
fn ticking_temporal_moves_no_control() {
    let mut s = scene_settings();
    s.views.scene.restir = true;
    s.views.scene.reuse.temporal = None;
    let mut h = logic_harness(s);
    settle(&mut h);
    let place = |h: &Harness<'static, RisLabApp>| -> Vec<(String, Rect)> {
        CONTROLS
            .iter()
            .flat_map(|r| h.query_all_by_role(*r))
            .map(|n| (format!("{:?}", n.accesskit_node().label()), n.rect()))
            .collect()
    };
    let before = place(&h);
    h.get_by_role_and_label(Role::CheckBox, "temporal").click();
    h.run_steps(3);
    assert!(h.state().settings.views.scene.reuse.temporal.is_some());
    assert_eq!(place(&h), before);
}

/// Figure 1 names its curves in the legend above the plot: no text is drawn on the data
/// (labels there were crossed by the other curves).
#[test]
fn figure1_draws_no_label_on_its_curves() {
    let mut h = logic_harness(layout_settings(ViewKind::Figure1, "egsr2005-fig1"));
    settle(&mut h);
    let plots = style::frame_plots(&h.ctx);
    let plot = plots
        .iter()
        .find(|p| p.name == "figure1")
        .expect("figure 1");
    let legend = plot.legend.expect("a legend");
    for t in painted_texts(&h) {
        let o = t.rect.intersect(plot.plot);
        assert!(
            o.width() <= 0.5 || o.height() <= 0.5,
            "{:?} is drawn on the plot",
            t.text
        );
    }
    let named = painted_texts(&h)
        .into_iter()
        .filter(|t| legend.contains_rect(t.rect) && t.text.starts_with("M = "))
        .count();
    assert_eq!(named, 4, "M = 1, 2, 8 and ∞ in the legend");
}

/// A narrow proposal's spike (σ = 0.005, over 20 times the target's peak) does not flatten
/// the target: on the linear axis the y range ends a little above the peak of g/∫g, and the
/// clipped proposal says so in the legend; on the log axis every curve is whole (the range
/// reaches the spike's top).
#[test]
fn a_narrow_proposal_does_not_flatten_the_target() {
    let mut s = layout_settings(ViewKind::Distribution, "x2sinx");
    s.proposal = "gauss:2.0,0.005".parse().unwrap();
    s.m = 1;
    let mut h = logic_harness(s);
    settle(&mut h);
    let d = h
        .state()
        .views
        .distribution
        .result
        .as_ref()
        .expect("a result");
    let peak = |ys: &[f64]| ys.iter().copied().fold(0.0, f64::max);
    let target = peak(&d.target.as_ref().expect("g/∫g").ys);
    let proposal = peak(&d.proposal.ys);
    assert!(proposal > 20.0 * target, "{proposal} vs {target}");
    let y_top = |h: &Harness<'static, RisLabApp>| {
        let plots = style::frame_plots(&h.ctx);
        let p = plots.iter().find(|p| p.name == "distribution").unwrap();
        p.y_range.expect("the plot's y range").1
    };
    let top = y_top(&h);
    assert!(
        top > target && top < 1.5 * target,
        "y up to {top}, g/∫g peaks at {target}"
    );
    assert!(
        painted_texts(&h)
            .iter()
            .any(|t| t.text.starts_with("proposal p (clipped: peak")),
        "the clipped proposal is marked in the legend"
    );
    h.get_by_role_and_label(Role::CheckBox, "log y").click();
    h.run_steps(4);
    let top = y_top(&h);
    assert!(
        top >= proposal.log10() && top < proposal.log10() + 0.5,
        "log y up to {top}, the proposal peaks at 10^{}",
        proposal.log10()
    );
}
