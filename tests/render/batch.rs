//! Batching: a batch of B views equals B single renders; mixed cameras in one batch; the
//! pixel environments render what their scenes show.

use mujoban_render::{Image, PixelConfig, PixelEnv, PixelVecEnv, RendererConfig, View};
use mujoban_sim::{Env, EnvConfig, Scene, VecEnv};

use super::{gpu, renderer};

/// Egocentric scenes of the start states of `n` episodes.
fn scenes(n: u64) -> Vec<Scene> {
    let mut env = Env::new(EnvConfig::default()).unwrap();
    (0..n)
        .map(|seed| {
            env.reset(seed).unwrap();
            env.scene().expect("scene after reset")
        })
        .collect()
}

/// Every view is rasterised alone at the same window coordinates, wherever it lands in the
/// atlas, so a view's pixels equal a single render of it exactly (a pixel agent's episode
/// must not depend on its slot).
fn assert_same(batch: &Image, single: &Image, what: &str) {
    let d = batch.diff(single, 0);
    assert_eq!(d.max_abs, 0, "{what}: batch and single render differ: {d:?}");
}

#[test]
#[cfg_attr(
    mujoban_skip_gpu_tests,
    ignore = "needs a graphics adapter (MUJOBAN_SKIP_GPU_TESTS=1)"
)]
fn a_batch_of_b_equals_b_single_renders() {
    // Capacity 4 < 12 views also exercises growing the atlas.
    let config = RendererConfig {
        batch_capacity: 4,
        ..RendererConfig::default()
    };
    let mut r = renderer(config);
    let scenes = scenes(6);
    let views: Vec<View> = scenes
        .iter()
        .flat_map(|s| [View::egocentric(s), View::top_down(s)])
        .collect();
    let batch = r.render(&views).unwrap().to_vec();
    assert_eq!(batch.len(), views.len() * 64 * 64 * 3);
    for (i, view) in views.iter().enumerate() {
        let single = r.render_image(*view).unwrap();
        assert_same(
            &Image::from_batch(&batch, i, 64, 64),
            &single,
            &format!("view {i}"),
        );
    }
    // The allocation-free path gives the same pixels (at other atlas places: views 0..6).
    let mut out = vec![0; scenes.len() * r.image_bytes()];
    r.render_egocentric_into(&scenes, &mut out).unwrap();
    for i in 0..scenes.len() {
        assert_same(
            &Image::from_batch(&out, i, 64, 64),
            &Image::from_batch(&batch, 2 * i, 64, 64),
            &format!("egocentric {i}"),
        );
    }
}

#[test]
#[cfg_attr(
    mujoban_skip_gpu_tests,
    ignore = "needs a graphics adapter (MUJOBAN_SKIP_GPU_TESTS=1)"
)]
fn a_batch_larger_than_one_atlas_column_wraps_into_columns() {
    // 300 views of 64 px are 19,200 rows: more than lavapipe's 16,384-pixel textures hold, so
    // the atlas wraps into a second column there (GPUs with 32,768 keep one column).
    let mut r = renderer(RendererConfig::default());
    let scenes = scenes(3);
    let views: Vec<View> = (0..300).map(|i| View::egocentric(&scenes[i % 3])).collect();
    let batch = r.render(&views).unwrap().to_vec();
    for i in [0, 1, 2, 255, 256, 257, 299] {
        let single = r.render_image(views[i]).unwrap();
        assert_same(
            &Image::from_batch(&batch, i, 64, 64),
            &single,
            &format!("view {i}"),
        );
    }
}

#[test]
#[cfg_attr(
    mujoban_skip_gpu_tests,
    ignore = "needs a graphics adapter (MUJOBAN_SKIP_GPU_TESTS=1)"
)]
fn the_pixel_vec_env_renders_every_slot() {
    let vec = VecEnv::new(EnvConfig::default(), 3).unwrap();
    let mut env = gpu(PixelVecEnv::new(vec, &PixelConfig::with_top_down(32)));
    env.reset(11).unwrap();
    let actions = [-1.0f32, 0.3].repeat(3);
    for _ in 0..5 {
        env.step(&actions).unwrap();
    }
    let ego = env.egocentric().to_vec();
    let top = env.top_down().unwrap().to_vec();
    assert_eq!((ego.len(), top.len()), (3 * 64 * 64 * 3, 3 * 32 * 32 * 3));
    let mut r = renderer(RendererConfig::default());
    for (i, scene) in env.scenes().iter().enumerate() {
        let single = r.render_image(View::egocentric(scene)).unwrap();
        assert_same(&Image::from_batch(&ego, i, 64, 64), &single, &format!("slot {i}"));
    }
    assert!(
        ego[..64 * 64 * 3] != ego[64 * 64 * 3..2 * 64 * 64 * 3],
        "slots 0 and 1 look alike"
    );
}

#[test]
#[cfg_attr(
    mujoban_skip_gpu_tests,
    ignore = "needs a graphics adapter (MUJOBAN_SKIP_GPU_TESTS=1)"
)]
fn the_pixel_env_renders_after_reset_and_step() {
    let env = Env::new(EnvConfig::default()).unwrap();
    let mut env = gpu(PixelEnv::new(env, &PixelConfig::default()));
    assert!(env.top_down().is_none());
    env.reset(5).unwrap();
    let first = env.egocentric().to_vec();
    for _ in 0..10 {
        env.step(&[-1.0, 0.0]).unwrap();
    }
    assert_eq!(first.len(), 64 * 64 * 3);
    assert!(
        first != env.egocentric(),
        "rolling forward for 0.5 s changed nothing"
    );
}
