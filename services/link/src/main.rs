//! `edm-link`: one pipeline across hosts. Bridges the pipeline's topics (`edm/<prefix>/…`)
//! and their wake-up event services between this host's iceoryx2 domain and the `edm-link`
//! of other hosts, over Zenoh, with iceoryx2 0.10's link tunnel (`iceoryx2-link`,
//! `iceoryx2-link-tunnel`, `iceoryx2-integrations-zenoh-link-carrier`). See
//! `docs/DEPLOYMENT.md`.

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    edm_process::init_logging("info,zenoh=warn");
    let args = edm_link::LinkArgs::parse();
    edm_process::exit_code("edm-link", edm_link::run(&args))
}
