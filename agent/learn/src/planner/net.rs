//! The learned planner's network as a deployable module: a [`Drc`] with its config, saved as a
//! folder (`net.toml` + `weights.bpk`) and acting greedily on batches of abstract states.

use super::symmetry::Symmetry;
use super::visits::Visits;
use crate::error::{Error, Result};
use crate::nn::input::abstract_states;
use crate::nn::{Drc, DrcConfig};
use burn::module::Module;
use burn::prelude::*;
use mujoban_levels::rules::{self, Outcome};
use mujoban_levels::solver::Solver;
use mujoban_levels::{Action, Grid, State};
use serde::{Deserialize, Serialize};
use std::cmp::Reverse;
use std::path::Path;

pub use crate::run::{NET_FILE, WEIGHTS_FILE};

/// A planner network on a plain (inference) device.
#[derive(Clone, Debug)]
pub struct PlannerNet {
    config: DrcConfig,
    drc: Drc,
    device: Device,
    /// Whether [`PlannerNet::heads`] averages over the grid's symmetries.
    average_symmetries: bool,
}

impl PlannerNet {
    /// Wraps `drc` (built from `config`), moving it off autodiff for acting.
    pub fn new(config: DrcConfig, drc: &Drc) -> PlannerNet {
        PlannerNet {
            config,
            drc: drc.valid(),
            device: Device::flex(),
            average_symmetries: false,
        }
    }

    /// The same network, its outputs averaged over the eight symmetries of the grid when
    /// `on` (quarter turns and mirror images: the state is read through each, and the
    /// logits, mapped back to the state's actions, are averaged; eight forward passes per
    /// state). Sokoban's rules do not change under the symmetries and training draws one at
    /// random per sample, so each view is as valid as the state itself; averaging is
    /// test-time augmentation of one network, not a search, and not in the paper.
    pub fn with_symmetries_averaged(mut self, on: bool) -> PlannerNet {
        self.average_symmetries = on;
        self
    }

    /// Whether the outputs are averaged over the grid's symmetries.
    pub fn averages_symmetries(&self) -> bool {
        self.average_symmetries
    }

    /// The policy of a DRC MPO learner (`policy`, of shape `config`) as a planner.
    ///
    /// # Panics
    /// If the learner's networks are not DRCs.
    pub fn from_policy(config: DrcConfig, policy: &crate::train::CategoricalSnapshot) -> PlannerNet {
        PlannerNet::new(config, policy.drc().expect("a DRC learner's policy"))
    }

    /// A freshly initialised (untrained) network of shape `config`, its weights drawn from
    /// `seed` exactly as a training run with that seed starts.
    pub fn init(config: DrcConfig, seed: u64) -> Result<PlannerNet> {
        let device = Device::flex().autodiff();
        let drc = crate::train::nets::seeded_init(&device, seed, || config.init(&device), |m, t| m.visit(t))?;
        Ok(PlannerNet::new(config, &drc))
    }

    /// The network's shape.
    pub fn config(&self) -> &DrcConfig {
        &self.config
    }

    /// The network itself (plain device).
    pub fn drc(&self) -> &Drc {
        &self.drc
    }

    /// Loads a model folder written by [`PlannerNet::save`].
    pub fn load(dir: &Path) -> Result<PlannerNet> {
        let config: DrcConfig = crate::run::load_config(dir)?;
        let device = Device::flex();
        let drc = crate::run::load_weights(dir, config.init(&device)?)?;
        Ok(PlannerNet {
            config,
            drc,
            device,
            average_symmetries: false,
        })
    }

    /// Writes `net.toml` and `weights.bpk` into `dir` (created if missing), each atomically.
    pub fn save(&self, dir: &Path) -> Result<()> {
        crate::run::save_model(dir, &self.config, &self.drc)
    }

    /// Policy logits for `batch` states given as 0/1 bytes `[B, H, W, 4]`
    /// (`levels::encoding::encode`), flattened `[B * 5]` in `Action::ALL` order.
    pub fn logits(&self, states: &[u8], batch: usize) -> Result<Vec<f32>> {
        Ok(self.heads(states, batch)?.0)
    }

    /// Policy logits and, if the network has a dead head, its deadlock logits, both flattened
    /// `[B * 5]` in `Action::ALL` order (see [`PlannerNet::logits`]).
    pub fn heads(&self, states: &[u8], batch: usize) -> Result<(Vec<f32>, Option<Vec<f32>>)> {
        if self.average_symmetries {
            self.symmetric_heads(states, batch)
        } else {
            self.plain_heads(states, batch)
        }
    }

    /// [`PlannerNet::heads`] averaged over the eight symmetries of the grid: each state is
    /// read through every [`Symmetry`], and each image's logits are mapped back to the
    /// state's actions before the mean (of the policy logits, and of the deadlock logits).
    fn symmetric_heads(&self, states: &[u8], batch: usize) -> Result<(Vec<f32>, Option<Vec<f32>>)> {
        let [h, w] = self.config.grid;
        if h != w {
            return Err(Error::Config {
                field: "drc.grid",
                value: format!("{h}x{w}"),
                reason: "averaging over the grid's symmetries needs a square grid",
            });
        }
        let per = h * w * self.config.input_channels;
        if states.len() != batch * per {
            return Err(Error::Shape {
                what: "planner states",
                expected: format!("{batch} x {per} bytes"),
                actual: format!("{} bytes", states.len()),
            });
        }
        let views = Symmetry::ALL.len();
        let mut images = vec![0u8; views * states.len()];
        for (k, s) in Symmetry::ALL.iter().enumerate() {
            for i in 0..batch {
                let at = (k * batch + i) * per;
                s.state(h, &states[i * per..(i + 1) * per], &mut images[at..at + per]);
            }
        }
        let (l, d) = self.plain_heads(&images, views * batch)?;
        let back = |x: &[f32]| {
            let mut out = vec![0.0f32; batch * Action::COUNT];
            for (k, s) in Symmetry::ALL.iter().enumerate() {
                for i in 0..batch {
                    let row = &x[(k * batch + i) * Action::COUNT..(k * batch + i + 1) * Action::COUNT];
                    for a in Action::ALL {
                        out[i * Action::COUNT + a.index()] += row[s.action(a).index()] / views as f32;
                    }
                }
            }
            out
        };
        Ok((back(&l), d.as_deref().map(back)))
    }

    /// The heads of the network as it is, one forward pass.
    fn plain_heads(&self, states: &[u8], batch: usize) -> Result<(Vec<f32>, Option<Vec<f32>>)> {
        let [h, w] = self.config.grid;
        let x = abstract_states(states, batch, h, w, &self.device)?;
        let out = self.drc.forward(x);
        let read = |t: Tensor<2>| t.into_data().try_to_vec::<f32>().expect("float logits");
        Ok((read(out.logits), out.dead.map(read)))
    }

    /// The greedy action of each of `batch` states (see [`PlannerNet::logits`]).
    pub fn greedy(&self, states: &[u8], batch: usize) -> Result<Vec<Action>> {
        let logits = self.logits(states, batch)?;
        Ok(logits.chunks(Action::COUNT).map(argmax).collect())
    }
}

/// How the greedy action is read from the logits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Greedy {
    /// The largest of the five logits, whatever it does (the raw policy).
    Any,
    /// The largest logit among the moves that change the position: moves into a wall or
    /// against an immovable box, and stay, are skipped (stay only if nothing moves). It
    /// needs only the abstract state the planner reads.
    Legal,
    /// As [`Greedy::Legal`], but a move back into a position this attempt has already been
    /// in is skipped while another move leads somewhere new; if every move leads back, the
    /// move into the position entered least often ([`Visits`]) is played, the largest logit
    /// among equals (until 2026-12-25 it was the largest logit of all, which could cycle
    /// through the same few positions). The network is feed-forward, so without this a
    /// position met twice repeats for ever. A hand-written rule on top of the network (it
    /// needs the attempt's history), not something the network learned; the paper's planner
    /// has no such rule.
    Fresh,
    /// As [`Greedy::Fresh`], but first skipping the moves the network's own dead head calls
    /// dead (deadlock logit above 0) while a move it does not call dead exists. Among the
    /// moves not called dead a new position is preferred, then the one entered least often;
    /// if every move is called dead, the rule is `Fresh`'s. Without a dead head it is
    /// `Fresh`. The rule of a learned planner whose model folder names none (the shipped
    /// `acting.toml` names [`Greedy::Checked`]).
    #[default]
    Safe,
    /// As [`Greedy::Safe`], but first skipping the pushes the solver's own pruning rules
    /// prove dead ([`Solver::pruned_after_push`]: onto a dead square, freezing a box off a
    /// target, or leaving no assignment of boxes to targets), before anything else is
    /// weighed, unless the rules prove the position itself dead already ([`Solver::pruned`];
    /// then it is `Safe`). A hand-written check on top of the network (the rules a Sokoban
    /// solver prunes with), not something it learned; the paper's planner has none.
    Checked,
}

impl Greedy {
    /// Whether the rule reads the attempt's positions and how often it entered each
    /// (`Fresh`, `Safe` and `Checked`).
    pub fn remembers(self) -> bool {
        matches!(self, Greedy::Fresh | Greedy::Safe | Greedy::Checked)
    }
}

/// The greedy action of one row of policy logits on the position `state` of `grid`. `dead`
/// is the row's deadlock logits, if the network has a dead head; only [`Greedy::Safe`] and
/// [`Greedy::Checked`] read it. `visits` holds the positions this attempt has been in and how
/// often; only `Fresh`, `Safe` and `Checked` read it.
pub fn choose(
    logits: &[f32],
    dead: Option<&[f32]>,
    grid: &Grid,
    state: &State,
    greedy: Greedy,
    visits: &Visits,
) -> Action {
    choose_avoiding(logits, dead, grid, state, greedy, visits, &[])
}

/// As [`choose`], but the moves in `avoid` (e.g. moves that already failed from `state` in
/// the physical world) are skipped while another move changes the position; if every such
/// move is in `avoid`, the choice is [`choose`]'s. [`Greedy::Any`] ignores `avoid`.
pub fn choose_avoiding(
    logits: &[f32],
    dead: Option<&[f32]>,
    grid: &Grid,
    state: &State,
    greedy: Greedy,
    visits: &Visits,
    avoid: &[Action],
) -> Action {
    if greedy == Greedy::Any {
        return argmax(logits);
    }
    let remembers = greedy.remembers();
    let avoids_dead = matches!(greedy, Greedy::Safe | Greedy::Checked);
    // On a position the rules already prove dead every push is pruned, and the proof says
    // nothing about which to play (on an estimated position, that the estimate is wrong).
    let solver = (greedy == Greedy::Checked)
        .then(|| Solver::new(grid))
        .filter(|solver| !solver.pruned(&state.boxes));
    // Each moving action's rank: (not proven dead, not avoided, not called dead), then the
    // fewest entries into the position it leads to (none: new), then the logit, compared in
    // that order.
    type Rank = ([bool; 3], Reverse<u32>);
    let mut best: Option<(Rank, Action)> = None;
    for action in Action::ALL {
        let mut next = *state;
        let outcome = rules::apply(grid, &mut next, action);
        if matches!(outcome, Outcome::Stayed | Outcome::Blocked) {
            continue;
        }
        let live = match (&solver, outcome) {
            (Some(solver), Outcome::Pushed { to, .. }) => !solver.pruned_after_push(&next.boxes, to),
            _ => true,
        };
        let safe = !(avoids_dead && dead.is_some_and(|d| d[action.index()] > 0.0));
        let entered = if remembers { visits.count(&next) } else { 0 };
        let free = !avoid.contains(&action);
        let rank = ([live, free, safe], Reverse(entered));
        let better = best.is_none_or(|(r, b)| {
            rank.cmp(&r)
                .then(logits[action.index()].total_cmp(&logits[b.index()]))
                .is_gt()
        });
        if better {
            best = Some((rank, action));
        }
    }
    best.map_or(Action::Stay, |(_, a)| a)
}

/// The action of the largest logit (the first on ties).
pub fn argmax(logits: &[f32]) -> Action {
    let mut best = 0;
    for (i, &v) in logits.iter().enumerate() {
        if v > logits[best] {
            best = i;
        }
    }
    Action::from_index(best).expect("one logit per action")
}

#[cfg(test)]
mod tests {
    use super::*;
    use mujoban_levels::Level;

    #[test]
    fn legal_greedy_skips_walls_blocked_boxes_and_stay() {
        // East pushes a box into a box (blocked); stay is never chosen while something moves.
        let level: Level = "######\n#    #\n# @$$#\n#  ..#\n######\n".parse().unwrap();
        let (g, s) = (level.grid(), level.state());
        // Logits in N, E, S, W, stay order: the raw argmax is stay, then East, then North.
        let logits = [2.0, 3.0, 0.5, 1.0, 4.0];
        let none = Visits::new();
        assert_eq!(choose(&logits, None, g, s, Greedy::Any, &none), Action::Stay);
        assert_eq!(choose(&logits, None, g, s, Greedy::Legal, &none), Action::North);
        assert_eq!(choose(&logits, None, g, s, Greedy::Fresh, &none), Action::North);
        let walled: Level = "#####\n#@$.#\n#####\n".parse().unwrap();
        let logits = [5.0, 0.0, 4.0, 3.0, 1.0];
        assert_eq!(
            choose(&logits, None, walled.grid(), walled.state(), Greedy::Legal, &none),
            Action::East,
            "north, south and west are walls"
        );
    }

    #[test]
    fn avoided_moves_are_skipped_while_another_move_exists() {
        let level: Level = "#######\n#@ $ .#\n#######\n".parse().unwrap();
        let (g, s) = (level.grid(), level.state());
        let none = Visits::new();
        // Only East moves; West, North and South are walls.
        let logits = [0.0, 3.0, 0.0, 1.0, 0.0];
        for greedy in [Greedy::Legal, Greedy::Fresh, Greedy::Safe] {
            assert_eq!(
                choose_avoiding(&logits, None, g, s, greedy, &none, &[]),
                Action::East
            );
            assert_eq!(
                choose_avoiding(&logits, None, g, s, greedy, &none, &[Action::East]),
                Action::East,
                "nothing else moves"
            );
        }
        let open: Level = "#######\n#     #\n#  @  #\n# $.  #\n#######\n".parse().unwrap();
        let (g, s) = (open.grid(), open.state());
        let logits = [1.0, 3.0, 0.0, 2.0, 5.0];
        let avoid = [Action::East];
        assert_eq!(
            choose_avoiding(&logits, None, g, s, Greedy::Fresh, &none, &avoid),
            Action::West
        );
        assert_eq!(
            choose_avoiding(&logits, None, g, s, Greedy::Any, &none, &avoid),
            Action::Stay,
            "the raw policy ignores the list"
        );
        // An avoided move loses even to a move the dead head calls dead.
        let dead = [-1.0, -1.0, -1.0, 1.0, -1.0];
        assert_eq!(
            choose_avoiding(
                &logits,
                Some(&dead),
                g,
                s,
                Greedy::Safe,
                &none,
                &[Action::East, Action::North, Action::South]
            ),
            Action::West
        );
    }

    #[test]
    fn checked_greedy_skips_pushes_the_solver_proves_dead_before_all_else() {
        // North pushes the box against the top wall, where no target can be reached.
        let level: Level = "#######\n#     #\n#.  $ #\n#   @ #\n#######\n".parse().unwrap();
        let (g, s) = (level.grid(), level.state());
        let none = Visits::new();
        let logits = [5.0, 2.0, 0.0, 3.0, 0.0];
        assert_eq!(choose(&logits, None, g, s, Greedy::Safe, &none), Action::North);
        assert_eq!(choose(&logits, None, g, s, Greedy::Checked, &none), Action::West);
        // The proof outranks the dead head and the list of moves to avoid.
        let dead = [-1.0, -1.0, -1.0, 1.0, -1.0];
        assert_eq!(
            choose_avoiding(
                &logits,
                Some(&dead),
                g,
                s,
                Greedy::Checked,
                &none,
                &[Action::East]
            ),
            Action::West
        );
        assert_eq!(
            choose(&logits, Some(&dead), g, s, Greedy::Checked, &none),
            Action::East
        );
        // From a position already proven dead (a second box in the top-left corner) the
        // rules say nothing and the choice is Safe's.
        let lost: Level = "#######\n#$    #\n#.  $ #\n#.  @ #\n#######\n".parse().unwrap();
        let (g, s) = (lost.grid(), lost.state());
        assert_eq!(choose(&logits, None, g, s, Greedy::Checked, &none), Action::North);
    }

    #[test]
    fn fresh_greedy_skips_moves_back_into_positions_already_met() {
        let level: Level = "#######\n#     #\n# @$. #\n#     #\n#######\n".parse().unwrap();
        let (g, s) = (level.grid(), *level.state());
        // The network prefers North, then West, then East.
        let logits = [3.0, 1.0, 0.0, 2.0, 0.0];
        let after = |a: Action| {
            let mut next = s;
            rules::apply(g, &mut next, a);
            next
        };
        let mut seen = Visits::starting_at(s);
        assert_eq!(choose(&logits, None, g, &s, Greedy::Fresh, &seen), Action::North);
        seen.enter(after(Action::North));
        assert_eq!(
            choose(&logits, None, g, &s, Greedy::Fresh, &seen),
            Action::West,
            "North was met"
        );
        assert_eq!(
            choose(&logits, None, g, &s, Greedy::Legal, &seen),
            Action::North,
            "Legal has no memory"
        );
        for a in Action::ALL {
            seen.enter(after(a));
        }
        // North's position has been entered twice, the others once (stay's is the start).
        assert_eq!(
            choose(&logits, None, g, &s, Greedy::Fresh, &seen),
            Action::West,
            "every move leads back: the position entered least often, then the logit"
        );
        seen.enter(after(Action::West));
        seen.enter(after(Action::South));
        assert_eq!(
            choose(&logits, None, g, &s, Greedy::Fresh, &seen),
            Action::East,
            "East's position is now the one entered least often"
        );
    }

    #[test]
    fn averaged_heads_are_equivariant_and_differ_from_one_view() {
        // An untrained network is not symmetric, so one view differs from the average; the
        // average read through a symmetry is the average of the image, action for action.
        let config = DrcConfig {
            encoder: vec![8, 8],
            hidden: 8,
            depth: 1,
            ticks: 2,
            fc: 32,
            dead_head: true,
            ..DrcConfig::default()
        };
        let plain = PlannerNet::init(config, 3).unwrap();
        let net = plain.clone().with_symmetries_averaged(true);
        assert!(net.averages_symmetries() && !plain.averages_symmetries());
        let level = mujoban_levels::generator::generate(mujoban_levels::Difficulty::Hard, 9)
            .unwrap()
            .padded(10, 10)
            .unwrap();
        let mut x = vec![0u8; 10 * 10 * mujoban_levels::encoding::CHANNELS];
        mujoban_levels::encoding::encode(level.grid(), level.state(), &mut x);
        let (avg, avg_dead) = net.heads(&x, 1).unwrap();
        let (one, _) = plain.heads(&x, 1).unwrap();
        assert!(
            avg.iter().zip(&one).any(|(a, b)| (a - b).abs() > 1e-4),
            "{avg:?} {one:?}"
        );
        let avg_dead = avg_dead.expect("a dead head");
        for s in Symmetry::ALL {
            let mut image = vec![0u8; x.len()];
            s.state(10, &x, &mut image);
            let (l, d) = net.heads(&image, 1).unwrap();
            let d = d.unwrap();
            for a in Action::ALL {
                let b = s.action(a).index();
                assert!((l[b] - avg[a.index()]).abs() < 1e-4, "{s:?} {a:?}");
                assert!((d[b] - avg_dead[a.index()]).abs() < 1e-4, "{s:?} {a:?}");
            }
        }
        assert!(net.heads(&x[1..], 1).is_err(), "a short state is a shape error");
    }
}
