//! The cells every writer shares: a number as a CSV cell, a JSON number or a table cell,
//! each empty, `null` or `-` when the number is absent or not finite.

use serde_json::{Value, json};

use crate::core::num::Num;

/// A CSV cell: the number, or empty when it is absent or not finite.
pub fn cell(v: Option<f64>) -> String {
    match v {
        Some(v) if v.is_finite() => Num(v).to_string(),
        _ => String::new(),
    }
}

/// A JSON number, or `null` when absent or not finite (JSON has no NaN or ∞).
pub fn json_num(v: Option<f64>) -> Value {
    match v {
        Some(v) if v.is_finite() => json!(v),
        _ => Value::Null,
    }
}

/// A table cell: `format(v)`, or `-` when absent or not finite.
pub fn or_dash(v: Option<f64>, format: impl Fn(f64) -> String) -> String {
    match v {
        Some(v) if v.is_finite() => format(v),
        _ => "-".into(),
    }
}

/// `v` with `decimals` decimals when that is short (|v| between 1e-4 and 1e16, or 0), else
/// as [`Num`] writes it: never hundreds of digits.
pub fn fixed(v: f64, decimals: usize) -> String {
    let a = v.abs();
    if v == 0.0 || (1e-4..1e16).contains(&a) {
        format!("{v:.decimals$}")
    } else {
        Num(v).to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn absent_numbers() {
        assert_eq!(cell(None), "");
        assert_eq!(cell(Some(f64::INFINITY)), "");
        assert_eq!(cell(Some(1e-300)), "1e-300");
        assert_eq!(json_num(Some(f64::NAN)), Value::Null);
        assert_eq!(or_dash(None, |v| v.to_string()), "-");
        assert_eq!(or_dash(Some(2.5), |v| format!("{v:.1}")), "2.5");
    }
}
