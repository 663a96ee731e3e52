//! Per-call latency and heap allocations of the iceoryx2 calls on the real-time path.
//!
//! `cargo bench -p edm-ipc --bench ipc_calls` (release profile). Prints a markdown table:
//! median / p99 / max in ns over many iterations, and heap allocations per call counted by
//! a `#[global_allocator]` with per-thread counters (only the measured call on the
//! measuring thread is counted). Every time includes one `now_ns()` pair, given as the
//! first row. Runs in its own iceoryx2 domain and removes it at the end.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::error::Error;
use std::time::Duration;

use edm_ipc::testing::TestDomain;
use edm_ipc::{
    CallbackProgression, IpcNode, IpcSettings, PlacementDefault, StreamPublisher, StreamSettings,
    StreamSubscriber, ZeroCopySend, new_waitset,
};
use edm_msgs::DisturbanceReport;
use edm_os::{PeriodicTimer, now_ns, sleep_until_ns};

// ---------------------------------------------------------------- allocation counting

struct CountingAllocator;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
    static ALLOCATED_BYTES: Cell<u64> = const { Cell::new(0) };
}

fn count(bytes: usize) {
    // Const-initialised, destructor-free thread locals: no allocation, never torn down.
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
    let _ = ALLOCATED_BYTES.try_with(|b| b.set(b.get() + bytes as u64));
}

// SAFETY: forwards every call unchanged to the system allocator; only counts.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count(layout.size());
        // SAFETY: same contract as ours.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count(layout.size());
        // SAFETY: same contract as ours.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count(new_size);
        // SAFETY: same contract as ours.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as ours.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn allocation_counters() -> (u64, u64) {
    (
        ALLOCATIONS.try_with(Cell::get).unwrap_or(0),
        ALLOCATED_BYTES.try_with(Cell::get).unwrap_or(0),
    )
}

// ---------------------------------------------------------------- payloads

#[derive(Debug, Clone, Copy, ZeroCopySend, PlacementDefault)]
#[repr(C)]
#[type_name("edm.bench.Small.v1")]
struct Small {
    seq: u64,
    stamp_ns: u64,
    q_rad: [f64; 7],
}

impl Small {
    fn new(seq: u64) -> Self {
        Self {
            seq,
            stamp_ns: now_ns(),
            q_rad: [0.1; 7],
        }
    }
}

#[derive(Debug, ZeroCopySend, PlacementDefault)]
#[repr(C)]
#[type_name("edm.bench.Large.v1")]
struct Large {
    seq: u64,
    data: [f64; 8192], // 64 KiB
}

// ---------------------------------------------------------------- statistics

struct Row {
    name: String,
    n: usize,
    median: u64,
    p99: u64,
    max: u64,
    allocs_per_call: f64,
    bytes_per_call: f64,
    max_allocs: u64,
}

fn row(name: &str, mut times: Vec<u64>, allocs: &[u64], bytes: u64) -> Row {
    times.sort_unstable();
    let n = times.len().max(1);
    let at = |q: f64| times[((n as f64 * q) as usize).min(n - 1)];
    let total: u64 = allocs.iter().sum();
    Row {
        name: name.to_owned(),
        n: times.len(),
        median: at(0.5),
        p99: at(0.99),
        max: times.last().copied().unwrap_or(0),
        allocs_per_call: total as f64 / n as f64,
        bytes_per_call: bytes as f64 / n as f64,
        max_allocs: allocs.iter().copied().max().unwrap_or(0),
    }
}

/// Runs `prepare` (not measured) then `call` (measured) `iterations` times after a warm-up.
fn measure<P: FnMut(), C: FnMut()>(
    name: &str,
    iterations: usize,
    mut prepare: P,
    mut call: C,
) -> Row {
    for _ in 0..iterations / 10 + 10 {
        prepare();
        call();
    }
    let mut times = Vec::with_capacity(iterations);
    let mut allocs = Vec::with_capacity(iterations);
    let mut bytes = 0;
    for _ in 0..iterations {
        prepare();
        let (a0, b0) = allocation_counters();
        let t0 = now_ns();
        call();
        let t1 = now_ns();
        let (a1, b1) = allocation_counters();
        times.push(t1 - t0);
        allocs.push(a1 - a0);
        bytes += b1 - b0;
    }
    row(name, times, &allocs, bytes)
}

fn print(rows: &[Row]) {
    println!(
        "| call | n | median ns | p99 ns | max ns | allocs/call | bytes/call | max allocs in one call |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|");
    for r in rows {
        println!(
            "| {} | {} | {} | {} | {} | {:.2} | {:.1} | {} |",
            r.name, r.n, r.median, r.p99, r.max, r.allocs_per_call, r.bytes_per_call, r.max_allocs
        );
    }
}

// ---------------------------------------------------------------- benchmarks

const N: usize = 100_000;
const TOPIC: &str = "edm/bench/small";
const WAKE_COUNT: usize = 5_000;
const WAKE_PERIOD_NS: u64 = 200_000;
const CHILD_ENV: &str = "EDM_IPC_BENCH_CHILD";

fn calls(settings: &IpcSettings, rows: &mut Vec<Row>) -> Result<(), Box<dyn Error>> {
    rows.push(measure("now_ns() pair (timing overhead)", N, || {}, || {}));

    let producer = IpcNode::create("bench-producer", settings)?;
    let consumer = IpcNode::create("bench-consumer", settings)?;
    let stream = StreamSettings::latest_value().with_buffer(4);
    let publisher = StreamPublisher::<Small>::create(&producer, TOPIC, &stream)?;
    let subscriber = StreamSubscriber::<Small>::create(&consumer, TOPIC, &stream)?;

    // Raw iceoryx2 ports on a second stream, to separate the iceoryx2 calls.
    let name = "edm/bench/raw".try_into()?;
    let raw_pubsub = producer
        .node()
        .service_builder(&name)
        .publish_subscribe::<Small>()
        .subscriber_max_buffer_size(4)
        .history_size(0)
        .open_or_create()?;
    let raw_event = producer
        .node()
        .service_builder(&name)
        .event()
        .open_or_create()?;
    let raw_publisher = raw_pubsub.publisher_builder().create()?;
    let raw_subscriber = raw_pubsub.subscriber_builder().buffer_size(4).create()?;
    let raw_notifier = raw_event.notifier_builder().create()?;
    let raw_listener = raw_event.listener_builder().create()?;

    let mut seq = 0;
    let drain_raw = || {
        while let Ok(Some(_)) = raw_subscriber.receive() {}
    };
    rows.push(measure(
        "iceoryx2 loan_uninit + write_payload + send (1 subscriber)",
        N,
        drain_raw,
        || {
            seq += 1;
            if let Ok(sample) = raw_publisher.loan_uninit() {
                let _ = sample.write_payload(Small::new(seq)).send();
            }
        },
    ));
    rows.push(measure(
        "iceoryx2 Notifier::notify, listener drained before each call",
        N,
        || {
            let _ = raw_listener.try_wait(|_| {});
        },
        || {
            let _ = raw_notifier.notify();
        },
    ));
    rows.push(measure(
        "iceoryx2 Notifier::notify, listener not drained (coalesced)",
        N,
        || {},
        || {
            let _ = raw_notifier.notify();
        },
    ));
    let _ = raw_listener.try_wait(|_| {});
    rows.push(measure(
        "iceoryx2 Listener::try_wait, nothing pending",
        N,
        || {},
        || {
            let _ = raw_listener.try_wait(|_| {});
        },
    ));
    rows.push(measure(
        "iceoryx2 Listener::try_wait, 1 notification pending",
        N,
        || {
            let _ = raw_notifier.notify();
        },
        || {
            let _ = raw_listener.try_wait(|_| {});
        },
    ));
    rows.push(measure(
        "iceoryx2 Subscriber::receive + drop, 1 pending",
        N,
        || {
            let _ = raw_publisher.send_copy(Small::new(1));
        },
        || {
            let _ = raw_subscriber.receive();
        },
    ));
    rows.push(measure(
        "iceoryx2 Subscriber::receive, queue empty",
        N,
        || {},
        || {
            let _ = raw_subscriber.receive();
        },
    ));

    let drain = || {
        let _ = subscriber.take_all(|_| {});
    };
    rows.push(measure(
        "edm StreamPublisher::publish (loan+write+send+notify)",
        N,
        drain,
        || {
            seq += 1;
            let _ = publisher.publish(Small::new(seq));
        },
    ));
    rows.push(measure(
        "edm StreamSubscriber::take_latest, 1 pending",
        N,
        || {
            let _ = publisher.publish(Small::new(1));
        },
        || {
            let _ = subscriber.take_latest();
        },
    ));
    rows.push(measure(
        "edm StreamSubscriber::take_latest, 4 pending",
        N,
        || {
            for s in 0..4 {
                let _ = publisher.publish(Small::new(s));
            }
        },
        || {
            let _ = subscriber.take_latest();
        },
    ));
    rows.push(measure(
        "edm StreamSubscriber::take_latest, nothing pending",
        N,
        || {},
        || {
            let _ = subscriber.take_latest();
        },
    ));

    rows.push(measure(
        "edm StreamSubscriber::poll_latest, 1 pending (no listener syscall)",
        N,
        || {
            let _ = publisher.publish(Small::new(1));
        },
        || {
            let _ = subscriber.poll_latest();
        },
    ));
    rows.push(measure(
        "edm StreamSubscriber::poll_latest, 4 pending",
        N,
        || {
            for s in 0..4 {
                let _ = publisher.publish(Small::new(s));
            }
        },
        || {
            let _ = subscriber.poll_latest();
        },
    ));
    rows.push(measure(
        "edm StreamSubscriber::poll_latest, nothing pending",
        N,
        || {},
        || {
            let _ = subscriber.poll_latest();
        },
    ));
    rows.push(measure(
        "edm StreamPublisher::publish, consumer polls (wake-up not drained)",
        N,
        || {
            let _ = subscriber.poll_all(|_| {});
        },
        || {
            seq += 1;
            let _ = publisher.publish(Small::new(seq));
        },
    ));
    rows.push(measure(
        "edm StreamPublisher::publish after prepare_next, consumer polls (the loan done before)",
        N,
        || {
            let _ = subscriber.poll_all(|_| {});
            let _ = publisher.prepare_next();
        },
        || {
            seq += 1;
            let _ = publisher.publish(Small::new(seq));
        },
    ));

    // The disturbance report (9 112 bytes, sized for 32 joints), a 7-joint arm's: all of it
    // copied, or only its used parts written onto the prepared, zeroed sample.
    let mut report = DisturbanceReport::ZERO;
    report.dof = 7;
    report.nullity = 4;
    for row in report.z2.iter_mut() {
        row[..7].fill(0.25);
    }
    for row in report.null_basis[..7].iter_mut() {
        row[..7].fill(-0.5);
    }
    let report_pub =
        StreamPublisher::<DisturbanceReport>::create(&producer, "edm/bench/report", &stream)?;
    let report_sub =
        StreamSubscriber::<DisturbanceReport>::create(&consumer, "edm/bench/report", &stream)?;
    rows.push(measure(
        "edm publish_ref after prepare_next, the 9 112-byte disturbance report, consumer polls",
        N,
        || {
            let _ = report_sub.poll_all(|_| {});
            let _ = report_pub.prepare_next();
        },
        || {
            let _ = report_pub.publish_ref(&report);
        },
    ));
    rows.push(measure(
        "edm publish_onto_zeroed after prepare_next, the same report's 7-joint used parts",
        N,
        || {
            let _ = report_sub.poll_all(|_| {});
            let _ = report_pub.prepare_next();
        },
        || {
            let _ = report_pub.publish_onto_zeroed(|slot| report.write_used_onto_zeroed(slot));
        },
    ));

    let mut small_settings = StreamSettings::latest_value();
    small_settings.max_subscribers = 2;
    let large_pub =
        StreamPublisher::<Large>::create(&producer, "edm/bench/large", &small_settings)?;
    let large_sub =
        StreamSubscriber::<Large>::create(&consumer, "edm/bench/large", &small_settings)?;
    let drain_large = || {
        let _ = large_sub.take_all(|_| {});
    };
    rows.push(measure(
        "edm publish_with, 64 KiB payload in place (placement default + 1 write)",
        N / 10,
        drain_large,
        || {
            let _ = large_pub.publish_with(|large| large.seq = 1);
        },
    ));
    rows.push(measure(
        "edm take_latest_with, 64 KiB payload, read in place",
        N / 10,
        || {
            let _ = large_pub.publish_with(|large| large.seq = 1);
        },
        || {
            let _ = large_sub.take_latest_with(|large| large.data[8191]);
        },
    ));
    Ok(())
}

/// WaitSet wake-up latency: the time from `now_ns()` in the publisher to `now_ns()` after
/// `take_latest` in the woken consumer; allocations counted on the consumer thread per
/// `wait_and_process_once` (the wait itself included).
fn wake_latency(
    name: &str,
    settings: &IpcSettings,
    spawn_publisher: impl FnOnce() -> Result<Box<dyn FnOnce()>, Box<dyn Error>>,
) -> Result<Row, Box<dyn Error>> {
    let consumer = IpcNode::create("bench-waiter", settings)?;
    let stream = StreamSettings::latest_value();
    let subscriber = StreamSubscriber::<Small>::create(&consumer, "edm/bench/wake", &stream)?;
    let waitset = new_waitset()?;
    let guard = subscriber.attach(&waitset)?;
    let finish = spawn_publisher()?;

    let mut latencies = Vec::with_capacity(WAKE_COUNT);
    let mut allocs = Vec::with_capacity(WAKE_COUNT);
    let mut bytes = 0;
    let mut last_seq = 0;
    let start = now_ns();
    while last_seq < WAKE_COUNT as u64 && now_ns() - start < 30_000_000_000 {
        let (a0, b0) = allocation_counters();
        let mut woke_at = None;
        waitset.wait_and_process_once_with_timeout(
            |id| {
                if id.has_event_from(&guard)
                    && let Ok(Some(sample)) = subscriber.take_latest()
                {
                    woke_at = Some((now_ns(), sample));
                }
                CallbackProgression::Continue
            },
            Duration::from_millis(100),
        )?;
        let (a1, b1) = allocation_counters();
        if let Some((t, sample)) = woke_at {
            // Skip the first wakes (connection set-up) like a warm-up.
            if sample.seq > 50 {
                latencies.push(t.saturating_sub(sample.stamp_ns));
                allocs.push(a1 - a0);
                bytes += b1 - b0;
            }
            last_seq = sample.seq;
        }
    }
    finish();
    Ok(row(name, latencies, &allocs, bytes))
}

fn publish_paced(publisher: &StreamPublisher<Small>) {
    let mut next = now_ns();
    for seq in 1..=WAKE_COUNT as u64 + 10 {
        next += WAKE_PERIOD_NS;
        let _ = sleep_until_ns(next);
        let _ = publisher.publish(Small::new(seq));
    }
}

fn wait_for_subscriber(publisher: &StreamPublisher<Small>) {
    let start = now_ns();
    while publisher.subscriber_count() == 0 && now_ns() - start < 10_000_000_000 {
        let _ = sleep_until_ns(now_ns() + 1_000_000);
    }
}

/// The child process of the cross-process wake-up measurement.
fn child_publisher() -> Result<(), Box<dyn Error>> {
    let settings = IpcSettings::builder().env_overrides()?.build()?;
    let node = IpcNode::create("bench-remote-publisher", &settings)?;
    let publisher =
        StreamPublisher::<Small>::create(&node, "edm/bench/wake", &StreamSettings::latest_value())?;
    wait_for_subscriber(&publisher);
    publish_paced(&publisher);
    Ok(())
}

/// 10 kHz timerfd in a WaitSet: wake-up lateness relative to each period's nominal
/// expiry, slips, and allocations per `wait_and_process_once`.
fn timer_loop(rows: &mut Vec<Row>) -> Result<(u64, u64), Box<dyn Error>> {
    const TICKS: usize = 20_000;
    let period = 100_000;
    let timer = PeriodicTimer::new(period)?;
    let first = timer.first_expiry_ns();
    let waitset = new_waitset()?;
    let tick = waitset.attach_notification(&timer)?;
    let mut lateness = Vec::with_capacity(TICKS);
    let mut allocs = Vec::with_capacity(TICKS);
    let mut bytes = 0;
    let mut expired_total = 0;
    let mut slips = 0;
    while lateness.len() < TICKS {
        let (a0, b0) = allocation_counters();
        let mut woke = None;
        waitset.wait_and_process_once(|id| {
            if id.has_event_from(&tick)
                && let Ok(Some(e)) = timer.read()
            {
                woke = Some((now_ns(), e));
            }
            CallbackProgression::Continue
        })?;
        let (a1, b1) = allocation_counters();
        if let Some((t, e)) = woke {
            expired_total += e.count;
            slips += e.slips();
            let nominal = first + (expired_total - 1) * period;
            lateness.push(t.saturating_sub(nominal));
            allocs.push(a1 - a0);
            bytes += b1 - b0;
        }
    }
    rows.push(row(
        "WaitSet wake on 10 kHz timerfd: lateness vs nominal expiry (per wake_and_process_once)",
        lateness,
        &allocs,
        bytes,
    ));
    Ok((expired_total, slips))
}

/// 10 kHz timerfd without WaitSet (`PeriodicTimer::wait`: poll + read): lateness and
/// allocations per wake.
fn timer_direct(rows: &mut Vec<Row>) -> Result<(u64, u64), Box<dyn Error>> {
    const TICKS: usize = 20_000;
    let period = 100_000;
    let timer = PeriodicTimer::new(period)?;
    let first = timer.first_expiry_ns();
    let mut lateness = Vec::with_capacity(TICKS);
    let mut allocs = Vec::with_capacity(TICKS);
    let mut bytes = 0;
    let mut expired_total = 0;
    let mut slips = 0;
    while lateness.len() < TICKS {
        let (a0, b0) = allocation_counters();
        let expired = timer.wait()?;
        let t = now_ns();
        let (a1, b1) = allocation_counters();
        expired_total += expired.count;
        slips += expired.slips();
        let nominal = first + (expired_total - 1) * period;
        lateness.push(t.saturating_sub(nominal));
        allocs.push(a1 - a0);
        bytes += b1 - b0;
    }
    rows.push(row(
        "PeriodicTimer::wait at 10 kHz (no WaitSet): lateness vs nominal expiry",
        lateness,
        &allocs,
        bytes,
    ));
    Ok((expired_total, slips))
}

fn main() -> Result<(), Box<dyn Error>> {
    if std::env::var(CHILD_ENV).is_ok() {
        return child_publisher();
    }
    let domain = TestDomain::new()?;
    let settings = domain.settings().clone();
    let mut rows = Vec::new();
    calls(&settings, &mut rows)?;

    let thread_settings = settings.clone();
    rows.push(wake_latency(
        "WaitSet wake-up, publisher in another thread (publish -> take_latest done)",
        &settings,
        move || {
            let handle = std::thread::spawn(move || -> Result<(), String> {
                let node = IpcNode::create("bench-thread-publisher", &thread_settings)
                    .map_err(|e| e.to_string())?;
                let publisher = StreamPublisher::<Small>::create(
                    &node,
                    "edm/bench/wake",
                    &StreamSettings::latest_value(),
                )
                .map_err(|e| e.to_string())?;
                wait_for_subscriber(&publisher);
                publish_paced(&publisher);
                Ok(())
            });
            Ok(Box::new(move || {
                let _ = handle.join();
            }))
        },
    )?);

    let exe = std::env::current_exe()?;
    let env = domain.env();
    rows.push(wake_latency(
        "WaitSet wake-up, publisher in another process (publish -> take_latest done)",
        &settings,
        move || {
            let mut child = std::process::Command::new(exe)
                .env(CHILD_ENV, "1")
                .envs(env)
                .spawn()?;
            Ok(Box::new(move || {
                let _ = child.wait();
            }))
        },
    )?);

    let (expired, slips) = timer_loop(&mut rows)?;
    let (direct_expired, direct_slips) = timer_direct(&mut rows)?;
    print(&rows);
    println!();
    println!("10 kHz timer in WaitSet: {expired} periods expired, {slips} slips (missed periods)");
    println!(
        "10 kHz timer, PeriodicTimer::wait: {direct_expired} periods expired, {direct_slips} slips"
    );
    drop(domain);
    Ok(())
}
