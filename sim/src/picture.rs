//! A top-down picture of an episode (plotters): obstacles, pedestrian paths, the robot's path
//! coloured by time, start and goal, and time marks every `mark_every_s` seconds.
//! `.svg` files carry text labels; `.png` files are drawn without text (no font needed).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::recording::Recording;
use crate::scenario::ObstacleSpec;

/// Drawing failed.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw {path}: {message}")]
pub struct PictureError {
    path: String,
    message: String,
}

impl PictureError {
    pub(crate) fn new(path: &Path, message: String) -> Self {
        Self { path: path.display().to_string(), message }
    }
}

/// The standard title of an episode's picture: pipeline, scenario, seed, outcome.
pub fn title(rec: &Recording) -> String {
    let h = &rec.header;
    let ok = crate::metrics::EpisodeMetrics::compute(rec).success;
    format!("{} · {} · seed {} · {}", h.pipeline, h.scenario, h.seed, if ok { "success" } else { "failure" })
}

/// Writes the picture; the format follows the extension (`.svg` or `.png`).
pub fn write_picture(rec: &Recording, path: &Path, title: &str) -> Result<(), PictureError> {
    let err = |message: String| PictureError { path: path.display().to_string(), message };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| err(e.to_string()))?;
    }
    let size = (900, 900);
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("svg") => {
            let root = SVGBackend::new(path, size).into_drawing_area();
            draw(rec, &root, title, true).map_err(err)?;
            root.present().map_err(|e| err(e.to_string()))
        }
        Some("png") => {
            let root = BitMapBackend::new(path, size).into_drawing_area();
            draw(rec, &root, title, false).map_err(err)?;
            root.present().map_err(|e| err(e.to_string()))
        }
        other => Err(err(format!("unsupported picture format {other:?}; use .svg or .png"))),
    }
}

/// Square world bounds `(x0, x1, y0, y1)` holding everything of an episode, with a margin.
pub fn bounds(rec: &Recording) -> (f64, f64, f64, f64) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    let mut take = |x: f64, y: f64| {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    };
    take(rec.header.goal[0], rec.header.goal[1]);
    take(rec.header.robot_start[0], rec.header.robot_start[1]);
    for f in &rec.frames {
        take(f.robot.x, f.robot.y);
        for p in &f.pedestrians {
            take(p.x, p.y);
        }
    }
    for o in &rec.header.obstacles {
        match o {
            ObstacleSpec::Segment { a, b } => {
                take(a[0], a[1]);
                take(b[0], b[1]);
            }
            ObstacleSpec::Polygon { points } => points.iter().for_each(|p| take(p[0], p[1])),
            ObstacleSpec::Circle { center, radius_m } => {
                take(center[0] - radius_m, center[1] - radius_m);
                take(center[0] + radius_m, center[1] + radius_m);
            }
        }
    }
    // Square, with a margin.
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let half = ((x1 - x0).max(y1 - y0) / 2.0 + 1.0).max(2.0);
    (cx - half, cx + half, cy - half, cy + half)
}

fn time_color(t: f64, t_max: f64) -> RGBColor {
    let a = (t / t_max.max(1e-9)).clamp(0.0, 1.0);
    RGBColor((20.0 + 200.0 * a) as u8, (60.0 + 40.0 * (1.0 - a)) as u8, (220.0 - 180.0 * a) as u8)
}

const PED_COLORS: [RGBColor; 6] = [
    RGBColor(230, 120, 20),
    RGBColor(40, 160, 70),
    RGBColor(200, 40, 120),
    RGBColor(120, 90, 40),
    RGBColor(20, 150, 160),
    RGBColor(150, 150, 30),
];

fn draw<DB: DrawingBackend>(
    rec: &Recording,
    root: &DrawingArea<DB, Shift>,
    title: &str,
    text: bool,
) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let (x0, x1, y0, y1) = bounds(rec);
    let mut builder = ChartBuilder::on(root);
    builder.margin(20);
    if text {
        builder.caption(title, ("sans-serif", 20)).x_label_area_size(30).y_label_area_size(40);
    }
    let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(e)?;
    if text {
        chart
            .configure_mesh()
            .x_desc("x [m]")
            .y_desc("y [m]")
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(e)?;
    }
    let grey = RGBColor(120, 120, 120);
    for o in &rec.header.obstacles {
        match o {
            ObstacleSpec::Segment { a, b } => {
                chart
                    .draw_series(LineSeries::new([(a[0], a[1]), (b[0], b[1])], grey.stroke_width(4)))
                    .map_err(e)?;
            }
            ObstacleSpec::Polygon { points } => {
                let pts: Vec<(f64, f64)> = points.iter().map(|p| (p[0], p[1])).collect();
                chart.draw_series(std::iter::once(Polygon::new(pts, grey.filled()))).map_err(e)?;
            }
            ObstacleSpec::Circle { center, radius_m } => {
                let pts: Vec<(f64, f64)> = (0..48)
                    .map(|k| {
                        let a = k as f64 / 48.0 * std::f64::consts::TAU;
                        (center[0] + radius_m * a.cos(), center[1] + radius_m * a.sin())
                    })
                    .collect();
                chart.draw_series(std::iter::once(Polygon::new(pts, grey.filled()))).map_err(e)?;
            }
        }
    }
    let t_max = rec.frames.last().map_or(1.0, |f| f.t_s);
    let mark_every_s = if t_max > 20.0 { 4.0 } else { 2.0 };
    let mark_step = ((mark_every_s / rec.header.dt_s).round() as usize).max(1);

    // Pedestrian paths.
    let mut ids: Vec<u32> = rec.frames.iter().flat_map(|f| f.pedestrians.iter().map(|p| p.id)).collect();
    ids.sort_unstable();
    ids.dedup();
    for (k, id) in ids.iter().enumerate() {
        let color = PED_COLORS[k % PED_COLORS.len()];
        let path: Vec<(usize, (f64, f64))> = rec
            .frames
            .iter()
            .enumerate()
            .filter_map(|(i, f)| f.pedestrians.iter().find(|p| p.id == *id).map(|p| (i, (p.x, p.y))))
            .collect();
        chart
            .draw_series(LineSeries::new(path.iter().map(|(_, p)| *p), color.mix(0.8).stroke_width(2)))
            .map_err(e)?;
        if let Some((_, first)) = path.first() {
            chart.draw_series(std::iter::once(Circle::new(*first, 4, color.filled()))).map_err(e)?;
        }
        let r_px = 5;
        chart
            .draw_series(
                path.iter()
                    .filter(|(i, _)| i % mark_step == 0)
                    .map(|(_, p)| Circle::new(*p, r_px, color.stroke_width(1))),
            )
            .map_err(e)?;
    }

    // Robot path coloured by time.
    let robot: Vec<(f64, (f64, f64))> = rec.frames.iter().map(|f| (f.t_s, (f.robot.x, f.robot.y))).collect();
    for w in robot.windows(2) {
        let c = time_color(w[0].0, t_max);
        chart.draw_series(LineSeries::new([w[0].1, w[1].1], c.stroke_width(4))).map_err(e)?;
    }
    for (i, (t, p)) in robot.iter().enumerate() {
        if i % mark_step == 0 {
            chart
                .draw_series(std::iter::once(Circle::new(*p, 6, time_color(*t, t_max).filled())))
                .map_err(e)?;
            if text {
                chart
                    .draw_series(std::iter::once(Text::new(
                        format!("{t:.0}s"),
                        (p.0 + 0.15, p.1 + 0.15),
                        ("sans-serif", 12),
                    )))
                    .map_err(e)?;
            }
        }
    }
    let s = rec.header.robot_start;
    let g = rec.header.goal;
    chart.draw_series(std::iter::once(Circle::new((s[0], s[1]), 8, BLUE.stroke_width(3)))).map_err(e)?;
    chart.draw_series(std::iter::once(Cross::new((g[0], g[1]), 10, RED.stroke_width(3)))).map_err(e)?;
    if text {
        chart
            .draw_series(std::iter::once(Text::new("goal", (g[0] + 0.2, g[1] - 0.3), ("sans-serif", 14))))
            .map_err(e)?;
        chart
            .draw_series(std::iter::once(Text::new("start", (s[0] + 0.2, s[1] - 0.3), ("sans-serif", 14))))
            .map_err(e)?;
    }
    Ok(())
}
