//! Generator invariants: every difficulty gives 10x10 levels with a wall border, the paper's
//! box count, one connected floor region, determinism by seed (also across thread counts) and
//! solvability.

use mujoban_levels::{Bits, Difficulty, Level, SolverConfig, generate, solve};
use rayon::prelude::*;

const SEEDS: u64 = 40;

fn check_invariants(level: &Level, d: Difficulty, seed: u64) {
    let g = level.grid();
    let ctx = format!("difficulty {d} seed {seed}\n{level}");
    assert_eq!((g.width(), g.height()), (10, 10), "{ctx}");
    for i in 0..10 {
        for cell in [g.index(0, i), g.index(9, i), g.index(i, 0), g.index(i, 9)] {
            assert!(
                g.is_wall(cell),
                "border cell {:?} is not a wall: {ctx}",
                g.row_col(cell)
            );
        }
    }
    assert_eq!(level.num_boxes(), d.boxes(), "{ctx}");
    assert_eq!(g.targets().len(), d.boxes(), "{ctx}");
    assert!(
        level.state().boxes.and(g.targets()).is_empty(),
        "the generator leaves no box on a target: {ctx}"
    );
    // The floor is one region: flooding from the player (boxes ignored) reaches every non-wall.
    let floor: Bits = (0..100).filter(|&c| !g.is_wall(c)).collect();
    assert_eq!(g.flood(level.state().player, &Bits::EMPTY), floor, "{ctx}");
    // The generated room fits in the difficulty's grid, centred in the 10x10 board.
    let off = (10 - d.size()) / 2;
    for c in floor.iter() {
        let (r, col) = g.row_col(c);
        assert!(
            r > off && r < off + d.size() - 1 && col > off && col < off + d.size() - 1,
            "{ctx}"
        );
    }
}

#[test]
fn generated_levels_satisfy_the_invariants_and_are_solvable() {
    for d in Difficulty::ALL {
        let levels: Vec<Level> = (0..SEEDS)
            .into_par_iter()
            .map(|s| generate(d, s).unwrap())
            .collect();
        for (seed, level) in levels.iter().enumerate() {
            check_invariants(level, d, seed as u64);
            let report = solve(level, &SolverConfig::default());
            assert!(
                report.solution().is_some(),
                "unsolved: difficulty {d} seed {seed}\n{level}"
            );
        }
    }
}

#[test]
fn same_seed_same_level_for_any_thread_count() {
    let gen_with = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                (0..16u64)
                    .into_par_iter()
                    .map(|s| generate(Difficulty::Hard, s).unwrap().to_string())
                    .collect::<Vec<_>>()
            })
    };
    assert_eq!(gen_with(1), gen_with(2));
    assert_eq!(gen_with(1), gen_with(5));
}

/// Pins the generator's output for one seed: it must not change across machines, operating
/// systems or releases of our dependencies (rand_chacha's ChaCha8 stream is portable).
#[test]
fn seed_42_hard_level_is_pinned() {
    let level = generate(Difficulty::Hard, 42).unwrap();
    assert_eq!(level.to_string(), PINNED_HARD_42, "got\n{level}");
}

const PINNED_HARD_42: &str = "##########\n#######  #\n####### .#\n#######.$#\n#######. #\n#######$.#\n#######  #\n#####@$ $#\n######   #\n##########";
