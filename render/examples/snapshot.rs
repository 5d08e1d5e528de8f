//! Renders the egocentric and top-down views of a fixed level to PNG files:
//! `cargo run --release -p mujoban-render --example snapshot -- OUT_DIR [WALL FLOOR]`.

use std::path::PathBuf;

use mujoban_levels::parse_level;
use mujoban_render::{Renderer, RendererConfig, View};
use mujoban_sim::{Appearance, EnvConfig, WalkerPose, level_scene};

const LEVEL: &str = "\
##########
#   ######
# $ .  ###
#  ##  ###
# @ $* . #
##  ###  #
##  ###  #
#    $  .#
#        #
##########
";

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let out = PathBuf::from(args.get(1).map(String::as_str).unwrap_or("/tmp/mujoban-snapshot"));
    let wall = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0);
    let floor = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(0);
    std::fs::create_dir_all(&out)?;
    let level = parse_level(LEVEL, "snapshot")?;
    let pose = WalkerPose::at_player(&level, std::f32::consts::FRAC_PI_2);
    let scene = level_scene(&level, &EnvConfig::default(), Appearance { wall, floor }, pose)?;
    let mut ego = Renderer::new(RendererConfig::default())?;
    println!("adapter: {}", ego.adapter());
    let mut top = ego.sibling(RendererConfig::with_size(128, 128))?;
    ego.render_image(View::egocentric(&scene))?
        .save_png(&out.join("ego.png"))?;
    top.render_image(View::top_down(&scene))?
        .save_png(&out.join("top.png"))?;
    let mut big = ego.sibling(RendererConfig::with_size(256, 256))?;
    big.render_image(View::egocentric(&scene))?
        .save_png(&out.join("ego_256.png"))?;
    println!("wrote {}", out.display());
    Ok(())
}
