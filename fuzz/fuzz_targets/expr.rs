//! The expression parser and compiler on arbitrary text: a parse error with a position
//! inside the text, or an expression that evaluates (point and block) without panicking.
#![no_main]

use libfuzzer_sys::fuzz_target;
use ris_lab::core::{CoreError, Expr};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match Expr::parse(text) {
        Ok(e) => {
            let xs = [-1.0, 0.0, 0.5, 1e300];
            let mut out = [0.0; 4];
            e.eval_block(&xs, &mut out, &mut Default::default());
            for (x, o) in xs.iter().zip(out) {
                let v = e.eval(*x);
                assert!(v.to_bits() == o.to_bits() || (v.is_nan() && o.is_nan()));
            }
        }
        Err(CoreError::Parse { position, .. }) => assert!(position <= text.chars().count()),
        Err(other) => panic!("not a parse error: {other:?}"),
    }
});
