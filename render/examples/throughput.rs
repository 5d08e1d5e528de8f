//! Quick frames/s probe (the criterion bench `cargo bench --bench render` is the reference):
//! `cargo run --release -p mujoban-render --example throughput -- [BATCH...]`
//! (environment: `PATTERNS=0` plain looks, `MSAA=4` anti-aliasing, `TOP=1` top-down camera,
//! `EMPTY=1` scenes without shapes, which measures the fixed cost of a batch).

use std::time::Instant;

use mujoban_render::{Renderer, RendererConfig};
use mujoban_sim::{Env, EnvConfig, Scene};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let batches: Vec<usize> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let batches = if batches.is_empty() {
        vec![1, 16, 64]
    } else {
        batches
    };
    let max = *batches.iter().max().unwrap_or(&1);
    let mut env = Env::new(EnvConfig::default())?;
    let t = Instant::now();
    let scenes: Vec<Scene> = (0..max as u64)
        .map(|seed| env.reset(seed).and_then(|_| env.scene()))
        .collect::<Result<_, _>>()?;
    println!("{} scenes in {:.2?}", scenes.len(), t.elapsed());
    let mut scenes = scenes;
    if std::env::var_os("EMPTY").is_some() {
        for s in &mut scenes {
            s.static_shapes.clear();
            s.dynamic_shapes.clear();
        }
    }
    let t = Instant::now();
    // PATTERNS=0 draws plain wall and floor colours; MSAA=4 turns on anti-aliasing.
    let patterns = std::env::var("PATTERNS").map_or(true, |v| v != "0");
    let msaa_samples = std::env::var("MSAA")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1);
    let mut renderer = Renderer::new(RendererConfig {
        batch_capacity: max,
        patterns,
        msaa_samples,
        ..Default::default()
    })?;
    println!("renderer {} in {:.2?}", renderer.adapter(), t.elapsed());
    for &b in &batches {
        let mut out = vec![0u8; b * renderer.image_bytes()];
        let top = std::env::var_os("TOP").is_some();
        renderer.render_egocentric_into(&scenes[..b], &mut out)?;
        let iters = (4000 / b).max(20);
        let t = Instant::now();
        for _ in 0..iters {
            if top {
                renderer.render_top_down_into(&scenes[..b], &mut out)?;
            } else {
                renderer.render_egocentric_into(&scenes[..b], &mut out)?;
            }
        }
        let secs = t.elapsed().as_secs_f64();
        println!(
            "batch {b:5}: {:8.0} ego frames/s ({:.3} ms per batch)",
            (iters * b) as f64 / secs,
            1e3 * secs / iters as f64
        );
    }
    Ok(())
}
