//! Presets: named problems shipped as data (`assets/presets.toml`) or loaded from a file.

use serde::{Deserialize, Serialize};

use super::error::{CoreError, Result};
use super::files::{check_toml_nesting, read_text};
use super::limits;
use super::problem::{Problem, ProblemSpec};

/// The presets the program ships, embedded at build time from `assets/presets.toml`.
pub const BUILTIN_PRESETS: &str = include_str!("../../assets/presets.toml");

/// One named problem with what to show and say about it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Preset {
    /// Identifier used on the command line.
    pub name: String,
    /// Title shown above the plot.
    pub title: String,
    /// One line for `ris-lab presets`.
    pub description: String,
    /// Two or three sentences of what to look for.
    #[serde(default)]
    pub caption: String,
    #[serde(flatten)]
    pub spec: ProblemSpec,
    /// Default number of candidates.
    #[serde(default = "default_m")]
    pub m: u64,
    /// The finite M values of the figure view (∞ is always added).
    #[serde(default = "default_figure_m")]
    pub figure_m: Vec<u64>,
}

fn default_m() -> u64 {
    8
}

fn default_figure_m() -> Vec<u64> {
    vec![1, 2, 8]
}

/// A preset as written in a file: [`Preset`]'s fields with [`ProblemSpec`]'s inline, and
/// nothing else (an unknown key is an error naming its line, as in scene files).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PresetEntry {
    name: String,
    title: String,
    description: String,
    #[serde(default)]
    caption: String,
    target: String,
    #[serde(default)]
    integrand: Option<String>,
    proposal: String,
    domain: [String; 2],
    #[serde(default)]
    exact: Option<String>,
    #[serde(default = "default_m")]
    m: u64,
    #[serde(default = "default_figure_m")]
    figure_m: Vec<u64>,
}

impl From<PresetEntry> for Preset {
    fn from(e: PresetEntry) -> Preset {
        Preset {
            name: e.name,
            title: e.title,
            description: e.description,
            caption: e.caption,
            spec: ProblemSpec {
                target: e.target,
                integrand: e.integrand,
                proposal: e.proposal,
                domain: e.domain,
                exact: e.exact,
            },
            m: e.m,
            figure_m: e.figure_m,
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PresetFile {
    preset: Vec<PresetEntry>,
}

#[derive(Debug, Serialize)]
struct PresetFileOut<'a> {
    preset: &'a [Preset],
}

/// A list of presets.
#[derive(Debug, Clone, PartialEq)]
pub struct Presets {
    list: Vec<Preset>,
}

impl Presets {
    /// No presets.
    pub fn empty() -> Presets {
        Presets { list: Vec::new() }
    }

    /// The shipped presets.
    pub fn builtin() -> Result<Presets> {
        Presets::parse(BUILTIN_PRESETS, "assets/presets.toml")
    }

    /// Parses a preset file (TOML with `[[preset]]` tables); `origin` names it in errors.
    /// Every preset must build into a valid problem.
    pub fn parse(text: &str, origin: &str) -> Result<Presets> {
        check_toml_nesting(text, origin)?;
        let file: PresetFile = toml::from_str(text).map_err(|e| {
            let at = e
                .span()
                .map(|s| {
                    let before = &text[..s.start.min(text.len())];
                    let line = before.matches('\n').count() + 1;
                    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
                    format!(" at line {line}, column {col}")
                })
                .unwrap_or_default();
            CoreError::Preset(format!(
                "{origin}{at}: invalid TOML: {}",
                e.message().split_whitespace().collect::<Vec<_>>().join(" ")
            ))
        })?;
        let list: Vec<Preset> = file.preset.into_iter().map(Preset::from).collect();
        for (i, p) in list.iter().enumerate() {
            if list[..i].iter().any(|q| q.name == p.name) {
                return Err(CoreError::Preset(format!(
                    "{origin}: preset `{}` is defined twice",
                    p.name
                )));
            }
            p.spec
                .build()
                .map_err(|e| CoreError::Preset(format!("{origin}: preset `{}`: {e}", p.name)))?;
            limits::M
                .check(p.m)
                .map_err(|e| CoreError::Preset(format!("{origin}: preset `{}`: {e}", p.name)))?;
            limits::M_VALUES
                .check(p.figure_m.len() as u64)
                .and_then(|_| {
                    p.figure_m
                        .iter()
                        .try_for_each(|&m| limits::M.check(m).map(|_| ()))
                })
                .map_err(|e| {
                    CoreError::Preset(format!("{origin}: preset `{}`: figure_m: {e}", p.name))
                })?;
        }
        Ok(Presets { list })
    }

    /// Reads a preset file from disk.
    pub fn from_file(path: &std::path::Path) -> Result<Presets> {
        let text = read_text(path)?;
        Presets::parse(&text, &path.display().to_string())
    }

    /// Adds (or replaces by name) presets from another list.
    pub fn extend(&mut self, other: Presets) {
        for p in other.list {
            match self.list.iter_mut().find(|q| q.name == p.name) {
                Some(q) => *q = p,
                None => self.list.push(p),
            }
        }
    }

    /// The problem of preset `name`, built.
    pub fn problem(&self, name: &str) -> Result<Problem> {
        self.get(name)?.spec.build()
    }

    /// All presets in file order.
    pub fn all(&self) -> &[Preset] {
        &self.list
    }

    /// The preset called `name`, or an error listing the known ones.
    pub fn get(&self, name: &str) -> Result<&Preset> {
        self.list.iter().find(|p| p.name == name).ok_or_else(|| {
            CoreError::Preset(format!(
                "unknown preset `{name}` (known: {})",
                self.list
                    .iter()
                    .map(|p| p.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })
    }

    /// Serialises presets back to the file format.
    pub fn to_toml(presets: &[Preset]) -> Result<String> {
        toml::to_string(&PresetFileOut { preset: presets })
            .map_err(|e| CoreError::Preset(e.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_presets_load() {
        let p = Presets::builtin().unwrap();
        for name in [
            "egsr2005-fig1",
            "cos-sin2",
            "x2sinx",
            "gauss-to-uniform",
            "missing-support",
            "too-few-candidates",
        ] {
            let pr = p.get(name).unwrap();
            assert!(!pr.description.is_empty());
            pr.spec.build().unwrap();
        }
        for pr in p.all() {
            // Shown above the plot: a title and two or three sentences of what to look for.
            assert!(!pr.title.is_empty(), "{}", pr.name);
            let text = pr.caption.trim();
            let sentences = text.matches(". ").count() + usize::from(text.ends_with('.'));
            assert!(
                (2..=3).contains(&sentences),
                "{}: {sentences} sentences in `{}`",
                pr.name,
                pr.caption
            );
        }
        let x2 = p.get("x2sinx").unwrap().spec.build().unwrap();
        assert!((x2.exact.unwrap() - 2.4694834).abs() < 1e-7);
    }

    #[test]
    fn broken_files_are_errors() {
        assert!(Presets::parse("[[preset]]\nname = 3", "t").is_err());
        let e = Presets::parse("[[preset]]\nname = \"b\"\ntitle = \n", "t")
            .unwrap_err()
            .to_string();
        assert!(!e.contains('\n') && e.contains("line 3"), "{e}");
        let bad_expr = r#"[[preset]]
name = "b"
title = "b"
description = "b"
target = "cos("
proposal = "uniform"
domain = ["0", "1"]
"#;
        let e = Presets::parse(bad_expr, "t").unwrap_err().to_string();
        assert!(e.contains("preset `b`"), "{e}");
        assert!(Presets::builtin().unwrap().get("nope").is_err());
        // An unknown key (a typo) is an error naming it and its line.
        let typo = bad_expr.replace("target = \"cos(\"", "target = \"x\"\ntargte = \"x\"");
        let e = Presets::parse(&typo, "t").unwrap_err().to_string();
        assert!(e.contains("targte") && e.contains("line 6"), "{e}");
    }

    #[test]
    fn round_trips() {
        let p = Presets::builtin().unwrap();
        let text = Presets::to_toml(p.all()).unwrap();
        assert_eq!(Presets::parse(&text, "t").unwrap(), p);
    }
}
