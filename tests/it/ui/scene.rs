//! The Scene view's own controls: the keys change the M the visible view renders with, and
//! every number box of the view refuses what `ris-lab scene` refuses, with the command line's
//! message next to the box, the last valid value kept and no job started.

use egui::Key;
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use ris_lab::app::RisLabApp;
use ris_lab::app::ViewKind;
use ris_lab::core::scene::SceneMethod;

use super::boxes::{NumberBox, box_text, refuses_what_the_cli_refuses};
use super::{logic_harness, play_settings, scene_settings, settle, until_shown};
use crate::common;

/// The M of RIS in the scene view's latest rendering.
fn rendered_ris_m(h: &Harness<'static, RisLabApp>) -> u64 {
    let o = h
        .state()
        .views
        .scene
        .result
        .as_ref()
        .expect("a scene result");
    o.runs
        .iter()
        .find(|r| r.scored.image.method == SceneMethod::Ris)
        .expect("a RIS run")
        .scored
        .image
        .m
}

/// Right and Left double and halve the scene's own M while the Scene view is shown (the one
/// it renders with and shows in its box), and the side panel's M in the Distribution view.
#[test]
fn the_keys_change_the_m_of_the_visible_view() {
    let mut h = logic_harness(scene_settings());
    settle(&mut h);
    let shared = h.state().settings.m;
    assert_eq!(h.state().settings.views.scene.m, 8);
    assert_eq!(rendered_ris_m(&h), 8);
    h.key_press(Key::ArrowRight);
    settle(&mut h);
    assert_eq!(
        h.state().settings.views.scene.m,
        16,
        "Right doubles the scene's M"
    );
    assert_eq!(h.state().settings.m, shared, "the side panel's M stays");
    assert_eq!(rendered_ris_m(&h), 16, "the scene renders with it");
    assert_eq!(box_text(&h, "scene M ="), "16", "and shows it in its box");
    h.key_press(Key::ArrowLeft);
    h.key_press(Key::ArrowLeft);
    h.run_steps(2);
    assert_eq!(h.state().settings.views.scene.m, 4, "Left halves it");
    for _ in 0..5 {
        h.key_press(Key::ArrowLeft);
    }
    h.run_steps(2);
    assert_eq!(h.state().settings.views.scene.m, 1, "at least 1");
    assert_eq!(h.state().settings.m, shared);
    assert_eq!(box_text(&h, "scene M ="), "1");
    h.state_mut().worker_cancel();

    h.state_mut().settings.view = ViewKind::Distribution;
    h.run_steps(2);
    h.key_press(Key::ArrowRight);
    h.run_steps(2);
    assert_eq!(
        h.state().settings.m,
        2 * shared,
        "Right doubles the panel's M"
    );
    assert_eq!(h.state().settings.views.scene.m, 1, "the scene's M stays");
    h.state_mut().worker_cancel();
}

#[test]
fn the_scene_boxes_refuse_what_the_command_line_refuses() {
    let pixels = NumberBox {
        label: "pixels",
        cli: &["scene", "--pixels"],
        takes: &[],
        value: |s| s.views.scene.pixels.to_string(),
    };
    let m = NumberBox {
        label: "scene M =",
        cli: &["scene", "--m"],
        takes: &[],
        value: |s| s.views.scene.m.to_string(),
    };
    let spp = NumberBox {
        label: "spp",
        cli: &["scene", "--spp"],
        takes: &[],
        value: |s| s.views.scene.spp.to_string(),
    };
    let runs = NumberBox {
        label: "runs",
        cli: &["scene", "--runs"],
        takes: &[],
        value: |s| s.views.scene.runs.to_string(),
    };
    let mut h = logic_harness(scene_settings());
    settle(&mut h);
    refuses_what_the_cli_refuses(&mut h, &[pixels, m, spp, runs]);

    let mut s = scene_settings();
    s.views.scene.equal_time = true;
    s.views.scene.seconds = 0.2;
    let seconds = NumberBox {
        label: "s per method",
        cli: &["scene", "--time-budget"],
        takes: &[],
        value: |s| s.views.scene.seconds.to_string(),
    };
    let mut h = logic_harness(s);
    settle(&mut h);
    refuses_what_the_cli_refuses(&mut h, &[seconds]);

    let per_frame = NumberBox {
        label: "spp / frame",
        cli: &["scene", "--spp-per-frame"],
        takes: &[],
        value: |s| s.views.scene.play.spp_per_frame.to_string(),
    };
    let mut h = logic_harness(play_settings("swinging-lamp"));
    until_shown(&mut h);
    refuses_what_the_cli_refuses(&mut h, &[per_frame]);

    // The guide's and ReSTIR's boxes (guided sampling and ReSTIR with temporal reuse on).
    let mut s = scene_settings();
    s.views.scene.guided = true;
    s.views.scene.restir = true;
    s.views.scene.reuse.temporal = Some(20.0);
    let bins = NumberBox {
        label: "guide bins",
        cli: &["scene", "--bins"],
        takes: &[],
        value: |s| s.views.scene.guide.bins.to_string(),
    };
    let defensive = NumberBox {
        label: "defensive share",
        cli: &["scene", "--defensive"],
        takes: &[],
        value: |s| s.views.scene.guide.defensive.to_string(),
    };
    let cap = NumberBox {
        label: "cap ×M",
        cli: &["scene", "--confidence-cap"],
        takes: &[],
        value: |s| (s.views.scene.reuse.temporal).map_or_else(String::new, |c| c.to_string()),
    };
    let mut h = logic_harness(s);
    settle(&mut h);
    refuses_what_the_cli_refuses(&mut h, &[bins, defensive, cap]);
}

/// While a box holds a refused text no job starts, whatever else changes; corrected, the
/// job starts with the other change. More runs than the app keeps (but the command line
/// takes) and pixels × spp beyond the limit are refused beside their boxes, not clamped.
#[test]
fn no_scene_job_starts_while_a_box_is_refused() {
    let mut h = logic_harness(scene_settings());
    settle(&mut h);
    let generation = h.state().generation();
    h.get_by_role_and_label(Role::TextInput, "scene M =")
        .set_text_value_accesskit("abc");
    h.run_steps(2);
    h.get_by_label("ReSTIR").click();
    h.run_steps(3);
    assert!(!h.state().settings.views.scene.restir);
    assert_eq!(h.state().generation(), generation, "no job starts");
    h.get_by_role_and_label(Role::TextInput, "scene M =")
        .set_text_value_accesskit("4");
    settle(&mut h);
    assert!(
        h.state().generation() > generation,
        "corrected, the job starts"
    );
    assert_eq!(rendered_ris_m(&h), 4);
    assert_eq!(h.state().views.scene.result.as_ref().unwrap().runs.len(), 3);

    // 17 runs: `ris-lab scene --runs 17` renders them; the app refuses them beside the box.
    let generation = h.state().generation();
    h.get_by_role_and_label(Role::TextInput, "runs")
        .set_text_value_accesskit("17");
    h.run_steps(3);
    let cap = ris_lab::core::limits::APP_RUNS
        .check(17)
        .unwrap_err()
        .to_string();
    assert!(h.query_all_by_label_contains(&cap).count() >= 1, "{cap}");
    assert_eq!(h.state().generation(), generation, "no job starts");
    assert_eq!(h.state().status.error.as_deref(), Some(cap.as_str()));
    h.get_by_role_and_label(Role::TextInput, "runs")
        .set_text_value_accesskit("2");
    settle(&mut h);
    assert_eq!(h.state().status.error, None);
    let o = h.state().views.scene.result.as_ref().unwrap();
    assert!(o.runs.iter().all(|r| r.scored.runs == 2));

    // 65536 pixels × 10^9 spp: each is within its limit, the product is not (as on the
    // command line, word for word).
    let generation = h.state().generation();
    h.get_by_role_and_label(Role::TextInput, "pixels")
        .set_text_value_accesskit("65536");
    h.run_steps(2);
    h.state_mut().worker_cancel();
    let generation_pixels = h.state().generation();
    assert!(generation_pixels > generation);
    h.get_by_role_and_label(Role::TextInput, "spp")
        .set_text_value_accesskit("1e9");
    h.run_steps(3);
    let cli = common::fails_one_line(&["scene", "--pixels", "65536", "--spp", "1e9"]);
    let product = cli.strip_prefix("error: ").unwrap_or(&cli).to_string();
    assert!(
        h.query_all_by_label_contains(&product).count() >= 1,
        "{product}"
    );
    assert_eq!(h.state().generation(), generation_pixels, "no job starts");
    h.state_mut().worker_cancel();
}
