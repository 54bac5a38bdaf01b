//! Presets: named problems shipped as data (`assets/presets.toml`) or loaded from a file.

use std::collections::{HashMap, HashSet};
use std::fmt;

use serde::{Deserialize, Serialize};
use toml::Spanned;

use super::error::{CoreError, Result};
use super::expr::Expr;
use super::files::{check_toml_nesting, read_text};
use super::limits;
use super::num::Num;
use super::problem::{Problem, ProblemSpec};
use super::text::shorten;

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
/// nothing else (an unknown key is an error naming its line, as in scene files). The fields
/// checked after parsing keep their place in the file, for errors that name the line.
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
    domain: Spanned<Vec<String>>,
    #[serde(default)]
    exact: Option<Spanned<String>>,
    #[serde(default)]
    m: Option<Spanned<u64>>,
    #[serde(default)]
    figure_m: Option<Spanned<Vec<u64>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PresetFile {
    preset: Vec<Spanned<PresetEntry>>,
}

/// Line (1-based) of byte `offset` in `text`.
fn line_of(text: &str, offset: usize) -> usize {
    let end = offset.min(text.len());
    text.as_bytes()[..end]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// `origin, line L: preset `name`: what`.
fn at(text: &str, origin: &str, offset: usize, name: &str, what: impl fmt::Display) -> CoreError {
    CoreError::Preset(format!(
        "{origin}, line {}: preset `{}`: {what}",
        line_of(text, offset),
        shorten(name)
    ))
}

/// The preset that `entry` describes, checked against the limits: a domain of exactly two
/// ends, a finite exact value, M and the figure's M values within [`limits::M`] (at most
/// [`limits::M_VALUES`] of them), and a problem that builds. Errors name `origin` and the
/// line.
fn checked(
    entry: Spanned<PresetEntry>,
    text: &str,
    origin: &str,
    built: &mut HashSet<ProblemSpec>,
) -> Result<Preset> {
    let start = entry.span().start;
    let e = entry.into_inner();
    let name = e.name;
    let domain = match <[String; 2]>::try_from(e.domain.get_ref().clone()) {
        Ok(d) => d,
        Err(v) => {
            return Err(at(
                text,
                origin,
                e.domain.span().start,
                &name,
                format!(
                    "domain must have exactly two ends, [\"A\", \"B\"]; it has {}",
                    v.len()
                ),
            ));
        }
    };
    let exact = match e.exact {
        None => None,
        Some(x) => {
            let v = Expr::constant(x.get_ref())
                .map_err(|err| at(text, origin, x.span().start, &name, format!("exact: {err}")))?;
            if !v.is_finite() {
                return Err(at(
                    text,
                    origin,
                    x.span().start,
                    &name,
                    format!(
                        "exact = `{}` is {}: the exact value of ∫f must be a finite number",
                        shorten(x.get_ref()),
                        Num(v)
                    ),
                ));
            }
            Some(x.into_inner())
        }
    };
    let m = match e.m {
        None => default_m(),
        Some(m) => limits::M
            .check(*m.get_ref())
            .map_err(|err| at(text, origin, m.span().start, &name, format!("m: {err}")))?,
    };
    let figure_m = match e.figure_m {
        None => default_figure_m(),
        Some(f) => {
            let offset = f.span().start;
            let list = f.into_inner();
            limits::M_VALUES
                .check(list.len() as u64)
                .and_then(|_| {
                    list.iter()
                        .try_for_each(|&m| limits::M.check(m).map(|_| ()))
                })
                .map_err(|err| at(text, origin, offset, &name, format!("figure_m: {err}")))?;
            list
        }
    };
    let preset = Preset {
        name,
        title: e.title,
        description: e.description,
        caption: e.caption,
        spec: ProblemSpec {
            target: e.target,
            integrand: e.integrand,
            proposal: e.proposal,
            domain,
            exact,
        },
        m,
        figure_m,
    };
    // A problem already built for an earlier preset of the file is not built again.
    if !built.contains(&preset.spec) {
        preset
            .spec
            .build()
            .map_err(|err| at(text, origin, start, &preset.name, err))?;
        built.insert(preset.spec.clone());
    }
    Ok(preset)
}

#[derive(Debug, Serialize)]
struct PresetFileOut<'a> {
    preset: &'a [Preset],
}

/// Preset names listed in the refusal of an unknown one.
pub const NAMES_SHOWN: usize = 20;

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
        // Counted before parsing too: the parsed document takes some kilobytes per preset.
        let headers = text
            .lines()
            .filter(|l| l.trim_start().starts_with("[[preset]]"))
            .count();
        limits::PRESETS
            .check(headers as u64)
            .map_err(|e| CoreError::Preset(format!("{origin}: {e}")))?;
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
        limits::PRESETS
            .check(file.preset.len() as u64)
            .map_err(|e| CoreError::Preset(format!("{origin}: {e}")))?;
        let mut names = HashSet::with_capacity(file.preset.len());
        let mut list = Vec::with_capacity(file.preset.len());
        let mut built = HashSet::new();
        for entry in file.preset {
            let start = entry.span().start;
            let p = checked(entry, text, origin, &mut built)?;
            if !names.insert(p.name.clone()) {
                return Err(at(text, origin, start, &p.name, "defined twice"));
            }
            list.push(p);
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
        let mut index: HashMap<String, usize> = self
            .list
            .iter()
            .enumerate()
            .map(|(i, p)| (p.name.clone(), i))
            .collect();
        for p in other.list {
            match index.get(&p.name) {
                Some(&i) => self.list[i] = p,
                None => {
                    index.insert(p.name.clone(), self.list.len());
                    self.list.push(p);
                }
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

    /// The preset called `name`, or an error listing the known ones (the first
    /// [`NAMES_SHOWN`] of them, each shortened).
    pub fn get(&self, name: &str) -> Result<&Preset> {
        self.list.iter().find(|p| p.name == name).ok_or_else(|| {
            let mut known = self
                .list
                .iter()
                .take(NAMES_SHOWN)
                .map(|p| shorten(&p.name))
                .collect::<Vec<_>>()
                .join(", ");
            if self.list.len() > NAMES_SHOWN {
                known += &format!(" and {} more", self.list.len() - NAMES_SHOWN);
            }
            CoreError::Preset(format!(
                "unknown preset `{}` (known: {known})",
                shorten(name)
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

    /// A preset file of `n` presets named p0, p1, … with `extra` lines in each.
    fn file_of(n: usize, extra: &str) -> String {
        let mut s = String::new();
        for i in 0..n {
            s += &format!(
                "[[preset]]\nname = \"p{i}\"\ntitle = \"t\"\ndescription = \"d\"\n\
                 target = \"x+1\"\nproposal = \"uniform\"\n{extra}\n"
            );
            if !extra.contains("domain") {
                s += "domain = [\"0\", \"1\"]\n";
            }
        }
        s
    }

    #[test]
    fn values_are_checked_at_load_with_their_line() {
        for (extra, words) in [
            (
                "exact = \"1e308*10\"",
                &["line 7", "exact", "inf", "finite"][..],
            ),
            ("exact = \"0/0\"", &["line 7", "exact", "NaN", "finite"]),
            (
                "domain = [\"0\", \"1\", \"2\"]",
                &["line 7", "exactly two ends", "3"],
            ),
            ("domain = [\"0\"]", &["line 7", "exactly two ends", "1"]),
            ("figure_m = [0]", &["line 7", "figure_m", "M = 0"]),
            (
                "figure_m = [100000000000]",
                &["line 7", "figure_m", "10^11"],
            ),
            ("m = 0", &["line 7", "M = 0"]),
        ] {
            let e = Presets::parse(&file_of(1, extra), "pf.toml")
                .unwrap_err()
                .to_string();
            assert!(!e.contains('\n'), "{e}");
            for w in words.iter().chain(&["pf.toml", "preset `p0`"]) {
                assert!(e.contains(w), "{extra}: `{e}` should mention `{w}`");
            }
        }
        // The second preset's error names the second preset's line.
        let mut two = file_of(1, "");
        two += &file_of(1, "exact = \"1/0\"").replace("p0", "p1");
        let e = Presets::parse(&two, "t").unwrap_err().to_string();
        assert!(e.contains("line 15") && e.contains("`p1`"), "{e}");
        // A duplicate, with the line of its second definition.
        let dup = file_of(2, "").replace("p1", "p0");
        let e = Presets::parse(&dup, "t").unwrap_err().to_string();
        assert!(e.contains("defined twice") && e.contains("line 9"), "{e}");
        // A problem that ProblemSpec::build refuses the same way elsewhere.
        let mut spec = Presets::builtin().unwrap().all()[0].spec.clone();
        spec.exact = Some("1e308*10".into());
        assert!(spec.build().unwrap_err().to_string().contains("finite"));
    }

    #[test]
    fn many_presets_load_in_linear_time_up_to_the_limit() {
        // 20 000 presets (2.3 MB): about 0.3 s in a debug build (the duplicate check and
        // the extension by name were quadratic: 15 000 took 6 s).
        let n = 20_000;
        let p = Presets::parse(&file_of(n, ""), "big").unwrap();
        assert_eq!(p.all().len(), n);
        assert_eq!(p.get("p19999").unwrap().name, "p19999");
        let mut all = Presets::builtin().unwrap();
        let shipped = all.all().len();
        all.extend(p);
        assert_eq!(all.all().len(), shipped + n);
        // One more than the limit is refused before it is parsed.
        let over = limits::PRESETS.max as usize + 1;
        let e = Presets::parse(&"[[preset]]\n".repeat(over), "huge")
            .unwrap_err()
            .to_string();
        assert!(e.contains("number of presets") && e.contains("huge"), "{e}");
    }

    #[test]
    fn round_trips() {
        let p = Presets::builtin().unwrap();
        let text = Presets::to_toml(p.all()).unwrap();
        assert_eq!(Presets::parse(&text, "t").unwrap(), p);
    }
}
