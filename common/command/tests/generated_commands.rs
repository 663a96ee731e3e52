//! Generated joint commands against the validator (issue 14): whatever arrives on the wire —
//! any joint count, any bit pattern, values at and around every limit, any sequence — the
//! validator answers without panicking, and its answer is the first rule that fails, stated
//! here rule by rule from the bounds (not from the validator's code). CI runs a few thousand
//! cases; `EDM_LONG_FUZZ_SECS=S` runs for S seconds.
#![allow(clippy::unwrap_used)]

use edm_command::{CommandValidator, JointBounds, LimitSettings};
use edm_msgs::{CommandRejection, JointCommand};
use edm_testkit::fuzz::cases;
use edm_testkit::random::Seeded;

const SLACK: f64 = 1e-9;

fn bounds() -> JointBounds {
    let model = edm_model::builtin::resolve("table2_three_link")
        .unwrap()
        .model;
    JointBounds::new(
        &model,
        &LimitSettings {
            default_acceleration_max: Some(50.0),
            ..LimitSettings::default()
        },
    )
}

/// A value near `limit` (either sign), exactly at it, or anything at all.
fn value(rng: &mut Seeded, limit: f64) -> f64 {
    let l = if limit.is_finite() { limit } else { 10.0 };
    match rng.below(10) {
        0 => f64::from_bits(rng.word()),
        1 => [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -0.0, 5e-324][rng.below(5)],
        2 => l,
        3 => -l,
        4 => l * (1.0 + SLACK * 0.5),
        5 => l * (1.0 + SLACK * 2.0) + SLACK,
        6 => l + [1e-6, -1e-6, 1.0, 1e300][rng.below(4)],
        _ => l * ((rng.word() % 2001) as f64 / 1000.0 - 1.0) * 1.2,
    }
}

fn within(x: f64, lo: f64, hi: f64) -> bool {
    let slack = |v: f64| SLACK * v.abs().max(1.0);
    x >= lo - slack(lo) && x <= hi + slack(hi)
}

/// The expected verdict, rule by rule in the documented order.
fn expected(b: &JointBounds, c: &JointCommand, last: Option<u64>) -> Result<(), CommandRejection> {
    let n = b.position_min.len();
    if c.dof as usize != n {
        return Err(CommandRejection::WrongDof);
    }
    let (q, qd, qdd) = (&c.q[..n], &c.qd[..n], &c.qdd[..n]);
    if !q.iter().chain(qd).chain(qdd).all(|x| x.is_finite()) {
        return Err(CommandRejection::NonFinite);
    }
    if !(0..n).all(|j| within(q[j], b.position_min[j], b.position_max[j])) {
        return Err(CommandRejection::PositionLimit);
    }
    if !(0..n).all(|j| within(qd[j], -b.velocity_max[j], b.velocity_max[j])) {
        return Err(CommandRejection::VelocityLimit);
    }
    if !(0..n).all(|j| within(qdd[j], -b.acceleration_max[j], b.acceleration_max[j])) {
        return Err(CommandRejection::AccelerationLimit);
    }
    match last {
        Some(l) if c.sequence == l => Err(CommandRejection::DuplicateSequence),
        Some(l) if c.sequence < l => Err(CommandRejection::OutOfOrderSequence),
        _ => Ok(()),
    }
}

#[test]
fn generated_commands_get_the_first_failing_rule_and_nothing_else() {
    let b = bounds();
    let n = b.position_min.len();
    let mut v = CommandValidator::new(b.clone());
    let mut rng = Seeded::new(0x5eed_0018);
    let mut seen = [0u64; CommandRejection::ALL.len() + 1];
    for case in cases(20_000) {
        let mut c = JointCommand::ZERO;
        c.dof = match rng.below(12) {
            0 => rng.word() as u32,
            1 => (n + 1 + rng.below(4)) as u32,
            2 => rng.below(n) as u32,
            _ => n as u32,
        };
        for slot in 0..c.q.len() {
            let j = slot.min(n - 1);
            let (lo, hi) = (b.position_min[j], b.position_max[j]);
            c.q[slot] = if rng.below(2) == 0 {
                value(&mut rng, lo)
            } else {
                value(&mut rng, hi)
            };
            c.qd[slot] = value(&mut rng, b.velocity_max[j]);
            c.qdd[slot] = value(&mut rng, b.acceleration_max[j]);
            // Mostly valid values, so that the later rules are reached too.
            if rng.below(3) > 0 {
                c.q[slot] = 0.5 * (lo.max(-10.0) + hi.min(10.0));
                c.qd[slot] = 0.0;
                c.qdd[slot] = 0.0;
            }
        }
        let last = v.last_sequence();
        c.sequence = match (last, rng.below(4)) {
            (Some(l), 0) => l,
            (Some(l), 1) => l.saturating_sub(1 + rng.below(3) as u64),
            (Some(l), _) => l.saturating_add(1 + rng.below(3) as u64),
            (None, _) => rng.word() % 1000,
        };
        let want = expected(&b, &c, last);
        assert_eq!(v.check(&c), want, "case {case}: {c:?} after {last:?}");
        assert_eq!(v.last_sequence(), last, "check changes nothing");
        assert_eq!(v.admit(&c), want, "case {case}");
        let after = if want.is_ok() { Some(c.sequence) } else { last };
        assert_eq!(
            v.last_sequence(),
            after,
            "case {case}: only an accept advances"
        );
        seen[want.err().map_or(0, |r| r.code() as usize + 1)] += 1;
        if rng.below(50) == 0 {
            v.reset_sequence();
        }
    }
    // Every verdict the validator can give occurred (the generator reaches every rule),
    // except the simulator's own Discontinuous.
    for (k, count) in seen.iter().enumerate() {
        let discontinuous = k == CommandRejection::Discontinuous.code() as usize + 1;
        assert!(
            discontinuous || *count > 0,
            "verdict {k} never generated: {seen:?}"
        );
    }
}
