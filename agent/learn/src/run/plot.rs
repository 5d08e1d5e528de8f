//! Learning curves as one PNG, a panel per metric against env steps: every logged metric of a
//! run ([`plot`]), or chosen metrics of several runs overlaid, one colour per run, optionally
//! smoothed ([`compare`]). Text is drawn with DejaVu Sans Mono (Bitstream Vera licence,
//! `assets/`) through plotters' `ab_glyph` backend, so no system fonts are needed.

use super::folder::RunDir;
use super::metrics::{Metric, MetricsLine, read_metrics};
use crate::error::{Error, Result};
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

const FONT: &[u8] = include_bytes!("../../assets/DejaVuSansMono.ttf");
const FAMILY: &str = "sans-serif";
const PANEL: (u32, u32) = (420, 300);
const COLUMNS: usize = 4;
/// Colours of the overlaid runs, in order (then repeated).
const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
];

/// One curve of a panel: its legend label (empty: no legend) and its points.
type Curve = (String, Vec<(f64, f64)>);

/// Height of one line of the legend strip above overlaid panels, pixels.
const LEGEND_LINE: u32 = 18;
/// Font size of the legend, and the advance of one of its (monospace) characters, pixels.
const LEGEND_FONT: u32 = 12;
const LEGEND_CHAR: f64 = 7.3;
/// Width of a legend entry's line sample and the gaps after it and after its label.
const LEGEND_SAMPLE: i32 = 16;
const LEGEND_GAP: (i32, i32) = (6, 18);

/// Where each legend entry starts in the strip, `(x, line)`, wrapping to a new line when the
/// next entry would pass `width`.
fn legend_layout(labels: &[&str], width: u32) -> Vec<(i32, u32)> {
    let mut at = Vec::with_capacity(labels.len());
    let (mut x, mut line) = (LEGEND_GAP.1 / 2, 0);
    for label in labels {
        let w = LEGEND_SAMPLE + LEGEND_GAP.0 + (LEGEND_CHAR * label.chars().count() as f64).ceil() as i32;
        if x > LEGEND_GAP.1 / 2 && x + w > width as i32 {
            (x, line) = (LEGEND_GAP.1 / 2, line + 1);
        }
        at.push((x, line));
        x += w + LEGEND_GAP.1;
    }
    at
}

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
    let panels = Metric::ALL
        .into_iter()
        .map(|m| (m, vec![(String::new(), points(&lines, m, 1))]))
        .filter(|(_, curves)| !curves[0].1.is_empty())
        .collect::<Vec<_>>();
    let path = dir.join("curves.png");
    write_png(&path, &panels)?;
    Ok(path)
}

/// Draws `metrics` of several runs into `out`, one panel per metric and one coloured curve per
/// run, labelled in one legend strip above the panels (on more lines when the labels do not
/// fit on one), so that no legend hides a curve; each curve is the trailing mean of `smooth`
/// logged points (1: as logged). `runs` pairs each run's label with its metrics lines. A
/// metric no run logged is an error (a misspelt or unlogged name should not give an empty
/// panel).
pub fn compare(
    runs: &[(String, Vec<MetricsLine>)],
    metrics: &[Metric],
    smooth: usize,
    out: &Path,
) -> Result<()> {
    let mut panels = Vec::with_capacity(metrics.len());
    for &m in metrics {
        let curves: Vec<Curve> = runs
            .iter()
            .map(|(label, lines)| (label.clone(), points(lines, m, smooth)))
            .collect();
        if curves.iter().all(|(_, pts)| pts.is_empty()) {
            return Err(Error::Config {
                field: "metrics",
                value: m.name().to_string(),
                reason: "no run logged this metric",
            });
        }
        panels.push((m, curves));
    }
    write_png(out, &panels)
}

/// The finite values of `metric` against env steps, each the mean of itself and the up to
/// `smooth - 1` values before it.
fn points(lines: &[MetricsLine], metric: Metric, smooth: usize) -> Vec<(f64, f64)> {
    let raw: Vec<(f64, f64)> = lines
        .iter()
        .filter_map(|l| {
            l.values
                .get(&metric)
                .filter(|v| v.is_finite())
                .map(|v| (l.env_steps as f64, *v))
        })
        .collect();
    let k = smooth.max(1);
    (0..raw.len())
        .map(|i| {
            let from = (i + 1).saturating_sub(k);
            let mean = raw[from..=i].iter().map(|p| p.1).sum::<f64>() / (i + 1 - from) as f64;
            (raw[i].0, mean)
        })
        .collect()
}

fn write_png(path: &Path, panels: &[(Metric, Vec<Curve>)]) -> Result<()> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let (width, height, rgb) = render(panels).map_err(|e| io(std::io::Error::other(e)))?;
    let file = std::fs::File::create(path).map_err(io)?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(|e| io(std::io::Error::other(e)))?;
    writer
        .write_image_data(&rgb)
        .map_err(|e| io(std::io::Error::other(e)))?;
    writer.finish().map_err(|e| io(std::io::Error::other(e)))?;
    Ok(())
}

/// Renders the panels into an RGB buffer: `(width, height, pixels)`.
fn render(panels: &[(Metric, Vec<Curve>)]) -> std::result::Result<(u32, u32, Vec<u8>), String> {
    register_font();
    let count = panels.len().max(1);
    let rows = count.div_ceil(COLUMNS);
    let cols = count.min(COLUMNS);
    let width = PANEL.0 * cols as u32;
    // Overlaid runs get one legend strip above every panel (the runs are the same in each),
    // so no legend hides a curve.
    let labels: Vec<&str> = panels
        .first()
        .map(|(_, curves)| curves.iter().map(|(label, _)| label.as_str()).collect())
        .unwrap_or_default();
    let legend = labels.iter().any(|label| !label.is_empty());
    let layout = if legend {
        legend_layout(&labels, width)
    } else {
        Vec::new()
    };
    let strip = layout.last().map_or(0, |&(_, line)| (line + 1) * LEGEND_LINE + 6);
    let height = strip + PANEL.1 * rows as u32;
    let mut rgb = vec![255u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        let e = |e: &dyn std::fmt::Display| e.to_string();
        root.fill(&WHITE).map_err(|x| e(&x))?;
        let (top, body) = root.split_vertically(strip);
        let font = (FAMILY, LEGEND_FONT).into_font().color(&BLACK);
        for (i, (label, &(x, line))) in labels.iter().zip(&layout).enumerate() {
            let colour = PALETTE[i % PALETTE.len()];
            let y = (3 + line * LEGEND_LINE + LEGEND_LINE / 2) as i32;
            top.draw(&PathElement::new(
                [(x, y), (x + LEGEND_SAMPLE, y)],
                colour.stroke_width(3),
            ))
            .map_err(|x| e(&x))?;
            let text_at = (x + LEGEND_SAMPLE + LEGEND_GAP.0, y - LEGEND_FONT as i32 / 2 - 1);
            top.draw(&Text::new(label.to_string(), text_at, font.clone()))
                .map_err(|x| e(&x))?;
        }
        let areas = body.split_evenly((rows, cols));
        for ((metric, curves), area) in panels.iter().zip(areas) {
            let all = || curves.iter().flat_map(|(_, pts)| pts.iter());
            let (x0, x1) = bounds(all().map(|p| p.0));
            let (y0, y1) = bounds(all().map(|p| p.1));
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
            for (i, (_, pts)) in curves.iter().enumerate() {
                let colour = PALETTE[i % PALETTE.len()];
                chart
                    .draw_series(LineSeries::new(pts.iter().copied(), colour.stroke_width(2)))
                    .map_err(|x| e(&x))?;
            }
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
        let panels: Vec<(Metric, Vec<Curve>)> = [Metric::EpisodeReturn, Metric::LossCritic]
            .into_iter()
            .map(|m| (m, vec![(String::new(), points(&lines, m, 1))]))
            .collect();
        let (width, height, rgb) = render(&panels).unwrap();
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

    /// Legend entries go left to right and wrap to a new line instead of passing the width.
    #[test]
    fn legend_entries_wrap_at_the_width() {
        let at = legend_layout(&["a", "bb"], 840);
        assert_eq!(at.len(), 2);
        assert_eq!((at[0].1, at[1].1), (0, 0));
        assert!(at[1].0 > at[0].0);
        let long = "x".repeat(60);
        let at = legend_layout(&[&long, &long, "y"], 840);
        assert_eq!(at.iter().map(|a| a.1).collect::<Vec<_>>(), vec![0, 1, 1]);
        assert_eq!(at[0].0, at[1].0);
    }

    /// The trailing mean covers the point and the ones before it, fewer at the start; values
    /// that are not finite are left out.
    #[test]
    fn smoothing_is_a_trailing_mean() {
        let lines: Vec<MetricsLine> = [1.0, 3.0, f64::NAN, 5.0, 7.0]
            .into_iter()
            .enumerate()
            .map(|(i, v)| {
                let mut l = MetricsLine {
                    env_steps: 10 * i as u64,
                    ..Default::default()
                };
                l.values.insert(Metric::QMean, v);
                l
            })
            .collect();
        let pts = points(&lines, Metric::QMean, 2);
        assert_eq!(pts, vec![(0.0, 1.0), (10.0, 2.0), (30.0, 4.0), (40.0, 6.0)]);
        assert_eq!(points(&lines, Metric::QMean, 1)[2], (30.0, 5.0));
    }

    /// Two runs overlaid: the PNG is written with one panel per asked metric and both runs'
    /// colours in it; a metric neither run logged is an error.
    #[test]
    fn compare_overlays_runs_and_rejects_unlogged_metrics() {
        let run = |slope: f64| -> Vec<MetricsLine> {
            (0..30u64)
                .map(|i| {
                    let mut l = MetricsLine {
                        env_steps: i * 100,
                        ..Default::default()
                    };
                    l.values.insert(Metric::QMean, slope * i as f64);
                    l.values
                        .insert(Metric::LossCritic, 1.0 / (1.0 + slope * i as f64));
                    l
                })
                .collect()
        };
        let runs = vec![("a".to_string(), run(1.0)), ("b".to_string(), run(2.0))];
        let dir = crate::run::folder::tests::scratch("compare");
        std::fs::create_dir_all(&dir).unwrap();
        let out = dir.join("cmp.png");
        compare(&runs, &[Metric::QMean, Metric::LossCritic], 4, &out).unwrap();
        let bytes = std::fs::read(&out).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        let panels: Vec<(Metric, Vec<Curve>)> = [Metric::QMean, Metric::LossCritic]
            .into_iter()
            .map(|m| {
                let curves = runs
                    .iter()
                    .map(|(label, l)| (label.clone(), points(l, m, 4)))
                    .collect();
                (m, curves)
            })
            .collect();
        let (width, height, rgb) = render(&panels).unwrap();
        // One legend line above the panels: both labels fit in 840 pixels.
        let strip = LEGEND_LINE + 6;
        assert_eq!((width, height), (2 * PANEL.0, strip + PANEL.1));
        let (legend, plots) = rgb.split_at((strip * width * 3) as usize);
        for colour in &PALETTE[..2] {
            let hits = |px: &[u8]| {
                px.chunks(3)
                    .filter(|p| p[0] == colour.0 && p[1] == colour.1 && p[2] == colour.2)
                    .count()
            };
            assert!(
                hits(plots) > 200,
                "{colour:?}: {} pixels in the panels",
                hits(plots)
            );
            assert!(
                hits(legend) >= 16,
                "{colour:?}: {} pixels in the legend",
                hits(legend)
            );
        }
        let text = legend
            .chunks(3)
            .filter(|p| p[0] == p[1] && p[1] == p[2] && p[0] < 128)
            .count();
        assert!(text > 10, "legend labels: {text} dark pixels");
        assert!(compare(&runs, &[Metric::KlMean], 1, &out).is_err());
    }
}
