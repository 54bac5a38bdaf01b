//! The writer of the explainer's draws (the app's Explainer view).

use std::fmt::Write as _;

use crate::core::explainer::Explainer;
use crate::core::num::Num;

/// The explainer's last draw (one row per candidate) and its running histogram (None before
/// the first draw).
pub fn explainer_csv(e: &Explainer) -> Option<String> {
    let d = e.last()?;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# draw {}, M = {}, seed {}, sum of weights {}, estimate {}",
        d.index + 1,
        e.m(),
        e.seed(),
        Num(d.weight_sum),
        Num(d.estimate)
    );
    let _ = writeln!(out, "candidate,x,p,g,w,probability,selected");
    for (j, (c, prob)) in d.candidates.iter().zip(d.probabilities()).enumerate() {
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{}",
            j + 1,
            Num(c.x),
            Num(c.p),
            Num(c.g),
            Num(c.w),
            Num(prob),
            u8::from(d.selected == Some(j))
        );
    }
    let h = e.histogram();
    let _ = writeln!(out, "\nlo,hi,count,density");
    for (k, dens) in e.density().iter().enumerate() {
        let _ = writeln!(
            out,
            "{},{},{},{}",
            Num(h.edge(k)),
            Num(h.edge(k + 1)),
            h.counts()[k],
            Num(*dens)
        );
    }
    Some(out)
}
