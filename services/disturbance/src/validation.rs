//! Joint-command validation: every command is checked before it reaches the kernel, by the
//! one validator every process uses (`edm-command`: the same checks in the same order, the
//! same reasons as the simulator's).

pub use edm_command::{CommandValidator, JointBounds, LimitSettings, record_rejection};
