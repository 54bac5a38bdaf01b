//! How a limit of the table ([`super`]) is checked, refused, clamped and read from text:
//! the one syntax of counts, and the ranges of counts and of real quantities.

use std::fmt;

use crate::core::error::{CoreError, Result};
use crate::core::num::{Count, Num};
use crate::core::text::shorten;

/// Why a text is not a count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CountError {
    /// Not a number at all.
    NotANumber,
    /// A number, but not a whole one.
    Fraction,
    /// Negative, or beyond u64.
    OutOfU64,
}

/// Reads a count written as 1000000, 1_000_000, 1e6 or 10^6: the one syntax of counts on
/// the command line and in the app.
pub fn parse_count(s: &str) -> std::result::Result<u64, CountError> {
    let t = s.trim().replace('_', "");
    if let Ok(v) = t.parse::<u64>() {
        return Ok(v);
    }
    let v = if let Some((base, exp)) = t.split_once('^') {
        let base: f64 = base.parse().map_err(|_| CountError::NotANumber)?;
        let exp: f64 = exp.parse().map_err(|_| CountError::NotANumber)?;
        base.powf(exp)
    } else {
        t.parse::<f64>().map_err(|_| CountError::NotANumber)?
    };
    if v.is_nan() {
        return Err(CountError::NotANumber);
    }
    if v < 0.0 || v >= u64::MAX as f64 {
        return Err(CountError::OutOfU64);
    }
    if v.fract() != 0.0 {
        return Err(CountError::Fraction);
    }
    Ok(v as u64)
}

/// The allowed range of a count, and why it ends where it does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CountLimit {
    /// The quantity as the user knows it (`M`, `N`, `bins`, …).
    pub name: &'static str,
    pub min: u64,
    pub max: u64,
    /// Why the range ends there, said in the refusal.
    pub why: &'static str,
}

/// The allowed range of a real quantity (seconds, sizes), and why.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RealLimit {
    pub name: &'static str,
    /// Exclusive lower end when `min_exclusive`.
    pub min: f64,
    pub min_exclusive: bool,
    pub max: f64,
    pub why: &'static str,
}

impl CountLimit {
    /// `v` if it lies in the range, else the refusal.
    pub fn check(&self, v: u64) -> Result<u64> {
        if v < self.min || v > self.max {
            Err(self.refuse(Count(v)))
        } else {
            Ok(v)
        }
    }

    /// The refusal of `value` (written as the user gave it, e.g. `-3` or `1e30`).
    pub fn refuse(&self, value: impl fmt::Display) -> CoreError {
        CoreError::OutOfRange {
            name: self.name.to_string(),
            value: value.to_string(),
            range: format!("{} … {}", Count(self.min), Count(self.max)),
            why: self.why.to_string(),
        }
    }

    /// Whether `v` lies in the range.
    pub fn contains(&self, v: u64) -> bool {
        (self.min..=self.max).contains(&v)
    }

    /// `v` moved into the range (for sliders and keys that must stay inside it).
    pub fn clamp(&self, v: u64) -> u64 {
        v.clamp(self.min, self.max)
    }

    /// Reads `text` as a count ([`parse_count`]) within the range; the refusal names the
    /// value (shortened), the range and why. The command line's flags and the app's boxes
    /// both read counts with it.
    pub fn parse(&self, text: &str) -> Result<u64> {
        let shown = shorten(text.trim());
        let not = |message: String| CoreError::NotANumber {
            name: self.name.to_string(),
            message,
        };
        match parse_count(text) {
            Ok(v) => self.check(v),
            Err(CountError::OutOfU64) => Err(self.refuse(shown)),
            Err(CountError::Fraction) => Err(not(format!(
                "{} = {shown} is not a whole number",
                self.name
            ))),
            Err(CountError::NotANumber) => Err(not(format!(
                "`{shown}` is not a count for {} (write 1000000, 1e6, 10^6 or 1_000_000)",
                self.name
            ))),
        }
    }
}

/// Reads `text` as a number (NaN and infinities included) for the quantity `name`, before
/// its range is known (a bandwidth's depends on the problem's domain): the refusal names
/// the quantity as [`RealLimit::parse`]'s does.
pub fn parse_real(name: &str, text: &str) -> Result<f64> {
    text.trim().parse().map_err(|_| CoreError::NotANumber {
        name: name.to_string(),
        message: format!("`{}` is not a number for {name}", shorten(text.trim())),
    })
}

impl RealLimit {
    /// `v` if it is a number in the range, else the refusal.
    pub fn check(&self, v: f64) -> Result<f64> {
        let low_ok = if self.min_exclusive {
            v > self.min
        } else {
            v >= self.min
        };
        if low_ok && v <= self.max {
            Ok(v)
        } else {
            Err(self.refuse(Num(v)))
        }
    }

    /// The refusal of `value`.
    pub fn refuse(&self, value: impl fmt::Display) -> CoreError {
        let open = if self.min_exclusive { "(" } else { "[" };
        CoreError::OutOfRange {
            name: self.name.to_string(),
            value: value.to_string(),
            range: format!("{open}{}, {}]", Num(self.min), Num(self.max)),
            why: self.why.to_string(),
        }
    }

    /// Reads `text` as a number within the range.
    pub fn parse(&self, text: &str) -> Result<f64> {
        self.check(parse_real(self.name, text)?)
    }

    /// `v` moved into the range (NaN goes to the lower end; an excluded lower end is
    /// replaced by the next number above it).
    pub fn clamp(&self, v: f64) -> f64 {
        let lo = if self.min_exclusive {
            self.min.next_up()
        } else {
            self.min
        };
        if v.is_nan() {
            lo
        } else {
            v.clamp(lo, self.max)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::{M, SECONDS};
    use super::*;

    #[test]
    fn counts_are_read_in_one_syntax() {
        assert_eq!(parse_count("1000"), Ok(1000));
        assert_eq!(parse_count("1e6"), Ok(1_000_000));
        assert_eq!(parse_count("10^6"), Ok(1_000_000));
        assert_eq!(parse_count("1_000"), Ok(1000));
        assert_eq!(parse_count("1.5"), Err(CountError::Fraction));
        assert_eq!(parse_count("-3"), Err(CountError::OutOfU64));
        assert_eq!(parse_count("nan"), Err(CountError::NotANumber));
        assert_eq!(parse_count("x"), Err(CountError::NotANumber));
        assert_eq!(
            parse_count("18446744073709551616"),
            Err(CountError::OutOfU64)
        );
        assert_eq!(M.parse("1e10"), Ok(10_000_000_000));
        let e = M.parse("1e11").unwrap_err().to_string();
        assert!(e.contains("M = 10^11") && e.contains("out of range"), "{e}");
        let e = M.parse("2.5").unwrap_err().to_string();
        assert_eq!(e, "M = 2.5 is not a whole number");
        assert!(
            M.parse("many")
                .unwrap_err()
                .to_string()
                .contains("not a count")
        );
        assert_eq!(SECONDS.parse(" 2 "), Ok(2.0));
        assert!(SECONDS.parse("soon").is_err() && SECONDS.parse("1e9").is_err());
    }
}
