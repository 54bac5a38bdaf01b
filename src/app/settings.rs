//! Everything the user sets, persisted between runs.

use serde::{Deserialize, Serialize};

use crate::core::limits;
use crate::core::sir::Method;
use crate::core::{Preset, ProblemSpec};

/// The tabs of the central area (also `ris-lab export --view`, named by [`ViewKind::cli_name`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, clap::ValueEnum)]
pub enum ViewKind {
    #[default]
    Distribution,
    Figure1,
    Integrate,
    Tradeoff,
    Explainer,
    Scene,
}

impl ViewKind {
    /// Every view, in tab order (keys 1, 2, … select them).
    pub const ALL: [ViewKind; 6] = [
        ViewKind::Distribution,
        ViewKind::Figure1,
        ViewKind::Integrate,
        ViewKind::Tradeoff,
        ViewKind::Explainer,
        ViewKind::Scene,
    ];

    /// Tab title.
    pub fn title(self) -> &'static str {
        match self {
            ViewKind::Distribution => "Distribution",
            ViewKind::Figure1 => "Figure 1 (EGSR 2005)",
            ViewKind::Integrate => "Integrate",
            ViewKind::Tradeoff => "Trade-off",
            ViewKind::Explainer => "Explainer",
            ViewKind::Scene => "Scene (direct lighting)",
        }
    }

    /// Name used on the command line (`--view`).
    pub fn cli_name(self) -> &'static str {
        match self {
            ViewKind::Distribution => "distribution",
            ViewKind::Figure1 => "figure1",
            ViewKind::Integrate => "integrate",
            ViewKind::Tradeoff => "tradeoff",
            ViewKind::Explainer => "explainer",
            ViewKind::Scene => "scene",
        }
    }

    /// The view named `name` on the command line or in a lesson file.
    pub fn from_cli_name(name: &str) -> Option<ViewKind> {
        ViewKind::ALL.into_iter().find(|v| v.cli_name() == name)
    }
}

/// The kinds of proposal the side panel offers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum ProposalKind {
    #[default]
    Uniform,
    UniformSub,
    Linear,
    Gauss,
    Expr,
}

impl ProposalKind {
    pub const ALL: [ProposalKind; 5] = [
        ProposalKind::Uniform,
        ProposalKind::UniformSub,
        ProposalKind::Linear,
        ProposalKind::Gauss,
        ProposalKind::Expr,
    ];

    pub fn label(self) -> &'static str {
        match self {
            ProposalKind::Uniform => "uniform",
            ProposalKind::UniformSub => "uniform on [lo, hi]",
            ProposalKind::Linear => "linear (p ~ x − a)",
            ProposalKind::Gauss => "truncated Gaussian",
            ProposalKind::Expr => "expression",
        }
    }
}

/// The proposal as edited in the side panel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ProposalSettings {
    pub kind: ProposalKind,
    pub lo: String,
    pub hi: String,
    pub mu: String,
    pub sigma: String,
    pub expr: String,
}

impl Default for ProposalSettings {
    fn default() -> Self {
        ProposalSettings {
            kind: ProposalKind::Uniform,
            lo: "0".into(),
            hi: "1".into(),
            mu: "0.5".into(),
            sigma: "0.2".into(),
            expr: "1+x".into(),
        }
    }
}

impl ProposalSettings {
    /// The specification string understood by [`crate::core::Proposal::parse`].
    pub fn spec(&self) -> String {
        match self.kind {
            ProposalKind::Uniform => "uniform".into(),
            ProposalKind::UniformSub => format!("uniform:{},{}", self.lo.trim(), self.hi.trim()),
            ProposalKind::Linear => "linear".into(),
            ProposalKind::Gauss => format!("gauss:{},{}", self.mu.trim(), self.sigma.trim()),
            ProposalKind::Expr => format!("expr:{}", self.expr.trim()),
        }
    }

    /// Reads a specification string (as in presets) into the editable form.
    pub fn from_spec(spec: &str) -> ProposalSettings {
        let mut s = ProposalSettings::default();
        let (name, args) = match spec.split_once(':') {
            Some((n, a)) => (n.trim(), a.trim()),
            None => (spec.trim(), ""),
        };
        let pair = crate::core::domain::split_pair(args);
        match (name, pair) {
            ("uniform", Some((l, h))) => {
                s.kind = ProposalKind::UniformSub;
                s.lo = l.into();
                s.hi = h.into();
            }
            ("linear", _) => s.kind = ProposalKind::Linear,
            ("gauss", Some((m, sg))) => {
                s.kind = ProposalKind::Gauss;
                s.mu = m.into();
                s.sigma = sg.into();
            }
            ("expr", _) => {
                s.kind = ProposalKind::Expr;
                s.expr = args.into();
            }
            _ => s.kind = ProposalKind::Uniform,
        }
        s
    }
}

/// How the finite-M curves of the figure view are estimated.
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

/// Settings of the figure view.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct FigureSettings {
    pub estimate: FigureEstimate,
    /// Reflect samples at the domain ends in the KDE (removes the boundary artifact).
    pub reflect: bool,
    /// The finite M values, as typed ("1, 2, 8").
    pub m_values: String,
    /// Samples per M for histogram and KDE.
    pub n: u64,
    /// Kernel bandwidth for the KDE mode (0.045 reproduces the paper's curves).
    pub bandwidth: f64,
}

impl Default for FigureSettings {
    fn default() -> Self {
        FigureSettings {
            estimate: FigureEstimate::Exact,
            reflect: false,
            m_values: "1, 2, 8".into(),
            n: 1_000_000,
            bandwidth: PAPER_BANDWIDTH,
        }
    }
}

/// The Gaussian kernel bandwidth whose estimates reproduce the paper's M = 2 and M = 8
/// peak heights (≈ 0.85 and ≈ 1.07 at θ ≈ π/12).
pub const PAPER_BANDWIDTH: f64 = 0.045;

/// Settings of the integrate view.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct IntegrateSettings {
    pub n: u64,
}

impl Default for IntegrateSettings {
    fn default() -> Self {
        IntegrateSettings { n: 100_000 }
    }
}

/// Settings of the trade-off view.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct TradeoffSettings {
    pub m_values: String,
    pub seconds_per_point: f64,
    pub budget: f64,
    pub target_error: f64,
}

impl Default for TradeoffSettings {
    fn default() -> Self {
        TradeoffSettings {
            m_values: "1, 2, 4, 8, 16, 32, 64, 128".into(),
            seconds_per_point: 0.1,
            budget: 1.0,
            target_error: 1e-3,
        }
    }
}

/// What the explainer's stem heights show.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum StemHeights {
    /// w_j = g(X_j)/p(X_j).
    #[default]
    Weight,
    /// w_j / Σw, the probability that candidate j is selected.
    Probability,
}

/// Settings of the explainer view.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ExplainerSettings {
    /// Draws per second while playing (1 … 1000).
    pub speed: f64,
    pub heights: StemHeights,
    /// Bins of the running histogram.
    pub bins: usize,
    /// Draws made as soon as the explainer starts (for `ris-lab export --draws`).
    #[serde(skip)]
    pub start_draws: u64,
    /// Time allowed for the start draws (an error when they do not fit).
    #[serde(skip)]
    pub start_budget: Option<std::time::Duration>,
}

impl Default for ExplainerSettings {
    fn default() -> Self {
        ExplainerSettings {
            speed: 10.0,
            heights: StemHeights::Weight,
            bins: 32,
            start_draws: 0,
            start_budget: None,
        }
    }
}

/// Settings of the scene view.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SceneSettings {
    /// A built-in scene's name or a scene file's path.
    pub scene: String,
    /// Candidates per sample of RIS and streaming RIS.
    pub m: u64,
    /// Equal time (each method renders for `seconds`) instead of equal samples (`spp`).
    pub equal_time: bool,
    pub seconds: f64,
    pub spp: u64,
    pub pixels: usize,
    /// The receiver point whose 1-D problem the distribution view shows, if one was clicked.
    pub point: Option<f64>,
}

impl Default for SceneSettings {
    fn default() -> Self {
        SceneSettings {
            scene: "many-lights".into(),
            m: 8,
            equal_time: true,
            seconds: 1.0,
            spp: 64,
            pixels: 256,
            point: None,
        }
    }
}

/// Presentation mode: full screen and larger text, for a projector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PresentationSettings {
    pub on: bool,
    /// UI zoom factor while presenting (1 = normal size).
    pub zoom: f32,
}

impl Default for PresentationSettings {
    fn default() -> Self {
        PresentationSettings {
            on: false,
            zoom: 1.5,
        }
    }
}

/// Zoom factors the presentation mode accepts.
pub const ZOOM_RANGE: std::ops::RangeInclusive<f32> = 0.5..=4.0;

/// Everything persisted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Settings {
    pub preset: String,
    pub target: String,
    /// Integrand f; empty means f = g.
    pub integrand: String,
    pub proposal: ProposalSettings,
    pub domain_a: String,
    pub domain_b: String,
    /// Exact ∫f from the preset, kept while the problem is the preset's.
    pub exact: Option<String>,
    pub m: u64,
    pub n: u64,
    pub bins: usize,
    pub seed: u64,
    pub method: Method,
    pub show_kde: bool,
    pub kde_reflect: bool,
    pub show_proposal: bool,
    pub view: ViewKind,
    pub dark: bool,
    pub figure: FigureSettings,
    pub integrate: IntegrateSettings,
    pub tradeoff: TradeoffSettings,
    pub explainer: ExplainerSettings,
    pub scene: SceneSettings,
    pub presentation: PresentationSettings,
    /// The parameter panel is collapsed (H).
    pub panel_hidden: bool,
    /// The lesson step shown, when a lesson is running.
    pub lesson_step: Option<usize>,
    /// Name under which "save as preset" writes the current problem.
    pub save_name: String,
    /// Folder for exported PNG and CSV files.
    pub export_dir: String,
    /// Hide wall-clock numbers (timings, rates) so that renders are reproducible.
    #[serde(skip)]
    pub reproducible_display: bool,
}

impl Default for Settings {
    fn default() -> Self {
        let mut s = Settings {
            preset: String::new(),
            target: "cos(x)+sin(6*x)^4".into(),
            integrand: String::new(),
            proposal: ProposalSettings::default(),
            domain_a: "0".into(),
            domain_b: "pi/2".into(),
            exact: Some("1+3*pi/16".into()),
            m: 8,
            n: 1_000_000,
            bins: 64,
            seed: 2005,
            method: Method::Batch,
            show_kde: false,
            kde_reflect: false,
            show_proposal: true,
            view: ViewKind::Distribution,
            dark: true,
            figure: FigureSettings::default(),
            integrate: IntegrateSettings::default(),
            tradeoff: TradeoffSettings::default(),
            explainer: ExplainerSettings::default(),
            scene: SceneSettings::default(),
            presentation: PresentationSettings::default(),
            panel_hidden: false,
            lesson_step: None,
            save_name: "my-problem".into(),
            export_dir: ".".into(),
            reproducible_display: false,
        };
        if let Ok(presets) = crate::core::Presets::builtin()
            && let Ok(p) = presets.get("egsr2005-fig1")
        {
            s.apply_preset(p);
        }
        s
    }
}

impl Settings {
    /// Loads a preset's problem and defaults (keeping N, seed, view and display choices).
    pub fn apply_preset(&mut self, p: &Preset) {
        self.scene.point = None;
        self.preset = p.name.clone();
        self.target = p.spec.target.clone();
        self.integrand = p.spec.integrand.clone().unwrap_or_default();
        self.proposal = ProposalSettings::from_spec(&p.spec.proposal);
        self.domain_a = p.spec.domain[0].clone();
        self.domain_b = p.spec.domain[1].clone();
        self.exact = p.spec.exact.clone();
        self.m = p.m.max(1);
        self.figure.m_values = p
            .figure_m
            .iter()
            .map(|m| m.to_string())
            .collect::<Vec<_>>()
            .join(", ");
    }

    /// Halves M (at least 1).
    pub fn halve_m(&mut self) {
        self.m = (self.m / 2).max(1);
    }

    /// Doubles M (at most [`MAX_M`]).
    pub fn double_m(&mut self) {
        self.m = self.m.saturating_mul(2).min(MAX_M);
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
            proposal: self.proposal.spec(),
            domain: [self.domain_a.clone(), self.domain_b.clone()],
            exact: self.exact.clone(),
        }
    }
}

/// Largest M the app accepts ([`limits::M`], as on the command line).
pub const MAX_M: u64 = limits::M.max;

/// Parses a list of M values ("1, 2, 8"): whole numbers within [`limits::M`], at most
/// [`limits::M_VALUES`] of them.
pub fn parse_m_list(text: &str) -> Result<Vec<u64>, String> {
    let mut out = Vec::new();
    for part in text.split([',', ' ', ';']).filter(|s| !s.trim().is_empty()) {
        let v: u64 = part
            .trim()
            .parse()
            .map_err(|_| format!("`{}` is not a whole number", part.trim()))?;
        out.push(limits::M.check(v).map_err(|e| e.to_string())?);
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
    fn proposal_specs_round_trip() {
        for spec in [
            "uniform",
            "uniform:0,0.6",
            "linear",
            "gauss:0.5,0.1",
            "expr:1+x",
        ] {
            assert_eq!(ProposalSettings::from_spec(spec).spec(), spec);
        }
    }

    #[test]
    fn command_line_view_names_are_the_cli_names() {
        use clap::ValueEnum;
        for v in ViewKind::ALL {
            let name = v.to_possible_value().unwrap();
            assert_eq!(name.get_name(), v.cli_name());
            assert_eq!(ViewKind::from_cli_name(v.cli_name()), Some(v));
        }
        assert_eq!(ViewKind::value_variants().len(), ViewKind::ALL.len());
    }

    #[test]
    fn m_lists() {
        assert_eq!(parse_m_list("1, 2,8").unwrap(), vec![1, 2, 8]);
        assert!(parse_m_list("0").is_err());
        assert!(parse_m_list("").is_err());
        assert!(parse_m_list("a").is_err());
    }

    #[test]
    fn default_is_figure_one() {
        let s = Settings::default();
        assert_eq!(s.preset, "egsr2005-fig1");
        s.spec().build().unwrap();
    }
}
