//! User expressions in one variable `x`: parsed with positioned errors, compiled to a small
//! stack tape ([`tape`]) and evaluated a block of points at a time.
//!
//! Preparing an expression is linear in its length: one pass of the lexer, one recursive
//! descent whose depth is bounded by [`limits::EXPRESSION_NESTING`] (parentheses, function
//! calls and powers; runs of signs are folded without recursion), and one pass of the
//! compiler. The length is bounded by [`limits::EXPRESSION_CHARS`]. Every refusal says at
//! which character and why.
//!
//! Semantics: `+ - * /` and `^` (right-associative, binding tighter than a leading sign, so
//! `-x^2` = −(x²) and `2^-x` works), the functions of [`UNARY_FUNCTIONS`] and
//! [`BINARY_FUNCTIONS`] with the meaning of the f64 methods of the same names (`log` is the
//! natural logarithm), and the constants of [`CONSTANTS`].

pub mod tape;

use std::fmt;
use std::sync::Arc;

use super::error::{CoreError, Result};
use super::limits;
use super::text::shorten;
use tape::{Fun1, Fun2, Tape};

/// Functions of one argument that expressions may call.
pub const UNARY_FUNCTIONS: &[&str] = &[
    "sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "asinh", "acosh", "atanh",
    "exp", "ln", "log", "log2", "log10", "sqrt", "cbrt", "abs", "floor", "ceil", "round", "signum",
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
    tape: Arc<Tape>,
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

/// Refuses a text longer than [`limits::EXPRESSION_CHARS`], counted as given (before any
/// trimming: spaces count too).
pub fn check_length(text: &str) -> Result<()> {
    let chars = text.chars().count();
    if chars > limits::EXPRESSION_CHARS.max as usize {
        return Err(parse_error(
            text,
            limits::EXPRESSION_CHARS.max as usize,
            format!(
                "the expression has {chars} characters, more than the limit of {} ({})",
                limits::EXPRESSION_CHARS.max,
                limits::EXPRESSION_CHARS.why
            ),
        ));
    }
    Ok(())
}

impl Expr {
    /// Parses `text`; errors say at which character and why.
    pub fn parse(text: &str) -> Result<Expr> {
        check_length(text)?;
        let tokens = lex(text)?;
        let mut parser = Parser {
            text,
            tokens: &tokens,
            pos: 0,
            depth: 0,
            nodes: Vec::with_capacity(tokens.len()),
        };
        let root = parser.expr()?;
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
        let tape = Tape::compile(&parser.nodes, root);
        Ok(Expr {
            text: text.trim().to_string(),
            tape: Arc::new(tape),
        })
    }

    /// Parses an expression that must not depend on `x` and evaluates it.
    pub fn constant(text: &str) -> Result<f64> {
        let e = Expr::parse(text)?;
        if e.uses_x() {
            return Err(parse_error(
                text,
                text.chars().position(|c| c == 'x').unwrap_or(0),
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
        self.tape.uses_x()
    }

    /// The compiled form.
    pub fn tape(&self) -> &Tape {
        &self.tape
    }

    /// Value at `x` (NaN or ±∞ where the arithmetic gives it).
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        self.tape.eval(x)
    }

    /// Values at every point of `xs` into `out` (same length).
    pub fn eval_block(&self, xs: &[f64], out: &mut [f64], scratch: &mut tape::Scratch) {
        self.tape.eval_block(xs, out, scratch)
    }
}

fn parse_error(text: &str, position: usize, reason: String) -> CoreError {
    CoreError::Parse {
        text: text.to_string(),
        position,
        reason,
    }
}

/// A node of the parsed expression; children are indices into the node list.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Node {
    Num(f64),
    X,
    Neg(usize),
    Add(usize, usize),
    Sub(usize, usize),
    Mul(usize, usize),
    Div(usize, usize),
    Pow(usize, usize),
    Call1(Fun1, usize),
    Call2(Fun2, usize, usize),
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
            Kind::Num(v) => format!("number {}", super::num::Num(*v)),
            Kind::Ident(s) => format!("`{}`", shorten(s)),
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
                .map_err(|_| parse_error(text, at, format!("`{}` is not a number", shorten(&s))))?;
            if !v.is_finite() {
                return Err(parse_error(
                    text,
                    at,
                    format!("`{}` is too large for f64", shorten(&s)),
                ));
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
    /// Open parentheses, function calls and powers around the current token.
    depth: usize,
    nodes: Vec<Node>,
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

    fn push(&mut self, n: Node) -> usize {
        self.nodes.push(n);
        self.nodes.len() - 1
    }

    /// Enters one more level of nesting at the current token, or refuses.
    fn enter(&mut self) -> Result<()> {
        self.depth += 1;
        if self.depth > limits::EXPRESSION_NESTING.max as usize {
            return self.err(format!(
                "nesting deeper than {} levels of parentheses, function calls and powers ({})",
                limits::EXPRESSION_NESTING.max,
                limits::EXPRESSION_NESTING.why
            ));
        }
        Ok(())
    }

    fn leave(&mut self) {
        self.depth -= 1;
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

    fn expr(&mut self) -> Result<usize> {
        let mut acc = self.term()?;
        while let Some(Kind::Op(c @ ('+' | '-'))) = self.peek() {
            let c = *c;
            self.pos += 1;
            let rhs = self.term()?;
            acc = self.push(if c == '+' {
                Node::Add(acc, rhs)
            } else {
                Node::Sub(acc, rhs)
            });
        }
        Ok(acc)
    }

    fn term(&mut self) -> Result<usize> {
        let mut acc = self.unary()?;
        while let Some(Kind::Op(c @ ('*' | '/'))) = self.peek() {
            let c = *c;
            self.pos += 1;
            let rhs = self.unary()?;
            acc = self.push(if c == '*' {
                Node::Mul(acc, rhs)
            } else {
                Node::Div(acc, rhs)
            });
        }
        Ok(acc)
    }

    /// Leading signs (any number, folded without recursion), then a power.
    fn unary(&mut self) -> Result<usize> {
        let mut negative = false;
        while let Some(Kind::Op(c @ ('+' | '-'))) = self.peek() {
            negative ^= *c == '-';
            self.pos += 1;
        }
        let inner = self.power()?;
        Ok(if negative {
            self.push(Node::Neg(inner))
        } else {
            inner
        })
    }

    fn power(&mut self) -> Result<usize> {
        let base = self.atom()?;
        if let Some(Kind::Op('^')) = self.peek() {
            self.pos += 1;
            self.enter()?;
            let exponent = self.unary()?;
            self.leave();
            return Ok(self.push(Node::Pow(base, exponent)));
        }
        Ok(base)
    }

    fn atom(&mut self) -> Result<usize> {
        let Some(kind) = self.peek().cloned() else {
            return self.err("the expression ends where a value is expected");
        };
        match kind {
            Kind::Num(v) => {
                self.pos += 1;
                Ok(self.push(Node::Num(v)))
            }
            Kind::Open => {
                self.enter()?;
                self.pos += 1;
                let inner = self.expr()?;
                self.expect(Kind::Close, "`)`")?;
                self.leave();
                Ok(inner)
            }
            Kind::Ident(name) => {
                if name == "x" {
                    self.pos += 1;
                    return Ok(self.push(Node::X));
                }
                if let Some((_, v)) = CONSTANTS.iter().find(|(n, _)| *n == name) {
                    self.pos += 1;
                    return Ok(self.push(Node::Num(*v)));
                }
                let unary = Fun1::from_name(&name);
                let binary = Fun2::from_name(&name);
                if unary.is_none() && binary.is_none() {
                    return self.err(format!(
                        "unknown name `{}` (the variable is `x`; functions: {}, {}; constants: pi, e)",
                        shorten(&name),
                        UNARY_FUNCTIONS.join(" "),
                        BINARY_FUNCTIONS.join(" ")
                    ));
                }
                self.enter()?;
                self.pos += 1;
                self.expect(Kind::Open, &format!("`(` after `{}`", shorten(&name)))?;
                let a = self.expr()?;
                let node = if let Some(f) = binary {
                    self.expect(
                        Kind::Comma,
                        &format!("`,` between the two arguments of `{}`", shorten(&name)),
                    )?;
                    let b = self.expr()?;
                    Node::Call2(f, a, b)
                } else if let Some(f) = unary {
                    Node::Call1(f, a)
                } else {
                    unreachable!("one of the two was found above")
                };
                self.expect(Kind::Close, "`)`")?;
                self.leave();
                Ok(self.push(node))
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
        assert_eq!(ev("--x", 2.0), 2.0);
        assert_eq!(ev("-+-x", 2.0), 2.0);
        assert_eq!(ev("x - -x", 2.0), 4.0);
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
        assert_eq!(ev("atan2(1, x)", 1.0), 1f64.atan2(1.0));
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

    fn position_of(text: &str) -> (usize, String) {
        match Expr::parse(text) {
            Err(CoreError::Parse {
                position, reason, ..
            }) => (position, reason),
            other => panic!("expected a parse error, got {other:?}"),
        }
    }

    #[test]
    fn nesting_and_length_are_limited_with_a_position() {
        let max = limits::EXPRESSION_NESTING.max as usize;
        let ok = format!("{}x{}", "(".repeat(max), ")".repeat(max));
        assert_eq!(ev(&ok, 2.0), 2.0);
        let deep = format!("{}x{}", "(".repeat(8000), ")".repeat(8000));
        let (at, why) = position_of(&deep[..limits::EXPRESSION_CHARS.max as usize]);
        assert_eq!(at, max, "{why}");
        assert!(why.contains("nesting"), "{why}");
        let powers = vec!["x"; 200].join("^");
        let (at, why) = position_of(&powers);
        assert!(why.contains("nesting") && at > 0, "{why}");
        let calls = format!("{}x{}", "sin(".repeat(100), ")".repeat(100));
        assert!(position_of(&calls).1.contains("nesting"));
        let long = "x+".repeat(6000) + "x";
        let (at, why) = position_of(&long);
        assert_eq!(at, limits::EXPRESSION_CHARS.max as usize);
        assert!(why.contains("characters"), "{why}");
        // A long run of signs is folded, not nested.
        let signs = format!("{}x", "-".repeat(9_001));
        assert_eq!(ev(&signs, 2.0), -2.0);
        // The error message of a long expression is an excerpt.
        let e = Expr::parse(&long).unwrap_err().to_string();
        assert!(e.len() < 400, "{e}");
    }

    #[test]
    fn preparing_is_linear_in_length() {
        // 3000 terms: the earlier compiler (nested text, then exmex) took seconds here.
        let text = vec!["x"; 3000].join("+");
        assert!(text.len() < limits::EXPRESSION_CHARS.max as usize);
        let e = Expr::parse(&text).unwrap();
        assert_eq!(e.eval(0.5), 1500.0);
        // Two steps per term (push x, add): the tape grows with the text, nothing else does.
        assert_eq!(e.tape().len(), 2 * 3000 - 1);
    }
}
