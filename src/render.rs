//! SVG drawings of a plan: obstacles, tree, path, start and goal.
//!
//! 3D maps are drawn as their top view (a column is dark when any cell in
//! it is blocked, shaded by how many are). World y points up, as in ROS. The
//! view is cropped to the free cells' bounding box plus a margin.

use std::fmt::Write;

use crate::map::{AnyGrid, Grid};

/// Longest side of the drawing, in pixels.
const CANVAS: f64 = 800.0;

/// What to draw, world coordinates (the first two coordinates are used).
pub struct Drawing<'a> {
    /// The (inflated) map.
    pub grid: &'a AnyGrid,
    /// Tree edges.
    pub tree_edges: &'a [(Vec<f64>, Vec<f64>)],
    /// The path.
    pub path: &'a [Vec<f64>],
    /// Start point.
    pub start: &'a [f64],
    /// Goal point.
    pub goal: &'a [f64],
}

/// Renders `d` as a standalone SVG document.
pub fn svg(d: &Drawing<'_>) -> String {
    match d.grid {
        AnyGrid::D2(g) => render(g.size(), g.resolution(), g.origin(), d, |x, y| {
            if g.is_blocked([x as i64, y as i64]) {
                1.0
            } else {
                0.0
            }
        }),
        AnyGrid::D3(g) => render_top_view(g, d),
    }
}

fn render_top_view(g: &Grid<3>, d: &Drawing<'_>) -> String {
    let [w, h, depth] = g.size();
    let o = g.origin();
    render([w, h], g.resolution(), [o[0], o[1]], d, |x, y| {
        let blocked = (0..depth)
            .filter(|&z| g.is_blocked([x as i64, y as i64, z as i64]))
            .count();
        blocked as f64 / depth as f64
    })
}

fn render(
    size: [usize; 2],
    res: f64,
    origin: [f64; 2],
    d: &Drawing<'_>,
    occupancy: impl Fn(usize, usize) -> f64,
) -> String {
    let [w, h] = size;
    // View: the free cells' bounding box (ROS maps are often mostly unknown
    // padding) grown by a margin, in cells.
    let (mut x0, mut y0, mut x1, mut y1) = (w, h, 0, 0);
    for y in 0..h {
        for x in 0..w {
            if occupancy(x, y) < 1.0 {
                x0 = x0.min(x);
                y0 = y0.min(y);
                x1 = x1.max(x + 1);
                y1 = y1.max(y + 1);
            }
        }
    }
    if x0 >= x1 || y0 >= y1 {
        (x0, y0, x1, y1) = (0, 0, w, h);
    }
    let margin = ((x1 - x0).max(y1 - y0) / 20).max(1);
    let (x0, y0) = (x0.saturating_sub(margin), y0.saturating_sub(margin));
    let (x1, y1) = ((x1 + margin).min(w), (y1 + margin).min(h));
    let (vw, vh) = (x1 - x0, y1 - y0);
    let scale = CANVAS / (vw.max(vh) as f64);
    let (pw, ph) = (vw as f64 * scale, vh as f64 * scale);
    let px = |p: &[f64]| -> (f64, f64) {
        let cx = (p[0] - origin[0]) / res - x0 as f64;
        let cy = (p[1] - origin[1]) / res - y0 as f64;
        (cx * scale, ph - cy * scale)
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{pw:.0}" height="{ph:.0}" viewBox="0 0 {pw:.1} {ph:.1}">"#
    );
    let _ = writeln!(s, r##"<rect width="100%" height="100%" fill="#ffffff"/>"##);
    // Obstacles: one path per shade made of horizontal runs, so no seams
    // appear between neighbouring cells.
    let mut shades: std::collections::BTreeMap<u8, String> = Default::default();
    for y in y0..y1 {
        let mut x = x0;
        while x < x1 {
            let v = occupancy(x, y);
            let mut end = x + 1;
            while end < x1 && (occupancy(end, y) - v).abs() < 1e-9 {
                end += 1;
            }
            if v > 0.0 {
                let shade = (200.0 - 160.0 * v).clamp(0.0, 255.0) as u8;
                let _ = write!(
                    shades.entry(shade).or_default(),
                    "M{:.2} {:.2}h{:.2}v{:.2}h{:.2}z",
                    (x - x0) as f64 * scale,
                    ph - (y + 1 - y0) as f64 * scale,
                    (end - x) as f64 * scale,
                    scale,
                    -((end - x) as f64 * scale)
                );
            }
            x = end;
        }
    }
    for (shade, path) in shades {
        let _ = writeln!(
            s,
            r#"<path fill="rgb({shade},{shade},{shade})" d="{path}"/>"#
        );
    }
    let _ = writeln!(
        s,
        r##"<g stroke="#7fa7d9" stroke-width="0.8" fill="none">"##
    );
    for (a, b) in d.tree_edges {
        let (ax, ay) = px(a);
        let (bx, by) = px(b);
        let _ = writeln!(
            s,
            r#"<line x1="{ax:.2}" y1="{ay:.2}" x2="{bx:.2}" y2="{by:.2}"/>"#
        );
    }
    let _ = writeln!(s, "</g>");
    if d.path.len() >= 2 {
        let pts: Vec<String> = d
            .path
            .iter()
            .map(|p| {
                let (x, y) = px(p);
                format!("{x:.2},{y:.2}")
            })
            .collect();
        let _ = writeln!(
            s,
            r##"<polyline points="{}" fill="none" stroke="#d62728" stroke-width="3" stroke-linejoin="round"/>"##,
            pts.join(" ")
        );
    }
    for (p, colour) in [(d.start, "#2ca02c"), (d.goal, "#ff7f0e")] {
        if p.len() >= 2 {
            let (x, y) = px(p);
            let _ = writeln!(
                s,
                r##"<circle cx="{x:.2}" cy="{y:.2}" r="7" fill="{colour}" stroke="#000" stroke-width="1"/>"##
            );
        }
    }
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_obstacles_path_and_markers_with_y_up() {
        let mut g = Grid::<2>::empty([10, 10], 1.0, [0.0, 0.0]).unwrap();
        g.set_blocked([0, 0], true);
        let grid = AnyGrid::D2(g);
        let path = vec![vec![1.5, 1.5], vec![8.5, 8.5]];
        let s = svg(&Drawing {
            grid: &grid,
            tree_edges: &[],
            path: &path,
            start: &path[0],
            goal: &path[1],
        });
        assert!(s.starts_with("<svg"));
        // Cell (0, 0) is drawn at the bottom-left: y = 800 − 80.
        assert!(s.contains(r#"d="M0.00 720.00h80.00v80.00h-80.00z""#), "{s}");
        assert!(s.contains("<polyline points=\"120.00,680.00 680.00,120.00\""));
        assert_eq!(s.matches("<circle").count(), 2);
    }
}
