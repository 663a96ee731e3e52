//! `edm cleanup`: removes what a dead iceoryx2 domain left in /dev/shm and below its root
//! path, and refuses while any process of the domain runs.

use clap::Args;
use edm_process::IpcDomainArgs;

/// Remove the shared memory and files a dead iceoryx2 domain left behind.
///
/// After every process of a domain was killed (kill -9, a crash), iceoryx2's segments and
/// files stay until some process opens the domain again. This removes them: first the dead
/// nodes' resources the iceoryx2 way, then every file of the domain's iceoryx2 prefix in
/// /dev/shm and below its root path. It refuses, removing nothing, while any process of the
/// domain is alive or cannot be inspected. The domain is the iceoryx2 prefix and root path
/// (--ipc-prefix, --ipc-root, EDM_IPC_PREFIX, EDM_IPC_ROOT), which every pipeline (--prefix)
/// of it shares: file names carry the iceoryx2 prefix only. Do not start a process of the
/// domain while it runs.
#[derive(Debug, Args)]
#[command(verbatim_doc_comment)]
pub(crate) struct CleanupArgs {
    #[command(flatten)]
    ipc: IpcDomainArgs,
    /// List what would be removed; remove nothing.
    #[arg(long)]
    dry_run: bool,
}

pub(crate) fn run(args: CleanupArgs) -> anyhow::Result<()> {
    let settings = args.ipc.settings()?;
    let domain = format!(
        "iceoryx2 domain {:?} (root {})",
        settings.prefix(),
        settings.root_path().display()
    );
    if args.dry_run {
        let live = edm_ipc::dead_domain::live_nodes(&settings)?;
        let files = settings.list_files()?;
        for n in &live {
            println!("running: {}", edm_ipc::dead_domain::describe(n));
        }
        for path in files.iter() {
            println!("would remove {}", path.display());
        }
        println!(
            "{domain}: {} file(s){}",
            files.len(),
            if live.is_empty() {
                String::new()
            } else {
                format!(", {} running process(es): cleanup would refuse", live.len())
            }
        );
        return Ok(());
    }
    let report = edm_ipc::clean_dead_domain(&settings)?;
    for n in &report.dead_nodes {
        println!("removed dead node {}", edm_ipc::dead_domain::describe(n));
    }
    for path in report.files.iter() {
        println!("removed {}", path.display());
    }
    println!(
        "{domain}: {} dead node(s) cleaned, {} file(s) removed ({} shared-memory segment(s))",
        report.dead_nodes.len(),
        report.files.len(),
        report.files.shm.len()
    );
    Ok(())
}
