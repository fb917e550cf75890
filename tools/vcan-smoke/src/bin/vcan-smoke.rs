//! The QEMU harness's smoke program: a driver and an answering peer talking
//! over a SocketCAN interface (vcan0 in the guest), the driver writing its
//! own `candump -L` log of every frame it sent and received.
//!
//! ```text
//! vcan-smoke peer  [--iface vcan0] [--idle-timeout-ms 10000]
//! vcan-smoke drive --log FILE [--iface vcan0] [--periods 300] [--period-ms 10]
//!                  [--reply-timeout-ms 1000]
//! ```
//!
//! Per period the driver sends a burst like a rig controller's: a valve-style
//! 8-byte frame (0x201), a heartbeat that gets no answer (0x060), a frame
//! whose length cycles through 0–8 bytes (0x101), an extended-id frame
//! (0x18DA00F1) and, every tenth period, a remote request (0x300, DLC 4). The
//! peer answers each but the heartbeat with a frame derived from it (data
//! reversed and inverted; the remote request with a counter), and the driver
//! checks every answer. Before the first period the driver pings (0x7F0)
//! until the peer answers (0x7F1); at the end it sends a stop frame (0x7FF).
//! Exit status: 0 all answers right, 1 a wrong or missing answer, 2 usage or
//! I/O error.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::process::ExitCode;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use socketcan::{
    CanFrame, CanSocket, EmbeddedFrame, ExtendedId, Frame as _, Id, Socket, SocketOptions,
    StandardId,
};
use vcan_smoke::log::{Entry, Frame};

const PING: u32 = 0x7F0;
const PONG: u32 = 0x7F1;
const STOP: u32 = 0x7FF;
const VALVES: u32 = 0x201;
const VALVES_ECHO: u32 = 0x182;
const HEARTBEAT: u32 = 0x060;
const VARLEN: u32 = 0x101;
const VARLEN_ECHO: u32 = 0x181;
const EXT: u32 = 0x18DA_00F1;
const EXT_ECHO: u32 = 0x18DA_F100;
const REMOTE: u32 = 0x300;
const REMOTE_ANSWER: u32 = 0x301;

/// A failure: message and exit status.
struct Failure(String, u8);

fn usage(msg: impl Into<String>) -> Failure {
    Failure(
        format!(
            "{}\nusage: vcan-smoke peer [--iface IF] [--idle-timeout-ms MS]\n       \
             vcan-smoke drive --log FILE [--iface IF] [--periods N] [--period-ms MS] \
             [--reply-timeout-ms MS]",
            msg.into()
        ),
        2,
    )
}

fn io(what: &str, e: impl std::fmt::Display) -> Failure {
    Failure(format!("{what}: {e}"), 2)
}

/// Command-line options of both modes.
struct Args {
    iface: String,
    log: Option<String>,
    periods: u32,
    period_ms: u64,
    reply_timeout_ms: u64,
    idle_timeout_ms: u64,
}

fn parse_args(args: &[String]) -> Result<Args, Failure> {
    let mut a = Args {
        iface: "vcan0".into(),
        log: None,
        periods: 300,
        period_ms: 10,
        reply_timeout_ms: 1000,
        idle_timeout_ms: 10_000,
    };
    let mut it = args.iter();
    while let Some(flag) = it.next() {
        let value = it
            .next()
            .ok_or_else(|| usage(format!("{flag} needs a value")))?;
        let number = || {
            value
                .parse::<u64>()
                .map_err(|_| usage(format!("{flag} {value}: not a non-negative integer")))
        };
        match flag.as_str() {
            "--iface" => a.iface = value.clone(),
            "--log" => a.log = Some(value.clone()),
            "--periods" => {
                a.periods = u32::try_from(number()?)
                    .map_err(|_| usage(format!("--periods {value}: too large")))?;
            }
            "--period-ms" => a.period_ms = number()?,
            "--reply-timeout-ms" => a.reply_timeout_ms = number()?,
            "--idle-timeout-ms" => a.idle_timeout_ms = number()?,
            _ => return Err(usage(format!("unknown option {flag}"))),
        }
    }
    Ok(a)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.split_first() {
        Some((mode, rest)) if mode == "peer" => parse_args(rest).and_then(|a| peer(&a)),
        Some((mode, rest)) if mode == "drive" => parse_args(rest).and_then(|a| drive(&a)),
        _ => Err(usage("expected `peer` or `drive`")),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure(msg, code)) => {
            eprintln!("vcan-smoke: {msg}");
            ExitCode::from(code)
        }
    }
}

fn std_id(id: u32) -> Id {
    // Only called with the constants above, all ≤ 0x7FF.
    Id::Standard(StandardId::new(id as u16).unwrap_or(StandardId::MAX))
}

fn ext_id(id: u32) -> Id {
    Id::Extended(ExtendedId::new(id).unwrap_or(ExtendedId::MAX))
}

fn data_frame(id: Id, data: &[u8]) -> Result<CanFrame, Failure> {
    CanFrame::new(id, data).ok_or_else(|| Failure(format!("cannot build a frame of {data:?}"), 2))
}

/// The log's view of a socketcan frame.
fn to_log(f: &CanFrame) -> Frame {
    let extended = f.is_extended();
    let id = f.raw_id();
    match f {
        CanFrame::Remote(_) => Frame {
            id,
            extended,
            kind: vcan_smoke::log::Kind::Remote {
                dlc: u8::try_from(f.dlc()).unwrap_or(0),
            },
            data: Vec::new(),
        },
        CanFrame::Error(_) => Frame {
            id: f.id_word() & 0x1FFF_FFFF,
            extended: true,
            kind: vcan_smoke::log::Kind::Error,
            data: f.data().to_vec(),
        },
        CanFrame::Data(_) => Frame {
            id,
            extended,
            kind: vcan_smoke::log::Kind::Data,
            data: f.data().to_vec(),
        },
    }
}

/// The peer's answer to a frame: data reversed and inverted under a reply id.
fn answer(f: &Frame, remote_count: u32) -> Option<Frame> {
    let echo = |id, extended| {
        let data: Vec<u8> = f.data.iter().rev().map(|b| !b).collect();
        Frame::data(id, extended, &data)
    };
    match (f.extended, f.id, f.kind) {
        (false, REMOTE, vcan_smoke::log::Kind::Remote { .. }) => {
            Frame::data(REMOTE_ANSWER, false, &remote_count.to_le_bytes())
        }
        (false, PING, _) => Frame::data(PONG, false, &f.data),
        (false, VALVES, _) => echo(VALVES_ECHO, false),
        (false, VARLEN, _) => echo(VARLEN_ECHO, false),
        (true, EXT, _) => echo(EXT_ECHO, true),
        _ => None,
    }
}

fn to_socketcan(f: &Frame) -> Result<CanFrame, Failure> {
    let id = if f.extended {
        ext_id(f.id)
    } else {
        std_id(f.id)
    };
    match f.kind {
        vcan_smoke::log::Kind::Remote { dlc } => CanFrame::new_remote(id, usize::from(dlc))
            .ok_or_else(|| Failure("cannot build a remote frame".into(), 2)),
        _ => data_frame(id, &f.data),
    }
}

fn peer(a: &Args) -> Result<(), Failure> {
    let sock = CanSocket::open(&a.iface).map_err(|e| io(&format!("open {}", a.iface), e))?;
    sock.set_read_timeout(Duration::from_millis(a.idle_timeout_ms))
        .map_err(|e| io("set read timeout", e))?;
    let (mut remote_count, mut answered) = (0u32, 0u64);
    loop {
        let f = sock.read_frame().map_err(|e| {
            io(
                &format!(
                    "peer: no frame for {} ms ({answered} answered)",
                    a.idle_timeout_ms
                ),
                e,
            )
        })?;
        let f = to_log(&f);
        if !f.extended && f.id == STOP {
            println!("vcan-smoke peer: stop after {answered} answers");
            return Ok(());
        }
        if matches!(f.kind, vcan_smoke::log::Kind::Remote { .. }) {
            remote_count += 1;
        }
        if let Some(reply) = answer(&f, remote_count) {
            sock.write_frame_insist(&to_socketcan(&reply)?)
                .map_err(|e| io("peer: write", e))?;
            answered += 1;
        }
    }
}

fn now_us() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| u64::try_from(d.as_micros()).unwrap_or(u64::MAX))
}

/// The driver side: its socket and its log.
struct Driver {
    sock: CanSocket,
    iface: String,
    log: BufWriter<File>,
    sent: u64,
    received: u64,
}

impl Driver {
    fn record(&mut self, time_us: u64, frame: Frame) -> Result<(), Failure> {
        let entry = Entry {
            time_us,
            iface: self.iface.clone(),
            frame,
        };
        writeln!(self.log, "{entry}").map_err(|e| io("write log", e))
    }

    fn send(&mut self, f: &Frame) -> Result<(), Failure> {
        let frame = to_socketcan(f)?;
        let t = now_us();
        self.sock
            .write_frame_insist(&frame)
            .map_err(|e| io("write", e))?;
        self.sent += 1;
        self.record(t, f.clone())
    }

    /// The next frame, with the kernel's receive time stamp (the one candump
    /// shows), or `None` when `deadline` passes first.
    fn receive(&mut self, deadline: Instant) -> Result<Option<Frame>, Failure> {
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Ok(None);
        }
        self.sock
            .set_read_timeout(left)
            .map_err(|e| io("set read timeout", e))?;
        match self.sock.read_frame_with_timestamp() {
            Ok((f, ts)) => {
                let t = ts
                    .duration_since(UNIX_EPOCH)
                    .map_or(0, |d| u64::try_from(d.as_micros()).unwrap_or(u64::MAX));
                let f = to_log(&f);
                self.received += 1;
                self.record(t, f.clone())?;
                Ok(Some(f))
            }
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                Ok(None)
            }
            Err(e) => Err(io("read", e)),
        }
    }
}

/// The frames of period `n`.
fn burst(n: u32) -> Vec<Frame> {
    let mut v = Vec::with_capacity(5);
    let mut valves = [0u8; 8];
    valves[..4].copy_from_slice(&n.to_le_bytes());
    valves[4..].copy_from_slice(&n.wrapping_mul(2_654_435_761).to_le_bytes());
    v.extend(Frame::data(VALVES, false, &valves));
    v.extend(Frame::data(HEARTBEAT, false, &[n as u8]));
    let len = (n % 9) as usize;
    let varlen: Vec<u8> = (0..len).map(|i| (n as usize + 31 * i) as u8).collect();
    v.extend(Frame::data(VARLEN, false, &varlen));
    v.extend(Frame::data(EXT, true, &[0xA5, (n >> 8) as u8, n as u8]));
    if n.is_multiple_of(10) {
        v.extend(Frame::remote(REMOTE, false, 4));
    }
    v
}

fn drive(a: &Args) -> Result<(), Failure> {
    let path = a
        .log
        .as_deref()
        .ok_or_else(|| usage("drive needs --log FILE"))?;
    let sock = CanSocket::open(&a.iface).map_err(|e| io(&format!("open {}", a.iface), e))?;
    sock.set_recv_timestamp(true)
        .map_err(|e| io("enable SO_TIMESTAMPNS", e))?;
    let log = BufWriter::new(File::create(path).map_err(|e| io(&format!("create {path}"), e))?);
    let mut d = Driver {
        sock,
        iface: a.iface.clone(),
        log,
        sent: 0,
        received: 0,
    };
    let reply_timeout = Duration::from_millis(a.reply_timeout_ms);

    // Handshake: ping every 100 ms for up to 10 s until the peer answers.
    let ping = Frame::data(PING, false, &[0x55]).ok_or_else(|| usage("ping"))?;
    let started = Instant::now();
    'handshake: loop {
        d.send(&ping)?;
        let deadline = Instant::now() + Duration::from_millis(100);
        while let Some(f) = d.receive(deadline)? {
            if answer(&ping, 0).as_ref() == Some(&f) {
                break 'handshake;
            }
        }
        if started.elapsed() > Duration::from_secs(10) {
            return Err(Failure("the peer never answered the ping".into(), 1));
        }
    }

    let (mut wrong, mut missing, mut remote_count) = (0u64, 0u64, 0u32);
    let mut worst_latency = Duration::ZERO;
    let period = Duration::from_millis(a.period_ms);
    let mut next = Instant::now();
    for n in 0..a.periods {
        let frames = burst(n);
        let t0 = Instant::now();
        for f in &frames {
            d.send(f)?;
        }
        let mut expected = Vec::new();
        for f in &frames {
            if matches!(f.kind, vcan_smoke::log::Kind::Remote { .. }) {
                remote_count += 1;
            }
            expected.extend(answer(f, remote_count));
        }
        let deadline = t0 + reply_timeout;
        for want in &expected {
            // A late answer to a repeated handshake ping is not an answer.
            let mut got = d.receive(deadline)?;
            while got.as_ref().is_some_and(|f| !f.extended && f.id == PONG) {
                got = d.receive(deadline)?;
            }
            match got {
                Some(got) if &got == want => {}
                Some(got) => {
                    wrong += 1;
                    eprintln!("vcan-smoke drive: period {n}: expected {want}, got {got}");
                }
                None => {
                    missing += 1;
                    eprintln!("vcan-smoke drive: period {n}: no answer {want}");
                }
            }
        }
        worst_latency = worst_latency.max(t0.elapsed());
        d.log.flush().map_err(|e| io("flush log", e))?;
        next += period;
        let now = Instant::now();
        if next > now {
            std::thread::sleep(next - now);
        } else {
            next = now;
        }
    }
    let stop = Frame::data(STOP, false, &[]).ok_or_else(|| usage("stop"))?;
    d.send(&stop)?;
    d.log.flush().map_err(|e| io("flush log", e))?;
    println!(
        "vcan-smoke drive: {} periods, sent {} frames, received {}, {wrong} wrong, {missing} \
         missing, slowest burst-to-last-answer {} µs",
        a.periods,
        d.sent,
        d.received,
        worst_latency.as_micros()
    );
    if wrong + missing > 0 {
        return Err(Failure(
            format!("{wrong} wrong and {missing} missing answers"),
            1,
        ));
    }
    Ok(())
}
