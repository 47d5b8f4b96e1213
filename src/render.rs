//! SVG drawings of a plan: obstacles (and, on 2D maps, the cells sent as
//! unknown, in their own colour), tree, path, start and goal, with a
//! legend, a scale bar and world coordinates at the corners.
//!
//! 3D maps are drawn as their top view (a column is dark when any cell in
//! it is blocked, shaded by how many are). World y points up, as in ROS. The
//! view is cropped to the free cells' bounding box plus a margin. The tree
//! is one path element (its edges as move/line pairs), which keeps a drawing
//! of tens of thousands of edges small.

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
    /// 2D maps: the cells that were sent as unknown (drawn apart from
    /// obstacles), row-major like the grid; `None` draws them as obstacles.
    pub unknown: Option<&'a [bool]>,
}

/// The fill of unknown cells (the viewer's colour).
const UNKNOWN_FILL: &str = "#b8c4d9";

/// Renders `d` as a standalone SVG document.
pub fn svg(d: &Drawing<'_>) -> String {
    match d.grid {
        AnyGrid::D2(g) => {
            let w = g.size()[0];
            let unknown = d.unknown.filter(|u| u.len() == g.cell_count());
            render(g.size(), g.resolution(), g.origin(), d, |x, y| {
                if unknown.is_some_and(|u| u[x + w * y]) {
                    UNKNOWN
                } else if g.is_blocked([x as i64, y as i64]) {
                    1.0
                } else {
                    0.0
                }
            })
        }
        AnyGrid::D3(g) => render_top_view(g, d),
    }
}

/// The occupancy value of an unknown cell in [`render`].
const UNKNOWN: f64 = -1.0;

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
            if (0.0..1.0).contains(&occupancy(x, y)) {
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
    let mut unknown = String::new();
    for y in y0..y1 {
        let mut x = x0;
        while x < x1 {
            let v = occupancy(x, y);
            let mut end = x + 1;
            while end < x1 && (occupancy(end, y) - v).abs() < 1e-9 {
                end += 1;
            }
            if v != 0.0 {
                let shade = (200.0 - 160.0 * v).clamp(0.0, 255.0) as u8;
                let target = if v == UNKNOWN {
                    &mut unknown
                } else {
                    shades.entry(shade).or_default()
                };
                let _ = write!(
                    target,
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
    let has_unknown = !unknown.is_empty();
    if has_unknown {
        let _ = writeln!(s, r#"<path fill="{UNKNOWN_FILL}" d="{unknown}"/>"#);
    }
    if !d.tree_edges.is_empty() {
        let mut tree = String::new();
        for (a, b) in d.tree_edges {
            let (ax, ay) = px(a);
            let (bx, by) = px(b);
            let _ = write!(tree, "M{ax:.1} {ay:.1}L{bx:.1} {by:.1}");
        }
        let _ = writeln!(
            s,
            r##"<path stroke="#7fa7d9" stroke-width="0.8" fill="none" d="{tree}"/>"##
        );
    }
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
    let world = |cx: usize, cy: usize| (origin[0] + cx as f64 * res, origin[1] + cy as f64 * res);
    annotate(
        &mut s,
        pw,
        ph,
        scale / res,
        world(x0, y0),
        world(x1, y1),
        has_unknown,
    );
    s.push_str("</svg>\n");
    s
}

/// The legend, a scale bar (`px_per_unit` pixels per world unit) and the
/// world coordinates of the view's corners `lo`, `hi`.
fn annotate(
    s: &mut String,
    pw: f64,
    ph: f64,
    px_per_unit: f64,
    lo: (f64, f64),
    hi: (f64, f64),
    has_unknown: bool,
) {
    let text = r##"font-family="sans-serif" font-size="12" fill="#000""##;
    let height = if has_unknown { 109 } else { 92 };
    let _ = writeln!(
        s,
        r##"<g {text}><rect x="6" y="6" width="116" height="{height}" fill="#ffffff" fill-opacity="0.85" stroke="#999"/>"##
    );
    let rows = [
        (
            r##"<rect x="14" y="14" width="14" height="10" fill="rgb(40,40,40)"/>"##,
            "obstacle",
        ),
        (
            r##"<line x1="14" y1="37" x2="28" y2="37" stroke="#7fa7d9" stroke-width="2"/>"##,
            "tree",
        ),
        (
            r##"<line x1="14" y1="54" x2="28" y2="54" stroke="#d62728" stroke-width="3"/>"##,
            "path",
        ),
        (
            r##"<circle cx="21" cy="71" r="5" fill="#2ca02c" stroke="#000"/>"##,
            "start",
        ),
        (
            r##"<circle cx="21" cy="88" r="5" fill="#ff7f0e" stroke="#000"/>"##,
            "goal",
        ),
    ];
    for (i, (mark, label)) in rows.iter().enumerate() {
        let _ = writeln!(
            s,
            r#"{mark}<text x="36" y="{}">{label}</text>"#,
            24 + 17 * i
        );
    }
    if has_unknown {
        let _ = writeln!(
            s,
            r#"<rect x="14" y="99" width="14" height="10" fill="{UNKNOWN_FILL}"/><text x="36" y="109">unknown</text>"#
        );
    }
    // A scale bar of a round length near a fifth of the width.
    let target = pw / 5.0 / px_per_unit;
    let magnitude = 10f64.powf(target.log10().floor());
    let length = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * magnitude)
        .rfind(|&l| l <= target)
        .unwrap_or(magnitude);
    let bar = length * px_per_unit;
    let (bx, by) = (pw - bar - 12.0, ph - 14.0);
    let _ = writeln!(
        s,
        r##"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="18" fill="#ffffff" fill-opacity="0.85"/><line x1="{bx:.1}" y1="{by:.1}" x2="{:.1}" y2="{by:.1}" stroke="#000" stroke-width="3"/><text x="{bx:.1}" y="{:.1}">{length} m</text>"##,
        bx - 4.0,
        by - 16.0,
        bar + 8.0,
        bx + bar,
        by - 4.0
    );
    let _ = writeln!(
        s,
        r#"<text x="4" y="{:.1}">({:.2}, {:.2})</text><text x="{:.1}" y="{:.1}" text-anchor="end">({:.2}, {:.2})</text></g>"#,
        ph - 4.0,
        lo.0,
        lo.1,
        pw - 4.0,
        if ph > 130.0 { 118.0 } else { ph - 30.0 },
        hi.0,
        hi.1
    );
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
            unknown: None,
        });
        assert!(s.starts_with("<svg"));
        // Cell (0, 0) is drawn at the bottom-left: y = 800 − 80.
        assert!(s.contains(r#"d="M0.00 720.00h80.00v80.00h-80.00z""#), "{s}");
        assert!(s.contains("<polyline points=\"120.00,680.00 680.00,120.00\""));
        // Start and goal, and their two legend marks.
        assert_eq!(s.matches("<circle").count(), 4);
        for label in [
            "obstacle",
            "tree",
            "path",
            "start",
            "goal",
            "2 m",
            "(0.00, 0.00)",
            "(10.00, 10.00)",
        ] {
            assert!(s.contains(label), "{label}: {s}");
        }
    }

    #[test]
    fn unknown_cells_are_drawn_apart_and_named_in_the_legend() {
        let mut g = Grid::<2>::empty([10, 10], 1.0, [0.0, 0.0]).unwrap();
        g.set_blocked([0, 0], true);
        g.set_blocked([9, 9], true);
        let grid = AnyGrid::D2(g);
        let mut unknown = vec![false; 100];
        unknown[99] = true;
        let path = vec![vec![1.5, 1.5], vec![8.5, 8.5]];
        let d = |u| Drawing {
            grid: &grid,
            tree_edges: &[],
            path: &path,
            start: &path[0],
            goal: &path[1],
            unknown: u,
        };
        let s = svg(&d(Some(&unknown)));
        let cell = format!(r#"<path fill="{UNKNOWN_FILL}" d="M720.00 0.00h80.00v80.00h-80.00z"/>"#);
        assert!(s.contains(&cell), "{s}");
        assert!(s.contains(">unknown</text>"));
        let plain = svg(&d(None));
        assert!(!plain.contains(UNKNOWN_FILL));
    }

    #[test]
    fn the_tree_is_one_path_element() {
        let grid = AnyGrid::D2(Grid::<2>::empty([10, 10], 1.0, [0.0, 0.0]).unwrap());
        let edges: Vec<(Vec<f64>, Vec<f64>)> = (0..50)
            .map(|i| (vec![1.0, 1.0], vec![1.0 + i as f64 * 0.1, 8.0]))
            .collect();
        let path = vec![vec![1.5, 1.5], vec![8.5, 8.5]];
        let s = svg(&Drawing {
            grid: &grid,
            tree_edges: &edges,
            path: &path,
            start: &path[0],
            goal: &path[1],
            unknown: None,
        });
        assert_eq!(s.matches("<line").count(), 3, "only the legend's lines");
        assert_eq!(s.matches("M80.0 720.0L").count(), 50);
    }
}
