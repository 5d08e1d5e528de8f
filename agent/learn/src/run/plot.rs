//! Learning curves of a run as one PNG: a panel per logged metric, against env steps. Text is
//! drawn with DejaVu Sans Mono (Bitstream Vera licence, `assets/`) through plotters' `ab_glyph`
//! backend, so no system fonts are needed.

use super::folder::RunDir;
use super::metrics::{Metric, MetricsLine, read_metrics};
use crate::error::{Error, Result};
use plotters::prelude::*;
use std::path::PathBuf;
use std::sync::Once;

const FONT: &[u8] = include_bytes!("../../assets/DejaVuSansMono.ttf");
const FAMILY: &str = "sans-serif";
const PANEL: (u32, u32) = (420, 300);
const COLUMNS: usize = 4;

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        plotters::style::register_font(FAMILY, FontStyle::Normal, FONT)
            .unwrap_or_else(|_| panic!("the bundled font parses"));
    });
}

/// Draws `RUN_DIR/plots/curves.png` from `metrics.jsonl` and returns its path: one panel per
/// metric that has at least one finite value, x = env steps.
pub fn plot(run: &RunDir) -> Result<PathBuf> {
    let lines = read_metrics(&run.metrics())?;
    let dir = run.plots();
    std::fs::create_dir_all(&dir).map_err(|source| Error::Io {
        path: dir.clone(),
        source,
    })?;
    let path = dir.join("curves.png");
    let io = |source| Error::Io {
        path: path.clone(),
        source,
    };
    let (width, height, rgb) = render(&lines).map_err(|e| io(std::io::Error::other(e)))?;
    let file = std::fs::File::create(&path).map_err(io)?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(|e| io(std::io::Error::other(e)))?;
    writer
        .write_image_data(&rgb)
        .map_err(|e| io(std::io::Error::other(e)))?;
    writer.finish().map_err(|e| io(std::io::Error::other(e)))?;
    Ok(path)
}

/// Renders the panels into an RGB buffer: `(width, height, pixels)`.
fn render(lines: &[MetricsLine]) -> std::result::Result<(u32, u32, Vec<u8>), String> {
    register_font();
    let series: Vec<(Metric, Vec<(f64, f64)>)> = Metric::ALL
        .into_iter()
        .map(|m| {
            let pts = lines
                .iter()
                .filter_map(|l| {
                    l.values
                        .get(&m)
                        .filter(|v| v.is_finite())
                        .map(|v| (l.env_steps as f64, *v))
                })
                .collect::<Vec<_>>();
            (m, pts)
        })
        .filter(|(_, pts)| !pts.is_empty())
        .collect();
    let panels = series.len().max(1);
    let rows = panels.div_ceil(COLUMNS);
    let cols = panels.min(COLUMNS);
    let (width, height) = (PANEL.0 * cols as u32, PANEL.1 * rows as u32);
    let mut rgb = vec![255u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        let e = |e: &dyn std::fmt::Display| e.to_string();
        root.fill(&WHITE).map_err(|x| e(&x))?;
        let areas = root.split_evenly((rows, cols));
        for ((metric, pts), area) in series.iter().zip(areas) {
            let (x0, x1) = bounds(pts.iter().map(|p| p.0));
            let (y0, y1) = bounds(pts.iter().map(|p| p.1));
            let mut chart = ChartBuilder::on(&area)
                .caption(metric.name(), (FAMILY, 18))
                .margin(8)
                .x_label_area_size(28)
                .y_label_area_size(56)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|x| e(&x))?;
            chart
                .configure_mesh()
                .x_labels(4)
                .y_labels(5)
                .label_style((FAMILY, 12))
                .x_label_formatter(&|x| format_count(*x))
                .draw()
                .map_err(|x| e(&x))?;
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), BLUE.stroke_width(2)))
                .map_err(|x| e(&x))?;
        }
        root.present().map_err(|x| e(&x))?;
    }
    Ok((width, height, rgb))
}

/// A padded `[min, max]` range of finite values (a flat series gets a unit range).
fn bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 {
        return (lo - 0.5, hi + 0.5);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

fn format_count(x: f64) -> String {
    if x.abs() >= 1e6 {
        format!("{:.1}M", x / 1e6)
    } else if x.abs() >= 1e3 {
        format!("{:.0}k", x / 1e3)
    } else {
        format!("{x:.0}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::{MetricsLine, MetricsWriter};

    /// Two metrics give a 2-panel image; each panel carries ink (curves, axes) and its caption
    /// strip is not blank (text is drawn); the PNG is written.
    #[test]
    fn draws_one_panel_per_metric() {
        let run = RunDir::create(crate::run::folder::tests::scratch("plot").join("run")).unwrap();
        let mut w = MetricsWriter::open(&run.metrics(), None).unwrap();
        for i in 0..20u64 {
            let mut l = MetricsLine {
                learner_steps: i,
                env_steps: i * 100,
                wall_s: i as f64,
                ..Default::default()
            };
            l.values.insert(Metric::EpisodeReturn, (i as f64).sqrt());
            l.values.insert(Metric::LossCritic, 1.0 / (1.0 + i as f64));
            w.write(&l).unwrap();
        }
        let lines = read_metrics(&run.metrics()).unwrap();
        let (width, height, rgb) = render(&lines).unwrap();
        assert_eq!((width, height), (2 * PANEL.0, PANEL.1));
        let px = |x: u32, y: u32| {
            let i = ((y * width + x) * 3) as usize;
            [rgb[i], rgb[i + 1], rgb[i + 2]]
        };
        for panel in 0..2 {
            let (mut ink, mut caption_ink) = (0, 0);
            for y in 0..PANEL.1 {
                for x in panel * PANEL.0..(panel + 1) * PANEL.0 {
                    if px(x, y) != [255, 255, 255] {
                        ink += 1;
                        if y < 28 {
                            caption_ink += 1;
                        }
                    }
                }
            }
            assert!(ink > 2000, "panel {panel}: {ink} non-white pixels");
            assert!(
                caption_ink > 50,
                "panel {panel}: caption has {caption_ink} non-white pixels"
            );
        }
        let path = plot(&run).unwrap();
        assert_eq!(&std::fs::read(path).unwrap()[1..4], b"PNG");
    }
}
