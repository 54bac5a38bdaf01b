//! The compiled form of an expression: a postfix tape for a stack machine whose registers
//! are whole blocks of points, so that an expression is interpreted once per block, not once
//! per point. Subexpressions without `x` are folded to constants when compiling, and an
//! operation with a constant operand carries it inline (`x*3` is one step, not two).

use pulp::{Simd, WithSimd};

use super::Node;
use crate::core::simd::{self, math};

/// A function of one argument.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fun1 {
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Sinh,
    Cosh,
    Tanh,
    Asinh,
    Acosh,
    Atanh,
    Exp,
    Ln,
    Log2,
    Log10,
    Sqrt,
    Cbrt,
    Abs,
    Floor,
    Ceil,
    Round,
    Signum,
}

impl Fun1 {
    /// The function called `name` in an expression (`log` is `ln`).
    pub fn from_name(name: &str) -> Option<Fun1> {
        use Fun1::*;
        Some(match name {
            "sin" => Sin,
            "cos" => Cos,
            "tan" => Tan,
            "asin" => Asin,
            "acos" => Acos,
            "atan" => Atan,
            "sinh" => Sinh,
            "cosh" => Cosh,
            "tanh" => Tanh,
            "asinh" => Asinh,
            "acosh" => Acosh,
            "atanh" => Atanh,
            "exp" => Exp,
            "ln" | "log" => Ln,
            "log2" => Log2,
            "log10" => Log10,
            "sqrt" => Sqrt,
            "cbrt" => Cbrt,
            "abs" => Abs,
            "floor" => Floor,
            "ceil" => Ceil,
            "round" => Round,
            "signum" => Signum,
            _ => return None,
        })
    }

    /// The value at `a`: sin, cos, exp and ln by the vector kernels of
    /// [`simd::math`](crate::core::simd::math) (within 2 ulp of std), the others as the f64
    /// method of the same name computes them.
    #[inline(always)]
    pub fn apply(self, a: f64) -> f64 {
        use Fun1::*;
        match self {
            Sin => math::sin(a),
            Cos => math::cos(a),
            Tan => a.tan(),
            Asin => a.asin(),
            Acos => a.acos(),
            Atan => a.atan(),
            Sinh => a.sinh(),
            Cosh => a.cosh(),
            Tanh => a.tanh(),
            Asinh => a.asinh(),
            Acosh => a.acosh(),
            Atanh => a.atanh(),
            Exp => math::exp(a),
            Ln => math::ln(a),
            Log2 => a.log2(),
            Log10 => a.log10(),
            Sqrt => a.sqrt(),
            Cbrt => a.cbrt(),
            Abs => a.abs(),
            Floor => a.floor(),
            Ceil => a.ceil(),
            Round => a.round(),
            Signum => a.signum(),
        }
    }
}

/// A function of two arguments.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fun2 {
    Min,
    Max,
    Atan2,
}

impl Fun2 {
    /// The function called `name` in an expression.
    pub fn from_name(name: &str) -> Option<Fun2> {
        Some(match name {
            "min" => Fun2::Min,
            "max" => Fun2::Max,
            "atan2" => Fun2::Atan2,
            _ => return None,
        })
    }

    /// The value at (a, b).
    #[inline(always)]
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            Fun2::Min => a.min(b),
            Fun2::Max => a.max(b),
            Fun2::Atan2 => a.atan2(b),
        }
    }
}

/// A binary arithmetic operation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bin {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    Fun(Fun2),
}

impl Bin {
    #[inline(always)]
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            Bin::Add => a + b,
            Bin::Sub => a - b,
            Bin::Mul => a * b,
            Bin::Div => a / b,
            Bin::Pow => pow(a, b),
            Bin::Fun(f) => f.apply(a, b),
        }
    }

    /// Whether a ∘ b is b ∘ a bit for bit (min and max are not: they may return either
    /// zero of min(−0, +0)).
    fn commutes(self) -> bool {
        matches!(self, Bin::Add | Bin::Mul)
    }
}

/// a^b: a·a for b = 2 (the same value as `powf`, faster), `powf` for other integer b (so
/// that 2^9 is 512 and (−2)^3 is −8 exactly), the vector kernel [`math::pow`] otherwise.
#[inline(always)]
pub fn pow(a: f64, b: f64) -> f64 {
    if b == 2.0 {
        a * a
    } else if b == b.trunc() {
        a.powf(b)
    } else {
        math::pow(a, b)
    }
}

/// One step of the tape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Op {
    /// Push a constant.
    Const(f64),
    /// Push the points.
    X,
    /// Negate the top.
    Neg,
    /// Apply a function to the top.
    F1(Fun1),
    /// Pop b, then replace the top a by a ∘ b.
    Bin(Bin),
    /// Replace the top a by a ∘ c.
    BinC(Bin, f64),
    /// Replace the top b by c ∘ b.
    CBin(f64, Bin),
}

/// A compiled expression.
#[derive(Debug, Clone, PartialEq)]
pub struct Tape {
    ops: Vec<Op>,
    /// Registers the tape needs at most.
    stack: usize,
    uses_x: bool,
}

/// A value known when compiling, or code that computes it.
enum Compiled {
    Const(f64),
    Code,
}

impl Tape {
    /// Compiles the tree `nodes` rooted at `root` (children before parents, as the parser
    /// pushes them), iteratively: the tree's depth costs no stack here.
    pub fn compile(nodes: &[Node], root: usize) -> Tape {
        // Post-order walk with an explicit stack of (node, children done).
        let mut ops = Vec::with_capacity(nodes.len());
        let mut results: Vec<Compiled> = Vec::new();
        let mut work: Vec<(usize, bool)> = vec![(root, false)];
        // Where each pending Code result starts in `ops` is not needed: constants are only
        // ever at the end of `ops` when they are pending, so they can be popped back out.
        while let Some((id, done)) = work.pop() {
            let node = nodes[id];
            if !done {
                work.push((id, true));
                match node {
                    Node::Num(_) | Node::X => {}
                    Node::Neg(a) | Node::Call1(_, a) => work.push((a, false)),
                    Node::Add(a, b)
                    | Node::Sub(a, b)
                    | Node::Mul(a, b)
                    | Node::Div(a, b)
                    | Node::Pow(a, b)
                    | Node::Call2(_, a, b) => {
                        work.push((b, false));
                        work.push((a, false));
                    }
                }
                continue;
            }
            let r = match node {
                Node::Num(v) => Compiled::Const(v),
                Node::X => {
                    ops.push(Op::X);
                    Compiled::Code
                }
                Node::Neg(_) => match results.pop() {
                    Some(Compiled::Const(v)) => Compiled::Const(-v),
                    _ => {
                        ops.push(Op::Neg);
                        Compiled::Code
                    }
                },
                Node::Call1(f, _) => match results.pop() {
                    Some(Compiled::Const(v)) => Compiled::Const(f.apply(v)),
                    _ => {
                        ops.push(Op::F1(f));
                        Compiled::Code
                    }
                },
                Node::Add(..)
                | Node::Sub(..)
                | Node::Mul(..)
                | Node::Div(..)
                | Node::Pow(..)
                | Node::Call2(..) => {
                    let op = match node {
                        Node::Add(..) => Bin::Add,
                        Node::Sub(..) => Bin::Sub,
                        Node::Mul(..) => Bin::Mul,
                        Node::Div(..) => Bin::Div,
                        Node::Pow(..) => Bin::Pow,
                        Node::Call2(f, ..) => Bin::Fun(f),
                        _ => unreachable!("matched above"),
                    };
                    let b = results.pop();
                    let a = results.pop();
                    match (a, b) {
                        (Some(Compiled::Const(x)), Some(Compiled::Const(y))) => {
                            Compiled::Const(op.apply(x, y))
                        }
                        (Some(Compiled::Code), Some(Compiled::Const(c))) => {
                            ops.push(Op::BinC(op, c));
                            Compiled::Code
                        }
                        (Some(Compiled::Const(c)), Some(Compiled::Code)) => {
                            ops.push(if op.commutes() {
                                Op::BinC(op, c)
                            } else {
                                Op::CBin(c, op)
                            });
                            Compiled::Code
                        }
                        _ => {
                            ops.push(Op::Bin(op));
                            Compiled::Code
                        }
                    }
                }
            };
            results.push(r);
        }
        if let Some(Compiled::Const(v)) = results.pop() {
            ops.push(Op::Const(v));
        }
        let mut depth = 0usize;
        let mut stack = 0usize;
        for op in &ops {
            match op {
                Op::Const(_) | Op::X => depth += 1,
                Op::Bin(_) => depth -= 1,
                _ => {}
            }
            stack = stack.max(depth);
        }
        let uses_x = ops.iter().any(|o| matches!(o, Op::X));
        Tape { ops, stack, uses_x }
    }

    /// Whether the expression depends on x.
    pub fn uses_x(&self) -> bool {
        self.uses_x
    }

    /// Steps of the tape.
    pub fn len(&self) -> usize {
        self.ops.len()
    }

    /// Whether the tape is empty (never, for a parsed expression).
    pub fn is_empty(&self) -> bool {
        self.ops.is_empty()
    }

    /// The value at one point.
    pub fn eval(&self, x: f64) -> f64 {
        const INLINE: usize = 16;
        if self.stack <= INLINE {
            let mut regs = [0.0f64; INLINE];
            self.run(&mut regs, x)
        } else {
            let mut regs = vec![0.0f64; self.stack];
            self.run(&mut regs, x)
        }
    }

    fn run(&self, regs: &mut [f64], x: f64) -> f64 {
        let mut sp = 0usize;
        for op in &self.ops {
            match *op {
                Op::Const(c) => {
                    regs[sp] = c;
                    sp += 1;
                }
                Op::X => {
                    regs[sp] = x;
                    sp += 1;
                }
                Op::Neg => regs[sp - 1] = -regs[sp - 1],
                Op::F1(f) => regs[sp - 1] = f.apply(regs[sp - 1]),
                Op::Bin(b) => {
                    sp -= 1;
                    regs[sp - 1] = b.apply(regs[sp - 1], regs[sp]);
                }
                Op::BinC(b, c) => regs[sp - 1] = b.apply(regs[sp - 1], c),
                Op::CBin(c, b) => regs[sp - 1] = b.apply(c, regs[sp - 1]),
            }
        }
        regs[0]
    }

    /// The values at every point of `xs` into `out` (same length), a block at a time, each
    /// block's loops compiled for the machine's widest vector units ([`simd::dispatch`]).
    pub fn eval_block(&self, xs: &[f64], out: &mut [f64], scratch: &mut Scratch) {
        debug_assert_eq!(xs.len(), out.len());
        if scratch.regs.len() < self.stack * BLOCK {
            scratch.regs.resize(self.stack * BLOCK, 0.0);
        }
        struct Run<'a> {
            tape: &'a Tape,
            xs: &'a [f64],
            out: &'a mut [f64],
            regs: &'a mut [f64],
        }
        impl WithSimd for Run<'_> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: Simd>(self, _: S) {
                for (xs, out) in self.xs.chunks(BLOCK).zip(self.out.chunks_mut(BLOCK)) {
                    self.tape.run_block(xs, out, self.regs);
                }
            }
        }
        simd::dispatch(Run {
            tape: self,
            xs,
            out,
            regs: &mut scratch.regs,
        });
    }

    #[inline(always)]
    fn run_block(&self, xs: &[f64], out: &mut [f64], regs: &mut [f64]) {
        let n = xs.len();
        let mut sp = 0usize;
        for op in &self.ops {
            match *op {
                Op::Const(c) => {
                    regs[sp * BLOCK..sp * BLOCK + n].fill(c);
                    sp += 1;
                }
                Op::X => {
                    regs[sp * BLOCK..sp * BLOCK + n].copy_from_slice(xs);
                    sp += 1;
                }
                Op::Neg => regs[(sp - 1) * BLOCK..][..n]
                    .iter_mut()
                    .for_each(|v| *v = -*v),
                Op::F1(f) => apply_fun1(f, &mut regs[(sp - 1) * BLOCK..][..n]),
                Op::Bin(b) => {
                    sp -= 1;
                    let (lo, hi) = regs.split_at_mut(sp * BLOCK);
                    let a = &mut lo[(sp - 1) * BLOCK..][..n];
                    let bv = &hi[..n];
                    apply_bin(b, a, bv);
                }
                Op::BinC(b, c) => {
                    let a = &mut regs[(sp - 1) * BLOCK..][..n];
                    match b {
                        Bin::Add => a.iter_mut().for_each(|v| *v += c),
                        Bin::Sub => a.iter_mut().for_each(|v| *v -= c),
                        Bin::Mul => a.iter_mut().for_each(|v| *v *= c),
                        Bin::Div => a.iter_mut().for_each(|v| *v /= c),
                        Bin::Pow if c == 2.0 => a.iter_mut().for_each(|v| *v *= *v),
                        Bin::Pow if c == c.trunc() => a.iter_mut().for_each(|v| *v = v.powf(c)),
                        Bin::Pow => math::pow_block(a, c),
                        Bin::Fun(f) => a.iter_mut().for_each(|v| *v = f.apply(*v, c)),
                    }
                }
                Op::CBin(c, b) => {
                    let a = &mut regs[(sp - 1) * BLOCK..][..n];
                    match b {
                        Bin::Sub => a.iter_mut().for_each(|v| *v = c - *v),
                        Bin::Div => a.iter_mut().for_each(|v| *v = c / *v),
                        _ => a.iter_mut().for_each(|v| *v = b.apply(c, *v)),
                    }
                }
            }
        }
        out.copy_from_slice(&regs[..n]);
    }
}

/// A function of one argument over a block in place, each case its own loop (so that the
/// kernels' loops vectorise).
#[inline(always)]
fn apply_fun1(f: Fun1, a: &mut [f64]) {
    match f {
        Fun1::Sin => math::sin_block(a),
        Fun1::Cos => math::cos_block(a),
        Fun1::Exp => a.iter_mut().for_each(|v| *v = math::exp(*v)),
        Fun1::Ln => a.iter_mut().for_each(|v| *v = math::ln(*v)),
        Fun1::Sqrt => a.iter_mut().for_each(|v| *v = v.sqrt()),
        Fun1::Abs => a.iter_mut().for_each(|v| *v = v.abs()),
        _ => a.iter_mut().for_each(|v| *v = f.apply(*v)),
    }
}

#[inline(always)]
fn apply_bin(b: Bin, a: &mut [f64], bv: &[f64]) {
    match b {
        Bin::Add => a.iter_mut().zip(bv).for_each(|(x, y)| *x += y),
        Bin::Sub => a.iter_mut().zip(bv).for_each(|(x, y)| *x -= y),
        Bin::Mul => a.iter_mut().zip(bv).for_each(|(x, y)| *x *= y),
        Bin::Div => a.iter_mut().zip(bv).for_each(|(x, y)| *x /= y),
        Bin::Pow => a.iter_mut().zip(bv).for_each(|(x, y)| *x = pow(*x, *y)),
        Bin::Fun(f) => a.iter_mut().zip(bv).for_each(|(x, y)| *x = f.apply(*x, *y)),
    }
}

/// Points per register of [`Tape::eval_block`].
pub const BLOCK: usize = 256;

/// Registers reused between calls of [`Tape::eval_block`] (one per thread).
#[derive(Debug, Default, Clone)]
pub struct Scratch {
    regs: Vec<f64>,
}
