//! How numbers are written in messages, warnings, tables and CSV: the shortest text that
//! reads back to the same f64, in exponent form when it is very small or very large (so
//! that 1e-300 is written `1e-300`, not three hundred digits).

use std::fmt;

/// A number written as [`Num`]'s module explains; `NaN`, `inf` and `-inf` as such.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let a = v.abs();
        if v.is_nan() {
            f.write_str("NaN")
        } else if v.is_infinite() {
            f.write_str(if v > 0.0 { "inf" } else { "-inf" })
        } else if v == 0.0 || (1e-4..1e16).contains(&a) {
            write!(f, "{v}")
        } else {
            write!(f, "{v:e}")
        }
    }
}

/// A count, with powers of ten of a million and more written `10^k`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Count(pub u64);

impl fmt::Display for Count {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        if v >= 1_000_000 {
            let k = v.ilog10();
            if 10u64.pow(k) == v {
                return write!(f, "10^{k}");
            }
        }
        write!(f, "{v}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_and_exact() {
        for (v, s) in [
            (0.0, "0"),
            (1.0, "1"),
            (0.5, "0.5"),
            (1e-300, "1e-300"),
            (-2.5e-7, "-2.5e-7"),
            (1e300, "1e300"),
            (123456.75, "123456.75"),
            (f64::NAN, "NaN"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
        ] {
            assert_eq!(Num(v).to_string(), s);
        }
        for v in [
            1e-320,
            0.1 + 0.2,
            f64::MAX,
            f64::MIN_POSITIVE,
            7.0e15,
            3.3e-5,
        ] {
            let back: f64 = Num(v).to_string().parse().unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{v}");
        }
        assert_eq!(Count(1_000_000_000_000).to_string(), "10^12");
        assert_eq!(Count(4096).to_string(), "4096");
        assert_eq!(Count(2_000_000).to_string(), "2000000");
    }
}
