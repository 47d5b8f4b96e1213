//! SVG drawings of a plan: obstacles, tree, path, start and goal.
//!
//! 3D maps are drawn as their top view (a column is dark when any cell in
//! it is blocked, shaded by how many are). World y points up, as in ROS.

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
    let scale = CANVAS / (w.max(h) as f64);
    let (pw, ph) = (w as f64 * scale, h as f64 * scale);
    let px = |p: &[f64]| -> (f64, f64) {
        let cx = (p[0] - origin[0]) / res;
        let cy = (p[1] - origin[1]) / res;
        (cx * scale, ph - cy * scale)
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{pw:.0}" height="{ph:.0}" viewBox="0 0 {pw:.1} {ph:.1}">"#
    );
    let _ = writeln!(s, r##"<rect width="100%" height="100%" fill="#ffffff"/>"##);
    // Obstacles as horizontal runs of equal shade.
    let _ = writeln!(s, r#"<g shape-rendering="crispEdges">"#);
    for y in 0..h {
        let mut x = 0;
        while x < w {
            let v = occupancy(x, y);
            let mut end = x + 1;
            while end < w && (occupancy(end, y) - v).abs() < 1e-9 {
                end += 1;
            }
            if v > 0.0 {
                let shade = (200.0 - 160.0 * v).clamp(0.0, 255.0) as u8;
                let _ = writeln!(
                    s,
                    r#"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" fill="rgb({shade},{shade},{shade})"/>"#,
                    x as f64 * scale,
                    ph - (y + 1) as f64 * scale,
                    (end - x) as f64 * scale,
                    scale
                );
            }
            x = end;
        }
    }
    let _ = writeln!(s, "</g>");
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
        assert!(
            s.contains(r#"<rect x="0.00" y="720.00" width="80.00" height="80.00""#),
            "{s}"
        );
        assert!(s.contains("<polyline points=\"120.00,680.00 680.00,120.00\""));
        assert_eq!(s.matches("<circle").count(), 2);
    }
}
