//! The code tables, read from the enums themselves (`ALL`, `code()`, `name()`).

use super::{CodeTable, CodeValue, Scalar};
use crate::{
    CommandRejection, EventCode, LimitKind, OutputMode, PlanBase, PlanGoal, PlanMethod,
    PlanProfile, PlanStatus, Severity, Source,
};

macro_rules! named_table {
    ($t:ident, $repr:ident, $meaning:expr) => {
        CodeTable {
            name: stringify!($t),
            repr: Scalar::$repr,
            meaning: $meaning,
            values: $t::ALL
                .iter()
                .map(|v| CodeValue {
                    name: v.name().to_owned(),
                    code: u64::from(v.code()),
                })
                .collect(),
        }
    };
}

/// Every code table carried in a message field.
pub fn code_tables() -> Vec<CodeTable> {
    vec![
        named_table!(Severity, U8, "how serious a warning or event is"),
        named_table!(
            LimitKind,
            U8,
            "which reaction-wheel limit a warning concerns"
        ),
        named_table!(
            CommandRejection,
            U8,
            "why a joint command was rejected; also the index into Health.rejected_by_reason"
        ),
        named_table!(OutputMode, U8, "what the service's outputs are based on"),
        named_table!(Source, U8, "which kind of process published an event"),
        named_table!(EventCode, U16, "what an event reports"),
        named_table!(PlanMethod, U8, "how a plan request wants the path found"),
        named_table!(PlanProfile, U8, "velocity profile along the path"),
        named_table!(
            PlanBase,
            U8,
            "what the spacecraft does during an end-effector goal"
        ),
        named_table!(PlanGoal, U8, "which goal a plan request gives"),
        named_table!(PlanStatus, U8, "the outcome of a plan request"),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_hold_every_value_with_its_code() {
        let tables = code_tables();
        let severity = tables.iter().find(|t| t.name == "Severity").unwrap();
        assert_eq!(severity.values.len(), Severity::ALL.len());
        assert_eq!(severity.values[3].name, "saturated");
        assert_eq!(severity.values[3].code, 3);
        let status = tables.iter().find(|t| t.name == "PlanStatus").unwrap();
        assert_eq!(status.values[3].name, "out_of_reach");
        assert_eq!(status.values[3].code, PlanStatus::OutOfReach.code() as u64);
    }
}
