//! Real functions of one variable: built-in Rust closures or user expressions.

use std::fmt;
use std::sync::Arc;

use super::domain::Domain;
use super::error::{CoreError, Result};
pub use super::expr::tape::Scratch as EvalScratch;
use super::expr::{Expr, check_length};
use super::simd::{self, math};
use super::text::shorten;

/// A built-in function: a name, the expression it equals, and its compiled Rust form (a
/// point at a time, and a block at a time on the widest vector units: the same values).
#[derive(Clone, Copy)]
pub struct Builtin {
    /// Short name, usable as `builtin:NAME`.
    pub name: &'static str,
    /// The same function written as an expression.
    pub expression: &'static str,
    /// The function itself.
    pub eval: fn(f64) -> f64,
    /// The function over a block: `out[i] = eval(xs[i])`.
    pub block: fn(&[f64], &mut [f64]),
}

/// A [`Builtin`] from `|x| body`, written with the kernels as `m::sin`, `m::cos`, …: `eval`
/// runs the body with the point kernels of [`math`], `block` with [`math::fast`] (which
/// vectorise) and then fixes any point those could not do with `eval` — the same values.
macro_rules! builtin {
    ($name:literal, $expression:literal, |$x:ident| $body:expr) => {
        Builtin {
            name: $name,
            expression: $expression,
            eval: {
                #[inline(always)]
                fn eval($x: f64) -> f64 {
                    use $crate::core::simd::math as m;
                    $body
                }
                eval
            },
            block: {
                fn block(xs: &[f64], out: &mut [f64]) {
                    #[inline(always)]
                    fn eval($x: f64) -> f64 {
                        use $crate::core::simd::math as m;
                        $body
                    }
                    simd::map_to(
                        xs,
                        out,
                        #[inline(always)]
                        |$x| {
                            use $crate::core::simd::math::fast as m;
                            $body
                        },
                    );
                    math::fix_nans(xs, out, eval);
                }
                block
            },
        }
    };
}

/// The built-in functions. An expression whose text (ignoring white space) equals one of these
/// is evaluated by the Rust function instead of the interpreter.
pub const BUILTINS: &[Builtin] = &[
    // One reduction of x instead of two (x and 6x): sin 6x = 2 sin 3x cos 3x with
    // sin 3x = s (3 − 4s²) and cos 3x = c (4c² − 3). Each factor keeps its relative accuracy
    // where it vanishes (s, c are accurate relatively), so g does too, also near π/2 where
    // cos x and sin 6x both go to 0; `the_paper_target_is_accurate` measures it against std
    // (18 ulp, the two-reduction form 15.5).
    builtin!("egsr-fig1", "cos(x)+sin(6*x)^4", |x| {
        let (s, c) = m::sin_cos(x);
        let s6 = 2.0 * (s * (3.0 - 4.0 * (s * s))) * (c * (4.0 * (c * c) - 3.0));
        let q = s6 * s6;
        c + q * q
    }),
    builtin!("cos-sin2", "cos(x)+sin(x)^2", |x| {
        let (s, c) = m::sin_cos(x);
        c + s * s
    }),
    builtin!("x2sinx", "x^2*sin(x)", |x| x * x * m::sin(x)),
    builtin!("xsinx", "x*sin(x)", |x| x * m::sin(x)),
];

#[derive(Clone)]
enum Repr {
    Builtin(&'static Builtin),
    Expr(Expr),
    Closure(Arc<dyn Fn(f64) -> f64 + Send + Sync>),
}

/// A real function of `x` with a display text.
#[derive(Clone)]
pub struct Func {
    text: String,
    repr: Repr,
}

impl fmt::Debug for Func {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Func({:?})", self.text)
    }
}

fn squash(s: &str) -> String {
    s.chars().filter(|c| !c.is_whitespace()).collect()
}

impl Func {
    /// Parses an expression in `x`, or `builtin:NAME`.
    pub fn parse(text: &str) -> Result<Func> {
        check_length(text)?;
        let t = text.trim();
        if let Some(name) = t.strip_prefix("builtin:") {
            let b = BUILTINS
                .iter()
                .find(|b| b.name == name.trim())
                .ok_or_else(|| CoreError::Parse {
                    text: text.to_string(),
                    position: 8,
                    reason: format!(
                        "unknown built-in `{}` (known: {})",
                        shorten(name.trim()),
                        BUILTINS
                            .iter()
                            .map(|b| b.name)
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                })?;
            return Ok(Func {
                text: b.expression.to_string(),
                repr: Repr::Builtin(b),
            });
        }
        let expr = Expr::parse(t)?;
        let key = squash(t);
        if let Some(b) = BUILTINS.iter().find(|b| squash(b.expression) == key) {
            return Ok(Func {
                text: t.to_string(),
                repr: Repr::Builtin(b),
            });
        }
        Ok(Func {
            text: t.to_string(),
            repr: Repr::Expr(expr),
        })
    }

    /// Wraps a Rust closure (for tests, scenes and derived functions).
    pub fn from_fn(
        text: impl Into<String>,
        f: impl Fn(f64) -> f64 + Send + Sync + 'static,
    ) -> Func {
        Func {
            text: text.into(),
            repr: Repr::Closure(Arc::new(f)),
        }
    }

    /// The display text (an expression, or a description).
    pub fn text(&self) -> &str {
        &self.text
    }

    /// Whether evaluation runs through a compiled Rust function rather than the interpreter.
    pub fn is_builtin(&self) -> bool {
        matches!(self.repr, Repr::Builtin(_))
    }

    /// Value at `x`.
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        match &self.repr {
            Repr::Builtin(b) => (b.eval)(x),
            Repr::Expr(e) => e.eval(x),
            Repr::Closure(f) => f(x),
        }
    }

    /// Values at every point of `xs` into `out` (same length): an expression is interpreted
    /// once per block of points, not once per point.
    pub fn eval_block(&self, xs: &[f64], out: &mut [f64], scratch: &mut EvalScratch) {
        match &self.repr {
            Repr::Builtin(b) => (b.block)(xs, out),
            Repr::Expr(e) => e.eval_block(xs, out, scratch),
            Repr::Closure(f) => xs.iter().zip(out.iter_mut()).for_each(|(x, o)| *o = f(*x)),
        }
    }

    /// Checks on a fine grid of `domain` (both end points included) that the function is
    /// finite and, if `non_negative`, ≥ 0; the error names `what` and the first bad x.
    pub fn check_on(&self, domain: &Domain, what: &str, non_negative: bool) -> Result<()> {
        for x in domain.probe_grid(PROBE_POINTS) {
            let v = self.eval(x);
            if !v.is_finite() {
                return Err(CoreError::NonFinite {
                    what: format!("{what} = {}", shorten(&self.text)),
                    x,
                    value: v,
                });
            }
            if non_negative && v < 0.0 {
                return Err(CoreError::Negative {
                    what: format!("{what} = {}", shorten(&self.text)),
                    x,
                    value: v,
                });
            }
        }
        Ok(())
    }
}

/// Points of the grid on which user functions are checked before a job starts.
pub const PROBE_POINTS: usize = 4097;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtins_match_their_expressions() {
        for b in BUILTINS {
            let e = Expr::parse(b.expression).unwrap();
            for i in 0..=100 {
                let x = -3.0 + 0.07 * i as f64;
                let (u, v) = ((b.eval)(x), e.eval(x));
                assert!(
                    (u - v).abs() <= 1e-13 * (1.0 + v.abs()),
                    "{} at {x}",
                    b.name
                );
            }
        }
    }

    /// The paper's target through one reduction and the multiple-angle identities, against
    /// std's cos(x) + sin(6x)⁴ with 6x formed exactly (a double-double, so the reference is
    /// not off by the rounding of 6x), in ulps of |cos x| + sin⁴ 6x (that is g on [0, π/2];
    /// beyond, where g crosses 0, no formula does better than that scale). Measured:
    /// 17.9 ulp, where sin 3x = s (3 − 4s²) cancels; the two-reduction form
    /// cos x + sin(6x)⁴ it replaced measures 15.5 (the rounding of 6x, raised to the 4th
    /// power). A wrong identity (e.g. sin 3x = s (3 − 3s²)) is off by O(1) and fails.
    #[test]
    fn the_paper_target_is_accurate() {
        let b = BUILTINS.iter().find(|b| b.name == "egsr-fig1").unwrap();
        let mut worst = 0.0f64;
        for i in 0..=200_000 {
            let x = -0.5 + 3.0 * i as f64 / 200_000.0;
            let (hi, lo) = (6.0 * x, (6.0f64).mul_add(x, -6.0 * x));
            let s6 = hi.sin() + lo * hi.cos();
            let want = x.cos() + s6.powi(4);
            let scale = x.cos().abs() + s6.powi(4);
            let ulp = f64::EPSILON * scale.max(f64::MIN_POSITIVE);
            worst = worst.max(((b.eval)(x) - want).abs() / ulp);
        }
        assert!(worst <= 24.0, "worst {worst} ulp");
    }

    /// A block gives the point values bit for bit, also where the vector kernels cannot
    /// reduce (|x| beyond `TRIG_LIMIT`, ±∞, NaN) and the second pass takes over, and at
    /// every vector level.
    #[test]
    fn blocks_give_the_point_values() {
        let mut xs: Vec<f64> = (0..3000).map(|i| -7.0 + 0.00471 * i as f64).collect();
        xs.extend([1e7, -3e12, f64::INFINITY, f64::NAN, 0.0, -0.0, 1e-310]);
        let mut exprs: Vec<String> = BUILTINS.iter().map(|b| b.expression.to_string()).collect();
        exprs.push("exp(-x^2)*cos(3*x)^2+0.1".into());
        exprs.push("ln(abs(x)+1)^1.5 + sin(x)*x^3".into());
        for text in exprs {
            let f = Func::parse(&text).unwrap();
            for level in crate::core::simd::Level::available_levels() {
                let mut out = vec![0.0; xs.len()];
                crate::core::simd::with_level(level, || {
                    f.eval_block(&xs, &mut out, &mut EvalScratch::default())
                });
                for (x, v) in xs.iter().zip(&out) {
                    let want = f.eval(*x);
                    assert!(
                        v.to_bits() == want.to_bits() || (v.is_nan() && want.is_nan()),
                        "{text} at {x} ({level}): {v} vs {want}"
                    );
                }
            }
        }
    }

    #[test]
    fn expression_text_picks_builtin() {
        assert!(Func::parse("cos(x) + sin(6*x)^4").unwrap().is_builtin());
        assert!(!Func::parse("cos(x) + sin(5*x)^4").unwrap().is_builtin());
        assert!(Func::parse("builtin:x2sinx").unwrap().is_builtin());
        assert!(Func::parse("builtin:nope").is_err());
    }

    #[test]
    fn check_reports_x() {
        let d = Domain::new(0.0, 1.0).unwrap();
        let f = Func::parse("1/x").unwrap();
        match f.check_on(&d, "g", true) {
            Err(CoreError::NonFinite { x, .. }) => assert_eq!(x, 0.0),
            other => panic!("{other:?}"),
        }
        let f = Func::parse("x-0.5").unwrap();
        match f.check_on(&d, "g", true) {
            Err(CoreError::Negative { x, .. }) => assert!(x < 0.5),
            other => panic!("{other:?}"),
        }
        assert!(Func::parse("x").unwrap().check_on(&d, "g", true).is_ok());
    }
}
