//! The integration / sampling interval [a, b].

use serde::{Deserialize, Serialize};

use super::error::{CoreError, Result};
use super::expr::Expr;
use super::num::Num;
use super::text::shorten;

/// Narrowest domain: densities on it stay below 1e300.
pub const MIN_WIDTH: f64 = 1e-300;

/// Fewest f64 values a domain must hold.
pub const MIN_ULPS: f64 = 256.0;

/// A finite interval [a, b] with a < b, wide enough to hold [`MIN_ULPS`] f64 values and at
/// least [`MIN_WIDTH`] wide.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Domain {
    a: f64,
    b: f64,
}

impl Domain {
    /// The interval [a, b]; both finite, a < b.
    pub fn new(a: f64, b: f64) -> Result<Domain> {
        let bad = |reason: &str| CoreError::Domain {
            a,
            b,
            reason: reason.to_string(),
        };
        if !a.is_finite() || !b.is_finite() {
            return Err(bad("both ends must be finite numbers"));
        }
        if a >= b {
            return Err(bad("the lower end must be below the upper end"));
        }
        let width = b - a;
        if !width.is_finite() {
            return Err(bad("the width b - a overflows"));
        }
        if width < MIN_WIDTH {
            return Err(bad(&format!(
                "the width {} is below {} (densities on it, such as 1/width, would overflow)",
                Num(width),
                Num(MIN_WIDTH)
            )));
        }
        let m = a.abs().max(b.abs());
        let ulp = m.next_up() - m;
        if width < MIN_ULPS * ulp {
            return Err(bad(&format!(
                "only {} f64 values lie in it (spacing {} near {}); at least {} are needed to \
                 sample and integrate on it",
                (width / ulp).round(),
                Num(ulp),
                Num(m),
                MIN_ULPS
            )));
        }
        Ok(Domain { a, b })
    }

    /// Parses `A,B` where A and B are constant expressions (`0,pi/2`).
    pub fn parse(text: &str) -> Result<Domain> {
        let (a, b) = split_pair(text).ok_or_else(|| {
            CoreError::parameter(
                "domain",
                format!("`{}` is not of the form A,B", shorten(text)),
            )
        })?;
        let end = |t: &str, which: &str| {
            Expr::constant(t)
                .map_err(|e| CoreError::parameter("domain", format!("{which} end: {e}")))
        };
        Domain::new(end(a, "lower")?, end(b, "upper")?)
    }

    /// Lower end.
    pub fn a(&self) -> f64 {
        self.a
    }

    /// Upper end.
    pub fn b(&self) -> f64 {
        self.b
    }

    /// b − a.
    pub fn width(&self) -> f64 {
        self.b - self.a
    }

    /// Whether a ≤ x ≤ b.
    pub fn contains(&self, x: f64) -> bool {
        x >= self.a && x <= self.b
    }

    /// `n` ≥ 2 equally spaced points from a to b inclusive.
    pub fn probe_grid(&self, n: usize) -> impl Iterator<Item = f64> + '_ {
        let n = n.max(2);
        let h = self.width() / (n - 1) as f64;
        (0..n).map(move |i| {
            if i == n - 1 {
                self.b
            } else {
                self.a + h * i as f64
            }
        })
    }
}

/// Splits `A,B` at the top-level comma (commas inside parentheses belong to A or B).
pub fn split_pair(text: &str) -> Option<(&str, &str)> {
    let mut depth = 0i32;
    let mut at = None;
    for (i, c) in text.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => depth -= 1,
            ',' if depth == 0 => {
                if at.is_some() {
                    return None;
                }
                at = Some(i);
            }
            _ => {}
        }
    }
    let i = at?;
    Some((text[..i].trim(), text[i + 1..].trim()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_expressions() {
        let d = Domain::parse("0, pi/2").unwrap();
        assert_eq!(d.a(), 0.0);
        assert!((d.b() - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!(Domain::parse("max(0,1),2").is_ok());
    }

    #[test]
    fn rejects_bad() {
        assert!(Domain::parse("1,1").is_err());
        assert!(Domain::parse("2,1").is_err());
        assert!(Domain::parse("1").is_err());
        assert!(Domain::parse("0,1,2").is_err());
        assert!(Domain::parse("0,1/0").is_err());
        assert!(Domain::new(-1e308, 1e308).is_err());
        assert!(Domain::parse("0,y").is_err());
        // Too narrow for f64: subnormal widths, and a width of a few ulps.
        let e = Domain::parse("1e-320,2e-320").unwrap_err().to_string();
        assert!(e.contains("1e-320") && e.contains("below"), "{e}");
        let e = Domain::new(1.0, 1.0 + 8.0 * f64::EPSILON)
            .unwrap_err()
            .to_string();
        assert!(e.contains("f64 values"), "{e}");
        assert!(Domain::new(1.0, 1.0 + 1e-12).is_ok());
    }
}
