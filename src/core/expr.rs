//! User expressions in one variable `x`, checked with positions and compiled by `exmex`.
//!
//! The text is first read by a small grammar check that reports *where* and *why* it is
//! malformed; a well-formed expression is then rewritten fully parenthesised (so that
//! `-x^2` means `-(x^2)` and `2^-x` works) and compiled by `exmex` for fast evaluation.

use std::fmt;
use std::sync::Arc;

use exmex::prelude::*;
use exmex::{FloatOpsFactory, MakeOperators, Operator};

use super::error::{CoreError, Result};

/// exmex's float operators plus the lower-case constant `pi`.
#[derive(Clone, Debug)]
struct Ops;

impl MakeOperators<f64> for Ops {
    fn make<'a>() -> Vec<Operator<'a, f64>> {
        let mut ops = FloatOpsFactory::<f64>::make();
        ops.push(Operator::make_constant("pi", std::f64::consts::PI));
        ops
    }
}

type Compiled = FlatEx<f64, Ops>;

/// Functions of one argument that expressions may call.
pub const UNARY_FUNCTIONS: &[&str] = &[
    "sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "exp", "ln", "log",
    "log2", "log10", "sqrt", "cbrt", "abs", "floor", "ceil", "round", "signum",
];
/// Functions of two arguments that expressions may call.
pub const BINARY_FUNCTIONS: &[&str] = &["min", "max", "atan2"];
/// Named constants.
pub const CONSTANTS: &[(&str, f64)] = &[
    ("pi", std::f64::consts::PI),
    ("PI", std::f64::consts::PI),
    ("e", std::f64::consts::E),
    ("E", std::f64::consts::E),
];

/// A parsed, compiled expression in `x` (or a constant expression).
#[derive(Clone)]
pub struct Expr {
    text: String,
    compiled: Arc<Compiled>,
    uses_x: bool,
}

impl fmt::Debug for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Expr({:?})", self.text)
    }
}

impl PartialEq for Expr {
    fn eq(&self, other: &Self) -> bool {
        self.text == other.text
    }
}

impl Expr {
    /// Parses `text`; errors say at which character and why.
    pub fn parse(text: &str) -> Result<Expr> {
        let tokens = lex(text)?;
        let mut parser = Parser {
            text,
            tokens: &tokens,
            pos: 0,
            uses_x: false,
        };
        let canonical = parser.expr()?;
        if parser.pos < tokens.len() {
            let t = &tokens[parser.pos];
            return Err(parse_error(
                text,
                t.at,
                format!(
                    "unexpected {} after a complete expression",
                    t.kind.describe()
                ),
            ));
        }
        let compiled = Compiled::parse(&canonical).map_err(|e| CoreError::Parse {
            text: text.to_string(),
            position: 0,
            reason: e.msg().to_string(),
        })?;
        Ok(Expr {
            text: text.trim().to_string(),
            compiled: Arc::new(compiled),
            uses_x: parser.uses_x,
        })
    }

    /// Parses an expression that must not depend on `x` and evaluates it.
    pub fn constant(text: &str) -> Result<f64> {
        let e = Expr::parse(text)?;
        if e.uses_x {
            return Err(parse_error(
                text,
                text.find('x').unwrap_or(0),
                "a number is expected here, not an expression in x".into(),
            ));
        }
        Ok(e.eval(0.0))
    }

    /// The expression as the user wrote it (trimmed).
    pub fn text(&self) -> &str {
        &self.text
    }

    /// Whether the expression depends on `x`.
    pub fn uses_x(&self) -> bool {
        self.uses_x
    }

    /// Value at `x`; NaN if evaluation itself fails.
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        let r = if self.uses_x {
            self.compiled.eval(&[x])
        } else {
            self.compiled.eval(&[])
        };
        r.unwrap_or(f64::NAN)
    }
}

fn parse_error(text: &str, position: usize, reason: String) -> CoreError {
    CoreError::Parse {
        text: text.to_string(),
        position,
        reason,
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Kind {
    Num(f64),
    Ident(String),
    Op(char),
    Open,
    Close,
    Comma,
}

impl Kind {
    fn describe(&self) -> String {
        match self {
            Kind::Num(v) => format!("number {v}"),
            Kind::Ident(s) => format!("`{s}`"),
            Kind::Op(c) => format!("operator `{c}`"),
            Kind::Open => "`(`".into(),
            Kind::Close => "`)`".into(),
            Kind::Comma => "`,`".into(),
        }
    }
}

#[derive(Debug, Clone)]
struct Token {
    kind: Kind,
    /// Character index in the source text.
    at: usize,
}

fn lex(text: &str) -> Result<Vec<Token>> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        let at = i;
        if c.is_ascii_digit() || c == '.' {
            let mut j = i;
            while j < chars.len() && (chars[j].is_ascii_digit() || chars[j] == '.') {
                j += 1;
            }
            // Optional exponent: 1e-3, 2.5E+10 (but not `2e` followed by a name).
            if j < chars.len() && (chars[j] == 'e' || chars[j] == 'E') {
                let mut k = j + 1;
                if k < chars.len() && (chars[k] == '+' || chars[k] == '-') {
                    k += 1;
                }
                if k < chars.len() && chars[k].is_ascii_digit() {
                    while k < chars.len() && chars[k].is_ascii_digit() {
                        k += 1;
                    }
                    j = k;
                }
            }
            let s: String = chars[i..j].iter().collect();
            let v: f64 = s
                .parse()
                .map_err(|_| parse_error(text, at, format!("`{s}` is not a number")))?;
            if !v.is_finite() {
                return Err(parse_error(text, at, format!("`{s}` is too large for f64")));
            }
            out.push(Token {
                kind: Kind::Num(v),
                at,
            });
            i = j;
        } else if c.is_alphabetic() || c == '_' {
            let mut j = i;
            while j < chars.len() && (chars[j].is_alphanumeric() || chars[j] == '_') {
                j += 1;
            }
            let s: String = chars[i..j].iter().collect();
            out.push(Token {
                kind: Kind::Ident(s),
                at,
            });
            i = j;
        } else {
            let kind = match c {
                '+' | '-' | '*' | '/' | '^' => Kind::Op(c),
                '(' => Kind::Open,
                ')' => Kind::Close,
                ',' => Kind::Comma,
                _ => {
                    return Err(parse_error(text, at, format!("unexpected character `{c}`")));
                }
            };
            out.push(Token { kind, at });
            i += 1;
        }
    }
    if out.is_empty() {
        return Err(parse_error(text, 0, "the expression is empty".into()));
    }
    Ok(out)
}

struct Parser<'a> {
    text: &'a str,
    tokens: &'a [Token],
    pos: usize,
    uses_x: bool,
}

impl Parser<'_> {
    fn peek(&self) -> Option<&Kind> {
        self.tokens.get(self.pos).map(|t| &t.kind)
    }

    fn here(&self) -> usize {
        self.tokens
            .get(self.pos)
            .map(|t| t.at)
            .unwrap_or_else(|| self.text.chars().count())
    }

    fn err<T>(&self, reason: impl Into<String>) -> Result<T> {
        Err(parse_error(self.text, self.here(), reason.into()))
    }

    fn expect(&mut self, kind: Kind, what: &str) -> Result<()> {
        if self.peek() == Some(&kind) {
            self.pos += 1;
            Ok(())
        } else {
            match self.peek() {
                Some(k) => {
                    let d = k.describe();
                    self.err(format!("expected {what}, found {d}"))
                }
                None => self.err(format!("expected {what} at the end")),
            }
        }
    }

    fn expr(&mut self) -> Result<String> {
        let mut acc = self.term()?;
        while let Some(Kind::Op(c @ ('+' | '-'))) = self.peek() {
            let c = *c;
            self.pos += 1;
            let rhs = self.term()?;
            acc = format!("({acc}{c}{rhs})");
        }
        Ok(acc)
    }

    fn term(&mut self) -> Result<String> {
        let mut acc = self.unary()?;
        while let Some(Kind::Op(c @ ('*' | '/'))) = self.peek() {
            let c = *c;
            self.pos += 1;
            let rhs = self.unary()?;
            acc = format!("({acc}{c}{rhs})");
        }
        Ok(acc)
    }

    fn unary(&mut self) -> Result<String> {
        match self.peek() {
            Some(Kind::Op('-')) => {
                self.pos += 1;
                let inner = self.unary()?;
                Ok(format!("(0-{inner})"))
            }
            Some(Kind::Op('+')) => {
                self.pos += 1;
                self.unary()
            }
            _ => self.power(),
        }
    }

    fn power(&mut self) -> Result<String> {
        let base = self.atom()?;
        if let Some(Kind::Op('^')) = self.peek() {
            self.pos += 1;
            let exponent = self.unary()?;
            return Ok(format!("({base}^{exponent})"));
        }
        Ok(base)
    }

    fn atom(&mut self) -> Result<String> {
        let Some(kind) = self.peek().cloned() else {
            return self.err("the expression ends where a value is expected");
        };
        match kind {
            Kind::Num(v) => {
                self.pos += 1;
                // Display of f64 never uses exponent notation and round-trips exactly.
                Ok(format!("({v})"))
            }
            Kind::Open => {
                self.pos += 1;
                let inner = self.expr()?;
                self.expect(Kind::Close, "`)`")?;
                Ok(format!("({inner})"))
            }
            Kind::Ident(name) => {
                if name == "x" {
                    self.pos += 1;
                    self.uses_x = true;
                    return Ok("(x)".into());
                }
                if let Some((_, v)) = CONSTANTS.iter().find(|(n, _)| *n == name) {
                    self.pos += 1;
                    return Ok(format!("({v})"));
                }
                let unary = UNARY_FUNCTIONS.contains(&name.as_str());
                let binary = BINARY_FUNCTIONS.contains(&name.as_str());
                if !unary && !binary {
                    return self.err(format!(
                        "unknown name `{name}` (the variable is `x`; functions: {}, {}; constants: pi, e)",
                        UNARY_FUNCTIONS.join(" "),
                        BINARY_FUNCTIONS.join(" ")
                    ));
                }
                self.pos += 1;
                self.expect(Kind::Open, &format!("`(` after `{name}`"))?;
                let a = self.expr()?;
                if binary {
                    self.expect(
                        Kind::Comma,
                        &format!("`,` between the two arguments of `{name}`"),
                    )?;
                    let b = self.expr()?;
                    self.expect(Kind::Close, "`)`")?;
                    Ok(format!("({name}(({a}),({b})))"))
                } else {
                    self.expect(Kind::Close, "`)`")?;
                    Ok(format!("({name}({a}))"))
                }
            }
            other => self.err(format!("expected a value, found {}", other.describe())),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ev(s: &str, x: f64) -> f64 {
        Expr::parse(s).unwrap().eval(x)
    }

    #[test]
    fn arithmetic_and_precedence() {
        assert_eq!(ev("1+2*3", 0.0), 7.0);
        assert_eq!(ev("-x^2", 3.0), -9.0);
        assert_eq!(ev("2^-1", 0.0), 0.5);
        assert_eq!(ev("2^3^2", 0.0), 512.0);
        assert_eq!(ev("8/4/2", 0.0), 1.0);
        assert_eq!(ev("10-4-3", 0.0), 3.0);
        assert_eq!(ev("-(x)*-2", 1.5), 3.0);
        assert!((ev("1.5e-3*x", 2.0) - 3e-3).abs() < 1e-18);
        assert_eq!(ev("1e300", 0.0), 1e300);
    }

    #[test]
    fn functions_and_constants() {
        let x = 0.3_f64;
        let g = ev("cos(x)+sin(6*x)^4", x);
        assert!((g - (x.cos() + (6.0 * x).sin().powi(4))).abs() < 1e-14);
        assert_eq!(ev("min(x, 2)", 5.0), 2.0);
        assert_eq!(ev("max(x, 2*x)", 1.0), 2.0);
        assert!((ev("pi/2", 0.0) - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((ev("ln(e)", 0.0) - 1.0).abs() < 1e-15);
        assert!((ev("log(e^2)", 0.0) - 2.0).abs() < 1e-15);
        assert_eq!(ev("sqrt(abs(-4))", 0.0), 2.0);
        assert!((ev("exp(-x^2/2)", 1.0) - (-0.5f64).exp()).abs() < 1e-15);
        assert!((ev("tan(x)", 0.5) - 0.5f64.tan()).abs() < 1e-15);
    }

    #[test]
    fn errors_say_where() {
        let cases = [
            ("cos(y)", 4, "unknown name"),
            ("x +* 2", 3, "expected a value"),
            ("sin(x", 5, "`)`"),
            ("x)", 1, "unexpected"),
            ("2 $ x", 2, "unexpected character"),
            ("", 0, "empty"),
            ("min(x)", 5, "`,`"),
            ("sin x", 4, "`(`"),
            ("x x", 2, "unexpected"),
        ];
        for (text, at, why) in cases {
            match Expr::parse(text) {
                Err(CoreError::Parse {
                    position, reason, ..
                }) => {
                    assert_eq!(position, at, "{text}: {reason}");
                    assert!(reason.contains(why), "{text}: {reason}");
                }
                other => panic!("{text}: expected a parse error, got {other:?}"),
            }
        }
    }

    #[test]
    fn constants_reject_x() {
        assert!((Expr::constant("pi/2").unwrap() - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!(Expr::constant("x+1").is_err());
    }
}
