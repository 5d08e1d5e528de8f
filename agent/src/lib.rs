//! The modular agent (perception, planner, controller; MPO training). Not yet implemented:
//! this crate is an empty shell until the agent issues; it will be the only crate that knows
//! burn.
