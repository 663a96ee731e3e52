//! A fixed number of simulator steps in one mode of the step benchmark, for a cost measure
//! that the machine's noise does not move: instructions per step under callgrind.
//!
//! `cargo build --release -p edm-simulation --example step_cost`, then
//! `valgrind --tool=callgrind --toggle-collect='*Simulator*step' target/release/examples/step_cost MODE STEPS`
//! (`tools/sim-step-cost.sh` runs every mode and prints instructions per step). MODE is one
//! of the benchmark's names (`free/prescribed`, …, `wheels+jets/tracking`).

#[path = "../benches/shared/modes.rs"]
mod modes;

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let names: Vec<&str> = modes::CASES.iter().map(|c| c.0).collect();
    let usage = format!(
        "usage: step_cost MODE STEPS (MODE one of {})",
        names.join(", ")
    );
    let [mode, steps] = args.as_slice() else {
        eprintln!("{usage}");
        return ExitCode::from(2);
    };
    let Some(&(_, control, arm)) = modes::CASES.iter().find(|c| c.0 == mode) else {
        eprintln!("unknown mode '{mode}'; {usage}");
        return ExitCode::from(2);
    };
    let steps = match steps.parse::<u64>() {
        Ok(s) if (1..=10_000_000).contains(&s) => s,
        _ => {
            eprintln!("STEPS must be a whole number from 1 to 10000000, not '{steps}'");
            return ExitCode::from(2);
        }
    };
    let mut sim = modes::simulator(control, arm);
    for _ in 0..steps {
        if let Err(e) = sim.step() {
            eprintln!("step failed: {e}");
            return ExitCode::FAILURE;
        }
    }
    println!("{mode}: {steps} steps, t = {:.3} s", sim.time());
    ExitCode::SUCCESS
}
