//! The classical sense-plan-act agent: true abstract state, the oracle planner, the scripted
//! controller.

use crate::modular::ModularAgent;
use crate::oracle::OraclePlanner;
use crate::scripted::ScriptedController;

/// The classical agent (name `classical`).
pub fn classical_agent() -> ModularAgent {
    ModularAgent::new(
        "classical",
        Box::new(OraclePlanner::default()),
        Box::new(ScriptedController::default()),
    )
}
