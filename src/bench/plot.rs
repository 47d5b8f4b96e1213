//! The cost-vs-time plot (PNG, plotters): for each planner, the mean over
//! scenes of best cost ÷ reference cost at each time, on a log time axis,
//! counting a scene from the moment that planner has solved it; the legend
//! gives the share of scenes solved at the end.

use std::path::Path;

use plotters::prelude::*;

use super::ResultRow;

/// DejaVu Sans, shipped so plots need no system fonts.
const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Writes `cost_vs_time.png` for `rows` with a `budget_ms` time axis.
///
/// # Errors
/// A message when drawing or writing fails.
pub fn cost_vs_time_png(rows: &[ResultRow], budget_ms: f64, path: &Path) -> Result<(), String> {
    // Registering twice is harmless; a failure only means no text.
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    let mut planners: Vec<&str> = rows
        .iter()
        .filter(|r| !r.cost_history.is_empty() || !r.success)
        .map(|r| r.planner.as_str())
        .collect();
    planners.sort();
    planners.dedup();
    let t_min = 0.05f64;
    let t_max = budget_ms.max(1.0);
    let samples: Vec<f64> = (0..=120)
        .map(|i| t_min * (t_max / t_min).powf(i as f64 / 120.0))
        .collect();
    let mut series = Vec::new();
    let mut y_max = 1.05f64;
    for name in &planners {
        let mine: Vec<&ResultRow> = rows.iter().filter(|r| r.planner == *name).collect();
        let mut pts = Vec::new();
        for &t in &samples {
            let ratios: Vec<f64> = mine
                .iter()
                .filter_map(|r| {
                    let c = super::cost_at(&r.cost_history, t)?;
                    let reference = r.reference_cost?;
                    (r.valid && reference > 0.0).then_some(c / reference)
                })
                .collect();
            // Start the curve once half the scenes are solved, so early
            // means over a few easy scenes do not mislead.
            if !ratios.is_empty() && ratios.len() * 2 >= mine.len() {
                let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
                y_max = y_max.max(mean);
                pts.push((t, mean));
            }
        }
        let solved = mine.iter().filter(|r| r.success).count();
        series.push((name.to_string(), solved, mine.len(), pts));
    }
    let y_max = (y_max * 1.02).min(3.0);
    let root = BitMapBackend::new(path, (960, 600)).into_drawing_area();
    let err = |e: &dyn std::fmt::Display| e.to_string();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Mean best cost / reference cost vs. time",
            ("sans-serif", 24),
        )
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d((t_min..t_max).log_scale(), 0.98f64..y_max)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc("time (ms, log scale)")
        .y_desc("cost / Theta* reference")
        .draw()
        .map_err(|e| err(&e))?;
    for (i, (name, solved, total, pts)) in series.into_iter().enumerate() {
        let colour = Palette99::pick(i).to_rgba();
        chart
            .draw_series(LineSeries::new(pts, colour.stroke_width(2)))
            .map_err(|e| err(&e))?
            .label(format!("{name} ({solved}/{total} solved)"))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}
