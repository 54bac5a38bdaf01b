//! sin, cos, exp, e^x − 1, ln and pow written without branches or libm calls, so that a loop
//! over a block of points vectorises at every [`Level`](super::Level) and gives the same bits
//! at each. The algorithms and coefficients are fdlibm's (as in musl): argument reduction by
//! π/2 in three parts, exp by 2^k · e^r with a rational approximation, ln by the exponent
//! and a polynomial in s = f/(2 + f); e^x − 1 is Kahan's from exp and ln. [`sin_cos`] gives
//! both values of one reduction.
//!
//! Accuracy against `std` (measured by the tests below over the ranges given): sin and cos
//! within 2 ulp for |x| ≤ [`TRIG_LIMIT`] (beyond it they are std's: the reduction is only
//! exact below); exp within 2 ulp, e^x − 1 within 4 (measured 2), ln within 2 ulp over the
//! whole f64 range; pow(x, y) = exp(y ln x) for x > 0 within (3 + 3 |y ln x|) ulp (the error
//! of ln scaled by y), std's value elsewhere. Special values (±0, ±∞, NaN, negative
//! arguments of ln) are std's.

// fdlibm's coefficients are kept digit for digit as published.
#![allow(clippy::excessive_precision, clippy::approx_constant)]

/// |x| up to which [`sin`] and [`cos`] reduce exactly (2^20 · π/2).
pub const TRIG_LIMIT: f64 = 1_647_099.0;

/// 1.5 · 2^52: adding and subtracting it rounds to the nearest integer (|v| < 2^51), and
/// the integer is then in the low bits.
const ROUND: f64 = 6_755_399_441_055_744.0;

/// The nearest integer to `v` (|v| < 2^51) as f64 and its bits' offset from [`ROUND`]'s.
#[inline(always)]
fn round_int(v: f64) -> (f64, i64) {
    let t = v + ROUND;
    (t - ROUND, t.to_bits() as i64 - ROUND.to_bits() as i64)
}

/// 2^k for −1022 ≤ k ≤ 1023.
#[inline(always)]
fn pow2i(k: i64) -> f64 {
    f64::from_bits(((k + 1023) as u64) << 52)
}

// fdlibm's π/2 in three 33-bit parts and the tail of their sum (≈ 152 bits in all).
const INVPIO2: f64 = 6.366_197_723_675_813_824_33e-01;
const PIO2_1: f64 = 1.570_796_326_734_125_614_17e+00;
const PIO2_2: f64 = 6.077_100_506_303_965_976_60e-11;
const PIO2_3: f64 = 2.022_266_248_711_166_455_80e-21;
const PIO2_3T: f64 = 8.478_427_660_368_899_569_97e-32;

/// a + b as the rounded sum and its exact error (Knuth's TwoSum).
#[inline(always)]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// x − n π/2 for n the nearest integer to 2x/π, and n mod 4 (|x| ≤ [`TRIG_LIMIT`]).
#[inline(always)]
fn reduce(x: f64) -> (f64, i64) {
    let (n, ni) = round_int(x * INVPIO2);
    // n · PIO2_k is exact (33-bit parts, |n| < 2^20), and so is x − n · PIO2_1 (Sterbenz).
    let t = x - n * PIO2_1;
    let (r2, e2) = two_sum(t, -(n * PIO2_2));
    let (r3, e3) = two_sum(r2, -(n * PIO2_3));
    (r3 + ((e2 + e3) - n * PIO2_3T), ni & 3)
}

/// sin on [−π/4, π/4] (fdlibm's __kernel_sin without the tail).
#[inline(always)]
fn sin_kernel(x: f64) -> f64 {
    const S1: f64 = -1.666_666_666_666_663_243_48e-01;
    const S2: f64 = 8.333_333_333_322_489_461_24e-03;
    const S3: f64 = -1.984_126_982_985_794_931_34e-04;
    const S4: f64 = 2.755_731_370_707_006_767_89e-06;
    const S5: f64 = -2.505_076_025_340_686_341_95e-08;
    const S6: f64 = 1.589_690_995_211_550_102_21e-10;
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    x + v * (S1 + z * r)
}

/// cos on [−π/4, π/4] (fdlibm's __kernel_cos without the tail).
#[inline(always)]
fn cos_kernel(x: f64) -> f64 {
    const C1: f64 = 4.166_666_666_666_660_190_37e-02;
    const C2: f64 = -1.388_888_888_887_410_957_49e-03;
    const C3: f64 = 2.480_158_728_947_672_941_78e-05;
    const C4: f64 = -2.755_731_435_139_066_330_35e-07;
    const C5: f64 = 2.087_572_321_298_174_827_90e-09;
    const C6: f64 = -1.135_964_755_778_819_482_65e-11;
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + z * r)
}

/// sin(x) for |x| ≤ [`TRIG_LIMIT`] (any value elsewhere).
#[inline(always)]
fn sin_reduced(x: f64) -> f64 {
    let (r, n) = reduce(x);
    let (s, c) = (sin_kernel(r), cos_kernel(r));
    let v = if n & 1 == 0 { s } else { c };
    let v = if n & 2 == 0 { v } else { -v };
    // Tiny arguments are their own sine (keeps the sign of −0).
    if x.abs() < 1e-9 { x } else { v }
}

/// cos(x) for |x| ≤ [`TRIG_LIMIT`] (any value elsewhere).
#[inline(always)]
fn cos_reduced(x: f64) -> f64 {
    let (r, n) = reduce(x);
    let (s, c) = (sin_kernel(r), cos_kernel(r));
    let v = if n & 1 == 0 { c } else { s };
    if (n + 1) & 2 == 0 { v } else { -v }
}

/// (sin x, cos x) from one reduction (|x| ≤ [`TRIG_LIMIT`]; any values elsewhere): the
/// same bits as [`sin_reduced`] and [`cos_reduced`], at the price of one of them.
#[inline(always)]
fn sin_cos_reduced(x: f64) -> (f64, f64) {
    let (r, n) = reduce(x);
    let (s, c) = (sin_kernel(r), cos_kernel(r));
    let (a, b) = if n & 1 == 0 { (s, c) } else { (c, s) };
    let sin = if n & 2 == 0 { a } else { -a };
    let cos = if (n + 1) & 2 == 0 { b } else { -b };
    (if x.abs() < 1e-9 { x } else { sin }, cos)
}

/// (sin x, cos x): the values of [`sin`] and [`cos`], bit for bit, for the work of one.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() <= TRIG_LIMIT {
        sin_cos_reduced(x)
    } else {
        (x.sin(), x.cos())
    }
}

/// sin(x), within 2 ulp of std's (std's own value beyond [`TRIG_LIMIT`] and for ±∞, NaN).
/// For one point; a loop over a block uses [`sin_block`] or [`fast::sin`] (a libm call in
/// a loop stops it vectorising).
#[inline(always)]
pub fn sin(x: f64) -> f64 {
    if x.abs() <= TRIG_LIMIT {
        sin_reduced(x)
    } else {
        x.sin()
    }
}

/// cos(x), within 2 ulp of std's (std's own value beyond [`TRIG_LIMIT`] and for ±∞, NaN).
/// For one point (see [`sin`]).
#[inline(always)]
pub fn cos(x: f64) -> f64 {
    if x.abs() <= TRIG_LIMIT {
        cos_reduced(x)
    } else {
        x.cos()
    }
}

/// The kernels for loops: no libm call, NaN where the point version would call libm (so
/// that a loop vectorises and a second pass can fix those points with [`fix_nans`]).
pub mod fast {
    use super::{TRIG_LIMIT, cos_reduced, sin_cos_reduced, sin_reduced};
    pub use super::{exp, exp_m1, ln};

    /// [`super::sin_cos`] for |x| ≤ [`TRIG_LIMIT`], NaN (both) elsewhere.
    #[inline(always)]
    pub fn sin_cos(x: f64) -> (f64, f64) {
        if x.abs() <= TRIG_LIMIT {
            sin_cos_reduced(x)
        } else {
            (f64::NAN, f64::NAN)
        }
    }

    /// [`super::sin`] for |x| ≤ [`TRIG_LIMIT`], NaN elsewhere.
    #[inline(always)]
    pub fn sin(x: f64) -> f64 {
        if x.abs() <= TRIG_LIMIT {
            sin_reduced(x)
        } else {
            f64::NAN
        }
    }

    /// [`super::cos`] for |x| ≤ [`TRIG_LIMIT`], NaN elsewhere.
    #[inline(always)]
    pub fn cos(x: f64) -> f64 {
        if x.abs() <= TRIG_LIMIT {
            cos_reduced(x)
        } else {
            f64::NAN
        }
    }

    /// [`super::pow`] for 0 < x < ∞ and finite y, NaN elsewhere.
    #[inline(always)]
    pub fn pow(x: f64, y: f64) -> f64 {
        if x > 0.0 && x < f64::INFINITY && y.is_finite() {
            exp(y * ln(x))
        } else {
            f64::NAN
        }
    }
}

/// Replaces every NaN of `out` by `f` at the same point of `xs`: the second pass after a
/// loop of [`fast`] kernels (`f` the point version; it gives NaN again where NaN is right).
#[inline(always)]
pub fn fix_nans(xs: &[f64], out: &mut [f64], f: impl Fn(f64) -> f64) {
    if out.iter().fold(false, |any, v| any | v.is_nan()) {
        for (x, o) in xs.iter().zip(out.iter_mut()) {
            if o.is_nan() {
                *o = f(*x);
            }
        }
    }
}

/// sin over a block in place: the vector kernel when every |x| ≤ [`TRIG_LIMIT`], else
/// point by point (the same values either way).
#[inline(always)]
pub fn sin_block(v: &mut [f64]) {
    if all_small(v) {
        v.iter_mut().for_each(|x| *x = sin_reduced(*x));
    } else {
        v.iter_mut().for_each(|x| *x = sin(*x));
    }
}

/// cos over a block in place (see [`sin_block`]).
#[inline(always)]
pub fn cos_block(v: &mut [f64]) {
    if all_small(v) {
        v.iter_mut().for_each(|x| *x = cos_reduced(*x));
    } else {
        v.iter_mut().for_each(|x| *x = cos(*x));
    }
}

/// a^c over a block in place for a constant c: the vector kernel when every a is in
/// (0, ∞), else point by point with [`pow`] (the same values either way).
#[inline(always)]
pub fn pow_block(v: &mut [f64], c: f64) {
    if c.is_finite()
        && v.iter()
            .fold(true, |ok, a| ok & (*a > 0.0) & (*a < f64::INFINITY))
    {
        v.iter_mut().for_each(|a| *a = exp(c * ln(*a)));
    } else {
        v.iter_mut().for_each(|a| *a = pow(*a, c));
    }
}

/// Whether every |x| ≤ [`TRIG_LIMIT`] (false for NaN).
#[inline(always)]
fn all_small(v: &[f64]) -> bool {
    v.iter().fold(true, |ok, x| ok & (x.abs() <= TRIG_LIMIT))
}

/// e^x within 2 ulp of std's, for every x (0 below −745.2, ∞ above 709.8, NaN for NaN).
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    const LN2_HI: f64 = 6.931_471_803_691_238_164_90e-01;
    const LN2_LO: f64 = 1.908_214_929_270_587_700_02e-10;
    const INVLN2: f64 = 1.442_695_040_888_963_387_00e+00;
    const P1: f64 = 1.666_666_666_666_660_190_37e-01;
    const P2: f64 = -2.777_777_777_701_559_338_42e-03;
    const P3: f64 = 6.613_756_321_437_934_361_17e-05;
    const P4: f64 = -1.653_390_220_546_525_153_90e-06;
    const P5: f64 = 4.138_136_797_057_238_460_39e-08;
    let xc = x.clamp(-1000.0, 1000.0);
    let (k, ki) = round_int(xc * INVLN2);
    let hi = xc - k * LN2_HI;
    let lo = k * LN2_LO;
    let r = hi - lo;
    let rr = r * r;
    let c = r - rr * (P1 + rr * (P2 + rr * (P3 + rr * (P4 + rr * P5))));
    let y = 1.0 + (r * c / (2.0 - c) - lo + hi);
    // 2^k in two normal factors, so that results reaching into the subnormals round once.
    let k1 = ki >> 1;
    let k2 = ki - k1;
    let e = y * pow2i(k1.clamp(-1022, 1023)) * pow2i(k2.clamp(-1022, 1023));
    if x.is_nan() { x } else { e }
}

/// e^x − 1 for every x, accurate also where it is tiny (Kahan's: with u = e^x rounded,
/// (u − 1) · (x / ln u), whose rounding errors cancel; x itself where u rounds to 1), within
/// 4 ulp of std's `exp_m1` (measured by the tests below: 2). No branch, so a loop over a
/// block vectorises.
#[inline(always)]
pub fn exp_m1(x: f64) -> f64 {
    let u = exp(x);
    let um1 = u - 1.0;
    let r = um1 * (x / ln(u));
    let r = if um1 == -1.0 { -1.0 } else { r };
    let r = if u == f64::INFINITY { u } else { r };
    if u == 1.0 || x.is_nan() { x } else { r }
}

/// ln x within 2 ulp of std's, for every x (−∞ at 0, NaN below 0 and for NaN, ∞ at ∞).
#[inline(always)]
pub fn ln(x: f64) -> f64 {
    const LN2_HI: f64 = 6.931_471_803_691_238_164_90e-01;
    const LN2_LO: f64 = 1.908_214_929_270_587_700_02e-10;
    const LG1: f64 = 6.666_666_666_666_735_130e-01;
    const LG2: f64 = 3.999_999_999_940_941_908e-01;
    const LG3: f64 = 2.857_142_874_366_239_149e-01;
    const LG4: f64 = 2.222_219_843_214_978_396e-01;
    const LG5: f64 = 1.818_357_216_161_805_012e-01;
    const LG6: f64 = 1.531_383_769_920_937_332e-01;
    const LG7: f64 = 1.479_819_860_511_658_591e-01;
    // Subnormals scaled into the normal range first.
    let sub = x < f64::MIN_POSITIVE;
    let xs = if sub { x * 18_014_398_509_481_984.0 } else { x };
    let bias: i64 = if sub { -54 } else { 0 };
    let bits = xs.to_bits() as i64;
    let hx = (bits >> 32) + (0x3ff0_0000 - 0x3fe6_a09e);
    let k = (hx >> 20) - 0x3ff + bias;
    let hx = (hx & 0x000f_ffff) + 0x3fe6_a09e;
    let m = f64::from_bits(((hx << 32) | (bits & 0xffff_ffff)) as u64);
    let f = m - 1.0;
    let hfsq = 0.5 * f * f;
    let s = f / (2.0 + f);
    let z = s * s;
    let w = z * z;
    let t1 = w * (LG2 + w * (LG4 + w * LG6));
    let t2 = z * (LG1 + w * (LG3 + w * (LG5 + w * LG7)));
    let r = t2 + t1;
    // k as f64 exactly, without an integer conversion instruction (AVX2 has none).
    let dk = f64::from_bits((0x4330_0000_0000_0000_i64 + k + 2048) as u64)
        - (4_503_599_627_370_496.0 + 2048.0);
    let v = s * (hfsq + r) + dk * LN2_LO - hfsq + f + dk * LN2_HI;
    if x > 0.0 && x < f64::INFINITY {
        v
    } else if x == 0.0 {
        f64::NEG_INFINITY
    } else if x == f64::INFINITY {
        x
    } else {
        f64::NAN
    }
}

/// x^y: exp(y ln x) for x > 0 and finite y (within (3 + 3 |y ln x|) ulp of std's), std's
/// `powf` elsewhere (x ≤ 0, ∞, NaN).
#[inline(always)]
pub fn pow(x: f64, y: f64) -> f64 {
    if x > 0.0 && x < f64::INFINITY && y.is_finite() {
        exp(y * ln(x))
    } else {
        x.powf(y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The distance in units in the last place between two finite values.
    fn ulps(a: f64, b: f64) -> u64 {
        if a == b || (a.is_nan() && b.is_nan()) {
            return 0;
        }
        let key = |v: f64| {
            let i = v.to_bits() as i64;
            if i < 0 { i64::MIN - i } else { i }
        };
        key(a).abs_diff(key(b))
    }

    /// Points spread over [lo, hi] (a fixed pseudo-random sequence), with the ends.
    fn points(lo: f64, hi: f64, n: usize) -> Vec<f64> {
        let mut s = 0x9E37_79B9_7F4A_7C15u64;
        let mut v = vec![lo, hi];
        for _ in 0..n {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            v.push(lo + (hi - lo) * ((s >> 11) as f64 / (1u64 << 53) as f64));
        }
        v
    }

    fn worst(f: impl Fn(f64) -> f64, g: impl Fn(f64) -> f64, xs: &[f64]) -> (u64, f64) {
        xs.iter()
            .map(|&x| (ulps(f(x), g(x)), x))
            .fold((0, 0.0), |a, b| if b.0 > a.0 { b } else { a })
    }

    #[test]
    fn sin_and_cos_within_2_ulp() {
        for (lo, hi) in [
            (-1.0, 1.0),
            (-10.0, 10.0),
            (-1e4, 1e4),
            (-TRIG_LIMIT, TRIG_LIMIT),
        ] {
            let xs = points(lo, hi, 200_000);
            let (u, x) = worst(sin, f64::sin, &xs);
            assert!(u <= 2, "sin on [{lo}, {hi}]: {u} ulp at {x}");
            let (u, x) = worst(cos, f64::cos, &xs);
            assert!(u <= 2, "cos on [{lo}, {hi}]: {u} ulp at {x}");
        }
        // Near multiples of π/2 (where the reduction cancels) and tiny arguments.
        let near: Vec<f64> = (1..2000)
            .flat_map(|k| {
                let c = k as f64 * std::f64::consts::FRAC_PI_2;
                [
                    c,
                    f64::from_bits(c.to_bits() + 1),
                    f64::from_bits(c.to_bits() - 1),
                ]
            })
            .chain([0.0, -0.0, 1e-300, -1e-12, 5e-324])
            .collect();
        // The reduction keeps ≈ 152 bits of π/2, so even the tiny values at the zeros of
        // sin and cos are within 2 ulp.
        for &x in &near {
            let (u, _) = worst(sin, f64::sin, &[x]);
            assert!(u <= 2, "sin({x}): {} vs {}", sin(x), x.sin());
            let (u, _) = worst(cos, f64::cos, &[x]);
            assert!(u <= 2, "cos({x}): {} vs {}", cos(x), x.cos());
        }
        assert_eq!(sin(-0.0).to_bits(), (-0.0f64).to_bits());
        for x in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN, 1e300] {
            assert_eq!(sin(x).to_bits(), x.sin().to_bits());
            assert_eq!(cos(x).to_bits(), x.cos().to_bits());
        }
    }

    #[test]
    fn exp_within_2_ulp() {
        for (lo, hi) in [
            (-1.0, 1.0),
            (-50.0, 50.0),
            (-745.2, 709.78),
            (-745.2, -708.0),
        ] {
            let xs = points(lo, hi, 200_000);
            let (u, x) = worst(exp, f64::exp, &xs);
            assert!(u <= 2, "exp on [{lo}, {hi}]: {u} ulp at {x}");
        }
        for x in [
            0.0,
            -0.0,
            709.8,
            710.0,
            -746.0,
            1e308,
            -1e308,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ] {
            assert_eq!(exp(x), x.exp(), "{x}");
        }
        assert!(exp(f64::NAN).is_nan());
    }

    #[test]
    fn ln_within_2_ulp() {
        for (lo, hi) in [(0.5, 2.0), (1e-6, 1e6), (1e-300, 1e300), (0.0, 1e-310)] {
            let xs = points(lo, hi, 200_000);
            let (u, x) = worst(ln, f64::ln, &xs);
            assert!(u <= 2, "ln on [{lo}, {hi}]: {u} ulp at {x}");
        }
        let logs: Vec<f64> = points(-740.0, 709.0, 100_000)
            .into_iter()
            .map(f64::exp)
            .collect();
        let (u, x) = worst(ln, f64::ln, &logs);
        assert!(u <= 2, "ln: {u} ulp at {x}");
        for x in [0.0, -0.0, 1.0, f64::INFINITY, f64::MAX, 5e-324] {
            assert_eq!(ln(x), x.ln(), "{x}");
        }
        for x in [-1.0, f64::NEG_INFINITY, f64::NAN, -5e-324] {
            assert!(ln(x).is_nan());
        }
    }

    #[test]
    fn pow_within_its_bound() {
        let xs = points(1e-3, 1e3, 20_000);
        let ys = points(-20.0, 20.0, 20_000);
        for (&x, &y) in xs.iter().zip(&ys) {
            let (a, b) = (pow(x, y), x.powf(y));
            let bound = 3 + (3.0 * (y * x.ln()).abs()).ceil() as u64;
            if b.is_finite() && b != 0.0 {
                assert!(
                    ulps(a, b) <= bound,
                    "{x}^{y}: {a} vs {b} ({} ulp)",
                    ulps(a, b)
                );
            }
        }
        for (x, y) in [
            (-2.0, 3.0),
            (0.0, 2.0),
            (-8.0, 1.0 / 3.0),
            (f64::INFINITY, -1.0),
        ] {
            assert_eq!(pow(x, y).to_bits(), x.powf(y).to_bits());
        }
    }

    /// The tests above see a wrong kernel (checked by replacing S1 by −0.1666 and LG1 by
    /// 0.6666: the sin and ln tests then report 2.9·10^11 and 6·10^9 ulp); and the kernels
    /// are not std's functions under another name.
    /// One reduction gives both values, bit for bit those of `sin` and `cos`, also beyond
    /// the reduction's range and at ±0, ±∞, NaN; the loop kernel is NaN where it cannot reduce.
    #[test]
    fn sin_cos_is_sin_and_cos() {
        let mut xs = points(-2.0 * TRIG_LIMIT, 2.0 * TRIG_LIMIT, 50_001);
        xs.extend(points(-10.0, 10.0, 50_001));
        xs.extend([
            0.0,
            -0.0,
            1e-300,
            -1e-12,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ]);
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
        for x in xs {
            let (s, c) = sin_cos(x);
            assert!(same(s, sin(x)) && same(c, cos(x)), "{x}");
            let (fs, fc) = fast::sin_cos(x);
            assert!(same(fs, fast::sin(x)) && same(fc, fast::cos(x)), "{x}");
        }
    }

    #[test]
    fn exp_m1_within_4_ulp() {
        let mut xs = points(-750.0, 710.0, 200_001);
        xs.extend(points(-1e-3, 1e-3, 100_001));
        xs.extend(points(-1.0, 1.0, 100_001));
        xs.extend(points(-40.0, -30.0, 10_001));
        let (w, at) = worst(exp_m1, f64::exp_m1, &xs);
        assert!(w <= 4, "exp_m1: {w} ulp at {at}");
        for x in [0.0, -0.0, 1e-300, -1e-300, 5e-324, 710.0, 1e300, -1e300] {
            let (a, b) = (exp_m1(x), x.exp_m1());
            assert!(
                a == b && a.is_sign_negative() == b.is_sign_negative(),
                "{x}: {a} vs {b}"
            );
        }
        assert_eq!(exp_m1(f64::INFINITY), f64::INFINITY);
        assert_eq!(exp_m1(f64::NEG_INFINITY), -1.0);
        assert!(exp_m1(f64::NAN).is_nan());
    }

    #[test]
    fn kernels_are_not_std_in_disguise() {
        // The vector kernel differs from std somewhere (else the tests would prove nothing).
        let xs = points(-10.0, 10.0, 100_000);
        assert!(xs.iter().any(|&x| sin(x).to_bits() != x.sin().to_bits()));
    }
}
