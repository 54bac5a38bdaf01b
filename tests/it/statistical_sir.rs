//! Statistical tests of SIR output against the exact finite-M density.
//!
//! # What "1 % wrong" means, and what the tests detect
//!
//! A sampler is *1 % wrong* when its output density is q = p_M·(1 + 0.01) on the lower half
//! of p_M's mass and p_M·(1 − 0.01) on the upper half (a relative error of 1 % everywhere,
//! of the lowest frequency). Its CDF is off by δ = 0.005 at the median. The main test of
//! each case is a Kolmogorov–Smirnov test against the exact CDF (the exact density's bin
//! integrals on `KS_BINS` = 240 bins, summed; the null-sample cell, when its probability is
//! positive, after the last bin): D = max_k |F_N(e_k) − F(e_k)| over the bin edges e_k.
//!
//! * **False failures.** Under a correct sampler, P(√N·D > c) ≤ 2 exp(−2c²) for every N
//!   (the Dvoretzky–Kiefer–Wolfowitz inequality with Massart's 1990 constant; D over bin
//!   edges is at most the continuous statistic, and a CDF with jumps only makes it smaller).
//!   At α = `ALPHA` = 10⁻⁸ this gives c = √(ln(2/α)/2) = 3.091.
//! * **Power.** If sup|F_q − F_p| = δ at an edge t, then F_N(t) is a binomial proportion
//!   with s.d. ≤ 0.5/√N, so P(reject) ≥ Φ(2(δ√N − c)). At N = `N_KS` = 1.6·10⁶ the test
//!   detects with probability ≥ 0.99 every output distribution whose CDF is off by
//!   δ₉₉ = (c + 1.163)/√N = 3.36·10⁻³ somewhere: the ±ε step above for ε ≥ 0.67 %. The 1 %
//!   step (δ = 0.005) is detected with probability ≥ Φ(6.5) = 1 − 5·10⁻¹¹.
//! * **Shown.** Each KS check is repeated, in the same test, on a deliberately 1 %-wrong
//!   sampler: the core's own outputs, each output in the upper half of the cells dropped with
//!   probability 1 − (1 − ε′)/(1 + ε) (binomial thinning of the cell counts, fixed seed), whose
//!   output density is exactly the 1 % wrong q above (ε = 0.01, ε′ = ε·P(A)/(1 − P(A)) with
//!   A the cells below the edge nearest the median). That arm must reject; the power bound
//!   Φ(2(δ√N′ − c)) ≥ 1 − 10⁻⁹ is asserted with it, so the arm itself fails falsely with
//!   probability < 10⁻⁹. `a_target_two_percent_high_on_half_the_outputs_is_rejected` adds
//!   a realistic 1 % bug: the core run on a target 2 % too high on one half of the outputs
//!   (weights × 1.02 there, output density ≈ ±1 %), with its exact law from ExactDensity.
//!   Measured values are printed (`--no-capture`) and quoted in each test's doc comment.
//!   The same reach also separates p_7 from p_8 (CDF distance 5.9·10⁻³), which the χ² at
//!   N = 2·10⁵ could not.
//!
//! The χ² test on the bins merged to 40–48 cells is kept beside the KS (it sees errors that
//! oscillate faster than the CDF shows); for the 1 % step at N = 1.6·10⁶ its noncentrality is
//! λ = N·ε² = 160 against a critical value of 110 (39 dof) or 123 (47 dof): with the normal
//! approximation of the noncentral χ² it detects the step with probability ≥ 0.99 from
//! ε ≈ 0.93 % on, but this is not asserted (the KS is the stated test). Tests at
//! N = `N_GOF` = 2·10⁵ (the merge, batch against streaming, large M, the wrong selectors)
//! keep their χ²; their power is stated in their doc comments.
//!
//! # False-failure budget (seeds drawn at random; the fixed seeds make each run the same)
//!
//! Every check rejects a correct sampler with probability ≤ α = 10⁻⁸ (χ² quantile
//! χ²_dof(1 − 10⁻⁸), KS as above, |z| > `Z_CRIT` = 5.73 for binomial z-tests), except the
//! block test at M = 10⁶ (|z| < 5.73 on N = 200 outputs: the exact binomial tail is
//! ≤ 1.7·10⁻⁸ for its spike probability in [0.6, 0.66]) and the
//! 10⁹-candidate test (|z| < 6, 2·10⁻⁹ each); each must-reject KS arm is asserted to have
//! power ≥ 1 − 10⁻⁹. `false_failure_budget_is_below_1e_6` counts the checks (83 at 10⁻⁸,
//! 35 arms) and asserts the union bound, ≈ 9·10⁻⁷, below 10⁻⁶. (Before the KS tests the
//! file made 39 checks at 10⁻⁷, ≈ 4·10⁻⁶.)
//!
//! Chi-square cells are the bins of the histogram `sample()` returns (merged), plus one cell
//! for null samples when their probability is positive (above 10⁻⁹; below that it is
//! quadrature round-off and null samples must not occur at all); bin probabilities are the
//! exact density's bin averages times the bin width. Cells with expected count below 5 are
//! merged with their neighbours; cells of probability zero are dropped (and any sample in one
//! is a rejection).

use rand::RngExt;
use ris_lab::core::density::{ExactDensity, Histogram, NormalizedTarget, total_variation};
use ris_lab::core::parallel::{Control, run_chunks};
use ris_lab::core::sample::{SampleConfig, SampleResult, sample};
use ris_lab::core::sir::Method;
use ris_lab::core::{Func, Presets, Problem, ProblemSpec};
use statrs::distribution::{ChiSquared, ContinuousCDF, Normal};

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

/// Per-check significance level: a correct sampler is rejected with probability α.
const ALPHA: f64 = 1e-8;

/// |z| above which a binomial proportion is rejected (two-sided p = 1.0·10⁻⁸).
const Z_CRIT: f64 = 5.73;

/// Minimum expected count per chi-square cell (smaller cells are merged).
const MIN_EXPECTED: f64 = 5.0;

/// Null-sample probabilities below this are quadrature round-off, taken as zero.
const NULL_ROUNDOFF: f64 = 1e-9;

/// Outputs per χ² run of the tests that are not KS tests.
const N_GOF: u64 = 200_000;

/// Outputs per KS run: δ√N − c ≥ 3.2 for the 1 % step (δ = 0.005), see the module notes.
const N_KS: u64 = 1_600_000;

/// Bins of the KS runs: 5 × 48, 6 × 40 and 12 × 20, so the χ² bins are whole groups of them.
const KS_BINS: usize = 240;

/// The relative density error of the deliberately wrong samplers.
const ONE_PERCENT: f64 = 0.01;

/// Power every must-reject KS arm is asserted to have: it fails by chance with probability
/// ≤ 10⁻⁹.
const ARM_POWER: f64 = 1.0 - 1e-9;

/// KS critical value of √N·D at α (DKW–Massart: P(√N·D > c) ≤ 2 exp(−2c²)).
fn ks_c() -> f64 {
    ((2.0 / ALPHA).ln() / 2.0).sqrt()
}

/// Lower bound on the KS test's power against a distribution whose CDF is off by `delta`
/// at a bin edge, with `n` outputs: Φ(2(δ√N − c)) (the binomial proportion at that edge has
/// s.d. ≤ 0.5/√N).
fn ks_power(delta: f64, n: u64) -> f64 {
    let z = 2.0 * (delta * (n as f64).sqrt() - ks_c());
    Normal::new(0.0, 1.0).unwrap().cdf(z)
}

/// The CDF error the KS test detects with probability ≥ 0.99 at `n` outputs.
fn ks_delta_99(n: u64) -> f64 {
    (ks_c() + 2.326_347_874 / 2.0) / (n as f64).sqrt()
}

/// A Kolmogorov–Smirnov test of binned counts against cell probabilities.
#[derive(Debug, Clone, Copy)]
struct Ks {
    /// max_k |F_N(e_k) − F(e_k)| over the cell boundaries.
    d: f64,
    n: u64,
    /// A count in a cell of probability zero (an outright rejection).
    impossible: bool,
}

impl Ks {
    fn new(observed: &[u64], probs: &[f64]) -> Ks {
        assert_eq!(observed.len(), probs.len());
        let total: f64 = probs.iter().sum();
        assert!(
            (total - 1.0).abs() < 1e-6,
            "cell probabilities sum to {total}, not 1"
        );
        let n: u64 = observed.iter().sum();
        let (mut f_n, mut f, mut d) = (0u64, 0.0, 0.0f64);
        let mut impossible = false;
        for (&o, &p) in observed.iter().zip(probs) {
            impossible |= p <= 0.0 && o > 0;
            f_n += o;
            f += p;
            d = d.max((f_n as f64 / n as f64 - f).abs());
        }
        Ks { d, n, impossible }
    }

    fn scaled(&self) -> f64 {
        self.d * (self.n as f64).sqrt()
    }

    fn rejects(&self) -> bool {
        self.impossible || !(self.scaled() <= ks_c())
    }
}

impl std::fmt::Display for Ks {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "KS √N·D = {:.3} (D = {:.2e}, N = {}; critical {:.3} at α = {ALPHA:e})",
            self.scaled(),
            self.d,
            self.n,
            ks_c()
        )
    }
}

/// A deliberately 1 % wrong sampler made from a correct one's cell counts: A = the cells
/// below the boundary nearest the median of `probs`; each output outside A is dropped with
/// probability 1 − (1 − ε′)/(1 + ε) (ε = 1 %, ε′ = ε·P(A)/(1 − P(A))), so the survivors have
/// exactly the density p·(1 + ε) on A and p·(1 − ε′) elsewhere. Returns the thinned counts
/// and the wrong distribution's CDF error at that boundary, δ = ε·P(A).
fn one_percent_wrong(counts: &[u64], probs: &[f64], seed: u64) -> (Vec<u64>, f64) {
    use rand::SeedableRng;
    use rand_distr::{Binomial, Distribution};
    let mut cum = 0.0;
    let (mut split, mut p_a, mut best) = (0, 0.0, f64::INFINITY);
    for (k, p) in probs.iter().enumerate() {
        cum += p;
        if (cum - 0.5).abs() < best {
            (split, p_a, best) = (k + 1, cum, (cum - 0.5).abs());
        }
    }
    let eps_out = ONE_PERCENT * p_a / (1.0 - p_a);
    let keep = (1.0 - eps_out) / (1.0 + ONE_PERCENT);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let thinned = counts
        .iter()
        .enumerate()
        .map(|(k, &c)| {
            if k < split || c == 0 {
                c
            } else {
                Binomial::new(c, keep).unwrap().sample(&mut rng)
            }
        })
        .collect();
    (thinned, ONE_PERCENT * p_a)
}

/// The KS test of `counts` against `probs`, and of the 1 %-wrong sampler made from them;
/// asserts that the first passes, that the arm's power bound is ≥ `ARM_POWER` and that the
/// arm is rejected.
fn ks_with_wrong_arm(what: &str, counts: &[u64], probs: &[f64], seed: u64) -> Ks {
    let t = Ks::new(counts, probs);
    let (thinned, delta) = one_percent_wrong(counts, probs, seed ^ 0x5eed);
    let wrong = Ks::new(&thinned, probs);
    let power = ks_power(delta, wrong.n);
    eprintln!(
        "{what}: {t}; 1 % wrong (δ = {delta:.4}, power ≥ 1 − {:.1e}): {wrong}",
        1.0 - power
    );
    assert!(!t.rejects(), "{what}: output does not fit: {t}");
    assert!(power >= ARM_POWER, "{what}: the 1 % arm has power {power}");
    assert!(
        wrong.rejects(),
        "{what}: the 1 % wrong sampler was not caught: {wrong}"
    );
    t
}

/// Sums each group of `k` consecutive cells (a trailing null cell, beyond `bins · k`, is kept).
fn coarsen(cells: &[u64], bins: usize, k: usize) -> Vec<u64> {
    let mut out: Vec<u64> = cells[..bins * k]
        .chunks(k)
        .map(|c| c.iter().sum())
        .collect();
    out.extend_from_slice(&cells[bins * k..]);
    out
}

/// As [`coarsen`], for cell probabilities.
fn coarsen_probs(probs: &[f64], bins: usize, k: usize) -> Vec<f64> {
    let mut out: Vec<f64> = probs[..bins * k]
        .chunks(k)
        .map(|c| c.iter().sum())
        .collect();
    out.extend_from_slice(&probs[bins * k..]);
    out
}

/// The outcome of a chi-square test.
#[derive(Debug, Clone, Copy)]
struct ChiSquare {
    stat: f64,
    dof: usize,
    /// P(χ²_dof ≥ stat).
    p_value: f64,
    /// χ²_dof quantile at 1 − α: the test rejects when `stat > critical`.
    critical: f64,
}

impl ChiSquare {
    fn new(stat: f64, dof: usize) -> ChiSquare {
        assert!(dof >= 1, "a chi-square test needs at least two cells");
        let dist = ChiSquared::new(dof as f64).unwrap();
        ChiSquare {
            stat,
            dof,
            p_value: if stat.is_finite() { dist.sf(stat) } else { 0.0 },
            critical: dist.inverse_cdf(1.0 - ALPHA),
        }
    }

    /// Whether the null hypothesis is rejected at level α.
    fn rejects(&self) -> bool {
        self.stat > self.critical
    }
}

impl std::fmt::Display for ChiSquare {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "χ² = {:.2} on {} dof (critical {:.2} at α = {ALPHA:e}), p = {:.3e}",
            self.stat, self.dof, self.critical, self.p_value
        )
    }
}

/// Groups consecutive cells so that every group has `weight` ≥ `min` (a short last group is
/// merged into the one before). Returns index ranges covering all cells.
fn merge_groups(weight: &[f64], min: f64) -> Vec<std::ops::Range<usize>> {
    let mut groups: Vec<std::ops::Range<usize>> = Vec::new();
    let (mut start, mut acc) = (0, 0.0);
    for (i, &w) in weight.iter().enumerate() {
        acc += w;
        if acc >= min {
            groups.push(start..i + 1);
            start = i + 1;
            acc = 0.0;
        }
    }
    if start < weight.len() {
        match groups.last_mut() {
            Some(last) => last.end = weight.len(),
            None => groups.push(start..weight.len()),
        }
    }
    groups
}

/// Pearson goodness of fit of `observed` counts (n = their sum) to cell probabilities
/// `probs` (which must sum to 1).
fn chi_square_gof(observed: &[u64], probs: &[f64]) -> ChiSquare {
    assert_eq!(observed.len(), probs.len());
    let total: f64 = probs.iter().sum();
    assert!(
        (total - 1.0).abs() < 1e-6,
        "cell probabilities sum to {total}, not 1"
    );
    let n: u64 = observed.iter().sum();
    let nf = n as f64;
    // Cells of probability zero: any count there is an outright rejection.
    let mut obs = Vec::new();
    let mut exp = Vec::new();
    for (&o, &p) in observed.iter().zip(probs) {
        assert!(p >= 0.0, "negative cell probability {p}");
        if p > 0.0 {
            obs.push(o as f64);
            exp.push(nf * p);
        } else if o > 0 {
            return ChiSquare::new(f64::INFINITY, (probs.len() - 1).max(1));
        }
    }
    let groups = merge_groups(&exp, MIN_EXPECTED);
    let stat = groups
        .iter()
        .map(|g| {
            let o: f64 = obs[g.clone()].iter().sum();
            let e: f64 = exp[g.clone()].iter().sum();
            (o - e) * (o - e) / e
        })
        .sum();
    ChiSquare::new(stat, groups.len() - 1)
}

/// Two-sample chi-square test of homogeneity: are the counts `a` and `b` (over the same
/// cells) drawn from one distribution?
fn chi_square_homogeneity(a: &[u64], b: &[u64]) -> ChiSquare {
    assert_eq!(a.len(), b.len());
    let (na, nb) = (a.iter().sum::<u64>() as f64, b.iter().sum::<u64>() as f64);
    let (fa, fb) = (na / (na + nb), nb / (na + nb));
    let pooled: Vec<f64> = a.iter().zip(b).map(|(x, y)| (x + y) as f64).collect();
    // Merge so that the smaller expected count of the two rows is ≥ MIN_EXPECTED.
    let weight: Vec<f64> = pooled.iter().map(|c| c * fa.min(fb)).collect();
    let groups: Vec<_> = merge_groups(&weight, MIN_EXPECTED)
        .into_iter()
        .filter(|g| pooled[g.clone()].iter().sum::<f64>() > 0.0)
        .collect();
    let stat = groups
        .iter()
        .map(|g| {
            let oa: f64 = a[g.clone()].iter().map(|&c| c as f64).sum();
            let ob: f64 = b[g.clone()].iter().map(|&c| c as f64).sum();
            let (ea, eb) = ((oa + ob) * fa, (oa + ob) * fb);
            (oa - ea).powi(2) / ea + (ob - eb).powi(2) / eb
        })
        .sum();
    ChiSquare::new(stat, groups.len() - 1)
}

/// Binomial z statistic of `k` successes in `n` trials against probability `p`.
fn binomial_z(k: u64, n: u64, p: f64) -> f64 {
    let nf = n as f64;
    (k as f64 - nf * p) / (nf * p * (1.0 - p)).sqrt()
}

/// Histogram counts, with the null-sample count as one more cell when `with_null`.
fn cells(hist: &Histogram, nulls: u64, with_null: bool) -> Vec<u64> {
    let mut c = hist.counts().to_vec();
    if with_null {
        c.push(nulls);
    } else {
        assert_eq!(nulls, 0, "null samples where their probability is zero");
    }
    c
}

/// Cells of a `sample()` result, checked for consistency with its config.
fn result_cells(r: &SampleResult, with_null: bool) -> Vec<u64> {
    assert_eq!(r.n_done, r.config.n);
    assert_eq!(
        r.hist.total() + r.null_samples,
        r.n_done,
        "outputs outside the domain"
    );
    cells(&r.hist, r.null_samples, with_null)
}

/// Cell probabilities of the exact M-candidate output density on `bins` equal bins of the
/// domain, plus the null-sample cell when its probability exceeds [`NULL_ROUNDOFF`].
fn exact_cells(problem: &Problem, m: u64, bins: usize) -> Vec<f64> {
    let exact = ExactDensity::new(&problem.target, &problem.proposal, m).unwrap();
    let (a, b) = (problem.domain.a(), problem.domain.b());
    let width = (b - a) / bins as f64;
    let mut probs: Vec<f64> = exact
        .bin_averages(a, b, bins)
        .iter()
        .map(|v| v * width)
        .collect();
    // `null_probability()` is 1 − Σ(quadrature mass where w > 0), so a target positive
    // everywhere still reports round-off (~4·10⁻¹⁴ for fig1 at M = 1): such values are
    // treated as zero (at N ≤ 10⁶ they would expect < 10⁻³ null samples).
    let null = exact.null_probability();
    if null > NULL_ROUNDOFF {
        probs.push(null);
    }
    probs
}

fn run(problem: &Problem, m: u64, n: u64, seed: u64, method: Method, bins: usize) -> SampleResult {
    let config = SampleConfig {
        m,
        n,
        seed,
        method,
        bins,
    };
    sample(problem, &config, &Control::new(), |_| {}).unwrap()
}

/// Samples N = `N_KS` outputs with the core on `KS_BINS` bins and tests them against the
/// exact finite-M density: the KS test with its 1 %-wrong arm ([`ks_with_wrong_arm`]), and
/// the χ² on the bins merged into `bins` (2 checks at α, 1 arm).
fn gof_exact(problem: &Problem, m: u64, seed: u64, method: Method, bins: usize) -> (Ks, ChiSquare) {
    let probs = exact_cells(problem, m, KS_BINS);
    let r = run(problem, m, N_KS, seed, method, KS_BINS);
    let obs = result_cells(&r, probs.len() > KS_BINS);
    let what = format!("{method:?} M={m}");
    let ks = ks_with_wrong_arm(&what, &obs, &probs, seed);
    let k = KS_BINS / bins;
    let chi2 = chi_square_gof(&coarsen(&obs, bins, k), &coarsen_probs(&probs, bins, k));
    eprintln!("{what}: {chi2}");
    (ks, chi2)
}

/// The paper's Figure 1: g = cos θ + sin⁴ 6θ on [0, π/2], uniform proposal.
fn fig1() -> Problem {
    Presets::builtin()
        .unwrap()
        .get("egsr2005-fig1")
        .unwrap()
        .spec
        .build()
        .unwrap()
}

/// g = exp(−(x−1)²) + 0.2 on [−1, 3] with a truncated Gaussian proposal N(0.5, 0.8²): the
/// weights g/p vary by a factor of ~20, so dividing by p matters.
fn gauss() -> Problem {
    spec("exp(-(x-1)^2) + 0.2", "gauss:0.5,0.8", "-1", "3")
}

/// g = max(x − 0.5, 0) on [0, 1], uniform proposal: P(w = 0) = 1/2, P(null) = 2^−M.
/// Two peaks from the shipped mixture of two Gaussians and a uniform (`mix:`).
fn mixture() -> Problem {
    Presets::builtin()
        .unwrap()
        .problem("two-peaks-mixture")
        .unwrap()
}

fn half_zero() -> Problem {
    spec("max(x-0.5, 0)", "uniform", "0", "1")
}

fn spec(target: &str, proposal: &str, a: &str, b: &str) -> Problem {
    ProblemSpec {
        target: target.into(),
        integrand: None,
        proposal: proposal.into(),
        domain: [a.into(), b.into()],
        exact: None,
    }
    .build()
    .unwrap()
}

const FIG1_BINS: usize = 48;
const GAUSS_BINS: usize = 40;

// ---------------------------------------------------------------------------------------------
// 1. Goodness of fit against the exact finite-M density
// ---------------------------------------------------------------------------------------------

/// Checks M ∈ {1, 2, 8, 32}: per M a KS test (N = 1.6·10⁶, 240 bins) and a χ² test on
/// `bins` merged bins, each rejecting a correct sampler with probability ≤ 10⁻⁸, and the KS
/// test's 1 %-wrong arm, which must reject (8 checks, 4 arms).
fn gof_all_m(problem: &Problem, method: Method, bins: usize, seed: u64) {
    for (i, m) in [1u64, 2, 8, 32].into_iter().enumerate() {
        let (_, chi2) = gof_exact(problem, m, seed + i as u64, method, bins);
        assert!(
            !chi2.rejects(),
            "{method:?}, M = {m}: output does not fit p_M: {chi2}"
        );
    }
}

/// egsr2005-fig1, batch, M ∈ {1, 2, 8, 32}: KS of N = 1.6·10⁶ outputs against the exact
/// CDF, which detects a CDF error of 3.36·10⁻³ (a ±0.67 % density step at the median) with
/// probability ≥ 0.99, and χ² on 48 bins; each rejects a correct sampler with probability
/// ≤ 10⁻⁸. Shown to reject the 1 %-wrong sampler (thinned core outputs, module notes) at every
/// M: √N·D = 6.73, 6.54, 6.76, 5.73 (M = 1, 2, 8, 32; the correct sampler 0.60, 0.72, 0.98, 0.91)
/// against the critical 3.091 (the correct sampler's values in the same line of output).
#[test]
fn gof_fig1_batch() {
    gof_all_m(&fig1(), Method::Batch, FIG1_BINS, 1000);
}

/// As `gof_fig1_batch`, with the streaming (reservoir) form. 1 %-wrong arm:
/// 6.93, 6.25, 5.87, 6.11 (M = 1, 2, 8, 32; the correct sampler 1.00, 0.43, 0.69, 1.06).
#[test]
fn gof_fig1_streaming() {
    gof_all_m(&fig1(), Method::Streaming, FIG1_BINS, 2000);
}

/// Gaussian proposal, batch: as `gof_fig1_batch` (χ² on 40 bins). 1 %-wrong arm:
/// 6.15, 6.71, 6.79, 6.08 (M = 1, 2, 8, 32; the correct sampler 0.66, 1.09, 0.90, 0.80).
#[test]
fn gof_gauss_batch() {
    gof_all_m(&gauss(), Method::Batch, GAUSS_BINS, 3000);
}

/// As `gof_gauss_batch`, with the streaming (reservoir) form. 1 %-wrong arm:
/// 5.91, 6.73, 6.20, 7.03 (M = 1, 2, 8, 32; the correct sampler 0.70, 1.24, 0.67, 0.94).
#[test]
fn gof_gauss_streaming() {
    gof_all_m(&gauss(), Method::Streaming, GAUSS_BINS, 4000);
}

/// A mixture proposal (balance-heuristic weights g / Σ cᵢpᵢ), batch: as `gof_fig1_batch`
/// (χ² on 40 bins). Weighting by one component's pdf instead fails
/// (`a_mixture_weighted_by_one_component_is_rejected`). 1 %-wrong arm: 6.57, 5.92, 6.11, 6.55 (M =
/// 1, 2, 8, 32; the correct sampler 0.78, 0.68, 0.64, 0.80).
#[test]
fn gof_mixture_batch() {
    gof_all_m(&mixture(), Method::Batch, GAUSS_BINS, 5000);
}

/// As `gof_mixture_batch`, with the streaming (reservoir) form. 1 %-wrong arm:
/// 5.93, 6.20, 5.89, 5.67 (M = 1, 2, 8, 32; the correct sampler 0.95, 0.80, 0.70, 0.90).
#[test]
fn gof_mixture_streaming() {
    gof_all_m(&mixture(), Method::Streaming, GAUSS_BINS, 6000);
}

/// The check above has power against the classic mixture mistake: candidates from the
/// mixture but weighted g / pᵢ by the component that drew them (not the balance heuristic's
/// g / Σ cᵢpᵢ). The outputs of that SIR at M = 8 are rejected against p_M.
#[test]
fn a_mixture_weighted_by_one_component_is_rejected() {
    use rand::{RngExt, SeedableRng};
    let problem = mixture();
    let domain = problem.domain;
    let parts = [
        (
            0.45,
            ris_lab::core::Proposal::parse("gauss:0.25,0.04", domain).unwrap(),
        ),
        (
            0.45,
            ris_lab::core::Proposal::parse("gauss:0.75,0.04", domain).unwrap(),
        ),
        (
            0.1,
            ris_lab::core::Proposal::parse("uniform", domain).unwrap(),
        ),
    ];
    let (m, n) = (8u64, N_GOF);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(77);
    let mut hist = Histogram::new(domain.a(), domain.b(), GAUSS_BINS);
    for _ in 0..n {
        let mut r = ris_lab::core::sampling::Reservoir::<f64>::new();
        for _ in 0..m {
            let u = rng.random::<f64>();
            let (i, _) = parts
                .iter()
                .enumerate()
                .scan(0.0, |acc, (i, (c, _))| {
                    *acc += c;
                    Some((i, *acc))
                })
                .find(|(_, acc)| u < *acc)
                .unwrap_or((2, 1.0));
            let x = parts[i].1.inverse_cdf(rng.random::<f64>());
            let w = problem.target.eval(x) / parts[i].1.pdf(x);
            r.add(x, w, rng.random::<f64>());
        }
        if let Some(y) = r.into_sample() {
            hist.add(y);
        }
    }
    let t = chi_square_gof(
        &cells(&hist, 0, false),
        &exact_cells(&problem, m, GAUSS_BINS),
    );
    eprintln!("component weights: {t}");
    assert!(t.rejects(), "the wrong weights were not caught: {t}");
}

/// SIR outputs at M = 2·`half` on `problem` as ReSTIR makes them: two reservoirs of `half`
/// candidates each, merged (`fair`: by [`Reservoir::merge`]; otherwise the wrong merge that
/// keeps either input's sample with probability ½, whatever their weight sums).
fn merged_outputs(problem: &Problem, half: u64, n: u64, seed: u64, fair: bool) -> Histogram {
    use rand::SeedableRng;
    use ris_lab::core::sampling::Reservoir;
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let (a, b) = (problem.domain.a(), problem.domain.b());
    let mut hist = Histogram::new(a, b, FIG1_BINS);
    let fill = |rng: &mut rand_pcg::Pcg64| {
        let mut r = Reservoir::<f64>::new();
        for _ in 0..half {
            let x = problem.proposal.inverse_cdf(rng.random::<f64>());
            let w = problem.target.eval(x) / problem.proposal.pdf(x);
            r.add(x, w, rng.random::<f64>());
        }
        r
    };
    for _ in 0..n {
        let (mut first, second) = (fill(&mut rng), fill(&mut rng));
        let u = rng.random::<f64>();
        let y = if fair {
            first.merge(second, u);
            first.into_sample()
        } else if u < 0.5 {
            first.into_sample()
        } else {
            second.into_sample()
        };
        if let Some(y) = y {
            hist.add(y);
        }
    }
    hist
}

/// Merging two reservoirs of 4 candidates is one reservoir over the 8 concatenated
/// candidates: N = 2·10⁵ merged outputs on egsr2005-fig1 fit the exact p_8 (χ², 48 bins,
/// rejects a correct merge with probability ≤ 10⁻⁸), while the merge that ignores the inputs'
/// weight sums is rejected. Power: the χ² detects the 1 % step of the module notes only from
/// ε ≈ 2.6 % on (λ = Nε² ≈ 136 needed on 47 dof, normal approximation of the noncentral χ²);
/// 1 % would need N ≈ 1.4·10⁶ merged outputs (≈ 7 s of this single-threaded loop).
#[test]
fn merged_reservoirs_are_one_reservoir_over_both_streams() {
    let problem = fig1();
    let exact = exact_cells(&problem, 8, FIG1_BINS);
    let fair = chi_square_gof(
        &cells(&merged_outputs(&problem, 4, N_GOF, 8100, true), 0, false),
        &exact,
    );
    eprintln!("merge: {fair}");
    assert!(!fair.rejects(), "merged outputs do not fit p_8: {fair}");
    let wrong = chi_square_gof(
        &cells(&merged_outputs(&problem, 4, N_GOF, 8200, false), 0, false),
        &exact,
    );
    eprintln!("merge by ½: {wrong}");
    assert!(
        wrong.rejects(),
        "the unweighted merge was not caught: {wrong}"
    );
}

// ---------------------------------------------------------------------------------------------
// 2. Batch and streaming agree in distribution
// ---------------------------------------------------------------------------------------------

/// Two-sample χ² homogeneity test of batch vs streaming histograms (N = 2·10⁵ each, different
/// seeds so the samples are independent) at M = 8, on both problems; each rejects equal
/// distributions with probability ≤ 10⁻⁸ (2 checks). Power: a ±ε step between the two
/// forms from ε ≈ 3.7 % (two samples of 2·10⁵ are one of 10⁵ against a known law); the
/// 1 %-level claim is each form's KS against the exact density (`gof_*`).
#[test]
fn batch_and_streaming_agree() {
    for (name, problem, bins) in [("fig1", fig1(), FIG1_BINS), ("gauss", gauss(), GAUSS_BINS)] {
        let a = run(&problem, 8, N_GOF, 5001, Method::Batch, bins);
        let b = run(&problem, 8, N_GOF, 5002, Method::Streaming, bins);
        let t = chi_square_homogeneity(&result_cells(&a, true), &result_cells(&b, true));
        eprintln!("{name}: batch vs streaming: {t}");
        assert!(
            !t.rejects(),
            "{name}: batch and streaming differ at M = 8: {t}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 3. M = 1 reproduces the proposal
// ---------------------------------------------------------------------------------------------

/// Bin probabilities of the proposal computed independently of the core: uniform bins
/// for fig1, differences of the normal CDF (renormalised to the truncation) for gauss.
fn proposal_cells(name: &str, problem: &Problem, bins: usize) -> Vec<f64> {
    let (a, b) = (problem.domain.a(), problem.domain.b());
    let edges: Vec<f64> = (0..=bins)
        .map(|k| a + (b - a) * k as f64 / bins as f64)
        .collect();
    match name {
        "fig1" => vec![1.0 / bins as f64; bins],
        "gauss" => {
            let nd = Normal::new(0.5, 0.8).unwrap();
            let mass = nd.cdf(b) - nd.cdf(a);
            edges
                .windows(2)
                .map(|e| (nd.cdf(e[1]) - nd.cdf(e[0])) / mass)
                .collect()
        }
        _ => unreachable!(),
    }
}

/// With one candidate the output is the proposal: N = 1.6·10⁶ outputs against p's own CDF
/// (uniform bins for fig1, the normal CDF renormalised to the truncation for gauss; not the
/// core's), both problems, both methods: KS (detects a CDF error of 3.36·10⁻³ with
/// probability ≥ 0.99) and χ² on 48 / 40 merged bins, each rejecting a correct sampler with
/// probability ≤ 10⁻⁸ (8 checks), and the KS's 1 %-wrong arm rejected at each (4 arms;
/// measured: √N·D = 6.02, 6.43, 6.05, 6.40 on the arm (fig1 batch, streaming, gauss batch,
/// streaming), 0.80, 1.04, 0.80, 1.02 on the core).
#[test]
fn m1_reproduces_proposal() {
    for (name, problem, bins) in [("fig1", fig1(), FIG1_BINS), ("gauss", gauss(), GAUSS_BINS)] {
        let probs = proposal_cells(name, &problem, KS_BINS);
        for (i, method) in [Method::Batch, Method::Streaming].into_iter().enumerate() {
            let seed = 6000 + i as u64;
            let r = run(&problem, 1, N_KS, seed, method, KS_BINS);
            let obs = result_cells(&r, false);
            ks_with_wrong_arm(&format!("{name} {method:?} M=1 vs p"), &obs, &probs, seed);
            let k = KS_BINS / bins;
            let t = chi_square_gof(&coarsen(&obs, bins, k), &coarsen_probs(&probs, bins, k));
            eprintln!("{name} {method:?} M=1 vs p: {t}");
            assert!(
                !t.rejects(),
                "{name}, {method:?}: M = 1 output is not p: {t}"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// 4. Large M approaches g/∫g
// ---------------------------------------------------------------------------------------------

/// At M = 1000 the exact density is within total variation 10⁻³ of g/∫g (both problems),
/// and N = 10⁵ fig1 outputs (batch) fit the bins of g/∫g (χ², rejecting at ≤ 10⁻⁸; power:
/// the ±ε step from ε ≈ 3.7 %, and see below for why no N here could do better against
/// g/∫g itself).
///
/// Why N = 10⁵ cannot tell p_1000 from g/∫g: the bin probabilities differ by at most
/// 2·TV ≲ 2·10⁻³ in total, so the expected counts move by ~TV·N while their noise is ~√N;
/// with TV·√N ≈ 0.3 the shift is a fraction of one standard error. Exactly: the χ²
/// noncentrality λ = N Σ (p_i − q_i)²/q_i is computed below and asserted to be < 1,
/// negligible next to the spread √(2·dof) ≈ 10 of the statistic.
#[test]
fn large_m_approaches_target() {
    const M: u64 = 1000;
    const N: u64 = 100_000;
    for (name, problem) in [("fig1", fig1()), ("gauss", gauss())] {
        let (a, b) = (problem.domain.a(), problem.domain.b());
        let exact = ExactDensity::new(&problem.target, &problem.proposal, M).unwrap();
        let norm = NormalizedTarget::new(&problem.target, problem.domain).unwrap();
        let fine = 1024;
        let tv = total_variation(
            &exact.bin_averages(a, b, fine),
            &norm.bin_averages(a, b, fine),
            (b - a) / fine as f64,
        );
        eprintln!("{name}: TV(p_{M}, g/∫g) = {tv:.3e}");
        assert!(tv < 1e-3, "{name}: TV(p_{M}, g/∫g) = {tv}");
    }

    let problem = fig1();
    let (a, b) = (problem.domain.a(), problem.domain.b());
    let width = (b - a) / FIG1_BINS as f64;
    let q: Vec<f64> = NormalizedTarget::new(&problem.target, problem.domain)
        .unwrap()
        .bin_averages(a, b, FIG1_BINS)
        .iter()
        .map(|v| v * width)
        .collect();
    let p = exact_cells(&problem, M, FIG1_BINS);
    let lambda: f64 = N as f64
        * p.iter()
            .zip(&q)
            .map(|(p, q)| (p - q).powi(2) / q)
            .sum::<f64>();
    eprintln!("fig1: noncentrality of p_{M} vs g/∫g at N = {N}: λ = {lambda:.3e}");
    assert!(lambda < 1.0, "λ = {lambda}");

    let r = run(&problem, M, N, 7000, Method::Batch, FIG1_BINS);
    let t = chi_square_gof(&result_cells(&r, false), &q);
    eprintln!("fig1 M={M} vs g/∫g: {t}");
    assert!(!t.rejects(), "M = {M} output does not fit g/∫g: {t}");
}

// ---------------------------------------------------------------------------------------------
// 5. Deliberately wrong selectors are caught
// ---------------------------------------------------------------------------------------------

/// A resampler written in this file, drawing from the same `chunk_rng` streams (through
/// `run_chunks`) as the core.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Mirror {
    /// Batch SIR done right (w = g/p, prefix-sum search): the control.
    Correct,
    /// (a) w = g: the division by p forgotten (right only for a uniform p).
    NoDivideByP,
    /// (b) Off by one: the candidate after the prefix-sum choice (wrapping) is returned.
    OffByOne,
    /// (c) Weights squared: w = (g/p)².
    Squared,
    /// (d) Reservoir comparing u·Σ with the weight sum *before* the new item was added, so an
    /// item replaces the kept one with probability min(1, w/Σ_prev) instead of w/Σ.
    ReservoirStaleSum,
}

/// Runs `mirror` for `n` outputs; returns the histogram and the number of null samples.
fn mirror_sample(
    problem: &Problem,
    mirror: Mirror,
    m: u64,
    n: u64,
    seed: u64,
    bins: usize,
) -> (Histogram, u64) {
    let (g, p) = (&problem.target, &problem.proposal);
    let m = m as usize;
    let weight = |x: f64| -> f64 {
        let (gx, px) = (g.eval(x), p.pdf(x));
        if px <= 0.0 {
            return 0.0;
        }
        match mirror {
            Mirror::NoDivideByP => gx,
            Mirror::Squared => (gx / px).powi(2),
            _ => gx / px,
        }
    };
    let mut acc = (
        Histogram::new(problem.domain.a(), problem.domain.b(), bins),
        0u64,
    );
    run_chunks(
        n,
        seed,
        &Control::new(),
        &mut acc,
        |rng, _, count| {
            let mut ys: Vec<Option<f64>> = Vec::with_capacity(count as usize);
            let (mut xs, mut cum) = (Vec::with_capacity(m), Vec::with_capacity(m));
            for _ in 0..count {
                if mirror == Mirror::ReservoirStaleSum {
                    let (mut kept, mut sum) = (None, 0.0);
                    for _ in 0..m {
                        let x = p.inverse_cdf(rng.random::<f64>());
                        let w = weight(x);
                        let u = rng.random::<f64>();
                        if w > 0.0 {
                            if u * sum < w {
                                kept = Some(x);
                            }
                            sum += w;
                        }
                    }
                    ys.push(kept);
                    continue;
                }
                xs.clear();
                cum.clear();
                let mut sum = 0.0;
                for _ in 0..m {
                    let x = p.inverse_cdf(rng.random::<f64>());
                    sum += weight(x);
                    xs.push(x);
                    cum.push(sum);
                }
                let u = rng.random::<f64>();
                if sum <= 0.0 || sum.is_nan() {
                    ys.push(None);
                    continue;
                }
                let mut k = cum.partition_point(|&c| c <= u * sum).min(m - 1);
                if mirror == Mirror::OffByOne {
                    k = (k + 1) % m;
                }
                ys.push(Some(xs[k]));
            }
            Ok(ys)
        },
        |(hist, nulls), ys| {
            for y in ys {
                match y {
                    Some(y) => hist.add(y),
                    None => *nulls += 1,
                }
            }
        },
        |_, _| {},
    )
    .unwrap();
    acc
}

/// Power: on the Gaussian-proposal problem at M = 8, N = 2·10⁵, the goodness-of-fit test of
/// section 1's χ² must REJECT (α = 10⁻⁸) each wrong selector (a)–(d) while accepting (at the
/// same α) the core `sample()` in both forms and the correct mirror, all with the same seed,
/// M, N and bins; and (e) a sampler drawing M − 1 candidates is rejected against p_M at M = 3
/// (3 checks that must pass, 5 that must reject, by margins of hundreds of σ). The correct
/// mirror consumes the streams exactly as the core's batch form does, so (with the current
/// core) it reproduces the core's histogram: the wrong mirrors differ from the core only by
/// their bug.
///
/// Limits of the power: at N = 2·10⁵ and 40–48 bins the test separates p_3 from p_4
/// (λ ≈ 340–590) but not p_7 from p_8 (λ ≈ 13–54), so an error as small as one candidate
/// fewer at M = 8 is beyond it.
#[test]
fn wrong_selectors_are_rejected() {
    const M: u64 = 8;
    const SEED: u64 = 8000;
    let problem = gauss();
    let probs = exact_cells(&problem, M, GAUSS_BINS);

    for method in [Method::Batch, Method::Streaming] {
        let r = run(&problem, M, N_GOF, SEED, method, GAUSS_BINS);
        let t = chi_square_gof(&result_cells(&r, false), &probs);
        eprintln!("core {method:?}: {t}");
        assert!(!t.rejects(), "the core {method:?} sampler is rejected: {t}");
    }
    let fit = |mirror| {
        let (hist, nulls) = mirror_sample(&problem, mirror, M, N_GOF, SEED, GAUSS_BINS);
        assert_eq!(hist.total() + nulls, N_GOF);
        chi_square_gof(&cells(&hist, nulls, false), &probs)
    };
    let t = fit(Mirror::Correct);
    eprintln!("mirror {:?}: {t}", Mirror::Correct);
    assert!(!t.rejects(), "the correct mirror sampler is rejected: {t}");
    for mirror in [
        Mirror::NoDivideByP,
        Mirror::OffByOne,
        Mirror::Squared,
        Mirror::ReservoirStaleSum,
    ] {
        let t = fit(mirror);
        eprintln!("mirror {mirror:?}: {t}");
        assert!(
            t.rejects(),
            "the wrong selector {mirror:?} was not caught: {t}"
        );
        assert!(t.p_value < ALPHA);
    }

    // (e) A subtler error: one candidate too few (the core run with M − 1 = 2 where M = 3 was
    // asked for). The χ² noncentrality λ = N Σ (p₂ − p₃)²/p₃ ≈ 1.7·10³ makes the rejection
    // certain (the statistic's mean is dof + λ, its sd √(2(dof + 2λ)) ≈ 84, the critical
    // value ~103); λ > 500 is asserted first so that the check keeps its power.
    let p3 = exact_cells(&problem, 3, GAUSS_BINS);
    let p2 = exact_cells(&problem, 2, GAUSS_BINS);
    let lambda = N_GOF as f64
        * p2.iter()
            .zip(&p3)
            .map(|(a, b)| (a - b).powi(2) / b)
            .sum::<f64>();
    assert!(lambda > 500.0, "λ(p₂ vs p₃) = {lambda}");
    let r = run(&problem, 2, N_GOF, SEED, Method::Batch, GAUSS_BINS);
    let t = chi_square_gof(&result_cells(&r, false), &p3);
    eprintln!("core with M − 1 = 2 candidates vs p_3 (λ = {lambda:.0}): {t}");
    assert!(t.rejects(), "M − 1 candidates at M = 3 not caught: {t}");
}

/// Cumulative sums of cell probabilities (the CDF at the cell boundaries).
fn cdf(probs: &[f64]) -> Vec<f64> {
    probs
        .iter()
        .scan(0.0, |acc, p| {
            *acc += p;
            Some(*acc)
        })
        .collect()
}

/// The largest CDF difference of two sets of cell probabilities.
fn cdf_distance(p: &[f64], q: &[f64]) -> f64 {
    cdf(p)
        .iter()
        .zip(cdf(q))
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

/// A realistic 1 % bug, and the KS test's reach in candidates. The core itself, run on a
/// target 2 % too high below the median y½ of p_32 (g′ = 1.02·g there: every weight in that
/// half × 1.02), gauss problem, M = 32, N = 1.6·10⁶, batch. Its exact output law is
/// ExactDensity(g′, p, 32), so its CDF error δ against p_32 and the KS power are computed,
/// not guessed: δ = 0.00470 (the output density ≈ ±1 % on the two halves), power
/// ≥ 1 − 5.4·10⁻⁹ (asserted ≥ 1 − 10⁻⁸); √N·D = 6.12 against p_32 (rejected;
/// critical 3.091) and 0.91 against its own law (accepted: 1 check at α = 10⁻⁸, which
/// shows the mutation is the one described).
///
/// Also printed: the CDF distance of p_{M−1} from p_M, i.e. whether one candidate too few is
/// within the KS test's 99 % reach δ₉₉ = 3.36·10⁻³ (it is at M = 8: distance 5.86·10⁻³ of p_7 from
/// p_8, detected with certainty; it is not at M = 32: 4.7·10⁻⁴ of p_31 from p_32).
#[test]
fn a_target_two_percent_high_on_half_the_outputs_is_rejected() {
    const M: u64 = 32;
    let problem = gauss();
    let probs = exact_cells(&problem, M, KS_BINS);
    let (a, b) = (problem.domain.a(), problem.domain.b());
    let split = cdf(&probs).iter().position(|&f| f >= 0.5).unwrap();
    let y_half = a + (b - a) * split as f64 / KS_BINS as f64;
    let g = problem.target.clone();
    let high = Func::from_fn("g, × 1.02 below the median of p_32", move |x| {
        if x < y_half {
            1.02 * g.eval(x)
        } else {
            g.eval(x)
        }
    });
    let wrong = Problem {
        domain: problem.domain,
        target: high.clone(),
        integrand: high,
        integrand_is_target: true,
        proposal: problem.proposal.clone(),
        exact: None,
    };
    let q = exact_cells(&wrong, M, KS_BINS);
    let delta = cdf_distance(&probs, &q);
    let power = ks_power(delta, N_KS);
    let r = run(&wrong, M, N_KS, 8300, Method::Batch, KS_BINS);
    let obs = result_cells(&r, false);
    let (against_p, own) = (Ks::new(&obs, &probs), Ks::new(&obs, &q));
    eprintln!(
        "weights × 1.02 below y½ = {y_half:.4}: δ = {delta:.5}, power ≥ 1 − {:.1e}; \
         vs p_32: {against_p}; vs its own law: {own}",
        1.0 - power
    );
    for m in [8u64, 32] {
        let d = cdf_distance(
            &exact_cells(&problem, m - 1, KS_BINS),
            &exact_cells(&problem, m, KS_BINS),
        );
        eprintln!(
            "M − 1 = {} for M = {m}: CDF distance {d:.2e} (δ₉₉ = {:.2e}), power ≥ {:.3}",
            m - 1,
            ks_delta_99(N_KS),
            ks_power(d, N_KS)
        );
    }
    assert!(
        !own.rejects(),
        "the mutated sampler does not fit its own law: {own}"
    );
    assert!(power >= 1.0 - 1e-8, "power {power} against the 2 % target");
    assert!(
        against_p.rejects(),
        "weights × 1.02 on half the outputs not caught: {against_p}"
    );
}

/// Forgetting to divide by p is harmless when p is uniform (fig1), and the test knows it:
/// the `NoDivideByP` mirror passes there (1 check at α = 10⁻⁸), while the off-by-one and
/// stale-sum selectors are still rejected at M = 8.
#[test]
fn no_divide_by_p_is_harmless_for_uniform_p() {
    const M: u64 = 8;
    let problem = fig1();
    let probs = exact_cells(&problem, M, FIG1_BINS);
    let fit = |mirror| {
        let (hist, nulls) = mirror_sample(&problem, mirror, M, N_GOF, 8100, FIG1_BINS);
        chi_square_gof(&cells(&hist, nulls, false), &probs)
    };
    let t = fit(Mirror::NoDivideByP);
    eprintln!("fig1 mirror NoDivideByP: {t}");
    assert!(
        !t.rejects(),
        "w = g with a uniform p is correct SIR, yet rejected: {t}"
    );
    for mirror in [Mirror::OffByOne, Mirror::ReservoirStaleSum] {
        let t = fit(mirror);
        eprintln!("fig1 mirror {mirror:?}: {t}");
        assert!(
            t.rejects(),
            "fig1: the wrong selector {mirror:?} was not caught: {t}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 6. Mass: null samples
// ---------------------------------------------------------------------------------------------

/// g = max(x − 0.5, 0) on [0, 1], uniform p, M ∈ {1, 2, 4}, N = 1.6·10⁶: the exact null
/// probability is 2^−M (to 10⁻⁹); the observed null fraction passes a binomial z-test at
/// |z| < 5.73 (p = 10⁻⁸; it detects a relative error of the null probability of
/// (5.73 + 2.33)/√(N·2^−M/(1 − 2^−M)) with probability ≥ 0.99: 0.66 % at M = 1, 1.1 % at
/// M = 2, 2.5 % at M = 4; the KS test sees the same error as a CDF error at b); the KS test
/// (null cell last) and the χ² on 20 merged bins with the null cell fit p_M (≤ 10⁻⁸ each),
/// with the KS's 1 %-wrong arm rejected (√N·D = 6.26, 6.86, 5.41 batch and 6.04, 6.87, 6.32
/// streaming at M = 1, 2, 4 against 3.091; the core 0.42, 0.62, 1.40 and 0.99, 0.84, 0.85); no
/// sample where g = 0 (9 checks, 3 arms per method).
fn null_mass(method: Method, seed: u64) {
    let problem = half_zero();
    let bins = 20;
    for (i, m) in [1u64, 2, 4].into_iter().enumerate() {
        let exact = ExactDensity::new(&problem.target, &problem.proposal, m).unwrap();
        let p_null = exact.null_probability();
        let want = 0.5f64.powi(m as i32);
        assert!(
            (p_null - want).abs() < 1e-9,
            "M = {m}: P(null) = {p_null}, want {want}"
        );
        assert!((exact.mass() - (1.0 - want)).abs() < 1e-9);

        let r = run(&problem, m, N_KS, seed + i as u64, method, KS_BINS);
        let z = binomial_z(r.null_samples, r.n_done, p_null);
        eprintln!(
            "{method:?} M={m}: null fraction {:.5} vs {p_null:.5}, z = {z:.2}",
            r.null_samples as f64 / r.n_done as f64
        );
        assert!(
            z.abs() < Z_CRIT,
            "{method:?}, M = {m}: null fraction off, z = {z}"
        );

        let obs = result_cells(&r, true);
        assert!(
            obs[..KS_BINS / 2].iter().all(|&c| c == 0),
            "samples where g = 0"
        );
        let probs = exact_cells(&problem, m, KS_BINS);
        ks_with_wrong_arm(
            &format!("{method:?} M={m} with null cell"),
            &obs,
            &probs,
            seed,
        );
        let k = KS_BINS / bins;
        let t = chi_square_gof(&coarsen(&obs, bins, k), &coarsen_probs(&probs, bins, k));
        eprintln!("{method:?} M={m} with null cell: {t}");
        assert!(
            !t.rejects(),
            "{method:?}, M = {m}: output does not fit p_M: {t}"
        );
    }
}

#[test]
fn null_mass_batch() {
    null_mass(Method::Batch, 9000);
}

#[test]
fn null_mass_streaming() {
    null_mass(Method::Streaming, 9100);
}

// ---------------------------------------------------------------------------------------------
// The helpers themselves
// ---------------------------------------------------------------------------------------------

#[test]
fn helpers_behave() {
    // Exact fit: statistic 0, p-value 1.
    let t = chi_square_gof(&[25, 25, 50], &[0.25, 0.25, 0.5]);
    assert!(
        t.stat.abs() < 1e-12 && (t.p_value - 1.0).abs() < 1e-12,
        "{t}"
    );
    // Critical value and p-value agree: sf(critical) = α.
    let d = ChiSquared::new(t.dof as f64).unwrap();
    assert!((d.sf(t.critical) / ALPHA - 1.0).abs() < 1e-6);
    // A count in a zero-probability cell is a rejection.
    assert!(chi_square_gof(&[10, 10, 1], &[0.5, 0.5, 0.0]).rejects());
    // An empty zero-probability cell is dropped (one degree of freedom fewer).
    let t = chi_square_gof(&[10, 10, 0], &[0.5, 0.5, 0.0]);
    assert!(t.stat.abs() < 1e-12 && t.dof == 1, "{t}");
    // Sparse cells are merged until each group expects ≥ 5; a short tail joins the last group.
    assert_eq!(merge_groups(&[1.0, 1.0, 1.0, 97.0], 5.0), vec![0..4]);
    assert_eq!(merge_groups(&[6.0, 1.0, 6.0, 1.0], 5.0), vec![0..1, 1..4]);
    // Homogeneity of identical rows: 0.
    let h = chi_square_homogeneity(&[10, 20, 30], &[10, 20, 30]);
    assert!(h.stat.abs() < 1e-12 && h.dof == 2);
    assert!((binomial_z(50, 100, 0.5)).abs() < 1e-12);
    // KS: the critical value is the DKW–Massart quantile, 2·exp(−2c²) = α.
    assert!((2.0 * (-2.0 * ks_c().powi(2)).exp() / ALPHA - 1.0).abs() < 1e-9);
    assert!((ks_c() - 3.0905).abs() < 1e-3);
    let t = Ks::new(&[25, 25, 50], &[0.25, 0.25, 0.5]);
    assert!(t.d.abs() < 1e-15 && !t.rejects(), "{t}");
    assert!(Ks::new(&[10, 10, 1], &[0.5, 0.5, 0.0]).rejects());
    // |F_N − F| is largest after the second cell: 0.6 − 0.5.
    assert!((Ks::new(&[30, 30, 40], &[0.25, 0.25, 0.5]).d - 0.1).abs() < 1e-12);
    // The 1 % step at N_KS: δ√N − c ≥ 3 (the arms' power), and δ₉₉ ≤ 0.005·0.7.
    assert!(0.005 * (0.995 * N_KS as f64).sqrt() - ks_c() > 3.2);
    assert!(ks_delta_99(N_KS) < 0.0034);
    assert!((ks_power(ks_delta_99(N_KS), N_KS) - 0.99).abs() < 1e-9);
    // The thinned sampler: all of A kept, the rest thinned to (1 − ε′)/(1 + ε).
    let (thin, delta) = one_percent_wrong(&[500_000, 500_000], &[0.5, 0.5], 1);
    assert_eq!(thin[0], 500_000);
    let keep = 0.99 / 1.01;
    let z = (thin[1] as f64 - 500_000.0 * keep) / (500_000.0 * keep * (1.0 - keep)).sqrt();
    assert!(
        z.abs() < Z_CRIT && (delta - 0.005).abs() < 1e-15,
        "{thin:?}, z = {z}"
    );
    assert_eq!(coarsen(&[1, 2, 3, 4, 9], 2, 2), vec![3, 7, 9]);
}

/// The file's false-failure probability for a correct implementation, seeds drawn at random
/// (union bound over every check that a correct sampler could fail by chance):
/// * at α = 10⁻⁸: 6 `gof_*` × 4 M × (KS, χ²) = 48; `m1_reproduces_proposal` 4 × 2 = 8;
///   `null_mass_*` 2 × 3 M × (z, KS, χ²) = 18; merge 1; batch vs streaming 2; large M 1;
///   wrong selectors 3 (core × 2, correct mirror); no-divide-by-p 1; the 2 % target's own
///   law 1: 83 checks;
/// * the block test at M = 10⁶: |z| < 5.73 on N = 200, whose exact binomial tail is summed
///   here for spike probabilities across [0.6, 0.66] (the range that test asserts); the two
///   10⁹-candidate means, |z| < 6: 2 · 2·10⁻⁹;
/// * the 34 must-reject KS arms of [`ks_with_wrong_arm`] (6 × 4 + 4 + 6), each asserted to
///   have power ≥ 1 − 10⁻⁹, and the 2 % target's arm (≥ 1 − 10⁻⁸). The χ² must-reject arms
///   reject by hundreds of σ (λ in the thousands): negligible.
///
/// Total ≈ 9·10⁻⁷ < 10⁻⁶ (printed).
#[test]
fn false_failure_budget_is_below_1e_6() {
    use statrs::distribution::{Binomial, Discrete};
    let at_alpha = (48 + 8 + 18 + 1 + 2 + 1 + 3 + 1 + 1) as f64 * ALPHA;
    let normal = Normal::new(0.0, 1.0).unwrap();
    let n = 200u64;
    let blocks = (0..=60)
        .map(|i| {
            let p = 0.6 + 0.001 * i as f64;
            let (mean, sd) = (n as f64 * p, (n as f64 * p * (1.0 - p)).sqrt());
            let b = Binomial::new(p, n).unwrap();
            (0..=n)
                .filter(|&k| (k as f64 - mean).abs() >= Z_CRIT * sd)
                .map(|k| b.pmf(k))
                .sum::<f64>()
        })
        .fold(0.0, f64::max);
    let huge_m = 2.0 * 2.0 * normal.sf(6.0);
    let arms = 34.0 * (1.0 - ARM_POWER) + 1e-8;
    let total = at_alpha + blocks + huge_m + arms;
    println!(
        "at α: {at_alpha:.2e}, blocks {blocks:.2e}, M = 10⁹ {huge_m:.2e}, arms {arms:.2e}: \
         total {total:.2e}"
    );
    assert!(blocks < 2e-8, "{blocks:e}");
    assert!(total < 1e-6, "{total:e}");
    assert!(
        (2.0 * normal.sf(Z_CRIT) / ALPHA - 1.0).abs() < 0.05,
        "Z_CRIT"
    );
}

// ---------------------------------------------------------------------------------------------
// Batch selection beyond one block (M > 1024): blocks combined by their weight sums
// ---------------------------------------------------------------------------------------------

/// g = 1 + 10¹² on [0, δ), 1 elsewhere, on [0, 1] with a uniform proposal and δ = 1/M: about
/// 63 % of the outputs at M come from the one candidate (if any) that fell in [0, δ), which
/// sits in one of M/1024 blocks. A selector that combined blocks with the wrong weights would
/// put ~0.1 % there.
fn spike_problem(delta: f64) -> Problem {
    let domain = ris_lab::core::Domain::new(0.0, 1.0).unwrap();
    let g = ris_lab::core::Func::from_fn("1 + 1e12 on [0, δ)", move |x| {
        if x < delta { 1.0 + 1e12 } else { 1.0 }
    });
    Problem {
        domain,
        target: g.clone(),
        integrand: g,
        integrand_is_target: true,
        proposal: ris_lab::core::Proposal::parse("uniform", domain).unwrap(),
        exact: None,
    }
}

/// The exact probability that an output lies in [0, δ).
fn exact_spike_probability(problem: &Problem, m: u64, delta: f64) -> f64 {
    let e = ExactDensity::new(&problem.target, &problem.proposal, m).unwrap();
    ris_lab::core::quadrature::integrate(|y| e.eval(y), 0.0, delta, 16, 8)
}

/// Outputs in [0, δ) among `n` batch draws (independent streams per output), by `draw`.
fn spike_count(
    n: u64,
    seed: u64,
    draw: &(dyn Fn(&mut ris_lab::core::sampling::ChunkRng) -> Option<f64> + Sync),
    delta: f64,
) -> u64 {
    use rayon::prelude::*;
    (0..n)
        .into_par_iter()
        .filter(|&k| {
            let mut rng = ris_lab::core::sampling::chunk_rng(seed, k);
            draw(&mut rng).is_some_and(|y| y < delta)
        })
        .count() as u64
}

/// M = 10⁶, N = 200 (977 blocks per output): the fraction of outputs in the spike against
/// the exact density's, a binomial z-test at |z| < 5.73 (exact binomial tail ≤ 1.7·10⁻⁸).
/// Power: only a spike probability off by ≥ 8.06 s.d. = 0.27 (of ≈ 0.63) is detected with
/// probability ≥ 0.99 at N = 200 (each output costs 10⁶ candidates); the bugs it is for are
/// gross: a block chosen uniformly puts 1/977 of the outputs there. Teeth: the same test
/// rejects a selector that picks a block uniformly instead of by its weight sum (it puts
/// 1/977 of the outputs there), and one that keeps only the first block.
#[test]
fn batch_blocks_match_the_exact_density_at_m_1e6() {
    use ris_lab::core::sampling::Total;
    use ris_lab::core::sir::{BLOCK, Scratch, Sir};
    const M: u64 = 1_000_000;
    const N: u64 = 200;
    let delta = 1.0 / M as f64;
    let problem = spike_problem(delta);
    let p = exact_spike_probability(&problem, M, delta);
    assert!((0.6..0.66).contains(&p), "exact P(Y < δ) = {p}");
    let sir = Sir::new(&problem.target, &problem.proposal, M).unwrap();
    let core = |rng: &mut ris_lab::core::sampling::ChunkRng| {
        sir.draw_batch(rng, &mut Scratch::default()).unwrap().y
    };
    let k = spike_count(N, 31, &core, delta);
    let z = binomial_z(k, N, p);
    eprintln!("core: {k} of {N} in [0, δ), exact p = {p:.4}, z = {z:.2}");
    assert!(z.abs() < Z_CRIT, "the core's block selection: z = {z}");

    // A block chosen uniformly, then a candidate within it by weight.
    let uniform_block = |rng: &mut ris_lab::core::sampling::ChunkRng| {
        let mut s = Scratch::default();
        let blocks = M.div_ceil(BLOCK as u64);
        let chosen = rng.random_range(0..blocks);
        let mut y = None;
        for b in 0..blocks {
            let n = (M - b * BLOCK as u64).min(BLOCK as u64) as usize;
            sir.block(rng, n, &mut s).unwrap();
            let u = rng.random::<f64>();
            if b == chosen {
                y = Total::of(s.ws()).pick(s.ws(), u).map(|k| s.xs()[k]);
            }
        }
        y
    };
    // Only the first block's candidates (M silently capped at one block).
    let first_block = |rng: &mut ris_lab::core::sampling::ChunkRng| {
        let capped = Sir::new(&problem.target, &problem.proposal, BLOCK as u64).unwrap();
        capped.draw_batch(rng, &mut Scratch::default()).unwrap().y
    };
    for (name, wrong) in [
        (
            "uniform block",
            &uniform_block
                as &(dyn Fn(&mut ris_lab::core::sampling::ChunkRng) -> Option<f64> + Sync),
        ),
        ("first block only", &first_block),
    ] {
        let k = spike_count(N, 31, wrong, delta);
        let z = binomial_z(k, N, p);
        eprintln!("{name}: {k} of {N} in [0, δ), z = {z:.2}");
        assert!(
            z.abs() > Z_CRIT,
            "the wrong selector `{name}` was not caught"
        );
    }
}

/// M = 10⁹ with N = 2: a batch draw holds one block at a time (1024 candidates, whatever M),
/// selects inside the support, and its mean weight (1/M)Σw agrees with E_p[w] within 6
/// standard deviations of a mean of 10⁹ weights — the blocks' sums are combined with their
/// right weights across 10⁶ blocks. g = 1 + x on [0, 1] with a uniform proposal (cheap
/// candidates): E[w] = 3/2, Var[w] = 1/12 in closed form.
#[test]
fn batch_blocks_at_m_1e9() {
    use ris_lab::core::sir::{Scratch, Sir};
    const M: u64 = 1_000_000_000;
    let domain = ris_lab::core::Domain::new(0.0, 1.0).unwrap();
    let g = ris_lab::core::Func::from_fn("1 + x", |x| 1.0 + x);
    let proposal = ris_lab::core::Proposal::parse("uniform", domain).unwrap();
    let (mean, sd) = (1.5, (1.0 / 12.0 / M as f64).sqrt());
    let sir = Sir::new(&g, &proposal, M).unwrap();
    use rayon::prelude::*;
    let draws: Vec<_> = (0..2u64)
        .into_par_iter()
        .map(|k| {
            let mut rng = ris_lab::core::sampling::chunk_rng(1009, k);
            sir.draw_batch(&mut rng, &mut Scratch::default()).unwrap()
        })
        .collect();
    for d in draws {
        let y = d.y.expect("g > 0 everywhere: no null sample");
        assert!(domain.contains(y));
        assert_eq!(d.g_y, 1.0 + y);
        let z = (d.mean_weight - mean) / sd;
        eprintln!(
            "M = 10^9: y = {y:.6}, (1/M)Σw = {:.9}, z = {z:.2}",
            d.mean_weight
        );
        assert!(z.abs() < 6.0, "mean weight off by {z} sd");
    }
}
