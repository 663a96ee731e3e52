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

/// The planner's codes have no `name()`: their variant names, in snake_case.
macro_rules! debug_table {
    ($t:ident, $meaning:expr) => {
        CodeTable {
            name: stringify!($t),
            repr: Scalar::U8,
            meaning: $meaning,
            values: $t::ALL
                .iter()
                .map(|v| CodeValue {
                    name: snake_case(&format!("{v:?}")),
                    code: u64::from(v.code()),
                })
                .collect(),
        }
    };
}

/// `HotSpot` → `hot_spot`.
fn snake_case(camel: &str) -> String {
    let mut out = String::with_capacity(camel.len() + 4);
    for (i, c) in camel.chars().enumerate() {
        if c.is_ascii_uppercase() {
            if i > 0 {
                out.push('_');
            }
            out.push(c.to_ascii_lowercase());
        } else {
            out.push(c);
        }
    }
    out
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
        debug_table!(PlanMethod, "how a plan request wants the path found"),
        debug_table!(PlanProfile, "velocity profile along the path"),
        debug_table!(
            PlanBase,
            "what the spacecraft does during an end-effector goal"
        ),
        debug_table!(PlanGoal, "which goal a plan request gives"),
        debug_table!(PlanStatus, "the outcome of a plan request"),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn snake_case_of_variant_names() {
        assert_eq!(snake_case("HotSpot"), "hot_spot");
        assert_eq!(snake_case("Held"), "held");
        assert_eq!(snake_case("ZeroDisturbance"), "zero_disturbance");
    }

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
