//! Typed streams: publish-subscribe plus an event service beside it that wakes consumers.
//!
//! # Naming
//! The wake-up event of stream `S` is the event service with the **same name** `S`.
//! iceoryx2 0.10 keys a service by (name, messaging pattern) — `ServiceHash` hashes both —
//! so a publish-subscribe service and an event service may share a name without clashing,
//! and no derived name can collide with another entry of the topic table.
//!
//! # Event ids on the stream's event service
//! See [`event_ids`]: 0 = new sample, 1/2/3 = a publisher appeared / left / was found dead.
//!
//! # Start order
//! Both ends `open_or_create` both services with the same [`StreamSettings`], so publishers
//! and subscribers may start in any order. A service created with larger limits is accepted
//! by an opener asking for smaller ones. A service that another process (a client in another
//! language) created with other numbers is opened as it is when it serves the end's needs
//! (see [`crate::compat`]); otherwise the error names the one setting that does not.
//!
//! # Real-time use (measured in `benches/ipc_calls.rs`, numbers in the notes)
//! - The receive side (`take_*`, `poll_*`, `drain_wakeups`) does not allocate, lock or
//!   print in steady state. `take_*` and `drain_wakeups` cost one syscall on the listener's
//!   socket (≈1 µs); `poll_*` only touch shared memory (≈0.1 µs).
//! - `publish` / `publish_with` do **one heap allocation of 48 bytes per call**, inside
//!   iceoryx2 0.10's `Publisher::loan_uninit` (an `Arc` for the loaned sample's shared
//!   state, `ChunkMutSharedState::new`); nothing in the public API avoids it, but
//!   `prepare_next` moves it (with the loan) off the publish, into the loop's idle time.
//!   Its notify costs a syscall (≈1 µs) only when the consumer drained the previous
//!   wake-up.
//! - A new or vanished peer makes the next call update its connections once (that may
//!   allocate).

use core::cell::Cell;
use core::fmt::Debug;
use core::mem::MaybeUninit;
use core::time::Duration;

use bytemuck::Zeroable;

use iceoryx2::port::listener::{Listener, ListenerCreateError, ListenerWaitError};
use iceoryx2::port::notifier::{Notifier, NotifierCreateError, NotifierNotifyError};
use iceoryx2::port::publisher::{Publisher, PublisherCreateError};
use iceoryx2::port::subscriber::{Subscriber, SubscriberCreateError};
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::port::{LoanError, ReceiveError, SendError};
use iceoryx2::prelude::{
    EventId, FileDescriptor, FileDescriptorBased, PlacementDefault, PortFactory,
    SynchronousMultiplexing, WaitSet, WaitSetGuard, ZeroCopySend,
};
use iceoryx2::service::builder::event::EventOpenOrCreateError;
use iceoryx2::service::builder::publish_subscribe::PublishSubscribeOpenOrCreateError;
use iceoryx2::waitset::WaitSetAttachmentError;

use crate::Ipc;
use crate::compat::{Incompatibility, Services, StreamEnd};
use crate::node::IpcNode;

/// A loaned, not yet sent sample of a [`StreamPublisher`].
type Loaned<T> = iceoryx2::sample_mut_uninit::SampleMutUninit<Ipc, MaybeUninit<T>, ()>;

/// The sample [`StreamPublisher::prepare_next`] loaned ahead, until a publish takes it.
struct Prepared<T: Debug + ZeroCopySend + 'static>(Cell<Option<Loaned<T>>>);

impl<T: Debug + ZeroCopySend + 'static> Debug for Prepared<T> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let held = self.0.take();
        let is_held = held.is_some();
        self.0.set(held);
        f.debug_tuple("Prepared").field(&is_held).finish()
    }
}

/// `subscriber_max_borrowed_samples` every stream is created with, and the least an existing
/// stream must offer a subscriber: `take_latest` holds the newest sample and the one before it.
pub const SUBSCRIBER_MAX_BORROWED_SAMPLES: usize = 2;
/// `enable_safe_overflow` of every stream, required of an existing one: latest value wins, a
/// full subscriber queue drops its oldest sample and a publisher never blocks.
pub const SAFE_OVERFLOW: bool = true;

/// Event ids used on a stream's event service.
pub mod event_ids {
    use iceoryx2::prelude::EventId;

    /// A publisher sent a new sample.
    pub const SAMPLE: EventId = EventId::new(0);
    /// A publisher was created (iceoryx2 `notifier_created_event`).
    pub const PUBLISHER_CREATED: EventId = EventId::new(1);
    /// A publisher was dropped (iceoryx2 `notifier_dropped_event`).
    pub const PUBLISHER_DROPPED: EventId = EventId::new(2);
    /// A publisher's process was found dead and cleaned up (iceoryx2 `notifier_dead_event`).
    pub const PUBLISHER_DEAD: EventId = EventId::new(3);
}

/// Quality-of-service of one stream; both ends must use the same values (they come from
/// the topic table).
///
/// Each publisher preallocates (and zeroes, at creation)
/// `max_subscribers · (max_buffer + 2) + history + 2` samples of `T` in shared memory
/// (iceoryx2 0.10's formula; 67 samples for [`StreamSettings::latest_value`]): lower
/// `max_subscribers` for large payloads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StreamSettings {
    /// Samples a subscriber queues; when full the oldest is overwritten (latest value wins).
    pub buffer: usize,
    /// The deepest queue a subscriber may ask for (the service's
    /// `subscriber_max_buffer_size`, at least `buffer`): a recorder, which must not miss a
    /// sample while it is not scheduled for a few periods, asks for it
    /// ([`StreamSubscriber::create_with_buffer`]); every other subscriber queues `buffer`.
    pub max_buffer: usize,
    /// Samples a subscriber that connects late receives from each publisher (0 or 1 for
    /// latest-value streams; ≤ `buffer`).
    pub history: usize,
    /// Publishers the stream supports at the same time.
    pub max_publishers: usize,
    /// Subscribers the stream supports at the same time.
    pub max_subscribers: usize,
    /// Nodes (≈ processes) that may have the stream open at the same time.
    pub max_nodes: usize,
    /// Optional deadline of the event service: the longest allowed time between two
    /// publishes. `None` leaves it to whoever creates the service (no deadline in our
    /// config) and accepts an existing service with any deadline.
    pub deadline: Option<Duration>,
}

impl StreamSettings {
    /// A "latest value wins" stream: buffer 2, history 1, 4 publishers, 16 subscribers.
    pub const fn latest_value() -> Self {
        Self {
            buffer: 2,
            max_buffer: 2,
            history: 1,
            max_publishers: 4,
            max_subscribers: 16,
            max_nodes: 32,
            deadline: None,
        }
    }

    /// The same settings with another subscriber queue length (the deepest allowed queue
    /// grows with it).
    pub const fn with_buffer(mut self, buffer: usize) -> Self {
        self.buffer = buffer;
        if self.max_buffer < buffer {
            self.max_buffer = buffer;
        }
        self
    }

    /// The same settings allowing subscribers a queue of up to `max_buffer` samples (never
    /// less than `buffer`).
    pub const fn with_max_buffer(mut self, max_buffer: usize) -> Self {
        self.max_buffer = if max_buffer < self.buffer {
            self.buffer
        } else {
            max_buffer
        };
        self
    }

    /// The same settings with an event deadline (the commander must publish at least
    /// every `deadline`).
    pub const fn with_deadline(mut self, deadline: Duration) -> Self {
        self.deadline = Some(deadline);
        self
    }
}

impl Default for StreamSettings {
    fn default() -> Self {
        Self::latest_value()
    }
}

/// Why a stream end could not be created.
#[derive(Debug, thiserror::Error)]
pub enum StreamCreateError {
    /// Not a valid iceoryx2 service name (empty, longer than 255 bytes, or `iox2://…`).
    #[error("invalid stream name {name:?}")]
    InvalidName {
        /// The rejected name.
        name: String,
    },
    /// The publish-subscribe service could not be opened or created (often: another
    /// payload type, or settings that differ from the existing service).
    #[error("stream {name:?}: publish-subscribe service")]
    PubSub {
        /// The stream.
        name: String,
        /// iceoryx2's reason.
        source: PublishSubscribeOpenOrCreateError,
    },
    /// The wake-up event service could not be opened or created.
    #[error("stream {name:?}: event service")]
    Event {
        /// The stream.
        name: String,
        /// iceoryx2's reason.
        source: EventOpenOrCreateError,
    },
    /// The publisher port could not be created (e.g. too many publishers).
    #[error("stream {name:?}: publisher")]
    Publisher {
        /// The stream.
        name: String,
        /// iceoryx2's reason.
        source: PublisherCreateError,
    },
    /// The subscriber port could not be created (e.g. too many subscribers).
    #[error("stream {name:?}: subscriber")]
    Subscriber {
        /// The stream.
        name: String,
        /// iceoryx2's reason.
        source: SubscriberCreateError,
    },
    /// The notifier port could not be created.
    #[error("stream {name:?}: notifier")]
    Notifier {
        /// The stream.
        name: String,
        /// iceoryx2's reason.
        source: NotifierCreateError,
    },
    /// The listener port could not be created.
    #[error("stream {name:?}: listener")]
    Listener {
        /// The stream.
        name: String,
        /// iceoryx2's reason.
        source: ListenerCreateError,
    },
    /// The stream exists (created by another process) with a setting this end cannot work
    /// with; the message names the setting, its value and the need.
    #[error("stream {name:?}: {what}")]
    Incompatible {
        /// The stream.
        name: String,
        /// The setting (boxed: keeps the error small).
        what: Box<Incompatibility>,
    },
}

/// Why a publish failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum PublishError {
    /// No shared-memory sample could be loaned.
    #[error("loan failed")]
    Loan(#[source] LoanError),
    /// The sample could not be delivered.
    #[error("send failed")]
    Send(#[source] SendError),
    /// The sample was delivered but the wake-up notification failed.
    #[error("sample sent, wake-up failed")]
    Notify(#[source] NotifierNotifyError),
}

/// Why receiving from a stream failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum StreamReceiveError {
    /// Taking a sample failed.
    #[error("receive failed")]
    Receive(#[source] ReceiveError),
    /// Draining the wake-up notifications failed.
    #[error("draining wake-ups failed")]
    Wake(#[source] ListenerWaitError),
}

/// The outcome of a successful publish.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Published {
    /// Subscribers the sample was delivered to.
    pub subscribers: usize,
    /// The stream has an event deadline and more time than that passed since the previous
    /// publish (the sample was still delivered and consumers woken).
    pub deadline_missed: bool,
}

/// Wake-up notifications a subscriber drained, by kind.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Wakeups {
    /// "New sample" notifications (coalesced: not a sample count).
    pub samples: u64,
    /// Publishers that appeared.
    pub publishers_created: u64,
    /// Publishers that left cleanly.
    pub publishers_dropped: u64,
    /// Publishers found dead.
    pub publishers_dead: u64,
    /// Notifications with other event ids.
    pub other: u64,
}

impl Wakeups {
    fn add(&mut self, id: EventId, count: u64) {
        let slot = match id {
            event_ids::SAMPLE => &mut self.samples,
            event_ids::PUBLISHER_CREATED => &mut self.publishers_created,
            event_ids::PUBLISHER_DROPPED => &mut self.publishers_dropped,
            event_ids::PUBLISHER_DEAD => &mut self.publishers_dead,
            _ => &mut self.other,
        };
        *slot = slot.saturating_add(count);
    }

    fn merged(self, other: Self) -> Self {
        Self {
            samples: self.samples.saturating_add(other.samples),
            publishers_created: self
                .publishers_created
                .saturating_add(other.publishers_created),
            publishers_dropped: self
                .publishers_dropped
                .saturating_add(other.publishers_dropped),
            publishers_dead: self.publishers_dead.saturating_add(other.publishers_dead),
            other: self.other.saturating_add(other.other),
        }
    }
}

/// The producing end of a stream of `T` (`#[repr(C)]`, `ZeroCopySend`, explicit
/// `#[type_name("…")]`).
#[derive(Debug)]
pub struct StreamPublisher<T: Debug + ZeroCopySend + 'static> {
    // Field order = drop order: a prepared sample before its publisher, ports before
    // their services.
    prepared: Prepared<T>,
    publisher: Publisher<Ipc, T, ()>,
    notifier: Notifier<Ipc>,
    services: Services<T>,
    known_subscribers: Cell<usize>,
}

impl<T: Debug + ZeroCopySend + 'static> StreamPublisher<T> {
    /// Opens or creates stream `name` and a publisher on it.
    pub fn create(
        node: &IpcNode,
        name: &str,
        settings: &StreamSettings,
    ) -> Result<Self, StreamCreateError> {
        let services = Services::<T>::open_or_create(node, name, settings, StreamEnd::Publisher)?;
        let publisher = services
            .pubsub
            .publisher_builder()
            .create()
            .map_err(|source| StreamCreateError::Publisher {
                name: name.to_owned(),
                source,
            })?;
        let notifier = services
            .event
            .notifier_builder()
            .default_event_id(event_ids::SAMPLE)
            .create()
            .map_err(|source| StreamCreateError::Notifier {
                name: name.to_owned(),
                source,
            })?;
        Ok(Self {
            prepared: Prepared(Cell::new(None)),
            publisher,
            notifier,
            services,
            known_subscribers: Cell::new(0),
        })
    }

    /// The stream name.
    pub fn name(&self) -> &str {
        self.services.name.as_str()
    }

    /// The settings the stream's services really have: [`StreamSettings`] as requested, or
    /// those of a service another process created first (see [`crate::compat`]).
    pub fn service_settings(&self) -> StreamSettings {
        self.services.settings()
    }

    /// Moves `value` into a loaned shared-memory sample, sends it and wakes the consumers.
    /// `value` is copied once (stack → shared memory); see [`StreamPublisher::publish_with`]
    /// for large payloads.
    pub fn publish(&self, value: T) -> Result<Published, PublishError> {
        let sample = self.loan()?;
        let subscribers = sample
            .write_payload(value)
            .send()
            .map_err(PublishError::Send)?;
        self.wake(subscribers)
    }

    /// Like [`StreamPublisher::publish`], copying `value` straight from where it is into
    /// shared memory (one `memcpy`, no stack temporary): for large payloads kept by the
    /// caller, such as the 9 KiB disturbance report.
    pub fn publish_ref(&self, value: &T) -> Result<Published, PublishError>
    where
        T: Copy,
    {
        let mut sample = self.loan()?;
        // SAFETY: the destination is the loaned, properly aligned, exclusively owned payload
        // slot of one T; the source is a valid T (Copy: a bitwise copy is a valid value) in
        // the caller's memory, which cannot overlap the freshly loaned slot.
        unsafe { core::ptr::copy_nonoverlapping(value, sample.payload_mut().as_mut_ptr(), 1) };
        // SAFETY: initialised just above.
        let sample = unsafe { sample.assume_init() };
        let subscribers = sample.send().map_err(PublishError::Send)?;
        self.wake(subscribers)
    }

    /// Publishes a value that is mostly zeros by writing only its other parts: `write`
    /// gets the sample with every byte zero and must write each part of the value that may
    /// be nonzero. The sample is the one [`StreamPublisher::prepare_next`] loaned and zeroed
    /// ahead, or without one a fresh loan zeroed here. For a large message whose arrays are
    /// used only up to a count (the disturbance report: a 7-joint arm uses about 700 of its
    /// 9 112 bytes): the copy on the publish path shrinks to the used part, and so does the
    /// data it pulls through this core's cache.
    ///
    /// Measured (BENCHMARKS.md §3b): the service's report published this way cut the report
    /// crossing of the 1 kHz busy-poll latency by a sixth on the development VM.
    pub fn publish_onto_zeroed<F: FnOnce(&mut T)>(
        &self,
        write: F,
    ) -> Result<Published, PublishError>
    where
        T: Zeroable,
    {
        let sample = match self.prepared.0.take() {
            Some(sample) => sample,
            None => {
                let mut sample = self.publisher.loan_uninit().map_err(PublishError::Loan)?;
                // SAFETY: writes the bytes of the one T in the loaned, exclusively owned
                // payload slot; a byte pattern written into MaybeUninit needs no validity.
                unsafe { core::ptr::write_bytes(sample.payload_mut().as_mut_ptr(), 0, 1) };
                sample
            }
        };
        // SAFETY: every byte of the slot is zero (prepare_next or just above), and for a
        // `Zeroable` T that is a valid value.
        let mut sample = unsafe { sample.assume_init() };
        write(sample.payload_mut());
        let subscribers = sample.send().map_err(PublishError::Send)?;
        self.wake(subscribers)
    }

    /// Loans a sample, default-initialises it in place (`PlacementDefault`, no stack
    /// temporary), lets `write` fill it, sends it and wakes the consumers: zero copies.
    pub fn publish_with<F: FnOnce(&mut T)>(&self, write: F) -> Result<Published, PublishError>
    where
        T: PlacementDefault,
    {
        let mut sample = self.loan()?;
        // SAFETY: the pointer is the loaned, properly aligned, exclusively owned payload
        // slot of type T; placement_default initialises every field of it.
        unsafe { T::placement_default(sample.payload_mut().as_mut_ptr()) };
        // SAFETY: initialised just above.
        let mut sample = unsafe { sample.assume_init() };
        write(sample.payload_mut());
        let subscribers = sample.send().map_err(PublishError::Send)?;
        self.wake(subscribers)
    }

    /// Loans the sample the next publish will fill and writes its bytes now (zeros), so
    /// that the publish finds its slot loaned and in this core's cache: call it after a
    /// publish, off the latency path (a loop's idle time). The loan's allocation (see the
    /// module docs) moves here too. Holds one of the publisher's two loans until the next
    /// publish; a second call before it does nothing.
    ///
    /// Measured (BENCHMARKS.md §3b): the service's report and the latency commander's
    /// command prepared this way cut the 1 kHz busy-poll command → report median by a
    /// fifth on the development VM, both crossings alike.
    pub fn prepare_next(&self) -> Result<(), PublishError> {
        let held = self.prepared.0.take();
        let sample = match held {
            Some(sample) => sample,
            None => {
                let mut sample = self.publisher.loan_uninit().map_err(PublishError::Loan)?;
                // SAFETY: writes the bytes of the one T in the loaned, exclusively owned
                // payload slot; a byte pattern written into MaybeUninit needs no validity.
                unsafe { core::ptr::write_bytes(sample.payload_mut().as_mut_ptr(), 0, 1) };
                sample
            }
        };
        self.prepared.0.set(Some(sample));
        Ok(())
    }

    /// The prepared sample, or a fresh loan.
    fn loan(&self) -> Result<Loaned<T>, PublishError> {
        match self.prepared.0.take() {
            Some(sample) => Ok(sample),
            None => self.publisher.loan_uninit().map_err(PublishError::Loan),
        }
    }

    fn wake(&self, subscribers: usize) -> Result<Published, PublishError> {
        match self.notifier.notify() {
            Ok(_) => Ok(Published {
                subscribers,
                deadline_missed: false,
            }),
            // iceoryx2 reports a missed deadline as an error although it delivered the
            // notification.
            Err(NotifierNotifyError::MissedDeadline) => Ok(Published {
                subscribers,
                deadline_missed: true,
            }),
            Err(e) => Err(PublishError::Notify(e)),
        }
    }

    /// Connects subscribers that appeared since the last publish and hands them the
    /// history (the last `history` samples), then wakes them. iceoryx2 does this on every
    /// publish anyway; call it periodically on a slow stream so that a late subscriber does
    /// not wait for the next publish. Cheap when nothing changed.
    pub fn deliver_history(&self) -> Result<(), PublishError> {
        self.publisher
            .update_connections()
            .map_err(|e| PublishError::Send(SendError::ConnectionError(e)))?;
        let subscribers = self.subscriber_count();
        if subscribers > self.known_subscribers.replace(subscribers) {
            self.wake(subscribers)?;
        }
        Ok(())
    }

    /// Subscribers currently connected to the stream.
    pub fn subscriber_count(&self) -> usize {
        self.services
            .pubsub
            .dynamic_config()
            .number_of_subscribers()
    }
}

/// The consuming end of a stream of `T`, with the listener that wakes it.
///
/// Event-driven use: attach it to a `WaitSet` ([`StreamSubscriber::attach`] or
/// `waitset.attach_notification(&subscriber)`); every `take_*` first drains the pending
/// wake-ups (so the WaitSet does not wake again for them) and tallies them in
/// [`StreamSubscriber::take_wakeups`]. Timer-paced use: `poll_*` read the queue only.
#[derive(Debug)]
pub struct StreamSubscriber<T: Debug + ZeroCopySend + 'static> {
    listener: Listener<Ipc>,
    /// The queue and the stream's services (dropped last, as before the listener existed
    /// on its own): what a subscriber without a listener has.
    polled: PolledSubscriber<T>,
    wakeups: Cell<Wakeups>,
}

impl<T: Debug + ZeroCopySend + 'static> StreamSubscriber<T> {
    /// Opens or creates stream `name` and a subscriber with a listener on it, queueing
    /// `settings.buffer` samples.
    pub fn create(
        node: &IpcNode,
        name: &str,
        settings: &StreamSettings,
    ) -> Result<Self, StreamCreateError> {
        Self::create_with_buffer(node, name, settings, settings.buffer)
    }

    /// As [`StreamSubscriber::create`], queueing `buffer` samples: at most the service's
    /// `subscriber_max_buffer_size` (`settings.max_buffer`, or what the service's creator
    /// chose), at least one.
    pub fn create_with_buffer(
        node: &IpcNode,
        name: &str,
        settings: &StreamSettings,
        buffer: usize,
    ) -> Result<Self, StreamCreateError> {
        let services = Services::<T>::open_or_create(node, name, settings, StreamEnd::Subscriber)?;
        // Listener first: a publisher that appears in between wakes it.
        let listener = services
            .event
            .listener_builder()
            .create()
            .map_err(|source| StreamCreateError::Listener {
                name: name.to_owned(),
                source,
            })?;
        Ok(Self {
            listener,
            polled: PolledSubscriber::on(services, name, buffer)?,
            wakeups: Cell::new(Wakeups::default()),
        })
    }

    /// The stream name.
    pub fn name(&self) -> &str {
        self.polled.services.name.as_str()
    }

    /// The settings the stream's services really have (see
    /// [`StreamPublisher::service_settings`]).
    pub fn service_settings(&self) -> StreamSettings {
        self.polled.services.settings()
    }

    /// The listener that wakes this subscriber.
    pub fn listener(&self) -> &Listener<Ipc> {
        &self.listener
    }

    /// The stream's event deadline, if the service has one.
    pub fn deadline(&self) -> Option<Duration> {
        self.listener.deadline()
    }

    /// Attaches the subscriber to `waitset`: as a deadline attachment when the stream has
    /// an event deadline (the WaitSet reports `has_missed_deadline` when no publish came in
    /// time), otherwise as a plain notification.
    pub fn attach<'ws, 'me>(
        &'me self,
        waitset: &'ws WaitSet<Ipc>,
    ) -> Result<WaitSetGuard<'ws, 'me, Ipc>, WaitSetAttachmentError> {
        match self.deadline() {
            Some(deadline) => waitset.attach_deadline(self, deadline),
            None => waitset.attach_notification(self),
        }
    }

    /// Attaches the subscriber with a deadline of the consumer's choosing (e.g. to detect
    /// a dead commander): the WaitSet reports `has_missed_deadline` when no wake-up came
    /// within `deadline`.
    pub fn attach_with_deadline<'ws, 'me>(
        &'me self,
        waitset: &'ws WaitSet<Ipc>,
        deadline: Duration,
    ) -> Result<WaitSetGuard<'ws, 'me, Ipc>, WaitSetAttachmentError> {
        waitset.attach_deadline(self, deadline)
    }

    /// Drains the pending wake-up notifications without blocking and returns them (also
    /// added to the tally of [`StreamSubscriber::take_wakeups`]).
    pub fn drain_wakeups(&self) -> Result<Wakeups, StreamReceiveError> {
        let mut drained = Wakeups::default();
        self.listener
            .try_wait(|activation| drained.add(activation.id, activation.count))
            .map_err(StreamReceiveError::Wake)?;
        self.wakeups.set(self.wakeups.get().merged(drained));
        Ok(drained)
    }

    /// Returns and resets the tally of drained wake-ups (e.g. to see `publishers_dead`).
    pub fn take_wakeups(&self) -> Wakeups {
        self.wakeups.take()
    }

    /// Drains the pending wake-ups and the queue and returns a copy of the newest sample
    /// only (`None`: nothing new). For consumers woken by the WaitSet.
    pub fn take_latest(&self) -> Result<Option<T>, StreamReceiveError>
    where
        T: Copy,
    {
        self.take_latest_with(|value| *value)
    }

    /// Like [`StreamSubscriber::take_latest`], but calls `read` on the newest sample in
    /// shared memory (no copy of `T`) and returns what `read` returned.
    pub fn take_latest_with<R, F: FnOnce(&T) -> R>(
        &self,
        read: F,
    ) -> Result<Option<R>, StreamReceiveError> {
        self.drain_wakeups()?;
        self.poll_latest_with(read)
    }

    /// Drains the pending wake-ups, then calls `read` on every queued sample, oldest first;
    /// returns how many there were.
    pub fn take_all<F: FnMut(&T)>(&self, read: F) -> Result<usize, StreamReceiveError> {
        self.drain_wakeups()?;
        self.poll_all(read)
    }

    /// The newest sample (copied), draining the queue but **not** the wake-ups: for loops
    /// paced by a timer that never wait on this subscriber. Saves the listener's syscall
    /// (≈1 µs); the undrained notifications coalesce, which also makes the publisher's
    /// notify cheaper.
    pub fn poll_latest(&self) -> Result<Option<T>, StreamReceiveError>
    where
        T: Copy,
    {
        self.poll_latest_with(|value| *value)
    }

    /// Like [`StreamSubscriber::poll_latest`], reading the sample in shared memory.
    pub fn poll_latest_with<R, F: FnOnce(&T) -> R>(
        &self,
        read: F,
    ) -> Result<Option<R>, StreamReceiveError> {
        let mut latest = None;
        while let Some(sample) = self
            .polled
            .subscriber
            .receive()
            .map_err(StreamReceiveError::Receive)?
        {
            // The previous sample goes back to its publisher here.
            latest = Some(sample);
        }
        Ok(latest.map(|sample| read(sample.payload())))
    }

    /// Calls `read` on every queued sample, oldest first, without draining the wake-ups;
    /// returns how many there were.
    pub fn poll_all<F: FnMut(&T)>(&self, read: F) -> Result<usize, StreamReceiveError> {
        self.polled.poll_all(read)
    }

    /// True when samples are queued (does not drain anything).
    pub fn has_samples(&self) -> Result<bool, StreamReceiveError> {
        self.polled
            .subscriber
            .has_samples()
            .map_err(|e| StreamReceiveError::Receive(ReceiveError::ConnectionFailure(e)))
    }

    /// Publishers currently connected to the stream (0: the producer is gone).
    pub fn publisher_count(&self) -> usize {
        self.polled.publisher_count()
    }
}

/// A subscriber **without a listener**, for consumers that read on their own clock (a
/// recorder's periodic take): no publisher ever notifies it, so it adds no wake-up system
/// call to the producer's publish — a [`StreamSubscriber`] that is drained now and then
/// costs the producer one each time it was drained. It still adds one queue to every
/// send, and it cannot be attached to a `WaitSet`.
#[derive(Debug)]
pub struct PolledSubscriber<T: Debug + ZeroCopySend + 'static> {
    subscriber: Subscriber<Ipc, T, ()>,
    services: Services<T>,
}

impl<T: Debug + ZeroCopySend + 'static> PolledSubscriber<T> {
    /// Opens or creates stream `name` and a subscriber on it (no listener), queueing
    /// `buffer` samples: at most the service's `subscriber_max_buffer_size`, at least one.
    pub fn create_with_buffer(
        node: &IpcNode,
        name: &str,
        settings: &StreamSettings,
        buffer: usize,
    ) -> Result<Self, StreamCreateError> {
        let services = Services::<T>::open_or_create(node, name, settings, StreamEnd::Subscriber)?;
        Self::on(services, name, buffer)
    }

    /// A subscriber of the opened `services` queueing `buffer` samples: at most the
    /// service's `subscriber_max_buffer_size`, at least one.
    fn on(services: Services<T>, name: &str, buffer: usize) -> Result<Self, StreamCreateError> {
        let subscriber = services
            .pubsub
            .subscriber_builder()
            .buffer_size(
                buffer
                    .min(services.pubsub.static_config().subscriber_max_buffer_size())
                    .max(1),
            )
            .create()
            .map_err(|source| StreamCreateError::Subscriber {
                name: name.to_owned(),
                source,
            })?;
        Ok(Self {
            subscriber,
            services,
        })
    }

    /// Calls `read` on every queued sample, oldest first; returns how many there were.
    pub fn poll_all<F: FnMut(&T)>(&self, mut read: F) -> Result<usize, StreamReceiveError> {
        let mut count = 0;
        while let Some(sample) = self
            .subscriber
            .receive()
            .map_err(StreamReceiveError::Receive)?
        {
            read(sample.payload());
            count += 1;
        }
        Ok(count)
    }

    /// Publishers currently connected to the stream (0: the producer is gone).
    pub fn publisher_count(&self) -> usize {
        self.services.pubsub.dynamic_config().number_of_publishers()
    }
}

impl<T: Debug + ZeroCopySend + 'static> FileDescriptorBased for StreamSubscriber<T> {
    fn file_descriptor(&self) -> &FileDescriptor {
        self.listener.file_descriptor()
    }
}

impl<T: Debug + ZeroCopySend + 'static> SynchronousMultiplexing for StreamSubscriber<T> {}
