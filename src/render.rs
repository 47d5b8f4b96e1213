//! SVG drawings of a plan: obstacles (and, on 2D maps, the cells sent as
//! unknown, in their own colour), tree, path, start and goal, with a
//! legend, a scale bar and x and y axes in world units (metres on ROS
//! maps), ticked at round steps (1, 2 or 5 × 10^k) outside the map area.
//!
//! 3D maps are drawn as their top view (a column is dark when any cell in
//! it is blocked, shaded by how many are). World y points up, as in ROS. The
//! view is cropped to the free cells' bounding box plus a margin. The tree
//! is one path element (its edges as move/line pairs), which keeps a drawing
//! of tens of thousands of edges small.

use std::fmt::Write;

use crate::map::{AnyGrid, Grid};

/// Longest side of the map area, in pixels.
const CANVAS: f64 = 800.0;

/// Margins around the map area, pixels: the y axis's labels and title on
/// the left, the x axis's below.
const LEFT: f64 = 58.0;
const BOTTOM: f64 = 38.0;
const TOP: f64 = 8.0;
const RIGHT: f64 = 14.0;

/// Least distance between two ticks, pixels (so labels never overlap).
const MIN_TICK_GAP: f64 = 70.0;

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
    let (tw, th) = (LEFT + pw + RIGHT, TOP + ph + BOTTOM);
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{tw:.0}" height="{th:.0}" viewBox="0 0 {tw:.1} {th:.1}">"#
    );
    let _ = writeln!(s, r##"<rect width="100%" height="100%" fill="#ffffff"/>"##);
    // Everything of the map in map-area pixels, moved clear of the axes.
    let _ = writeln!(s, r#"<g transform="translate({LEFT},{TOP})">"#);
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
    annotate(&mut s, pw, ph, scale / res, has_unknown);
    s.push_str("</g>\n");
    axes(&mut s, pw, ph, scale / res, world(x0, y0), world(x1, y1));
    s.push_str("</svg>\n");
    s
}

/// The least of 1, 2, 5 × 10^k that is at least `raw` (`raw` > 0).
fn nice_step(raw: f64) -> f64 {
    let magnitude = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * magnitude)
        .find(|&step| step >= raw * (1.0 - 1e-9))
        .unwrap_or(10.0 * magnitude)
}

/// The ticks of an axis over `lo..=hi` at `step`: multiples of the step,
/// as values and their labels (with the decimals the step needs). None on
/// a degenerate range, and at most 100 (a bad scale must not make a huge
/// file).
fn ticks(lo: f64, hi: f64, step: f64) -> Vec<(f64, String)> {
    if !(step.is_finite() && step > 0.0 && lo.is_finite() && hi.is_finite()) {
        return Vec::new();
    }
    let decimals = (-step.log10()).ceil().max(0.0) as usize;
    let (first, last) = ((lo / step - 1e-9).ceil(), (hi / step + 1e-9).floor());
    if last < first || last - first > 100.0 {
        return Vec::new();
    }
    (first as i64..=last as i64)
        .map(|n| {
            // An integer multiple: no drift from adding steps up, no "-0".
            let v = n as f64 * step;
            let v = if n == 0 { 0.0 } else { v };
            (v, format!("{v:.decimals$}"))
        })
        .collect()
}

/// The x and y axes around the map area (`pw` × `ph` pixels at
/// `px_per_unit` pixels per world unit, world corners `lo` and `hi`): a
/// frame, tick marks (one path per axis) and labels outside the area, y up.
fn axes(s: &mut String, pw: f64, ph: f64, px_per_unit: f64, lo: (f64, f64), hi: (f64, f64)) {
    let step = nice_step(MIN_TICK_GAP / px_per_unit);
    let (bottom, font) = (
        TOP + ph,
        r##"font-family="sans-serif" font-size="12" fill="#000""##,
    );
    let _ = writeln!(
        s,
        r##"<rect x="{LEFT}" y="{TOP}" width="{pw:.1}" height="{ph:.1}" fill="none" stroke="#666"/>"##
    );
    let mut marks = String::new();
    let mut labels = String::new();
    for (v, label) in ticks(lo.0, hi.0, step) {
        let x = LEFT + (v - lo.0) * px_per_unit;
        let _ = write!(marks, "M{x:.1} {bottom:.1}v5");
        let _ = write!(
            labels,
            r#"<text x="{x:.1}" y="{:.1}">{label}</text>"#,
            bottom + 18.0
        );
    }
    let _ = writeln!(
        s,
        r##"<g id="x-axis" {font} text-anchor="middle"><path stroke="#000" d="{marks}"/>{labels}<text x="{:.1}" y="{:.1}">x [m]</text></g>"##,
        LEFT + pw / 2.0,
        bottom + 34.0
    );
    marks.clear();
    labels.clear();
    for (v, label) in ticks(lo.1, hi.1, step) {
        let y = bottom - (v - lo.1) * px_per_unit;
        let _ = write!(marks, "M{LEFT} {y:.1}h-5");
        let _ = write!(
            labels,
            r#"<text x="{:.1}" y="{:.1}">{label}</text>"#,
            LEFT - 8.0,
            y + 4.0
        );
    }
    let mid = TOP + ph / 2.0;
    let _ = writeln!(
        s,
        r##"<g id="y-axis" {font} text-anchor="end"><path stroke="#000" d="{marks}"/>{labels}<text transform="translate(14 {mid:.1}) rotate(-90)" text-anchor="middle">y [m]</text></g>"##
    );
}

/// The legend and a scale bar (`px_per_unit` pixels per world unit), in
/// map-area pixels.
fn annotate(s: &mut String, pw: f64, ph: f64, px_per_unit: f64, has_unknown: bool) {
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
        r##"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="18" fill="#ffffff" fill-opacity="0.85"/><line x1="{bx:.1}" y1="{by:.1}" x2="{:.1}" y2="{by:.1}" stroke="#000" stroke-width="3"/><text x="{bx:.1}" y="{:.1}">{length} m</text></g>"##,
        bx - 4.0,
        by - 16.0,
        bar + 8.0,
        bx + bar,
        by - 4.0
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
            "obstacle", "tree", "path", "start", "goal", "2 m", "x [m]", "y [m]",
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

    /// The tick labels of the axis `id` (`x-axis`, `y-axis`) as (x, y,
    /// label), the axis title left out.
    fn tick_labels(svg: &str, id: &str) -> Vec<(f64, f64, String)> {
        let start = svg
            .find(&format!(r#"<g id="{id}""#))
            .expect("the axis group");
        let group = &svg[start..start + svg[start..].find("</g>").expect("its end")];
        group
            .split("<text ")
            .skip(1)
            .filter(|t| t.starts_with("x="))
            .map(|t| {
                let attr = |name: &str| -> f64 {
                    let a = &t[t.find(&format!(r#"{name}=""#)).unwrap() + name.len() + 2..];
                    a[..a.find('"').unwrap()].parse().unwrap()
                };
                let label = &t[t.find('>').unwrap() + 1..t.find("</text>").unwrap()];
                (attr("x"), attr("y"), label.to_string())
            })
            .filter(|(.., l)| !l.contains('['))
            .collect()
    }

    fn empty_drawing(grid: &AnyGrid, path: &[Vec<f64>]) -> String {
        svg(&Drawing {
            grid,
            tree_edges: &[],
            path,
            start: &path[0],
            goal: &path[1],
            unknown: None,
        })
    }

    #[test]
    fn axes_tick_every_unit_outside_the_map_with_y_up() {
        // 10 × 10 cells of 1 unit: 80 px per unit, so the step is 1.
        let grid = AnyGrid::D2(Grid::<2>::empty([10, 10], 1.0, [0.0, 0.0]).unwrap());
        let s = empty_drawing(&grid, &[vec![1.5, 1.5], vec![8.5, 8.5]]);
        let x = tick_labels(&s, "x-axis");
        let y = tick_labels(&s, "y-axis");
        let names = |t: &[(f64, f64, String)]| t.iter().map(|l| l.2.clone()).collect::<Vec<_>>();
        let want: Vec<String> = (0..=10).map(|v| v.to_string()).collect();
        assert_eq!(names(&x), want);
        assert_eq!(names(&y), want);
        // x = 5 is 400 px right of the map's left edge, below the map.
        let five = x.iter().find(|l| l.2 == "5").unwrap();
        assert_eq!(five.0, LEFT + 400.0);
        assert!(five.1 > TOP + 800.0, "below the map area");
        // y = 5 is 400 px up from the bottom edge; y = 10 at the top.
        let five = y.iter().find(|l| l.2 == "5").unwrap();
        assert_eq!(five.1, TOP + 800.0 - 400.0 + 4.0);
        assert!(five.0 < LEFT, "left of the map area");
        let ten = y.iter().find(|l| l.2 == "10").unwrap();
        assert!(ten.1 < five.1, "y points up");
        // One path of tick marks per axis, the map moved clear of them.
        assert_eq!(s.matches("v5").count(), 11);
        assert_eq!(s.matches("h-5").count(), 11);
        assert!(s.contains(&format!(r#"<g transform="translate({LEFT},{TOP})">"#)));
        assert!(s.contains(r#"width="872" height="846""#), "{}", &s[..200]);
    }

    #[test]
    fn ticks_take_round_steps_on_a_ros_map_with_a_negative_origin() {
        // 5 m × 2 m at 0.05 m from (−1.25, −0.5): 160 px per metre, so the
        // step is 0.5 m (70 px would be 0.44 m).
        let grid = AnyGrid::D2(Grid::<2>::empty([100, 40], 0.05, [-1.25, -0.5]).unwrap());
        let s = empty_drawing(&grid, &[vec![0.0, 0.0], vec![3.0, 1.0]]);
        let x: Vec<String> = tick_labels(&s, "x-axis").into_iter().map(|l| l.2).collect();
        let y = tick_labels(&s, "y-axis");
        assert_eq!(
            x,
            ["-1.0", "-0.5", "0.0", "0.5", "1.0", "1.5", "2.0", "2.5", "3.0", "3.5"]
        );
        let ys: Vec<&str> = y.iter().map(|l| l.2.as_str()).collect();
        assert_eq!(ys, ["-0.5", "0.0", "0.5", "1.0", "1.5"]);
        // y = 0 lies 0.5 m (80 px) above the bottom edge of the 320 px map.
        let zero = y.iter().find(|l| l.2 == "0.0").unwrap();
        assert!((zero.1 - (TOP + 320.0 - 80.0 + 4.0)).abs() < 0.05);
    }

    #[test]
    fn nice_steps_are_one_two_or_five_times_a_power_of_ten() {
        for (raw, step) in [
            (0.875, 1.0),
            (0.4375, 0.5),
            (1.2, 2.0),
            (3.0, 5.0),
            (7.0, 10.0),
            (0.05, 0.05),
            (0.011, 0.02),
            (250.0, 500.0),
        ] {
            assert!(
                (nice_step(raw) - step).abs() < 1e-12,
                "{raw} → {}",
                nice_step(raw)
            );
        }
        assert!(ticks(0.0, 1.0, f64::NAN).is_empty());
        assert!(ticks(0.0, 1e9, 1.0).is_empty(), "too many ticks");
    }
}
