//! Bar charts of one metric across variants, with 95 % confidence intervals (plotters, SVG).

use std::path::Path;

use plotters::prelude::*;

use crate::eval::Stat;

/// Writes `path`: one bar per variant (mean) with its CI as an error bar.
pub fn bar_chart(path: &Path, metric: &str, bars: &[(String, Stat)]) -> Result<(), String> {
    let root = SVGBackend::new(path, (120 + 110 * bars.len() as u32, 480)).into_drawing_area();
    let e = |x: DrawingAreaErrorKind<_>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let finite = |v: f64| if v.is_finite() { v } else { 0.0 };
    let top = bars.iter().map(|(_, s)| finite(s.mean) + finite(s.ci95)).fold(0.0f64, f64::max);
    let bottom = bars.iter().map(|(_, s)| finite(s.mean) - finite(s.ci95)).fold(0.0f64, f64::min);
    let (lo, hi) = (bottom.min(0.0), if top > 0.0 { top * 1.15 } else { 1.0 });
    let n = bars.len() as i32;
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("{metric} (mean ± 95 % CI)"), ("sans-serif", 18))
        .margin(15)
        .x_label_area_size(60)
        .y_label_area_size(60)
        .build_cartesian_2d((0..n).into_segmented(), lo..hi)
        .map_err(e)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(bars.len())
        .x_label_formatter(&|x| match x {
            SegmentValue::CenterOf(i) => bars.get(*i as usize).map(|b| b.0.clone()).unwrap_or_default(),
            _ => String::new(),
        })
        .y_desc(metric)
        .draw()
        .map_err(e)?;
    let color = RGBColor(70, 110, 180);
    for (i, (_, s)) in bars.iter().enumerate() {
        if s.n == 0 || !s.mean.is_finite() {
            continue;
        }
        let i = i as i32;
        let mut bar = Rectangle::new(
            [(SegmentValue::Exact(i), 0.0), (SegmentValue::Exact(i + 1), s.mean)],
            color.filled(),
        );
        bar.set_margin(0, 0, 18, 18);
        chart.draw_series(std::iter::once(bar)).map_err(e)?;
        if s.ci95.is_finite() {
            let c = SegmentValue::CenterOf(i);
            let whisker = vec![(c.clone(), s.mean - s.ci95), (c, s.mean + s.ci95)];
            chart
                .draw_series(std::iter::once(PathElement::new(whisker, BLACK.stroke_width(2))))
                .map_err(e)?;
        }
    }
    root.present().map_err(|x| x.to_string())
}
