//! What `ris-lab export` asks of a view: the flags of every view, typed, and the check that
//! a flag only some views take is given to one of them. Each view takes its own flags in
//! [`super::view::View::export`] and names the flags it takes in
//! [`super::view::View::EXPORT_FLAGS`]; nothing here names a view.

use serde::{Deserialize, Serialize};

use super::animation::Animation;
use super::settings::Settings;
use crate::core::CoreError;
use crate::core::merge::MergeBugs;
use crate::core::sample::SampleConfig;

/// How Figure 1's finite-M curves are estimated (a setting of that view, typed here so that
/// the export's flags can carry it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum FigureEstimate {
    /// The exact density (the truth).
    #[default]
    Exact,
    /// A histogram of samples.
    Histogram,
    /// A kernel density estimate with a fixed bandwidth, as the paper's plot.
    Kde,
}

/// The flags of `ris-lab export` that a view reads (the shared ones, M, N, seed, method,
/// are set on [`Settings`] before the view sees them).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ExportFlags {
    /// `-m`, when given.
    pub m: Option<u64>,
    /// `-n`, when given.
    pub n: Option<u64>,
    pub animate_m: Option<Vec<u64>>,
    pub animate: bool,
    pub frames: Option<u64>,
    pub spp_per_frame: Option<u64>,
    pub draws: u64,
    pub merge: bool,
    /// The `--merge-bug` switches (none: not given).
    pub merge_bugs: MergeBugs,
    pub estimate: FigureEstimate,
    pub reflect: bool,
    pub kde: bool,
    pub scene: String,
    pub spp: u64,
    pub pixels: u64,
    pub time_budget: Option<f64>,
}

/// The flags that only some views take, each with the flag it needs beside it.
pub const VIEW_FLAGS: [(&str, Option<&str>); 6] = [
    ("--animate-m", None),
    ("--animate", None),
    ("--frames", Some("--animate")),
    ("--spp-per-frame", Some("--animate")),
    ("--merge", None),
    ("--merge-bug", Some("--merge")),
];

impl ExportFlags {
    /// Whether `flag` (one of [`VIEW_FLAGS`]) was given.
    pub fn given(&self, flag: &str) -> bool {
        match flag {
            "--animate-m" => self.animate_m.is_some(),
            "--animate" => self.animate,
            "--frames" => self.frames.is_some(),
            "--spp-per-frame" => self.spp_per_frame.is_some(),
            "--merge" => self.merge,
            "--merge-bug" => self.merge_bugs != MergeBugs::default(),
            _ => false,
        }
    }

    /// Whether an animation (a GIF) is asked for.
    pub fn animated(&self) -> bool {
        self.animate_m.is_some() || self.animate
    }

    /// Refuses the flags that `view` does not take, or gives without the flag they need:
    /// `views` is every view's command-line name with the flags it takes
    /// ([`super::view::View::EXPORT_FLAGS`]).
    pub fn check_view(&self, view: &str, views: &[(&str, &[&str])]) -> Result<(), CoreError> {
        if self.animate_m.is_some() && self.animate {
            return Err(refuse(
                "animation",
                "give --animate-m or --animate, not both",
            ));
        }
        let takes = |name: &str, flag: &str| {
            views
                .iter()
                .any(|(v, flags)| *v == name && flags.contains(&flag))
        };
        for (flag, needs) in VIEW_FLAGS {
            if !self.given(flag) {
                continue;
            }
            let takers = takers(flag, views);
            let with = needs.map_or(String::new(), |n| format!(" {n}"));
            if !takes(view, flag) {
                let hint = if flag == "--animate" && takes(view, "--animate-m") {
                    format!(" (use --animate-m for {view})")
                } else {
                    String::new()
                };
                return Err(refuse(
                    flag,
                    format!("{flag} works with --view {takers}{with}, not {view}{hint}"),
                ));
            }
            if let Some(n) = needs
                && !self.given(n)
            {
                return Err(refuse(
                    flag,
                    format!("{flag} works with --view {takers}{with}: add {n}"),
                ));
            }
        }
        Ok(())
    }

    /// Refuses a picture into a GIF name, or an animation into a PNG name (`gif_out`: the
    /// output ends in .gif).
    pub fn check_out(
        &self,
        gif_out: bool,
        out: &str,
        views: &[(&str, &[&str])],
    ) -> Result<(), CoreError> {
        if self.animated() && !gif_out {
            return Err(refuse(
                "animation",
                format!(
                    "an animation is written as a GIF: give --out a name ending in .gif, not \
                     {out}"
                ),
            ));
        }
        if !self.animated() && gif_out {
            return Err(refuse(
                "animation",
                format!(
                    "--out ends in .gif: add --animate-m M,M,... ({}) or --animate ({}) for an \
                     animation, or name a .png",
                    takers("--animate-m", views).replace(" or ", ", "),
                    takers("--animate", views).replace(" or ", ", "),
                ),
            ));
        }
        Ok(())
    }
}

/// The views that take `flag`, as "a or b".
fn takers(flag: &str, views: &[(&str, &[&str])]) -> String {
    let names: Vec<&str> = views
        .iter()
        .filter(|(_, flags)| flags.contains(&flag))
        .map(|(v, _)| *v)
        .collect();
    names.join(" or ")
}

fn refuse(flag: &str, reason: impl Into<String>) -> CoreError {
    CoreError::parameter(flag.trim_start_matches('-'), reason)
}

/// Checks that drawing `s.n` outputs of M candidates is within the limits for M = `s.m`
/// and every M of `more` (as `ris-lab sample` checks it, before any work).
pub fn check_sampling(s: &Settings, more: &[u64]) -> Result<(), CoreError> {
    for &m in std::iter::once(&s.m).chain(more) {
        SampleConfig {
            m,
            n: s.n,
            seed: s.seed,
            method: s.method,
            bins: s.bins,
        }
        .validate()?;
    }
    Ok(())
}

/// The animation `flags` ask of a view animated by M (Figure 1, Distribution), its frames
/// within [`crate::core::limits::GIF_FRAMES`].
pub fn m_animation(flags: &ExportFlags) -> Result<Option<Animation>, CoreError> {
    match &flags.animate_m {
        Some(ms) => {
            crate::core::limits::GIF_FRAMES.check(ms.len() as u64)?;
            Ok(Some(Animation::M(ms.clone())))
        }
        None => Ok(None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const VIEWS: &[(&str, &[&str])] = &[
        ("a", &["--animate-m"]),
        ("b", &["--animate-m"]),
        ("c", &["--animate", "--frames"]),
        ("d", &[]),
    ];

    fn refusal(flags: &ExportFlags, view: &str) -> String {
        flags.check_view(view, VIEWS).unwrap_err().to_string()
    }

    #[test]
    fn a_flag_is_refused_with_the_views_that_take_it() {
        let m = ExportFlags {
            animate_m: Some(vec![1]),
            ..ExportFlags::default()
        };
        assert!(m.check_view("a", VIEWS).is_ok());
        assert!(refusal(&m, "d").contains("--animate-m works with --view a or b, not d"));
        let animate = ExportFlags {
            animate: true,
            ..ExportFlags::default()
        };
        assert!(refusal(&animate, "a").ends_with("not a (use --animate-m for a)"));
        assert!(!refusal(&animate, "d").contains("use --animate-m"));
        let frames = ExportFlags {
            frames: Some(5),
            ..ExportFlags::default()
        };
        assert!(refusal(&frames, "c").contains("--frames works with --view c --animate: add"));
        let both = ExportFlags { animate: true, ..m };
        assert!(refusal(&both, "c").contains("not both"));
        assert!(ExportFlags::default().check_view("d", VIEWS).is_ok());
    }

    #[test]
    fn the_output_name_follows_the_animation() {
        let none = ExportFlags::default();
        assert!(none.check_out(false, "x.png", VIEWS).is_ok());
        let e = none
            .check_out(true, "x.gif", VIEWS)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("--animate-m M,M,... (a, b) or --animate (c)"),
            "{e}"
        );
        let m = ExportFlags {
            animate_m: Some(vec![1]),
            ..none
        };
        assert!(m.check_out(true, "x.gif", VIEWS).is_ok());
        assert!(m.check_out(false, "x.png", VIEWS).is_err());
    }
}
