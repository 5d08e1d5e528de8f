//! The command-line program end to end: levels round trip, an episode GIF, the demo.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn mujoban(args: &[&str], dir: &Path) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_mujoban"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "mujoban {args:?} failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mujoban-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Frames and size of a GIF file.
fn gif_frames(path: &Path) -> (usize, u16, u16) {
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options.read_info(std::fs::File::open(path).unwrap()).unwrap();
    let (w, h) = (decoder.width(), decoder.height());
    let mut frames = 0;
    while decoder.read_next_frame().unwrap().is_some() {
        frames += 1;
    }
    (frames, w, h)
}

#[test]
fn generated_levels_are_solved_by_the_cli() {
    let dir = temp_dir("levels");
    let out = mujoban(
        &[
            "levels",
            "generate",
            "--difficulty",
            "3",
            "--count",
            "4",
            "--seed",
            "9",
        ],
        &dir,
    );
    std::fs::write(dir.join("set.txt"), &out.stdout).unwrap();
    let solved = mujoban(&["levels", "solve", "set.txt"], &dir);
    let text = String::from_utf8_lossy(&solved.stdout);
    assert!(text.contains("summary: 4/4 solved"), "{text}");
    let shown = mujoban(&["levels", "show", "set.txt", "--index", "2"], &dir);
    assert!(String::from_utf8_lossy(&shown.stdout).contains("10x10, 2 boxes"));
}

#[test]
fn an_episode_is_written_as_a_gif_with_both_views() {
    let dir = temp_dir("episode");
    let out = mujoban(
        &[
            "episode",
            "--difficulty",
            "1",
            "--seed",
            "2",
            "--size",
            "64",
            "--out",
            "ep.gif",
        ],
        &dir,
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("solved"), "{text}");
    let (frames, w, h) = gif_frames(&dir.join("ep.gif"));
    assert_eq!((w, h), (128, 64 + 14), "two 64x64 views over a caption strip");
    assert!(frames >= 2, "{frames} frames");
}

#[test]
fn the_demo_runs_on_defaults_and_writes_its_gif() {
    let dir = temp_dir("demo");
    let out = mujoban(&[], &dir);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("solved: return"), "{text}");
    let (frames, w, _) = gif_frames(&dir.join("out/demo.gif"));
    assert_eq!(w, 320);
    assert!(frames > 10);
}
