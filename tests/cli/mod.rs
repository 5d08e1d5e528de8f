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

/// `levels solve --planner learned` plays each level with a model folder and compares with the
/// solver; without a model it names the training command.
#[test]
fn the_learned_planner_plays_level_files() {
    use mujoban_learn::planner::PlannerNet;
    let dir = temp_dir("levels-learned");
    let out = mujoban(&["levels", "generate", "--difficulty", "1", "--count", "3"], &dir);
    std::fs::write(dir.join("set.txt"), &out.stdout).unwrap();
    let shape = mujoban_learn::nn::DrcConfig {
        encoder: vec![8],
        hidden: 8,
        fc: 16,
        ..mujoban_learn::nn::DrcConfig::new(1, 1)
    };
    let net = PlannerNet::init(shape.clone(), 1).unwrap();
    net.save(&dir.join("model")).unwrap();
    let solve = |file: &str, model: &str, extra: &[&str]| {
        let args = [
            &["levels", "solve", file, "--planner", "learned", "--model", model][..],
            extra,
        ]
        .concat();
        String::from_utf8_lossy(&mujoban(&args, &dir).stdout).into_owned()
    };
    for greedy in ["checked", "safe", "fresh", "legal", "any"] {
        let text = solve("set.txt", "model", &["--greedy", greedy]);
        assert_eq!(text.matches("(solver: ").count(), 3, "{text}");
        assert!(
            text.contains("/3 solved") && text.contains("by the learned planner"),
            "{text}"
        );
        assert!(
            text.to_lowercase().contains(&format!("({greedy} greedy")),
            "{text}"
        );
        assert!(!text.contains("dead head"), "no dead head, no audit: {text}");
    }
    // With a dead head (untrained) the summary checks its verdicts against the solver. An
    // attempt ends deadlocked exactly when it pushed into a dead position.
    let medium = mujoban(&["levels", "generate", "--difficulty", "4", "--count", "4"], &dir);
    std::fs::write(dir.join("medium.txt"), &medium.stdout).unwrap();
    PlannerNet::init(
        mujoban_learn::nn::DrcConfig {
            dead_head: true,
            ..shape
        },
        2,
    )
    .unwrap()
    .save(&dir.join("dead-model"))
    .unwrap();
    let text = solve("medium.txt", "dead-model", &[]);
    let number_before = |tail: &str| -> u64 {
        let at = text.find(tail).unwrap_or_else(|| panic!("no '{tail}' in {text}"));
        let head = text[..at].trim_end();
        head[head.rfind(' ').unwrap() + 1..].parse().unwrap()
    };
    assert!(text.contains("dead head, on every push open"), "{text}");
    assert!(number_before(" dead pushes called dead") > 0, "{text}");
    assert_eq!(
        number_before(" attempts pushed into a dead position"),
        number_before(" deadlocked,"),
        "{text}"
    );
    // Without `--greedy` the rule is the model folder's `acting.toml`'s, as in the agents.
    assert!(text.contains("(Safe greedy"), "no acting.toml: safe; {text}");
    std::fs::write(
        dir.join("dead-model").join("acting.toml"),
        "greedy = \"checked\"\n",
    )
    .unwrap();
    let text = solve("medium.txt", "dead-model", &[]);
    assert!(text.contains("(Checked greedy"), "{text}");
    let e = mujoban_fails(
        &[
            "levels",
            "solve",
            "set.txt",
            "--planner",
            "learned",
            "--model",
            "nowhere",
        ],
        &dir,
    );
    assert!(e.contains("mujoban train planner --preset cpu"), "{e}");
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
fn the_demo_plays_the_all_learned_agent_on_defaults_and_writes_its_gif() {
    let dir = temp_dir("demo");
    let out = mujoban(&[], &dir);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("the all-learned agent (learned/learned/learned)"),
        "{text}"
    );
    // Whether the learned agent solves the level is a measurement (README), not asserted
    // here; the summary line is there either way.
    assert!(text.contains("solved: return"), "{text}");
    let (frames, w, _) = gif_frames(&dir.join("out/demo.gif"));
    assert_eq!(
        w,
        3 * 160,
        "first-person view, top-down view and perception's map"
    );
    assert!(frames > 10);
}

#[test]
fn the_classical_demo_solves_its_level() {
    let dir = temp_dir("demo-classical");
    let out = mujoban(&["--classical"], &dir);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("the classical agent"), "{text}");
    assert!(text.contains("\nsolved: return"), "{text}");
    let (frames, w, _) = gif_frames(&dir.join("out/demo.gif"));
    assert_eq!(w, 2 * 160, "first-person and top-down views");
    assert!(frames > 10);
    let err = mujoban_fails(&["--classical", "levels", "show", "x"], &dir);
    assert!(err.contains("--agent classical"), "{err}");
}

/// Runs `mujoban` expecting failure; returns stderr.
fn mujoban_fails(args: &[&str], dir: &Path) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_mujoban"))
        .args(args)
        .current_dir(dir)
        .env_remove("MUJOBAN_BOXOBAN_DIR")
        .output()
        .expect("runs");
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!out.status.success(), "mujoban {args:?} should fail");
    assert!(
        !stderr.contains("panicked"),
        "mujoban {args:?} panicked:\n{stderr}"
    );
    stderr
}

#[test]
fn bad_input_is_an_error_message_not_a_panic() {
    let dir = temp_dir("bad-input");
    std::fs::write(dir.join("one.txt"), "#####\n#@$.#\n#####\n").unwrap();
    for limit in ["nan", "-1", "0", "inf"] {
        let flag = format!("--time-limit={limit}");
        let e = mujoban_fails(&["levels", "solve", "one.txt", &flag], &dir);
        assert!(e.contains("--time-limit"), "{limit}: {e}");
    }
    let e = mujoban_fails(&["eval", "--episodes", "1", "--time-limit", "nan"], &dir);
    assert!(e.contains("time_limit") || e.contains("--time-limit"), "{e}");
    let e = mujoban_fails(&["eval", "--episodes", "1", "--difficulty", "7"], &dir);
    assert!(e.contains("difficulty"), "{e}");
    let e = mujoban_fails(&["eval", "--episodes", "1", "--boxoban"], &dir);
    assert!(e.contains("MUJOBAN_BOXOBAN_DIR"), "{e}");
    let e = mujoban_fails(&["eval", "--episodes", "1", "--planner", "magic"], &dir);
    assert!(e.contains("oracle, learned"), "{e}");
    // No weights where the models folder points: the error names the command that trains them.
    for (module, flag) in [("controller", "--controller"), ("perception", "--perception")] {
        let out = Command::new(env!("CARGO_BIN_EXE_mujoban"))
            .args(["eval", "--episodes", "1", flag, "learned"])
            .current_dir(&dir)
            .env("MUJOBAN_MODELS", dir.join("no-models"))
            .output()
            .expect("runs");
        let e = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && !e.contains("panicked"), "{e}");
        assert!(e.contains(&format!("mujoban train {module} --preset cpu")), "{e}");
    }
}

#[test]
fn eval_composes_agents_from_modules_and_reports_level_sets_by_name() {
    let dir = temp_dir("eval-set");
    let level = "##########\n#@$  .   #\n##########\n##########\n##########\n##########\n##########\n##########\n##########\n##########";
    std::fs::write(dir.join("set.txt"), level).unwrap();
    let out = mujoban(
        &[
            "eval",
            "--perception",
            "true",
            "--planner",
            "oracle",
            "--controller",
            "scripted",
            "--levels",
            "set.txt",
            "--episodes",
            "2",
            "--out",
            "ev",
        ],
        &dir,
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("| true/oracle/scripted |"), "{text}");
    assert!(text.contains("| level set | 2 | 100.0% |"), "{text}");
    assert!(
        !text.contains("| 0 |"),
        "a level set is not difficulty 0:\n{text}"
    );
}

#[test]
fn the_table_puts_our_rows_beside_the_papers_and_says_why_rows_are_missing() {
    let dir = temp_dir("table");
    // The classical row only, and the models folder empty: the learned rows say which
    // command trains their modules.
    let out = Command::new(env!("CARGO_BIN_EXE_mujoban"))
        .args([
            "table",
            "--episodes",
            "2",
            "--rows",
            "classical,all-learned",
            "--out",
            "tb",
        ])
        .current_dir(&dir)
        .env("MUJOBAN_MODELS", dir.join("no-models"))
        .output()
        .expect("runs");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains(
            "| classical (solver + scripted controller; not in the paper) | `true/oracle/scripted` |"
        ),
        "{text}"
    );
    assert!(
        text.contains("| 100.0% | - | 100.0% | - | 100.0% | - | none / none / none |"),
        "{text}"
    );
    assert!(text.contains("| modular: all learned | `learned/learned/learned` | - | 11.4 | - | 90.2% | - | 78.7% | - | 78.7% |"), "{text}");
    assert!(
        text.contains("modular: all learned: the learned perception is not trained yet"),
        "{text}"
    );
    assert!(
        text.contains("oracle planner + learned controller: not selected"),
        "{text}"
    );
    assert!(
        text.contains("monolithic MPO (best variant): not built in this project"),
        "{text}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("tb/eval.json")).unwrap()).unwrap();
    assert_eq!(json["rows"].as_array().unwrap().len(), 6);
    let e = mujoban_fails(&["table", "--episodes", "1", "--rows", "nope"], &dir);
    assert!(e.contains("nope") && e.contains("oracle-learned"), "{e}");
}

/// A tiny training run from a config file: the run folder holds the config (saved before
/// step 0), metrics, a checkpoint and the curves; `--resume` of the finished run continues
/// from its checkpoint with its own config (no steps left, same counters); `mujoban plot`
/// redraws the curves, and overlays runs' chosen metrics (an unknown name is refused).
#[test]
fn a_training_run_writes_its_folder_and_resumes() {
    let dir = temp_dir("train");
    std::fs::write(
        dir.join("tiny.toml"),
        "eval_episodes = 16\n[task]\nkind = \"point-mass\"\n[task.env]\nbatch = 4\n\
         [train]\nenv_steps = 1200\nlog_every = 10\nreplay_capacity = 5000\n\
         [train.limiter]\nmin_size_to_sample = 200\nerror_buffer = 1000.0\n\
         [train.learner]\nhidden = [16]\nbatch_size = 32\n",
    )
    .unwrap();
    let out = mujoban(&["train", "--config", "tiny.toml", "--run-dir", "run"], &dir);
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(text.contains("1200 env steps"), "{text}");
    let run = dir.join("run");
    for f in ["config.toml", "metrics.jsonl", "plots/curves.png"] {
        assert!(run.join(f).exists(), "{f} missing in the run folder:\n{text}");
    }
    assert!(std::fs::read_dir(run.join("checkpoints")).unwrap().count() > 0);
    let again = mujoban(&["train", "--resume", "run"], &dir);
    let again = String::from_utf8_lossy(&again.stdout).to_string();
    assert!(again.contains("1200 env steps"), "{again}");
    let longer = mujoban(&["train", "--resume", "run", "--env-steps", "1600"], &dir);
    let longer = String::from_utf8_lossy(&longer.stdout).to_string();
    assert!(
        longer.contains("budget: 1200 -> 1600") && longer.contains("1600 env steps"),
        "{longer}"
    );
    let saved = std::fs::read_to_string(run.join("config.toml")).unwrap();
    assert!(
        saved.contains("env_steps = 1600"),
        "the new budget is saved:\n{saved}"
    );
    let e = mujoban_fails(&["train", "--config", "tiny.toml", "--run-dir", "run"], &dir);
    assert!(
        e.contains("resume"),
        "a second run into the same folder is refused: {e}"
    );
    let plotted = mujoban(&["plot", "run"], &dir);
    assert!(String::from_utf8_lossy(&plotted.stdout).contains("curves.png"));
    let overlay = [
        "plot",
        "run",
        "run",
        "--metrics",
        "loss_critic",
        "--labels",
        "one,two",
        "--smooth",
        "4",
        "--out",
        "cmp.png",
    ];
    let plotted = mujoban(&overlay, &dir);
    assert!(String::from_utf8_lossy(&plotted.stdout).contains("cmp.png"));
    assert_eq!(&std::fs::read(dir.join("cmp.png")).unwrap()[1..4], b"PNG");
    let e = mujoban_fails(
        &["plot", "run", "run", "--metrics", "no_such", "--out", "x.png"],
        &dir,
    );
    assert!(e.contains("unknown metric `no_such`"), "{e}");
    let e = mujoban_fails(&["train", "no-such-preset"], &dir);
    assert!(e.contains("point-mass, sokoban-easy"), "{e}");
}
