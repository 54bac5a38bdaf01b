//! The guide's learned proposal, and guided candidates: each pixel's alias table over its
//! cells, and candidates drawn from its mixture with the power proposal and weighted by
//! the guided target g · Ṽ over the mixture's exact density.

use rayon::prelude::*;

use super::{Guide, PixelGuide, cell};
use crate::core::sampling::AliasTable;
use crate::core::scene::geometry::{Point, RECEIVER_NORMAL, geometry};
use crate::core::scene::lights::{Candidates, Prepared};

/// Every pixel's learned proposal from the guide's current estimates (None where all of a
/// pixel's weights are 0).
pub(super) fn rebuild(guide: &Guide, p: &Prepared) -> Vec<Option<AliasTable>> {
    (0..guide.pixels)
        .into_par_iter()
        .map_init(Vec::new, |weights, i| {
            cell_weights(p, guide.x(i), guide.pixel(i), weights);
            let total: f64 = weights.iter().sum();
            (total > 0.0 && total.is_finite()).then(|| AliasTable::new(weights))
        })
        .collect()
}

/// The weights of a learned proposal at receiver point x from its pixel's guide into `out`:
/// each cell's Ṽ × g at its centre × its length, about the cell's share of the shadowed
/// integrand.
fn cell_weights(p: &Prepared, x: Point, g: PixelGuide<'_>, out: &mut Vec<f64>) {
    out.clear();
    let bins = g.bins();
    for (li, l) in p.lights.iter().enumerate() {
        let length = l.length / bins as f64;
        for b in 0..bins {
            let t = (b as f64 + 0.5) / bins as f64;
            let e = g.visibility_of_cell(li * bins + b);
            out.push(e * l.scale * geometry(x, RECEIVER_NORMAL, l.point(t), l.normal) * length);
        }
    }
}

/// Guided candidates of receiver point x at the uniform pairs `c.pairs`, with resampling
/// weights w = g · Ṽ / (the candidates' density). Without a learned table (before the
/// first rebuild, or with a defensive share of 1) they are the power proposal's, weighted by
/// Ṽ; with one, see [`learned`].
pub(crate) fn guided_candidates(p: &Prepared, x: Point, c: &mut Candidates, g: PixelGuide<'_>) {
    if let Some(table) = g.proposal {
        return learned(p, x, c, g, table);
    }
    p.power_candidates(x, c);
    for (j, w) in c.ws.iter_mut().enumerate() {
        *w *= g.visibility(c.lights[j], c.pairs[2 * j + 1]);
    }
}

/// Candidates from the mixture of the power proposal (share d, the defensive share) and the
/// learned proposal `table` over the guide's cells (a cell, then a uniform place in it).
/// A candidate's place t is written back into its pair, and its weight is g · Ṽ over the
/// mixture's density at y, d · L_e/Φ + (1 − d) · P(cell) · bins / length.
fn learned(p: &Prepared, x: Point, c: &mut Candidates, g: PixelGuide<'_>, table: &AliasTable) {
    let n = c.pairs.len() / 2;
    c.lights.resize(n, 0);
    c.ys.resize(n, [0.0; 2]);
    c.ws.resize(n, 0.0);
    let (bins, d) = (g.bins(), g.defensive);
    for j in 0..n {
        let (u, v) = (c.pairs[2 * j], c.pairs[2 * j + 1]);
        let (light, t, drawn) = if u < d {
            (p.pick_light(u / d) as usize, v, None)
        } else {
            let (k, pk) = table.pick_with_probability((u - d) / (1.0 - d));
            let t = ((k % bins) as f64 + v) / bins as f64;
            (k / bins, t.min(1.0), Some((k, pk)))
        };
        let l = &p.lights[light];
        let y = l.point(t);
        let k = cell(bins, light as u32, t);
        // The drawn cell's probability came with it, unless rounding moved t out of it.
        let pk = match drawn {
            Some((drawn, pk)) if drawn == k => pk,
            _ => table.probability(k),
        };
        let density = d * l.density + (1.0 - d) * pk * bins as f64 / l.length;
        let target = l.target(x, y) * g.visibility_of_cell(k);
        c.lights[j] = light as u32;
        c.pairs[2 * j + 1] = t;
        c.ys[j] = y;
        c.ws[j] = if target > 0.0 { target / density } else { 0.0 };
    }
}
