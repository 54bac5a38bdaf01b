//! `ris-lab export` of animations: the GIFs decode with one frame per M (or per few draws,
//! or per frame of a moving scene), loop forever, and hostile flags are one `error:` line with exit code 2.
//!
//! Rendering needs a wgpu adapter (Mesa's lavapipe without a GPU); without one the tests
//! that render skip with the reason printed, unless `RIS_LAB_REQUIRE_GPU_TESTS` is set.

use crate::common;

use std::path::PathBuf;

use common::{assert_mentions, fails_one_line};
use image::AnimationDecoder;
use image::codecs::gif::GifDecoder;

/// A path `name` in a new directory of this test's own (left for the OS to clean, as a
/// failing test's output is worth looking at).
fn out(name: &str) -> PathBuf {
    common::kept_dir("gif").join(name)
}

/// Whether rendering tests can run (an adapter exists, or it is required and missing).
fn can_render() -> bool {
    match ris_lab::app::headless::render_state() {
        Ok(_) => true,
        Err(e) => {
            assert!(
                std::env::var_os("RIS_LAB_REQUIRE_GPU_TESTS").is_none(),
                "RIS_LAB_REQUIRE_GPU_TESTS is set but there is no wgpu adapter: {e}"
            );
            eprintln!("skipping a rendering test: {e}");
            false
        }
    }
}

/// Decodes `path` as a GIF: (frames, width, height, delays in ms); loops forever.
fn decode(path: &PathBuf) -> (usize, u32, u32, Vec<u32>) {
    let bytes = std::fs::read(path).unwrap();
    // NETSCAPE2.0 application extension with a loop count of 0: loop forever.
    assert!(
        bytes.windows(11).any(|w| w == b"NETSCAPE2.0"),
        "the GIF must loop"
    );
    let dec = GifDecoder::new(std::io::Cursor::new(bytes)).unwrap();
    let frames = dec.into_frames().collect_frames().unwrap();
    let (w, h) = frames[0].buffer().dimensions();
    let delays = frames
        .iter()
        .map(|f| {
            let (n, d) = f.delay().numer_denom_ms();
            n / d.max(1)
        })
        .collect();
    (frames.len(), w, h, delays)
}

#[test]
fn figure1_sweep_has_one_frame_per_m() {
    if !can_render() {
        return;
    }
    let path = out("fig1.gif");
    let p = path.to_str().unwrap();
    common::ok(&[
        "export",
        "--view",
        "figure1",
        "--animate-m",
        "1,2,8",
        "--frame-delay",
        "300",
        "--width",
        "640",
        "--height",
        "400",
        "--out",
        p,
    ]);
    let (frames, w, h, delays) = decode(&path);
    assert_eq!((frames, w, h), (3, 640, 400));
    assert!(delays.iter().all(|d| *d == 300), "{delays:?}");
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn distribution_sweep_and_explainer_playing() {
    if !can_render() {
        return;
    }
    let path = out("dist.gif");
    let p = path.to_str().unwrap();
    common::ok(&[
        "export",
        "--view",
        "distribution",
        "-n",
        "2e4",
        "--animate-m",
        "1,4",
        "--width",
        "512",
        "--height",
        "320",
        "--out",
        p,
    ]);
    assert_eq!(decode(&path).0, 2);
    // 300 draws are spread over 100 frames of 3 draws (at most 120 frames).
    let path2 = out("play.gif");
    let p2 = path2.to_str().unwrap();
    common::ok(&[
        "export",
        "--view",
        "explainer",
        "-m",
        "8",
        "--draws",
        "300",
        "--animate",
        "--width",
        "512",
        "--height",
        "320",
        "--frame-delay",
        "40",
        "--out",
        p2,
    ]);
    let (frames, _, _, delays) = decode(&path2);
    assert_eq!(frames, 100);
    assert!(delays.iter().all(|d| *d == 40));
    // Frames store only what changed: the last one, composed, is the picture of the same
    // 300 draws exported as a PNG (up to the GIF's 256-colour quantisation).
    let png = out("play-last.png");
    common::ok(&[
        "export",
        "--view",
        "explainer",
        "-m",
        "8",
        "--draws",
        "300",
        "--width",
        "512",
        "--height",
        "320",
        "--out",
        png.to_str().unwrap(),
    ]);
    let want = image::open(&png).unwrap().to_rgba8();
    let mean = mean_diff(&want, &last_frame(&path2));
    assert!(
        mean < 3.0,
        "the last frame differs from the PNG by {mean:.2} per channel"
    );
    std::fs::remove_file(&png).unwrap();
    std::fs::remove_file(&path).unwrap();
    std::fs::remove_file(&path2).unwrap();
}

/// The last frame of the GIF at `path`, composed over the frames before it (frames store
/// only what changed).
fn last_frame(path: &PathBuf) -> image::RgbaImage {
    let bytes = std::fs::read(path).unwrap();
    GifDecoder::new(std::io::Cursor::new(bytes))
        .unwrap()
        .into_frames()
        .collect_frames()
        .unwrap()
        .pop()
        .unwrap()
        .into_buffer()
}

/// Mean absolute difference per channel of two pictures of the same size.
fn mean_diff(a: &image::RgbaImage, b: &image::RgbaImage) -> f64 {
    assert_eq!(a.dimensions(), b.dimensions());
    let diff: u64 = a
        .as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(x, y)| u64::from(x.abs_diff(*y)))
        .sum();
    diff as f64 / a.as_raw().len() as f64
}

/// The Explainer's merge step exports as a PNG after --draws merges and as a GIF of one frame
/// per merge whose last frame is that PNG; the merge and each bug switch change the picture.
#[test]
fn merge_step_exports_and_animates() {
    if !can_render() {
        return;
    }
    // The Explainer at 1024×640 (where the merge panel's numbers show) into `path`.
    let export = |path: &PathBuf, extra: &[&str]| {
        let mut args = vec!["export", "--view", "explainer", "--out"];
        args.push(path.to_str().unwrap());
        args.extend_from_slice(&["--width", "1024", "--height", "640", "-m", "8"]);
        args.extend_from_slice(extra);
        common::ok(&args);
    };
    let png = |name: &str, extra: &[&str]| {
        let path = out(name);
        export(&path, extra);
        let img = image::open(&path).unwrap().to_rgba8();
        std::fs::remove_file(&path).unwrap();
        img
    };
    let merged = png("merge.png", &["--merge", "--draws", "6"]);
    let one_draw = png("draw.png", &["--draws", "6"]);
    let buggy = png(
        "merge-bug.png",
        &["--merge", "--draws", "6", "--merge-bug", "wsum-as-weight"],
    );
    let changed = |a: &image::RgbaImage, b: &image::RgbaImage| {
        a.pixels().zip(b.pixels()).filter(|(x, y)| x != y).count() as f64
            / (a.width() * a.height()) as f64
    };
    // Measured: 29 % of the pixels differ from one draw's picture, 0.56 % with the bug (its
    // numbers and its switch).
    assert!(changed(&merged, &one_draw) > 0.1, "--merge changed nothing");
    assert!(
        changed(&merged, &buggy) > 0.002,
        "--merge-bug changed nothing"
    );
    let gif = out("merge.gif");
    export(&gif, &["--merge", "--animate", "--draws", "6"]);
    assert_eq!(decode(&gif).0, 6);
    let d = mean_diff(&merged, &last_frame(&gif));
    assert!(
        d < 3.0,
        "the last frame differs from the PNG by {d:.2} per channel"
    );
    std::fs::remove_file(&gif).unwrap();
}

/// Counts the frames of the GIF at `path` with the gif crate's own decoder: (frames, width,
/// height, the frames' delays in hundredths of a second).
fn gif_frames(path: &PathBuf) -> (usize, u16, u16, Vec<u16>) {
    let file = std::fs::File::open(path).unwrap();
    let mut dec = gif::DecodeOptions::new().read_info(file).unwrap();
    let (w, h) = (dec.width(), dec.height());
    let mut delays = Vec::new();
    while let Some(frame) = dec.read_next_frame().unwrap() {
        delays.push(frame.delay);
    }
    (delays.len(), w, h, delays)
}

/// The scene's Play mode exported: one GIF frame per scene frame, at 25 frames a second by
/// default, and the picture changes from frame to frame (the louvre slides, the images are
/// each frame's own samples).
#[test]
fn scene_animation_has_one_frame_per_scene_frame() {
    if !can_render() {
        return;
    }
    let path = out("blinds.gif");
    let p = path.to_str().unwrap();
    common::ok(&[
        "export",
        "--view",
        "scene",
        "--scene",
        "moving-blinds",
        "--frames",
        "5",
        "--animate",
        "--pixels",
        "64",
        "--width",
        "800",
        "--height",
        "600",
        "--out",
        p,
    ]);
    let (frames, w, h, delays) = gif_frames(&path);
    assert_eq!((frames, w, h), (5, 800, 600));
    assert!(delays.iter().all(|d| *d == 4), "{delays:?}");
    // Every frame after the first stores a changed rectangle: the pictures differ.
    let file = std::fs::File::open(&path).unwrap();
    let mut dec = gif::DecodeOptions::new().read_info(file).unwrap();
    let mut areas = Vec::new();
    while let Some(frame) = dec.read_next_frame().unwrap() {
        areas.push(u32::from(frame.width) * u32::from(frame.height));
    }
    assert!(areas[1..].iter().all(|a| *a > 1), "{areas:?}");
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn hostile_animation_flags_are_one_line_exit_2() {
    let path = out("bad.gif");
    let p = path.to_str().unwrap();
    let png = out("bad.png");
    let png = png.to_str().unwrap();
    let cases: &[(&[&str], &[&str])] = &[
        (&["--animate-m", "0,2"], &["M = 0"]),
        (&["--animate-m", "1,x"], &["M values"]),
        (
            &["--animate-m", "1,2", "--frame-delay", "5"],
            &["frame delay (ms) = 5", "20 … 60000"],
        ),
        (
            &["--animate-m", "1,2", "--frame-delay", "-1"],
            &["frame delay"],
        ),
        (
            &["--view", "integrate", "--animate-m", "1,2"],
            // The views that take it, in tab order.
            &["--view distribution or figure1", "not integrate"],
        ),
        (&["--view", "figure1", "--animate"], &["--view explainer"]),
        (
            &["--view", "explainer", "--animate", "--animate-m", "1"],
            &["not both"],
        ),
        (&["--view", "explainer"], &[".gif", "--animate"]),
        (
            &["--zoom", "9", "--presentation"],
            &["zoom = 9", "[0.5, 4]"],
        ),
        (
            &["--view", "scene", "--animate", "--frames", "0"],
            &["frames = 0", "1 … 120"],
        ),
        (
            &["--view", "scene", "--animate", "--frames", "121"],
            &["frames = 121", "1 … 120"],
        ),
        (
            &["--view", "scene", "--animate", "--frames", "1e400"],
            &["frames"],
        ),
        (
            &["--view", "scene", "--animate", "--spp-per-frame", "0"],
            &["spp"],
        ),
        (
            &["--view", "scene", "--animate", "--scene", "no-such-scene"],
            &["no-such-scene"],
        ),
        (
            &["--view", "scene", "--animate", "--time-budget", "1"],
            &["--time-budget"],
        ),
        (
            &["--view", "explainer", "--animate", "--frames", "5"],
            &["--frames", "--view scene --animate"],
        ),
        (
            &["--view", "scene", "--frames", "5"],
            &["--frames", "--view scene --animate"],
        ),
    ];
    for (extra, words) in cases {
        let mut args = vec!["export", "--out", p];
        args.extend_from_slice(extra);
        let line = fails_one_line(&args);
        assert_mentions(&line, words);
    }
    // More than 120 values of M.
    let many: Vec<String> = (1..=121).map(|m| m.to_string()).collect();
    let many = many.join(",");
    let line = fails_one_line(&["export", "--out", p, "--animate-m", &many]);
    assert_mentions(&line, &["frames = 121", "1 … 120"]);
    // An animation into a PNG name.
    let line = fails_one_line(&["export", "--out", png, "--animate-m", "1,2"]);
    assert_mentions(&line, &["GIF", ".gif"]);
    // Any other name than .png or .gif (a .jpg would hold PNG data).
    for name in ["fig.jpg", "fig", "fig.png.txt"] {
        let other = out(name);
        let line = fails_one_line(&["export", "--out", other.to_str().unwrap()]);
        assert_mentions(&line, &[".png", ".gif"]);
        assert!(!other.exists());
    }
    // Into a .png: the merge step's flags outside the explainer, a bug switch without the
    // merge, merges that could not finish in the export's time (refused before any work),
    // an unknown bug.
    let png_cases: &[(&[&str], &[&str])] = &[
        (
            &["--view", "figure1", "--merge"],
            &["--merge", "--view explainer", "figure1"],
        ),
        (
            &["--view", "explainer", "--merge-bug", "wsum-as-weight"],
            &["--merge-bug", "add --merge"],
        ),
        (
            &[
                "--view",
                "explainer",
                "--merge",
                "-m",
                "1024",
                "--draws",
                "1e7",
            ],
            &["merge candidates", "30720000000", "10^9"],
        ),
        (
            &["--merge", "--merge-bug", "nope"],
            &["nope", "expected one of"],
        ),
    ];
    for (extra, words) in png_cases {
        let mut args = vec!["export", "--out", png];
        args.extend_from_slice(extra);
        assert_mentions(&fails_one_line(&args), words);
    }
    assert!(!path.exists());
}
