//! The recorder's command-line options (`edm-record` and `edm record` take the same).

use std::path::PathBuf;

use clap::Args;
use edm_msgs::Topic;

use crate::{RecordOptions, RecordSummary};

/// Record a pipeline's topics to an MCAP file.
#[derive(Debug, Clone, Args)]
pub struct RecordArgs {
    /// The MCAP file to write.
    #[arg(long, short)]
    pub out: PathBuf,
    #[command(flatten)]
    pub pipeline: edm_service::PipelineArgs,
    /// Topics to record, comma separated (default: every stream topic).
    #[arg(long, value_delimiter = ',')]
    pub topics: Option<Vec<String>>,
    /// Stop after this many seconds.
    #[arg(long)]
    pub duration: Option<f64>,
    /// Stop after this many messages.
    #[arg(long)]
    pub count: Option<u64>,
    /// The model the disturbance service runs (file or built-in name), stored in the
    /// recording for `edm replay --check`.
    #[arg(long)]
    pub model: Option<String>,
    /// The service's configuration file (default: its built-in one), stored likewise.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// No progress line, even on a terminal.
    #[arg(long)]
    pub quiet: bool,
    /// Bound of the spool between receipt and the writer (MiB of payload in flight): when
    /// the writer falls behind, latest-value samples give way at half of it, queued ones
    /// (joint commands, warnings, events) only at the bound, and are then counted as lost.
    #[arg(long, default_value_t = crate::spool::DEFAULT_MAX_MIB)]
    pub spool_mib: usize,
}

/// The stream topics, by name (`joint_command`, …).
pub fn parse_topics(names: Option<&[String]>) -> anyhow::Result<Vec<Topic>> {
    let streams: Vec<Topic> = Topic::ALL
        .iter()
        .copied()
        .filter(|t| edm_recording::codec::describe_topic(*t).is_some())
        .collect();
    let Some(names) = names else {
        return Ok(streams);
    };
    let mut out = Vec::new();
    for n in names {
        let t = streams
            .iter()
            .find(|t| t.suffix() == n.trim())
            .ok_or_else(|| {
                anyhow::anyhow!(
                    "--topics: unknown topic {n:?} (one of {})",
                    streams
                        .iter()
                        .map(|t| t.suffix())
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            })?;
        if !out.contains(t) {
            out.push(*t);
        }
    }
    anyhow::ensure!(!out.is_empty(), "--topics: name at least one topic");
    Ok(out)
}

impl RecordArgs {
    /// The options of a run.
    pub fn options(&self) -> anyhow::Result<RecordOptions> {
        if let Some(d) = self.duration {
            anyhow::ensure!(d.is_finite() && d > 0.0, "--duration {d}: must be positive");
        }
        if self.count == Some(0) {
            anyhow::bail!("--count 0: must be at least 1");
        }
        anyhow::ensure!(
            (1..=1 << 20).contains(&self.spool_mib),
            "--spool-mib {}: must be in 1..=1048576",
            self.spool_mib
        );
        Ok(RecordOptions {
            path: self.out.clone(),
            prefix: self.pipeline.prefix.clone(),
            topics: parse_topics(self.topics.as_deref())?,
            duration_s: self.duration,
            count: self.count,
            model: self.model.clone(),
            config: self.config.clone(),
            progress: !self.quiet,
            command_line: std::env::args().collect::<Vec<_>>().join(" "),
            spool: crate::spool::SpoolLimits {
                max_bytes: self.spool_mib << 20,
                ..crate::spool::SpoolLimits::default()
            },
        })
    }
}

/// Records as `args` say and prints the summary; the error names what failed.
pub fn run(args: &RecordArgs) -> anyhow::Result<RecordSummary> {
    let options = args.options()?;
    let settings = args.pipeline.settings()?;
    tracing::info!(
        "recording to {}: {}",
        options.path.display(),
        args.pipeline.describe(&settings)
    );
    let summary = crate::record(&settings, &options).map_err(|e| {
        anyhow::Error::new(e).context(format!("recording to {}", options.path.display()))
    })?;
    print_summary(&options, &summary);
    Ok(summary)
}

/// One line per topic: received, dropped, missed by sequence.
pub fn print_summary(options: &RecordOptions, s: &RecordSummary) {
    eprintln!(
        "recorded {} ({} bytes, {:.1} s, {:.2} MB/min)",
        options.path.display(),
        s.written.bytes,
        s.seconds,
        if s.seconds > 0.0 {
            s.written.bytes as f64 / 1e6 / s.seconds * 60.0
        } else {
            0.0
        }
    );
    eprintln!(
        "  spool: peak {:.1} MB in flight (bound {} MiB, latest values give way at half), \
         {} slots grown, drained in {:.2} s; writer thread {}",
        s.spool.peak_bytes as f64 / 1e6,
        options.spool.max_bytes >> 20,
        s.spool.grown_slots,
        s.drain_seconds,
        s.writer_class.map_or("not started", |c| c.name())
    );
    for (topic, c) in &s.counts {
        let gaps = c
            .gaps
            .map(|g| format!(", {} missed by sequence", g.missed))
            .unwrap_or_default();
        let dropped = if is_queued(*topic) && c.dropped > 0 {
            format!("{} LOST (spool at its bound)", c.dropped)
        } else {
            format!("{} dropped (writer behind)", c.dropped)
        };
        eprintln!(
            "  {:<20} {:>9} received, {dropped}{gaps}",
            topic.suffix(),
            c.received,
        );
    }
}

/// A queued topic (every sample must be recorded).
fn is_queued(topic: Topic) -> bool {
    use crate::receive::Recorded;
    match topic {
        Topic::JointCommand => edm_msgs::JointCommand::QUEUED,
        Topic::SaturationWarning => edm_msgs::SaturationWarning::QUEUED,
        Topic::Event => edm_msgs::Event::QUEUED,
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn topics_by_name_and_unknown_ones_named() {
        assert_eq!(parse_topics(None).map(|t| t.len()).ok(), Some(8));
        let t = parse_topics(Some(&["event".into(), "health".into(), "event".into()]));
        assert_eq!(t.ok(), Some(vec![Topic::Event, Topic::Health]));
        let e = parse_topics(Some(&["plan".into()]))
            .err()
            .map(|e| e.to_string());
        assert!(e.is_some_and(|e| e.contains("\"plan\"")));
    }
}
