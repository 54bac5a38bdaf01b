//! The writer of Figure 1's curves (the app's Figure 1 view).

use std::fmt::Write as _;

use super::cells::cell;
use crate::worker::FigureOutput;

/// θ, each exact curve (and its KDE when sampled), and M = ∞, one row per grid point.
pub fn figure_csv(f: &FigureOutput) -> Option<String> {
    let mut out = String::new();
    let mut header = vec!["theta".to_string()];
    for c in &f.curves {
        header.push(format!("exact_m{}", c.m));
        if c.kde.is_some() {
            header.push(format!("kde_x_m{}", c.m));
            header.push(format!("kde_m{}", c.m));
        }
    }
    header.push("m_infinity".into());
    let _ = writeln!(out, "{}", header.join(","));
    let grid = f
        .target
        .as_ref()
        .or_else(|| f.curves.iter().find_map(|c| c.exact.as_ref()))?;
    for (i, x) in grid.xs.iter().enumerate() {
        let mut row = vec![cell(Some(*x))];
        for c in &f.curves {
            row.push(cell(c.exact.as_ref().and_then(|e| e.ys.get(i).copied())));
            if let Some(k) = &c.kde {
                row.push(cell(k.xs.get(i).copied()));
                row.push(cell(k.ys.get(i).copied()));
            }
        }
        row.push(cell(f.target.as_ref().and_then(|t| t.ys.get(i).copied())));
        let _ = writeln!(out, "{}", row.join(","));
    }
    Some(out)
}
