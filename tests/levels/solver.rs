//! The solver against a plain breadth-first search over push states (no lower bound, no
//! deadlock pruning) on small generated levels: same push counts, moves that replay to a solve.

use mujoban_levels::rules::{Outcome as Rule, apply_move, is_solved};
use mujoban_levels::solver::Outcome;
use mujoban_levels::{Bits, Difficulty, Direction, Level, SolverConfig, generate, parse_level, solve};
use std::collections::{HashSet, VecDeque};

/// Fewest pushes by exhaustive BFS over (boxes, normalised player) states, or `None`.
fn bfs_pushes(level: &Level) -> Option<usize> {
    let g = level.grid();
    let start = *level.state();
    let norm = |player, boxes: &Bits| g.flood(player, boxes).iter().next().unwrap();
    let mut seen = HashSet::new();
    let mut queue = VecDeque::new();
    seen.insert((start.boxes, norm(start.player, &start.boxes)));
    queue.push_back((start, 0usize));
    while let Some((s, pushes)) = queue.pop_front() {
        if is_solved(g, &s) {
            return Some(pushes);
        }
        let reach = g.flood(s.player, &s.boxes);
        for b in s.boxes.iter() {
            for d in Direction::ALL {
                let stand = g.neighbour(b, d.opposite()).unwrap();
                let to = g.neighbour(b, d).unwrap();
                if !reach.contains(stand) || g.is_wall(to) || s.boxes.contains(to) {
                    continue;
                }
                let mut boxes = s.boxes;
                boxes.remove(b);
                boxes.insert(to);
                if seen.insert((boxes, norm(b, &boxes))) {
                    queue.push_back((mujoban_levels::State { player: b, boxes }, pushes + 1));
                }
            }
        }
    }
    None
}

fn replays_to_solve(level: &Level, moves: &[Direction]) -> bool {
    let mut s = *level.state();
    moves
        .iter()
        .all(|&d| apply_move(level.grid(), &mut s, d) != Rule::Blocked)
        && is_solved(level.grid(), &s)
}

#[test]
fn push_counts_are_optimal_against_bfs() {
    let mut checked = 0;
    for d in [
        Difficulty::Easy,
        Difficulty::Two,
        Difficulty::Three,
        Difficulty::Medium,
    ] {
        for seed in 0..25 {
            let level = generate(d, 500 + seed).unwrap();
            let report = solve(&level, &SolverConfig::default());
            let s = report.solution().expect("generated levels are solvable");
            assert_eq!(
                Some(s.pushes),
                bfs_pushes(&level),
                "difficulty {d} seed {seed}\n{level}"
            );
            assert!(
                replays_to_solve(&level, &s.moves),
                "moves {} do not solve\n{level}",
                s.lurd()
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 100);
}

#[test]
fn hand_made_levels_are_optimal_too() {
    let texts = [
        "#######\n#.  $ #\n# @ $.#\n#     #\n#######",
        "########\n#  .   #\n# $$$  #\n#  @ . #\n#   .  #\n########",
        "#######\n#.@ # #\n#$* $ #\n#   $ #\n# ..  #\n#  *  #\n#######",
    ];
    for t in texts {
        let level = parse_level(t, "t").unwrap();
        let s = solve(&level, &SolverConfig::default());
        let sol = s.solution().expect(t);
        assert_eq!(Some(sol.pushes), bfs_pushes(&level), "{t}");
        assert!(replays_to_solve(&level, &sol.moves));
    }
}

#[test]
fn unsolvable_and_out_of_budget_are_reported() {
    // Two boxes side by side in a corridor facing two targets: no push order works.
    let dead = parse_level("########\n#@ $$..#\n########", "t").unwrap();
    assert_eq!(bfs_pushes(&dead), None);
    assert_eq!(
        solve(&dead, &SolverConfig::default()).outcome,
        Outcome::Unsolvable
    );
    let hard = generate(Difficulty::Hard, 3).unwrap();
    let tiny = SolverConfig {
        max_nodes: 1,
        ..SolverConfig::default()
    };
    let r = solve(&hard, &tiny);
    assert!(
        matches!(r.outcome, Outcome::NodeLimit | Outcome::Solved(_)),
        "{:?}",
        r.outcome
    );
    let no_time = SolverConfig {
        time_limit: std::time::Duration::ZERO,
        max_nodes: usize::MAX,
    };
    let r = solve(&hard, &no_time);
    assert!(
        matches!(r.outcome, Outcome::TimeLimit | Outcome::Solved(_)),
        "{:?}",
        r.outcome
    );
}
