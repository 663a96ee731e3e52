//! `edm-record`: records a pipeline's topics to an MCAP file.

use std::process::ExitCode;

use clap::Parser;

/// Records every topic of a pipeline (or those of --topics) to an MCAP file: JSON messages
/// with unit-carrying keys, a JSON Schema per channel, zstd chunks, an index and a metadata
/// record (model, its SHA-256, the service configuration, versions, command line). Runs
/// until SIGINT/SIGTERM, --duration or --count, and always finishes a valid file.
#[derive(Debug, Parser)]
#[command(name = "edm-record", version, about, long_about)]
struct Args {
    #[command(flatten)]
    record: edm_recorder::cli::RecordArgs,
}

fn main() -> ExitCode {
    edm_process::init_logging("warn");
    let args = Args::parse();
    edm_process::exit_code(
        "edm-record",
        edm_recorder::cli::run(&args.record).map(|_| ()),
    )
}
