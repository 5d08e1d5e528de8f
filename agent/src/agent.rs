//! The interface every agent offers training loops and the evaluation harness: actions for a
//! whole batch of slots per control step.

use crate::error::Result;
use mujoban_sim::Batch;
use mujoban_sim::instruction::{CompletionSource, Instructions};
use serde::{Deserialize, Serialize};

/// The observations an agent needs beyond the physical fields of a [`Batch`]: the
/// environment renders only what some agent asks for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Needs {
    /// Egocentric RGB images (the learned controller, completion predictor and perception).
    pub egocentric: bool,
    /// Top-down RGB images.
    pub top_down: bool,
}

/// An agent acting on a batch of environments.
///
/// Per-slot state (a planner's plan, a recurrent core) belongs to the agent and is reset
/// when a slot's entry in the batch is `First` (the start of that slot's episode). Modular
/// agents issue instructions through the [`Instructions`] of the instruction layer the
/// environment runs under; monolithic agents ignore it.
pub trait Agent: Send {
    /// A short name for reports (e.g. `true/oracle/scripted`).
    fn name(&self) -> &str;

    /// The observations the agent reads.
    fn needs(&self) -> Needs {
        Needs::default()
    }

    /// Who ends instructions while this agent acts: the privileged test, or the agent itself
    /// (a learned completion predictor, reporting through [`Instructions::report_completion`]).
    fn completion_source(&self) -> CompletionSource {
        CompletionSource::Privileged
    }

    /// Writes the actions of every slot for the next control step into `actions`
    /// (`[B * action_dim]`, slot-major). Slots whose entry is `Last` are about to be reset:
    /// their action is ignored.
    fn act(&mut self, batch: &Batch, instructions: &mut Instructions, actions: &mut [f32]) -> Result<()>;

    /// The abstract state the agent's learned perception currently estimates for `slot`
    /// (`levels`' 10x10 encoding; empty before its first frame), for displays; `None` for
    /// agents that read the true state.
    fn belief(&self, _slot: usize) -> Option<&[u8]> {
        None
    }

    /// Whether slot `slot`'s planner met an abstract state it could not solve during the
    /// current episode (for failure reports).
    fn unsolvable(&self, _slot: usize) -> bool {
        false
    }
}
