//! `wait = "hybrid"` in the service settings: parsed, validated, refused with the key named.
#![allow(clippy::unwrap_used)]

use edm_disturbance::ServiceConfig;
use edm_disturbance::config::WaitStrategy;

const WHEELS: &str = "[wheels]\nfile = \"pyramid4.toml\"\n";

fn parse(loop_keys: &str) -> Result<ServiceConfig, String> {
    ServiceConfig::parse(&format!("[loop]\n{loop_keys}\n{WHEELS}"), "h.toml", None)
        .map_err(|e| e.to_string())
}

#[test]
fn the_hybrid_wait_and_its_margin_settings_parse() {
    let c = parse(
        "wait = \"hybrid\"\nrate_hz = 10000.0\nhybrid_quantile = 0.995\nhybrid_max_spin_fraction = 0.7",
    )
    .unwrap();
    let l = c.loop_settings;
    assert_eq!(l.wait, WaitStrategy::Hybrid);
    assert_eq!(l.period_ns, 100_000);
    assert_eq!(l.hybrid.quantile, 0.995);
    assert_eq!(l.hybrid.max_spin_fraction, 0.7);
    // Defaults when absent: the documented ones.
    let d = parse("wait = \"hybrid\"").unwrap().loop_settings.hybrid;
    assert_eq!(d, edm_os::HybridSettings::default());
}

#[test]
fn bad_margin_settings_name_their_key() {
    for (keys, key) in [
        ("hybrid_quantile = 1.0", "loop.hybrid_quantile"),
        ("hybrid_quantile = 0.0", "loop.hybrid_quantile"),
        ("hybrid_quantile = nan", "loop.hybrid_quantile"),
        (
            "hybrid_max_spin_fraction = 0.0",
            "loop.hybrid_max_spin_fraction",
        ),
        (
            "hybrid_max_spin_fraction = 1.01",
            "loop.hybrid_max_spin_fraction",
        ),
    ] {
        let err = parse(&format!("wait = \"hybrid\"\n{keys}")).unwrap_err();
        assert!(err.contains(key) && err.contains("h.toml"), "{keys}: {err}");
    }
    let err = parse("wait = \"spin\"").unwrap_err();
    assert!(err.contains("hybrid"), "the valid waits are listed: {err}");
}
