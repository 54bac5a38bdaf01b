//! What the user sets that every view reads, persisted between runs: the problem, the shared
//! parameters (M, N, seed, …) and the app's own options. The view shown and each view's own
//! settings are beside them in [`super::views::AppSettings`]. This file is a leaf (it imports
//! no other part of the app): the views import it.

use serde::{Deserialize, Serialize};

use crate::core::limits;
use crate::core::sir::Method;
use crate::core::{Preset, ProblemSpec, ProposalSpec};

/// The kinds of proposal the side panel offers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum ProposalKind {
    #[default]
    Uniform,
    UniformSub,
    Linear,
    Gauss,
    Expr,
    Mix,
}

impl ProposalKind {
    pub const ALL: [ProposalKind; 6] = [
        ProposalKind::Uniform,
        ProposalKind::UniformSub,
        ProposalKind::Linear,
        ProposalKind::Gauss,
        ProposalKind::Expr,
        ProposalKind::Mix,
    ];

    pub fn label(self) -> &'static str {
        match self {
            ProposalKind::Uniform => "uniform",
            ProposalKind::UniformSub => "uniform on [lo, hi]",
            ProposalKind::Linear => "linear (p ~ x − a)",
            ProposalKind::Gauss => "truncated Gaussian",
            ProposalKind::Expr => "expression",
            ProposalKind::Mix => "mixture (many proposals)",
        }
    }
}

impl ProposalKind {
    /// The kind of `spec`.
    pub fn of(spec: &ProposalSpec) -> ProposalKind {
        match spec {
            ProposalSpec::Uniform => ProposalKind::Uniform,
            ProposalSpec::UniformOn { .. } => ProposalKind::UniformSub,
            ProposalSpec::Linear => ProposalKind::Linear,
            ProposalSpec::Gauss { .. } => ProposalKind::Gauss,
            ProposalSpec::Expr(_) => ProposalKind::Expr,
            ProposalSpec::Mix(_) => ProposalKind::Mix,
        }
    }

    /// The proposal the side panel starts this kind with.
    pub fn default_spec(self) -> ProposalSpec {
        match self {
            ProposalKind::Uniform => ProposalSpec::Uniform,
            ProposalKind::UniformSub => ProposalSpec::UniformOn { lo: 0.0, hi: 1.0 },
            ProposalKind::Linear => ProposalSpec::Linear,
            ProposalKind::Gauss => ProposalSpec::Gauss {
                mu: 0.5,
                sigma: 0.2,
            },
            ProposalKind::Expr => ProposalSpec::Expr("1+x".into()),
            ProposalKind::Mix => ProposalSpec::Mix(vec![
                (0.5, ProposalSpec::Uniform),
                (
                    0.5,
                    ProposalSpec::Gauss {
                        mu: 0.3,
                        sigma: 0.1,
                    },
                ),
            ]),
        }
    }
}

/// The proposal as saved: its text, or (settings saved before the proposal was typed) its
/// kind and the texts of the side panel's boxes. One that does not parse (a half-typed
/// parameter) loads as the uniform proposal, so that the rest of the settings still load.
fn saved_proposal<'de, D: serde::Deserializer<'de>>(d: D) -> Result<ProposalSpec, D::Error> {
    use serde::de::{IgnoredAny, MapAccess, Visitor};
    struct Saved;
    impl<'de> Visitor<'de> for Saved {
        type Value = ProposalSpec;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a proposal's text, or its kind and parameter texts")
        }
        fn visit_str<E: serde::de::Error>(self, text: &str) -> Result<ProposalSpec, E> {
            Ok(text.parse().unwrap_or_default())
        }
        fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<ProposalSpec, A::Error> {
            let mut kind = ProposalKind::Uniform;
            let mut texts = std::collections::HashMap::new();
            while let Some(key) = map.next_key::<String>()? {
                match key.as_str() {
                    "kind" => kind = map.next_value()?,
                    "lo" | "hi" | "mu" | "sigma" | "expr" | "mix" => {
                        texts.insert(key, map.next_value::<String>()?);
                    }
                    _ => {
                        map.next_value::<IgnoredAny>()?;
                    }
                }
            }
            let get = |k: &str, default: &'static str| {
                texts.get(k).map_or(default, |t| t.trim()).to_string()
            };
            let text = match kind {
                ProposalKind::Uniform => "uniform".into(),
                ProposalKind::UniformSub => {
                    format!("uniform:{},{}", get("lo", "0"), get("hi", "1"))
                }
                ProposalKind::Linear => "linear".into(),
                ProposalKind::Gauss => {
                    format!("gauss:{},{}", get("mu", "0.5"), get("sigma", "0.2"))
                }
                ProposalKind::Expr => format!("expr:{}", get("expr", "1+x")),
                ProposalKind::Mix => {
                    let mix = get("mix", "0.5*uniform, 0.5*gauss:0.3,0.1");
                    format!("mix:{}", mix.strip_prefix("mix:").unwrap_or(&mix))
                }
            };
            Ok(text.parse().unwrap_or_default())
        }
    }
    d.deserialize_any(Saved)
}

/// Presentation mode: full screen and larger text, for a projector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PresentationSettings {
    pub on: bool,
    /// UI zoom factor while presenting (1 = normal size).
    pub zoom: f32,
    /// The parameter panel is shown while presenting (H); off by default, so that the
    /// plots have the projector's whole width.
    pub show_panel: bool,
}

impl Default for PresentationSettings {
    fn default() -> Self {
        PresentationSettings {
            on: false,
            zoom: 1.5,
            show_panel: false,
        }
    }
}

/// Zoom factors the presentation mode accepts.
pub const ZOOM_RANGE: std::ops::RangeInclusive<f32> = 0.5..=4.0;

/// The preset the app starts on.
pub const DEFAULT_PRESET: &str = "egsr2005-fig1";

/// The shared settings, persisted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Settings {
    pub preset: String,
    pub target: String,
    /// Integrand f; empty means f = g.
    pub integrand: String,
    /// The proposal, edited by the side panel's widgets.
    #[serde(deserialize_with = "saved_proposal")]
    pub proposal: ProposalSpec,
    pub domain_a: String,
    pub domain_b: String,
    /// Exact ∫f from the preset, kept while the problem is the preset's.
    pub exact: Option<String>,
    pub m: u64,
    pub n: u64,
    pub bins: usize,
    pub seed: u64,
    pub method: Method,
    pub dark: bool,
    pub presentation: PresentationSettings,
    /// The parameter panel is collapsed (H).
    pub panel_hidden: bool,
    /// The lesson step shown, when a lesson is running.
    pub lesson_step: Option<usize>,
    /// Name under which "save as preset" writes the current problem.
    pub save_name: String,
    /// Folder for exported PNG and CSV files.
    pub export_dir: String,
    /// The presets saved with "save as preset", offered again at the next launch.
    pub user_presets: Vec<Preset>,
    /// Hide wall-clock numbers (timings, rates) so that renders are reproducible.
    #[serde(skip)]
    pub reproducible_display: bool,
}

impl Default for Settings {
    /// Every option at its default, on the preset `egsr2005-fig1`.
    fn default() -> Self {
        let mut s = Settings::unloaded();
        if let Ok(presets) = crate::core::Presets::builtin()
            && let Ok(p) = presets.get(DEFAULT_PRESET)
        {
            s.apply_preset(p);
        }
        s
    }
}

impl Settings {
    /// Every option at its default, before a preset is loaded (no preset file is read: a
    /// clean start runs at every change of the settings).
    pub fn unloaded() -> Settings {
        Settings {
            preset: String::new(),
            target: "cos(x)+sin(6*x)^4".into(),
            integrand: String::new(),
            proposal: ProposalSpec::Uniform,
            domain_a: "0".into(),
            domain_b: "pi/2".into(),
            exact: Some("1+3*pi/16".into()),
            m: 8,
            n: 1_000_000,
            bins: 64,
            seed: 2005,
            method: Method::Batch,
            dark: true,
            presentation: PresentationSettings::default(),
            panel_hidden: false,
            lesson_step: None,
            save_name: "my-problem".into(),
            export_dir: ".".into(),
            user_presets: Vec::new(),
            reproducible_display: false,
        }
    }

    /// Whether the parameter panel is shown: outside presentation mode unless collapsed (H),
    /// in presentation mode only when H brought it back.
    pub fn panel_visible(&self) -> bool {
        if self.presentation.on {
            self.presentation.show_panel
        } else {
            !self.panel_hidden
        }
    }

    /// Shows or hides the panel in the current mode (H).
    pub fn toggle_panel(&mut self) {
        if self.presentation.on {
            self.presentation.show_panel = !self.presentation.show_panel;
        } else {
            self.panel_hidden = !self.panel_hidden;
        }
    }

    /// `base` with what a user expects to keep of these settings: the theme, the
    /// presentation mode and zoom, the panel, where files go and their own presets (a clean
    /// start, [`super::views::AppSettings::clean`]).
    pub fn keeping(&self, base: Settings) -> Settings {
        Settings {
            dark: self.dark,
            presentation: self.presentation.clone(),
            panel_hidden: self.panel_hidden,
            save_name: self.save_name.clone(),
            export_dir: self.export_dir.clone(),
            user_presets: self.user_presets.clone(),
            reproducible_display: self.reproducible_display,
            ..base
        }
    }

    /// Loads a preset's problem and M (keeping N, seed and display choices).
    pub fn apply_preset(&mut self, p: &Preset) {
        self.preset = p.name.clone();
        self.target = p.spec.target.clone();
        self.integrand = p.spec.integrand.clone().unwrap_or_default();
        self.proposal = p.spec.proposal.parse().unwrap_or_default();
        self.domain_a = p.spec.domain[0].clone();
        self.domain_b = p.spec.domain[1].clone();
        self.exact = p.spec.exact.clone();
        self.m = p.m.max(1);
    }

    /// Halves M (at least 1).
    pub fn halve_m(&mut self) {
        self.m = (self.m / 2).max(1);
    }

    /// Doubles M (at most [`MAX_M`]).
    pub fn double_m(&mut self) {
        self.m = self.m.saturating_mul(2).min(MAX_M);
    }

    /// M, N, seed, method and bins as a sampling run's configuration (each at least 1).
    pub fn sample_config(&self) -> crate::core::sample::SampleConfig {
        crate::core::sample::SampleConfig {
            m: self.m.max(1),
            n: self.n.max(1),
            seed: self.seed,
            method: self.method,
            bins: self.bins.max(1),
        }
    }

    /// The problem as text.
    pub fn spec(&self) -> ProblemSpec {
        ProblemSpec {
            target: self.target.clone(),
            integrand: if self.integrand.trim().is_empty() {
                None
            } else {
                Some(self.integrand.clone())
            },
            proposal: self.proposal.to_string(),
            domain: [self.domain_a.clone(), self.domain_b.clone()],
            exact: self.exact.clone(),
        }
    }
}

/// Largest M the app accepts ([`limits::M`], as on the command line).
pub const MAX_M: u64 = limits::M.max;

/// Parses a list of M values ("1, 2, 8", "1e3 1e10"): each a count within [`limits::M`]
/// read as the command line reads `--m-values` ([`limits::CountLimit::parse`]), at most
/// [`limits::M_VALUES`] of them.
pub fn parse_m_list(text: &str) -> Result<Vec<u64>, String> {
    let mut out = Vec::new();
    for part in text.split([',', ' ', ';']).filter(|s| !s.trim().is_empty()) {
        out.push(
            limits::M
                .parse(part)
                .map_err(|e| format!("M values: {e}"))?,
        );
        if out.len() as u64 > limits::M_VALUES.max {
            return Err(limits::M_VALUES.refuse(out.len()).to_string());
        }
    }
    if out.is_empty() {
        return Err("give at least one M".into());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_starts_with_a_proposal_of_its_kind() {
        for k in ProposalKind::ALL {
            let spec = k.default_spec();
            assert_eq!(ProposalKind::of(&spec), k);
            spec.check().unwrap();
        }
    }

    #[test]
    fn a_saved_mixture_reads_with_or_without_its_prefix() {
        for mix in [
            "mix:0.5*uniform, 0.5*gauss:0.3,0.1",
            "0.5*uniform, 0.5*gauss:0.3,0.1",
        ] {
            let saved = serde_json::json!({ "proposal": { "kind": "Mix", "mix": mix } });
            let s: Settings = serde_json::from_value(saved).unwrap();
            assert_eq!(
                s.proposal,
                "mix:0.5*uniform, 0.5*gauss:0.3,0.1".parse().unwrap(),
                "{mix}"
            );
        }
    }

    #[test]
    fn m_lists() {
        assert_eq!(parse_m_list("1, 2,8").unwrap(), vec![1, 2, 8]);
        // The M box's syntax (and the command line's): 1e10 is ten billion.
        assert_eq!(
            parse_m_list("1e10, 10^3").unwrap(),
            vec![10_000_000_000, 1000]
        );
        assert!(parse_m_list("1e11").unwrap_err().contains("out of range"));
        assert!(parse_m_list("0").is_err());
        assert!(parse_m_list("").is_err());
        assert!(parse_m_list("a").is_err());
    }

    #[test]
    fn default_is_figure_one() {
        let s = Settings::default();
        assert_eq!(s.preset, DEFAULT_PRESET);
        s.spec().build().unwrap();
    }
}
