//! An animated replay of a recording as a GIF: obstacles, each person as a disc with a short
//! trail, the robot as a disc with its heading and its path so far, the goal. Frames are
//! taken every `1 / fps` seconds of simulated time and shown in real time.

use std::path::Path;

use plotters::prelude::*;

use crate::picture::PictureError;
use crate::recording::Recording;
use crate::scenario::ObstacleSpec;

/// Writes an animated GIF replay of `rec` at `fps` frames per second of simulated time.
pub fn write_gif(rec: &Recording, path: &Path, fps: f64) -> Result<usize, PictureError> {
    let err = |m: String| PictureError::new(path, m);
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| err(e.to_string()))?;
    }
    let fps = fps.clamp(1.0, 50.0);
    let every = ((1.0 / fps) / rec.header.dt_s).round().max(1.0) as usize;
    let delay_ms = (every as f64 * rec.header.dt_s * 1000.0).round() as u32;
    let size = (480u32, 480u32);
    let root = BitMapBackend::gif(path, size, delay_ms).map_err(|e| err(e.to_string()))?.into_drawing_area();
    let bounds = crate::picture::bounds(rec);
    let mut frames = 0;
    for k in (0..rec.frames.len()).step_by(every) {
        draw_frame(&root, rec, k, bounds, size.0).map_err(err)?;
        root.present().map_err(|x| err(x.to_string()))?;
        frames += 1;
    }
    Ok(frames)
}

/// Frame `k` of `rec` as a `side_px` × `side_px` RGB picture (row-major, 3 bytes a pixel), drawn
/// as the replay draws it: what `SocNavEnv.render()` returns.
pub fn frame_rgb(rec: &Recording, k: usize, side_px: u32) -> Result<Vec<u8>, PictureError> {
    let mut buffer = vec![0u8; side_px as usize * side_px as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (side_px, side_px)).into_drawing_area();
        let err = |m: String| PictureError::new(std::path::Path::new("<frame>"), m);
        draw_frame(
            &root,
            rec,
            k.min(rec.frames.len().saturating_sub(1)),
            crate::picture::bounds(rec),
            side_px,
        )
        .map_err(err)?;
        root.present().map_err(|x| err(x.to_string()))?;
    }
    Ok(buffer)
}

/// Draws frame `k` of `rec` on `root`, the world window `bounds` across `width_px` pixels.
fn draw_frame<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    rec: &Recording,
    k: usize,
    (x0, x1, y0, y1): (f64, f64, f64, f64),
    width_px: u32,
) -> Result<(), String> {
    let px_per_m = width_px as f64 / (x1 - x0);
    let disc = |r: f64| ((r * px_per_m).round() as i32).max(2);
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let mut chart = ChartBuilder::on(root).build_cartesian_2d(x0..x1, y0..y1).map_err(e)?;
    let grey = RGBColor(120, 120, 120);
    for o in &rec.header.obstacles {
        match o {
            ObstacleSpec::Segment { a, b } => {
                chart
                    .draw_series(LineSeries::new([(a[0], a[1]), (b[0], b[1])], grey.stroke_width(3)))
                    .map_err(e)?;
            }
            ObstacleSpec::Polygon { points } => {
                let pts: Vec<(f64, f64)> = points.iter().map(|p| (p[0], p[1])).collect();
                chart.draw_series(std::iter::once(Polygon::new(pts, grey.filled()))).map_err(e)?;
            }
            ObstacleSpec::Circle { center, radius_m } => {
                chart
                    .draw_series(std::iter::once(Circle::new(
                        (center[0], center[1]),
                        disc(*radius_m),
                        grey.filled(),
                    )))
                    .map_err(e)?;
            }
        }
    }
    let g = rec.header.goal;
    chart.draw_series(std::iter::once(Cross::new((g[0], g[1]), 8, RED.stroke_width(2)))).map_err(e)?;
    let f = &rec.frames[k];
    let trail_from = k.saturating_sub((2.0 / rec.header.dt_s) as usize);
    for p in &f.pedestrians {
        let trail: Vec<(f64, f64)> = rec.frames[trail_from..=k]
            .iter()
            .filter_map(|g| g.pedestrians.iter().find(|q| q.id == p.id).map(|q| (q.x, q.y)))
            .collect();
        let color = RGBColor(230, 120, 20);
        chart.draw_series(LineSeries::new(trail, color.mix(0.5).stroke_width(2))).map_err(e)?;
        chart
            .draw_series(std::iter::once(Circle::new((p.x, p.y), disc(p.radius_m), color.filled())))
            .map_err(e)?;
    }
    let path_so_far: Vec<(f64, f64)> = rec.frames[..=k].iter().map(|g| (g.robot.x, g.robot.y)).collect();
    chart.draw_series(LineSeries::new(path_so_far, BLUE.mix(0.6).stroke_width(2))).map_err(e)?;
    let r = &f.robot;
    let color = if f.fault.is_some() { RED } else { BLUE };
    chart
        .draw_series(std::iter::once(Circle::new(
            (r.x, r.y),
            disc(rec.header.robot_radius_m),
            color.filled(),
        )))
        .map_err(e)?;
    let tip = (r.x + r.theta.cos() * 0.6, r.y + r.theta.sin() * 0.6);
    chart.draw_series(LineSeries::new([(r.x, r.y), tip], BLACK.stroke_width(2))).map_err(e)?;
    Ok(())
}
