//! `samples.svg`: a few demonstrations drawn side by side (image pixels as grey/colour cells,
//! the demonstrated path in black, constant velocity's in dashed blue where there is one).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

/// One panel: an image (`channels × side²`, `[c][iy][ix]`) over `extent` = (x0, x1, y0, y1),
/// and paths in the same coordinates.
pub struct Panel<'a> {
    /// The image.
    pub image: &'a [f32],
    /// Its channels.
    pub channels: usize,
    /// Its side, pixels.
    pub side: usize,
    /// World rectangle the image covers: x0, x1, y0, y1.
    pub extent: (f64, f64, f64, f64),
    /// The demonstrated path.
    pub path: &'a [[f64; 2]],
    /// An alternative path to compare (constant velocity).
    pub other: Option<&'a [[f64; 2]]>,
}

/// Channel colours: obstacles grey, people now red, forecasts orange.
const COLOURS: [RGBColor; 3] = [RGBColor(90, 90, 90), RGBColor(210, 40, 40), RGBColor(240, 160, 40)];

/// Writes the panels into a grid of `columns` columns: SVG, or PNG when `path` ends in `.png`.
pub fn write(path: &Path, title: &str, panels: &[Panel<'_>], columns: usize) -> Result<(), String> {
    let rows = panels.len().div_ceil(columns).max(1);
    let size = (260 * columns as u32, 260 * rows as u32 + 30);
    if path.extension().is_some_and(|e| e == "png") {
        // The bitmap backend has no fonts: no title.
        grid(&BitMapBackend::new(path, size).into_drawing_area(), None, panels, rows, columns)
    } else {
        grid(&SVGBackend::new(path, size).into_drawing_area(), Some(title), panels, rows, columns)
    }
}

fn grid<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: Option<&str>,
    panels: &[Panel<'_>],
    rows: usize,
    columns: usize,
) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let inner = match title {
        Some(t) => root.titled(t, ("sans-serif", 18)).map_err(e)?,
        None => root.margin(30, 0, 0, 0),
    };
    for (panel, area) in panels.iter().zip(inner.split_evenly((rows, columns))) {
        draw(panel, &area).map_err(e)?;
    }
    root.present().map_err(e)
}

fn draw<DB: DrawingBackend>(
    p: &Panel<'_>,
    area: &DrawingArea<DB, Shift>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (x0, x1, y0, y1) = p.extent;
    let mut chart = ChartBuilder::on(area).margin(8).build_cartesian_2d(x0..x1, y0..y1)?;
    let n = p.side;
    let (dx, dy) = ((x1 - x0) / n as f64, (y1 - y0) / n as f64);
    for c in 0..p.channels {
        let plane = &p.image[c * n * n..(c + 1) * n * n];
        let colour = COLOURS[if p.channels == 1 { 0 } else { c.min(2) }];
        chart.draw_series(plane.iter().enumerate().filter(|(_, v)| **v > 0.0).map(|(k, v)| {
            let (ix, iy) = ((k % n) as f64, (k / n) as f64);
            Rectangle::new(
                [(x0 + ix * dx, y0 + iy * dy), (x0 + (ix + 1.0) * dx, y0 + (iy + 1.0) * dy)],
                colour.mix(0.25 + 0.75 * *v as f64).filled(),
            )
        }))?;
    }
    chart.draw_series(std::iter::once(Rectangle::new([(x0, y0), (x1, y1)], BLACK.stroke_width(1))))?;
    if let Some(other) = p.other {
        chart.draw_series(LineSeries::new(other.iter().map(|q| (q[0], q[1])), BLUE.stroke_width(2)))?;
    }
    chart.draw_series(LineSeries::new(p.path.iter().map(|q| (q[0], q[1])), BLACK.stroke_width(2)))?;
    Ok(())
}
