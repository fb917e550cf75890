//! The in-memory bus: deterministic tests of the driver, emulator and
//! faults without a kernel.
//!
//! [`mem_bus`] returns two connected endpoints and a [`MemBusControl`]: a
//! frame sent on one endpoint is received on the other (never on the sender,
//! like SocketCAN without `CAN_RAW_RECV_OWN_MSGS`). Time comes from a
//! [`MemTime`]: simulated (a shared nanosecond counter the test advances) or
//! the monotonic clock. The control injects faults, deterministically, by
//! time window and frame id: drop, delay, corrupt (XOR), wrong length,
//! foreign frames, error frames, send errors and bus-off. It can keep a
//! transcript of everything that went on the wire (an independent observer,
//! like `candump`).

use std::collections::VecDeque;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use super::*;

/// Where an in-memory bus takes its time from.
#[derive(Clone, Debug)]
pub enum MemTime {
    /// Simulated: nanoseconds in a shared counter that the test (or a
    /// [`SimClock`](crate::rt::SimClock)) advances. Timestamps are this
    /// time since the Unix epoch (so logs start at 0.000000).
    Simulated(Arc<AtomicU64>),
    /// The monotonic clock from an origin; timestamps are the wall clock.
    Real(Instant),
}

impl MemTime {
    /// Nanoseconds since the origin.
    pub fn now_ns(&self) -> u64 {
        match self {
            MemTime::Simulated(t) => t.load(Ordering::SeqCst),
            MemTime::Real(origin) => u64::try_from(origin.elapsed().as_nanos()).unwrap_or(u64::MAX),
        }
    }

    /// The timestamp of a frame received now.
    pub fn stamp(&self) -> Duration {
        match self {
            MemTime::Simulated(t) => Duration::from_nanos(t.load(Ordering::SeqCst)),
            MemTime::Real(_) => SystemTime::now()
                .duration_since(UNIX_EPOCH)
                .unwrap_or_default(),
        }
    }
}

/// Which endpoint of an in-memory bus.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum End {
    /// The first endpoint (by convention the controller / driver).
    A,
    /// The second endpoint (by convention the rig / emulator).
    B,
}

impl End {
    fn index(self) -> usize {
        match self {
            End::A => 0,
            End::B => 1,
        }
    }
    fn other(self) -> End {
        match self {
            End::A => End::B,
            End::B => End::A,
        }
    }
}

/// What a fault rule does to a matching frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FaultAction {
    /// The frame never reaches the wire.
    Drop,
    /// The frame is delivered this much later.
    Delay(Duration),
    /// The data is XOR-ed with the mask.
    Corrupt([u8; 8]),
    /// The bytes selected by `mask` are overwritten: `(old & !mask) |
    /// (bits & mask)` (length kept).
    Overwrite {
        /// Which bits to overwrite.
        mask: [u8; 8],
        /// Their new values.
        bits: [u8; 8],
    },
    /// The frame gets this length (a wrong DLC).
    Length(u8),
}

/// A fault applied to frames sent in a time window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaultRule {
    /// Only frames sent from this end (`None`: both).
    pub from: Option<End>,
    /// Only this identifier (`None`: every frame).
    pub id: Option<u32>,
    /// Active from this bus time, s.
    pub start: f64,
    /// Active until this bus time, s (exclusive; `f64::INFINITY` for ever).
    pub end: f64,
    /// Apply to at most this many frames (`None`: all in the window).
    pub count: Option<u32>,
    /// What happens to a matching frame.
    pub action: FaultAction,
}

impl FaultRule {
    /// `action` on frames with `id` sent from `start` on, for ever.
    pub fn from_time(id: u32, start: f64, action: FaultAction) -> Self {
        FaultRule {
            from: None,
            id: Some(id),
            start,
            end: f64::INFINITY,
            count: None,
            action,
        }
    }

    /// `action` on the first frame with `id` sent at or after `start`.
    pub fn once(id: u32, start: f64, action: FaultAction) -> Self {
        FaultRule {
            count: Some(1),
            ..Self::from_time(id, start, action)
        }
    }
}

/// Something scheduled on the bus at a time.
#[derive(Clone, Debug, PartialEq)]
pub enum BusEvent {
    /// The bus goes off: every send fails with [`BusError::BusOff`] and each
    /// end receives one bus-off error frame.
    BusOff,
    /// An error frame is delivered to `to`.
    Error {
        /// The receiving end.
        to: End,
        /// The frame.
        frame: ErrorFrame,
    },
    /// Sends from `end` fail with this socket error (once).
    SendError {
        /// The end whose next send fails.
        end: End,
        /// The message.
        message: String,
    },
    /// A frame appears on the bus from a third node, delivered to both ends.
    Foreign(CanFrame),
}

/// One frame as it went on the wire of an in-memory bus.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WireRecord {
    /// Bus time it was sent, s.
    pub time: f64,
    /// Sending end (`None`: a foreign node).
    pub from: Option<End>,
    /// The frame after faults (dropped frames are not recorded).
    pub frame: CanFrame,
}

/// Frames a receive queue holds before new ones are dropped (a socket's
/// receive buffer).
pub const MEM_QUEUE_CAPACITY: usize = 4096;

#[derive(Debug)]
struct Queued {
    deliver_at: u64,
    frame: CanFrame,
}

#[derive(Debug)]
struct MemShared {
    time: MemTime,
    queues: [VecDeque<Queued>; 2],
    errors: [VecDeque<BusError>; 2],
    send_errors: [VecDeque<String>; 2],
    rules: Vec<(FaultRule, u32)>,
    schedule: Vec<(u64, BusEvent)>,
    bus_off: bool,
    transcript: Option<Vec<WireRecord>>,
    overflows: [u64; 2],
    sent: [u64; 2],
    alive: [bool; 2],
}

impl MemShared {
    fn secs(ns: u64) -> f64 {
        ns as f64 * 1e-9
    }

    /// Fires scheduled events that are due.
    fn run_schedule(&mut self, now: u64) {
        if self.schedule.iter().all(|(t, _)| *t > now) {
            return;
        }
        let (due, later): (Vec<_>, Vec<_>) = std::mem::take(&mut self.schedule)
            .into_iter()
            .partition(|(t, _)| *t <= now);
        self.schedule = later;
        for (_, ev) in due {
            match ev {
                BusEvent::BusOff => {
                    if !self.bus_off {
                        self.bus_off = true;
                        for e in &mut self.errors {
                            e.push_back(BusError::BusOff);
                        }
                    }
                }
                BusEvent::Error { to, frame } => {
                    let err = if frame.is_bus_off() {
                        BusError::BusOff
                    } else {
                        BusError::ErrorFrame(frame)
                    };
                    self.errors[to.index()].push_back(err);
                }
                BusEvent::SendError { end, message } => {
                    self.send_errors[end.index()].push_back(message);
                }
                BusEvent::Foreign(frame) => {
                    if let Some(t) = &mut self.transcript {
                        t.push(WireRecord {
                            time: Self::secs(now),
                            from: None,
                            frame,
                        });
                    }
                    for i in 0..2 {
                        self.enqueue(i, now, frame);
                    }
                }
            }
        }
    }

    fn enqueue(&mut self, to: usize, at: u64, frame: CanFrame) {
        let q = &mut self.queues[to];
        if q.len() >= MEM_QUEUE_CAPACITY {
            self.overflows[to] += 1;
            return;
        }
        // Keep the queue ordered by delivery time (delayed frames are
        // overtaken by later ones, as on a real bus with a slow node).
        let pos = q
            .iter()
            .rposition(|e| e.deliver_at <= at)
            .map_or(0, |p| p + 1);
        q.insert(
            pos,
            Queued {
                deliver_at: at,
                frame,
            },
        );
    }
}

/// One endpoint of an in-memory bus (see the [module docs](self)).
#[derive(Debug)]
pub struct MemBus {
    end: End,
    name: String,
    shared: Arc<Mutex<MemShared>>,
}

/// Fault injection and inspection of an in-memory bus.
#[derive(Debug, Clone)]
pub struct MemBusControl {
    shared: Arc<Mutex<MemShared>>,
}

/// Two connected endpoints named `name` and their control.
pub fn mem_bus(name: &str, time: MemTime) -> (MemBus, MemBus, MemBusControl) {
    let shared = Arc::new(Mutex::new(MemShared {
        time,
        queues: [VecDeque::new(), VecDeque::new()],
        errors: [VecDeque::new(), VecDeque::new()],
        send_errors: [VecDeque::new(), VecDeque::new()],
        rules: Vec::new(),
        schedule: Vec::new(),
        bus_off: false,
        transcript: None,
        overflows: [0; 2],
        sent: [0; 2],
        alive: [true; 2],
    }));
    let a = MemBus {
        end: End::A,
        name: name.to_string(),
        shared: shared.clone(),
    };
    let b = MemBus {
        end: End::B,
        name: name.to_string(),
        shared: shared.clone(),
    };
    (a, b, MemBusControl { shared })
}

fn lock(m: &Mutex<MemShared>) -> MutexGuard<'_, MemShared> {
    // A panic while holding the lock cannot leave the queues inconsistent
    // (every mutation is a single push/pop), so a poisoned lock is usable.
    m.lock().unwrap_or_else(|p| p.into_inner())
}

impl MemBusControl {
    /// Adds a fault rule.
    pub fn add_rule(&self, rule: FaultRule) {
        lock(&self.shared).rules.push((rule, 0));
    }

    /// Removes every fault rule.
    pub fn clear_rules(&self) {
        lock(&self.shared).rules.clear();
    }

    /// Schedules `event` at bus time `at` (s).
    pub fn schedule(&self, at: f64, event: BusEvent) {
        let ns = (at.max(0.0) * 1e9).round() as u64;
        lock(&self.shared).schedule.push((ns, event));
    }

    /// Starts (or clears) the wire transcript.
    pub fn record(&self, on: bool) {
        lock(&self.shared).transcript = on.then(Vec::new);
    }

    /// Everything that went on the wire since recording started.
    pub fn transcript(&self) -> Vec<WireRecord> {
        lock(&self.shared).transcript.clone().unwrap_or_default()
    }

    /// True once the bus went off.
    pub fn is_bus_off(&self) -> bool {
        lock(&self.shared).bus_off
    }

    /// Frames dropped because `end`'s receive queue was full.
    pub fn overflows(&self, end: End) -> u64 {
        lock(&self.shared).overflows[end.index()]
    }

    /// Frames sent from `end` (accepted by the bus, before fault rules).
    pub fn sent(&self, end: End) -> u64 {
        lock(&self.shared).sent[end.index()]
    }

    /// The bus time, s.
    pub fn now(&self) -> f64 {
        MemShared::secs(lock(&self.shared).time.now_ns())
    }
}

impl Bus for MemBus {
    fn send(&mut self, frame: &CanFrame) -> Result<(), BusError> {
        let mut s = lock(&self.shared);
        let now = s.time.now_ns();
        s.run_schedule(now);
        let me = self.end.index();
        if let Some(msg) = s.send_errors[me].pop_front() {
            return Err(BusError::Io(msg));
        }
        if s.bus_off {
            return Err(BusError::BusOff);
        }
        if !s.alive[self.end.other().index()] {
            // Nobody listens (like a vcan with no other socket): the frame
            // is gone.
            return Ok(());
        }
        s.sent[me] += 1;
        let t = MemShared::secs(now);
        let mut frame = *frame;
        let mut deliver = now;
        for (rule, used) in &mut s.rules {
            let matches = rule.from.is_none_or(|e| e == self.end)
                && rule.id.is_none_or(|id| id == frame.id())
                && t >= rule.start
                && t < rule.end
                && rule.count.is_none_or(|c| *used < c);
            if !matches {
                continue;
            }
            *used += 1;
            match rule.action {
                FaultAction::Drop => return Ok(()),
                FaultAction::Delay(d) => {
                    deliver =
                        deliver.saturating_add(u64::try_from(d.as_nanos()).unwrap_or(u64::MAX))
                }
                FaultAction::Corrupt(mask) => frame = frame.xored(&mask),
                FaultAction::Overwrite { mask, bits } => {
                    let old = frame.payload();
                    let new: [u8; 8] =
                        core::array::from_fn(|i| (old[i] & !mask[i]) | (bits[i] & mask[i]));
                    let len = usize::from(frame.len());
                    frame = CanFrame::new(frame.id(), frame.is_extended(), &new[..len])
                        .unwrap_or(frame);
                }
                FaultAction::Length(len) => frame = frame.with_len(len),
            }
        }
        if let Some(tr) = &mut s.transcript {
            tr.push(WireRecord {
                time: MemShared::secs(deliver),
                from: Some(self.end),
                frame,
            });
        }
        s.enqueue(self.end.other().index(), deliver, frame);
        Ok(())
    }

    fn recv(&mut self, timeout: Option<Duration>) -> Result<Option<Received>, BusError> {
        let deadline = timeout.filter(|t| !t.is_zero()).map(|t| Instant::now() + t);
        loop {
            {
                let mut s = lock(&self.shared);
                let now = s.time.now_ns();
                s.run_schedule(now);
                let me = self.end.index();
                if let Some(e) = s.errors[me].pop_front() {
                    return Err(e);
                }
                if s.queues[me].front().is_some_and(|q| q.deliver_at <= now) {
                    let stamp = s.time.stamp();
                    let q = s.queues[me].pop_front();
                    return Ok(q.map(|q| Received {
                        frame: q.frame,
                        timestamp: Some(stamp),
                    }));
                }
                // Simulated time does not pass while we wait.
                if matches!(s.time, MemTime::Simulated(_)) {
                    return Ok(None);
                }
            }
            match deadline {
                Some(d) if Instant::now() < d => std::thread::sleep(Duration::from_micros(50)),
                _ => return Ok(None),
            }
        }
    }

    fn interface(&self) -> &str {
        &self.name
    }
}

impl Drop for MemBus {
    fn drop(&mut self) {
        lock(&self.shared).alive[self.end.index()] = false;
    }
}
