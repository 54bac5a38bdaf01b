//! Proposal densities p on the domain, each with an exact pdf and an exact sampler.

use rand::Rng;
use rand::RngExt;
use rand::distr::Distribution;
use statrs::function::erf::{erfc, erfc_inv};

use super::domain::Domain;
use super::error::{CoreError, Result};
use super::function::Func;
use super::num::Num;
use super::proposal_spec::ProposalSpec;
use super::sampling::PiecewiseConstant1D;
use super::simd::{self, math};
use super::text::shorten;
use super::warning::Reason;

/// Cells of the table behind an `expr:` proposal.
pub const TABLE_CELLS: usize = 4096;

/// A proposal density on a domain, sampled by its exact inverse CDF.
#[derive(Debug, Clone)]
pub struct Proposal {
    spec: String,
    domain: Domain,
    kind: Kind,
}

#[derive(Debug, Clone)]
enum Kind {
    /// Uniform on [lo, hi] ⊆ [a, b].
    Uniform { lo: f64, hi: f64 },
    /// pdf ∝ x − a.
    Linear,
    /// Normal(mu, sigma) truncated to [a, b].
    Gauss(Gauss),
    /// Piecewise-constant pdf: an `expr:` proposal tabulated on equal cells, or cells of any
    /// widths given by their masses.
    Piecewise(PiecewiseConstant1D),
    /// A mixture Σ cᵢ pᵢ (Σ cᵢ = 1): a candidate comes from component i with probability cᵢ
    /// and its pdf is the mixture's, so w = g / Σ cᵢpᵢ is the balance heuristic's weight.
    Mix(Mixture),
}

#[derive(Debug, Clone)]
struct Mixture {
    /// The components with their normalised weights cᵢ > 0.
    parts: Vec<(f64, Proposal)>,
    /// c₀ + … + cᵢ₋₁ for each component (the first 0).
    starts: Vec<f64>,
}

impl Mixture {
    /// The component chosen by `u` ∈ [0, 1) and the uniform number left for it, (u − Cᵢ)/cᵢ.
    #[inline]
    fn component(&self, u: f64) -> (&Proposal, f64) {
        let i = self
            .starts
            .partition_point(|s| *s <= u)
            .saturating_sub(1)
            .min(self.parts.len() - 1);
        let (c, p) = &self.parts[i];
        (
            p,
            ((u - self.starts[i]) / c).clamp(0.0, 1.0 - f64::EPSILON / 2.0),
        )
    }

    #[inline]
    fn pdf(&self, x: f64) -> f64 {
        self.parts.iter().map(|(c, p)| c * p.pdf(x)).sum()
    }
}

#[derive(Debug, Clone)]
struct Gauss {
    mu: f64,
    sigma: f64,
    /// Standardised ends.
    alpha: f64,
    beta: f64,
    /// Whether tail probabilities are taken from the upper side (α > 0) for accuracy.
    upper: bool,
    /// Probability mass of the untruncated normal on [a, b].
    mass: f64,
    /// Φ(α) (or Q(α) when `upper`).
    start: f64,
}

/// Standard normal upper tail Q(z) = P(Z > z).
fn upper_tail(z: f64) -> f64 {
    0.5 * erfc(z / std::f64::consts::SQRT_2)
}

/// Inverse of [`upper_tail`].
fn upper_tail_inv(q: f64) -> f64 {
    std::f64::consts::SQRT_2 * erfc_inv(2.0 * q)
}

impl Proposal {
    /// Parses `uniform`, `uniform:LO,HI`, `linear`, `gauss:MU,SIGMA`, `expr:EXPR` or a
    /// mixture of these, `mix:W1*P1,W2*P2,…` (weights ≥ 0, normalised), on `domain`: the
    /// text's [`ProposalSpec`], built; [`Proposal::spec`] is the text as given (trimmed).
    pub fn parse(text: &str, domain: Domain) -> Result<Proposal> {
        let spec: ProposalSpec = text.parse()?;
        Proposal::build(&spec, text.trim().to_string(), domain)
    }

    /// The proposal `spec` on `domain`; [`Proposal::spec`] is the spec's text.
    pub fn new(spec: &ProposalSpec, domain: Domain) -> Result<Proposal> {
        Proposal::build(spec, spec.to_string(), domain)
    }

    /// `spec` on `domain`, checked (see [`ProposalSpec::check`]) and against the domain,
    /// named `label` (in errors too).
    fn build(spec: &ProposalSpec, label: String, domain: Domain) -> Result<Proposal> {
        let bad = |reason: String| CoreError::Proposal {
            spec: label.clone(),
            reason,
        };
        spec.check().map_err(bad)?;
        let kind = match spec {
            ProposalSpec::Uniform => Kind::Uniform {
                lo: domain.a(),
                hi: domain.b(),
            },
            &ProposalSpec::UniformOn { lo, hi } => {
                if lo < domain.a() || hi > domain.b() {
                    return Err(bad(format!(
                        "[{}, {}] is not inside the domain [{}, {}]",
                        Num(lo),
                        Num(hi),
                        Num(domain.a()),
                        Num(domain.b())
                    )));
                }
                Kind::Uniform { lo, hi }
            }
            ProposalSpec::Linear => Kind::Linear,
            &ProposalSpec::Gauss { mu, sigma } => {
                Kind::Gauss(Gauss::new(mu, sigma, domain).map_err(bad)?)
            }
            ProposalSpec::Expr(text) => {
                let f = Func::parse(text).map_err(|e| bad(e.to_string()))?;
                Kind::Piecewise(tabulate(&f, domain).map_err(|e| bad(e.to_string()))?)
            }
            ProposalSpec::Mix(parts) => Kind::Mix(mixture(parts, domain).map_err(bad)?),
        };
        Ok(Proposal {
            spec: label,
            domain,
            kind,
        })
    }

    /// The piecewise-constant density that gives cell k = [edges[k], edges[k+1]] the
    /// probability masses[k] / Σ masses (uniform within the cell), on the domain
    /// [edges[0], edges[last]]; its sampler is the exact inverse CDF. `label` is its
    /// [`Proposal::spec`] (for display: such a proposal cannot be parsed back).
    pub fn piecewise_constant(
        edges: &[f64],
        masses: &[f64],
        label: impl Into<String>,
    ) -> Result<Proposal> {
        let spec = label.into();
        let bad = |reason: String| CoreError::Proposal {
            spec: spec.clone(),
            reason,
        };
        let table = PiecewiseConstant1D::new(edges, masses).map_err(bad)?;
        let domain = Domain::new(table.lo(), table.hi())?;
        Ok(Proposal {
            spec,
            domain,
            kind: Kind::Piecewise(table),
        })
    }

    /// The text of the proposal: as parsed ([`Proposal::parse`], trimmed) or its spec's
    /// ([`Proposal::new`]).
    pub fn spec(&self) -> &str {
        &self.spec
    }

    /// The domain the proposal lives on.
    pub fn domain(&self) -> Domain {
        self.domain
    }

    /// Why the proposal is narrower than f64 can resolve where it lives, if it is: a
    /// Gaussian with σ below 128 f64 spacings at its mode, or a uniform sub-interval holding
    /// fewer than 256 f64 values. Sampling still works (the candidates are a few points),
    /// but no density of it can be tabulated.
    pub fn too_narrow(&self) -> Option<Reason> {
        let spacing = |v: f64| v.abs().next_up() - v.abs();
        match &self.kind {
            Kind::Gauss(g) => {
                let at = g.mu.clamp(self.domain.a(), self.domain.b());
                let s = spacing(at);
                (g.sigma < 128.0 * s).then_some(Reason::ProposalTooNarrow {
                    sigma: g.sigma,
                    spacing: s,
                    at,
                })
            }
            Kind::Uniform { lo, hi } => {
                let s = spacing(lo.abs().max(hi.abs()));
                (hi - lo < 256.0 * s).then_some(Reason::ProposalTooNarrow {
                    sigma: hi - lo,
                    spacing: s,
                    at: *lo,
                })
            }
            Kind::Mix(m) => m.parts.iter().find_map(|(_, p)| p.too_narrow()),
            _ => None,
        }
    }

    /// The interval outside of which the pdf is zero.
    pub fn support(&self) -> (f64, f64) {
        match &self.kind {
            Kind::Uniform { lo, hi } => (*lo, *hi),
            Kind::Mix(m) => m
                .parts
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |s, (_, p)| {
                    let (lo, hi) = p.support();
                    (s.0.min(lo), s.1.max(hi))
                }),
            _ => (self.domain.a(), self.domain.b()),
        }
    }

    /// Points inside the support where the pdf or its derivatives change abruptly,
    /// sorted, including both ends of the support; quadrature should split there.
    pub fn breakpoints(&self) -> Vec<f64> {
        let (lo, hi) = self.support();
        let mut pts = vec![lo, hi];
        match &self.kind {
            Kind::Gauss(g) => {
                for k in -8..=8 {
                    let x = g.mu + k as f64 * g.sigma;
                    if x > lo && x < hi {
                        pts.push(x);
                    }
                }
            }
            Kind::Piecewise(pw) => pts.extend_from_slice(pw.edges()),
            Kind::Mix(m) => {
                for (_, p) in &m.parts {
                    pts.extend(p.breakpoints());
                }
            }
            _ => {}
        }
        pts.sort_by(f64::total_cmp);
        pts.dedup();
        pts
    }

    /// The probability density at `x` (0 outside the support).
    #[inline]
    pub fn pdf(&self, x: f64) -> f64 {
        let (a, b) = (self.domain.a(), self.domain.b());
        match &self.kind {
            Kind::Uniform { lo, hi } => uniform_pdf(*lo, *hi, x),
            Kind::Linear => linear_pdf(a, b, x),
            Kind::Gauss(g) => g.pdf_on(a, b, x),
            Kind::Piecewise(pw) => pw.pdf(x),
            Kind::Mix(m) => m.pdf(x),
        }
    }

    /// `ps[i] = pdf(xs[i])` for a block (the same values), on the widest vector units.
    pub fn pdf_block(&self, xs: &[f64], ps: &mut [f64]) {
        let (a, b) = (self.domain.a(), self.domain.b());
        match &self.kind {
            Kind::Uniform { lo, hi } => {
                let (lo, hi) = (*lo, *hi);
                simd::map_to(
                    xs,
                    ps,
                    #[inline(always)]
                    |x| uniform_pdf(lo, hi, x),
                )
            }
            Kind::Linear => simd::map_to(
                xs,
                ps,
                #[inline(always)]
                |x| linear_pdf(a, b, x),
            ),
            Kind::Gauss(g) => simd::map_to(
                xs,
                ps,
                #[inline(always)]
                |x| g.pdf_on(a, b, x),
            ),
            Kind::Piecewise(pw) => xs.iter().zip(ps).for_each(|(x, p)| *p = pw.pdf(*x)),
            Kind::Mix(m) => {
                // Component by component, on each one's own block loop.
                ps.fill(0.0);
                let mut part = vec![0.0; xs.len()];
                for (c, p) in &m.parts {
                    p.pdf_block(xs, &mut part);
                    for (acc, v) in ps.iter_mut().zip(&part) {
                        *acc += c * v;
                    }
                }
            }
        }
    }

    /// The point with CDF value `u` ∈ [0, 1): an exact sample when `u` is uniform. (A
    /// mixture chooses its component by `u` and maps what is left of `u` through that
    /// component's inverse CDF: an exact sample, monotone within each component.)
    #[inline]
    pub fn inverse_cdf(&self, u: f64) -> f64 {
        let (a, b) = (self.domain.a(), self.domain.b());
        let (lo, hi) = self.support();
        match &self.kind {
            Kind::Uniform { lo, hi } => uniform_x(*lo, *hi, u),
            Kind::Linear => linear_x(a, b, u),
            Kind::Gauss(g) => g.inverse_cdf(u).clamp(lo, hi),
            Kind::Piecewise(pw) => pw.inverse_cdf(u).clamp(lo, hi),
            Kind::Mix(m) => {
                let (p, v) = m.component(u);
                p.inverse_cdf(v).clamp(lo, hi)
            }
        }
    }

    /// `xs[i] = inverse_cdf(us[i])` for a block (the same values); the uniform and linear
    /// proposals on the widest vector units.
    pub fn inverse_cdf_block(&self, us: &[f64], xs: &mut [f64]) {
        let (a, b) = (self.domain.a(), self.domain.b());
        match &self.kind {
            Kind::Uniform { lo, hi } => {
                let (lo, hi) = (*lo, *hi);
                simd::map_to(
                    us,
                    xs,
                    #[inline(always)]
                    |u| uniform_x(lo, hi, u),
                )
            }
            Kind::Linear => simd::map_to(
                us,
                xs,
                #[inline(always)]
                |u| linear_x(a, b, u),
            ),
            _ => us
                .iter()
                .zip(xs)
                .for_each(|(u, x)| *x = self.inverse_cdf(*u)),
        }
    }
}

#[inline(always)]
fn uniform_pdf(lo: f64, hi: f64, x: f64) -> f64 {
    if x >= lo && x <= hi {
        1.0 / (hi - lo)
    } else {
        0.0
    }
}

#[inline(always)]
fn linear_pdf(a: f64, b: f64, x: f64) -> f64 {
    if x >= a && x <= b {
        let w = b - a;
        2.0 * ((x - a) / w) / w
    } else {
        0.0
    }
}

#[inline(always)]
fn uniform_x(lo: f64, hi: f64, u: f64) -> f64 {
    // max/min, not clamp: clamp asserts lo ≤ hi on every call, which keeps the loop scalar.
    (lo + (hi - lo) * u).max(lo).min(hi)
}

#[inline(always)]
fn linear_x(a: f64, b: f64, u: f64) -> f64 {
    (a + (b - a) * u.sqrt()).max(a).min(b)
}

impl Distribution<f64> for Proposal {
    fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        self.inverse_cdf(rng.random::<f64>())
    }
}

impl Gauss {
    /// Normal(mu, sigma) on `domain`, with finite mu and sigma > 0 ([`ProposalSpec::check`]).
    fn new(mu: f64, sigma: f64, domain: Domain) -> std::result::Result<Gauss, String> {
        let alpha = (domain.a() - mu) / sigma;
        let beta = (domain.b() - mu) / sigma;
        let upper = alpha > 0.0;
        let (start, end) = if upper {
            (upper_tail(alpha), upper_tail(beta))
        } else {
            (upper_tail(-alpha), upper_tail(-beta))
        };
        let mass = (start - end).abs();
        if !(mass > 1e-300) {
            return Err(format!(
                "the normal ({}, {}) has no representable mass on [{}, {}]",
                Num(mu),
                Num(sigma),
                Num(domain.a()),
                Num(domain.b())
            ));
        }
        Ok(Gauss {
            mu,
            sigma,
            alpha,
            beta,
            upper,
            mass,
            start,
        })
    }

    /// The truncated density at x (0 outside [a, b]), with the exp kernel of
    /// [`math`] so that a block of points vectorises.
    #[inline(always)]
    fn pdf_on(&self, a: f64, b: f64, x: f64) -> f64 {
        let z = (x - self.mu) / self.sigma;
        let p = math::exp(-0.5 * z * z)
            / (self.sigma * (2.0 * std::f64::consts::PI).sqrt() * self.mass);
        if x >= a && x <= b { p } else { 0.0 }
    }

    fn inverse_cdf(&self, u: f64) -> f64 {
        let z = if self.upper {
            // Q decreases from Q(α) to Q(β).
            upper_tail_inv(self.start - u * self.mass)
        } else {
            // Φ(z) = Q(−z) increases from Φ(α) to Φ(β).
            -upper_tail_inv(self.start + u * self.mass)
        };
        (self.mu + self.sigma * z.clamp(self.alpha, self.beta)).clamp(
            self.mu + self.sigma * self.alpha,
            self.mu + self.sigma * self.beta,
        )
    }
}

/// The mixture of `parts` on `domain` (checked by [`ProposalSpec::check`]): components of
/// weight 0 are left out, the others' weights normalised.
fn mixture(parts: &[(f64, ProposalSpec)], domain: Domain) -> std::result::Result<Mixture, String> {
    let mut out = Vec::with_capacity(parts.len());
    for (c, spec) in parts {
        let p = Proposal::new(spec, domain).map_err(|e| e.to_string())?;
        if *c > 0.0 {
            out.push((*c, p));
        }
    }
    let total: f64 = out.iter().map(|(c, _)| c).sum();
    let mut starts = Vec::with_capacity(out.len());
    let mut acc = 0.0;
    for (c, _) in &mut out {
        *c /= total;
        starts.push(acc);
        acc += *c;
    }
    Ok(Mixture { parts: out, starts })
}

/// The `expr:` proposal's table: the mean of f over each of [`TABLE_CELLS`] equal cells of
/// the domain (three-point Gauss–Legendre), f finite and ≥ 0 at every node.
fn tabulate(f: &Func, domain: Domain) -> Result<PiecewiseConstant1D> {
    f.check_on(&domain, "the proposal", true)?;
    let n = TABLE_CELLS;
    let cell = domain.width() / n as f64;
    let r = (0.6f64).sqrt() * 0.5;
    let nodes = [
        (0.5 - r, 5.0 / 18.0),
        (0.5, 8.0 / 18.0),
        (0.5 + r, 5.0 / 18.0),
    ];
    let xs: Vec<f64> = (0..n)
        .flat_map(|k| nodes.map(|(t, _)| domain.a() + cell * (k as f64 + t)))
        .collect();
    let mut fx = vec![0.0; xs.len()];
    f.eval_block(&xs, &mut fx, &mut Default::default());
    for (&x, &v) in xs.iter().zip(&fx) {
        if !v.is_finite() {
            return Err(CoreError::NonFinite {
                what: format!("the proposal {}", shorten(f.text())),
                x,
                value: v,
            });
        }
        if v < 0.0 {
            return Err(CoreError::Negative {
                what: format!("the proposal {}", shorten(f.text())),
                x,
                value: v,
            });
        }
    }
    let values: Vec<f64> = fx
        .chunks(3)
        .map(|c| c.iter().zip(nodes).map(|(v, (_, w))| w * v).sum())
        .collect();
    PiecewiseConstant1D::equal_cells(domain.a(), domain.b(), &values).map_err(|_| {
        CoreError::Proposal {
            spec: f.text().to_string(),
            reason: "the expression has no positive, finite mass on the domain".into(),
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn integrate(p: &Proposal, n: usize) -> f64 {
        let d = p.domain();
        let h = d.width() / n as f64;
        (0..n)
            .map(|i| p.pdf(d.a() + h * (i as f64 + 0.5)) * h)
            .sum()
    }

    fn dom(a: f64, b: f64) -> Domain {
        Domain::new(a, b).unwrap()
    }

    #[test]
    fn pdfs_integrate_to_one() {
        for (spec, d) in [
            ("uniform", dom(0.0, 2.0)),
            ("uniform:0.5,1", dom(0.0, 2.0)),
            ("linear", dom(0.0, 2.0)),
            ("gauss:0.3,0.2", dom(0.0, 1.0)),
            ("gauss:5,0.5", dom(0.0, 1.0)),
            ("expr:x^2+0.1", dom(-1.0, 1.0)),
            ("mix:0.5*uniform,0.5*gauss:0.3,0.1", dom(0.0, 1.0)),
            (
                "mix:1*uniform:0,0.2, 3*uniform:0.6,1, 1*linear",
                dom(0.0, 1.0),
            ),
        ] {
            let p = Proposal::parse(spec, d).unwrap();
            let m = integrate(&p, 200_000);
            assert!((m - 1.0).abs() < 1e-4, "{spec}: {m}");
        }
    }

    #[test]
    fn inverse_cdf_matches_pdf() {
        // CDF(inverse_cdf(u)) = u, with the CDF integrated from the pdf.
        for (spec, d) in [
            ("linear", dom(0.0, 2.0)),
            ("gauss:0.3,0.2", dom(0.0, 1.0)),
            ("gauss:5,0.5", dom(0.0, 1.0)),
            ("gauss:-4,0.5", dom(0.0, 1.0)),
            ("expr:x^2+0.1", dom(-1.0, 1.0)),
            ("uniform:0.5,1", dom(0.0, 2.0)),
        ] {
            let p = Proposal::parse(spec, d).unwrap();
            for &u in &[0.01, 0.2, 0.5, 0.77, 0.99] {
                let x = p.inverse_cdf(u);
                let n = 100_000;
                let (lo, _) = p.support();
                let h = (x - lo) / n as f64;
                let c: f64 = (0..n).map(|i| p.pdf(lo + h * (i as f64 + 0.5)) * h).sum();
                assert!((c - u).abs() < 2e-4, "{spec} u={u}: cdf {c}");
            }
        }
    }

    #[test]
    fn piecewise_constant_is_exact() {
        let edges = [0.0, 0.5, 0.75, 2.0, 2.25];
        let masses = [1.0, 0.0, 3.0, 0.5];
        let p = Proposal::piecewise_constant(&edges, &masses, "lights").unwrap();
        assert_eq!(p.spec(), "lights");
        assert_eq!((p.domain().a(), p.domain().b()), (0.0, 2.25));
        assert!((p.pdf(0.25) - 1.0 / 4.5 / 0.5).abs() < 1e-15);
        assert_eq!(p.pdf(0.6), 0.0);
        assert!((p.pdf(1.0) - 3.0 / 4.5 / 1.25).abs() < 1e-15);
        assert!((p.pdf(2.25) - 0.5 / 4.5 / 0.25).abs() < 1e-15);
        assert_eq!(p.pdf(2.3), 0.0);
        assert!((integrate(&p, 90_000) - 1.0).abs() < 1e-4);
        // The inverse CDF is exact: the CDF of F⁻¹(u) is u, and it never lands in the
        // empty cell.
        let cdf = |x: f64| {
            let mut c = 0.0;
            for (k, w) in edges.windows(2).enumerate() {
                c += masses[k] / 4.5 * ((x.min(w[1]) - w[0]) / (w[1] - w[0])).clamp(0.0, 1.0);
            }
            c
        };
        for i in 0..1000 {
            let u = i as f64 / 1000.0;
            let x = p.inverse_cdf(u);
            assert!(
                (cdf(x) - u).abs() < 1e-14,
                "u = {u}: x = {x}, cdf {}",
                cdf(x)
            );
            assert!(!(x > 0.5 && x < 0.75), "{x}");
        }
        assert!(p.breakpoints().contains(&0.75));
        for (e, m) in [
            (&[0.0, 1.0][..], &[0.0][..]),
            (&[0.0, 1.0, 1.0], &[1.0, 1.0]),
            (&[0.0, 1.0], &[-1.0]),
            (&[0.0, 1.0], &[f64::NAN]),
            (&[0.0, 1.0, 2.0], &[1.0]),
            (&[0.0, f64::INFINITY], &[1.0]),
            (&[f64::NEG_INFINITY, 0.0], &[1.0]),
        ] {
            assert!(
                Proposal::piecewise_constant(e, m, "bad").is_err(),
                "{e:?} {m:?}"
            );
        }
    }

    #[test]
    fn linear_is_the_classic_one() {
        let p = Proposal::parse("linear", dom(0.0, 2.0)).unwrap();
        assert_eq!(p.pdf(1.0), 0.5);
        assert_eq!(p.pdf(0.0), 0.0);
        assert_eq!(p.inverse_cdf(0.25), 1.0);
    }

    #[test]
    fn bad_specs() {
        let d = dom(0.0, 1.0);
        for s in [
            "nope",
            "uniform:1",
            "uniform:0.5,0.2",
            "uniform:-1,0.5",
            "gauss:0,-1",
            "gauss:0",
            "gauss:100,0.01",
            "expr:x-0.5",
            "expr:0",
            "expr:sin(",
            "linear:3",
            "mix",
            "mix:",
            "mix:uniform",
            "mix:0.5*uniform,gauss:0.3,0.1",
            "mix:-1*uniform,2*linear",
            "mix:0*uniform",
            "mix:nan*uniform",
            "mix:1e400*uniform",
            "mix:1*mix:1*uniform",
            "mix:1*nope",
            "mix:1*gauss:0.3",
            "mix:1*uniform:0.5,2",
        ] {
            assert!(Proposal::parse(s, d).is_err(), "{s}");
        }
        let many = vec!["1*uniform"; 17].join(",");
        let e = Proposal::parse(&format!("mix:{many}"), d).unwrap_err();
        assert!(e.to_string().contains("mixture components"), "{e}");
        assert!(Proposal::parse(&format!("mix:{}", vec!["1*uniform"; 16].join(",")), d).is_ok());
    }

    /// A mixture draws component i with probability cᵢ and then from that component: over
    /// 200 000 draws of 0.25·U(0, 0.2) + 0.75·U(0.6, 1), the share below 0.2 is 0.25 within
    /// 6 σ, nothing falls in the gap, and the pdf is the weighted sum (balance heuristic).
    /// Choosing the components with equal probability misses by 258 σ.
    #[test]
    fn mixture_samples_its_components_by_weight() {
        let p = Proposal::parse("mix:1*uniform:0,0.2,3*uniform:0.6,1", dom(0.0, 1.0)).unwrap();
        assert!((p.pdf(0.1) - 0.25 / 0.2).abs() < 1e-12);
        assert!((p.pdf(0.8) - 0.75 / 0.4).abs() < 1e-12);
        assert_eq!(p.pdf(0.4), 0.0);
        assert_eq!(p.support(), (0.0, 1.0));
        assert!(p.breakpoints().contains(&0.2) && p.breakpoints().contains(&0.6));
        let n = 200_000;
        let us: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) / n as f64).collect();
        let mut xs = vec![0.0; n];
        p.inverse_cdf_block(&us, &mut xs);
        let below = xs.iter().filter(|x| **x <= 0.2).count() as f64;
        assert!(xs.iter().all(|x| *x <= 0.2 || *x >= 0.6));
        let sd = (n as f64 * 0.25 * 0.75).sqrt();
        assert!((below - 0.25 * n as f64).abs() < 6.0 * sd, "{below}");
        let mut ps = vec![0.0; n];
        p.pdf_block(&xs, &mut ps);
        for (x, q) in xs.iter().zip(&ps) {
            assert_eq!(*q, p.pdf(*x));
        }
    }
}
