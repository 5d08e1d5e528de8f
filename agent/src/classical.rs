//! The classical sense-plan-act agent: true abstract state, the oracle planner, the scripted
//! controller.

use crate::modular::ModularAgent;
use crate::oracle::OraclePlanner;
use crate::scripted::ScriptedController;

/// The classical agent (`true/oracle/scripted`).
pub fn classical_agent() -> ModularAgent {
    ModularAgent::new(
        "true/oracle/scripted",
        Box::new(|| Box::new(OraclePlanner::default())),
        Box::new(|| Box::new(ScriptedController::default())),
    )
}
