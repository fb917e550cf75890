//! A driver's own log of its bus traffic checked against an independent
//! observer's log of the same bus (`candump -L`).
//!
//! Each CAN id has exactly one sender on a bus, so per id the two logs must
//! hold the same frames (data, kind) in the same order and the same number of
//! times: the observer must see every frame the driver sent and received, and
//! nothing else. Across ids, order is defined per direction: the frames the
//! driver sent leave one socket in order, and the frames it received arrive
//! in bus order, so when the transmit ids are known the driver's transmitted
//! and received sequences must each equal the observer's exactly. (How the
//! two directions interleave in the driver's log depends on when it reads
//! its socket, so the merged sequence is not compared.)
//!
//! Time stamps are compared too: the offset driver − observer of each
//! matched frame is summarized, and can be bounded.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;

use crate::log::{Entry, FrameKey};

/// Problems listed in full before the rest are counted.
const MAX_LISTED: usize = 20;

/// What to require beyond frame-by-frame equality.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// The ids the driver transmits (all others are received). When given,
    /// the transmitted and the received sequences are compared across ids.
    pub tx_ids: Option<BTreeSet<FrameKey>>,
    /// Largest allowed |driver − observer| time stamp offset of a frame, µs.
    pub max_abs_dt_us: Option<u64>,
    /// Fewest frames the driver's log must hold (guards against two empty
    /// logs agreeing).
    pub min_frames: usize,
    /// The driver received only while it ran (it opened its socket after the
    /// other senders started, and stopped reading before they stopped): the
    /// observer's received-id frames before the one matching the driver's
    /// first received frame (same frame and time stamp; the same frame alone
    /// when no stamp matches) and after the driver's last are outside its
    /// window, counted and not compared. Needs `tx_ids`.
    pub rx_window: bool,
    /// Several processes send the received ids at the same time (a fault
    /// injected beside the emulator): frames two CPUs deliver at once may
    /// reach two sockets in different orders, with the same kernel time
    /// stamp on each. Received frames are then compared in the order of
    /// their time stamps (stable), not of their arrival. Needs `tx_ids`.
    pub rx_by_stamp: bool,
}

/// `log` with its received-id entries (not in `tx_ids`) stably sorted by
/// time stamp among themselves, in the places received entries held.
fn received_by_stamp(log: &[Entry], tx_ids: &BTreeSet<FrameKey>) -> Vec<Entry> {
    let is_rx = |e: &Entry| !tx_ids.contains(&e.frame.key());
    let mut rx: Vec<Entry> = log.iter().filter(|e| is_rx(e)).cloned().collect();
    rx.sort_by_key(|e| e.time_us);
    let mut rx = rx.into_iter();
    log.iter()
        .map(|e| {
            if is_rx(e) {
                rx.next().unwrap_or_else(|| e.clone())
            } else {
                e.clone()
            }
        })
        .collect()
}

/// Distribution of driver − observer time stamp offsets, µs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DtStats {
    /// Matched frames.
    pub count: usize,
    /// Smallest offset.
    pub min_us: i64,
    /// Median offset.
    pub p50_us: i64,
    /// Largest offset.
    pub max_us: i64,
}

impl DtStats {
    fn of(mut dts: Vec<i64>) -> Option<DtStats> {
        dts.sort_unstable();
        Some(DtStats {
            count: dts.len(),
            min_us: *dts.first()?,
            p50_us: *dts.get(dts.len() / 2)?,
            max_us: *dts.last()?,
        })
    }

    /// Largest |offset|.
    pub fn max_abs_us(&self) -> u64 {
        self.min_us.unsigned_abs().max(self.max_us.unsigned_abs())
    }
}

impl fmt::Display for DtStats {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} frames, min {} µs, p50 {} µs, max {} µs",
            self.count, self.min_us, self.p50_us, self.max_us
        )
    }
}

/// Frame counts of one id in the two logs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct IdCount {
    /// The id.
    pub key: FrameKey,
    /// Whether the driver transmits it (`None`: transmit ids not given).
    pub tx: Option<bool>,
    /// Frames in the driver's log.
    pub driver: usize,
    /// Frames in the observer's log.
    pub observer: usize,
}

/// The outcome of [`compare`].
#[derive(Clone, Debug)]
pub struct Report {
    /// Frames in the driver's log.
    pub driver_frames: usize,
    /// Frames in the observer's log.
    pub observer_frames: usize,
    /// Per id counts, by id.
    pub ids: Vec<IdCount>,
    /// Offsets of the frames the driver sent (or of all, without `tx_ids`).
    pub dt_tx: Option<DtStats>,
    /// Offsets of the frames the driver received (only with `tx_ids`).
    pub dt_rx: Option<DtStats>,
    /// Every disagreement found; empty when the logs agree.
    pub problems: Vec<String>,
    /// Problems found beyond the listed ones.
    pub unlisted: usize,
    /// Observer frames of received ids before and after the driver's
    /// receive window (with `rx_window`).
    pub outside_window: (usize, usize),
}

impl Report {
    /// The logs agree.
    pub fn ok(&self) -> bool {
        self.problems.is_empty()
    }

    fn problem(&mut self, text: String) {
        if self.problems.len() < MAX_LISTED {
            self.problems.push(text);
        } else {
            self.unlisted += 1;
        }
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "driver log {} frames, observer log {} frames, {} ids",
            self.driver_frames,
            self.observer_frames,
            self.ids.len()
        )?;
        if self.outside_window != (0, 0) {
            writeln!(
                f,
                "observer frames outside the driver's receive window: {} before, {} after \
                 (not compared)",
                self.outside_window.0, self.outside_window.1
            )?;
        }
        for c in &self.ids {
            let dir = match c.tx {
                Some(true) => "tx",
                Some(false) => "rx",
                None => "  ",
            };
            writeln!(
                f,
                "  {dir} {:>8}  driver {:>6}  observer {:>6}",
                c.key.to_string(),
                c.driver,
                c.observer
            )?;
        }
        match (&self.dt_tx, &self.dt_rx) {
            (Some(tx), Some(rx)) => {
                writeln!(f, "time offset driver − observer, sent:     {tx}")?;
                writeln!(f, "time offset driver − observer, received: {rx}")?;
            }
            (Some(all), None) => writeln!(f, "time offset driver − observer: {all}")?,
            (None, Some(rx)) => writeln!(f, "time offset driver − observer, received: {rx}")?,
            (None, None) => {}
        }
        for p in &self.problems {
            writeln!(f, "MISMATCH: {p}")?;
        }
        if self.unlisted > 0 {
            writeln!(f, "MISMATCH: ... and {} more", self.unlisted)?;
        }
        Ok(())
    }
}

/// The observer's log without its received-id frames outside the driver's
/// receive window (see [`Options::rx_window`]), and how many were dropped
/// before and after. Unchanged when the driver received nothing or its first
/// received frame is not in the observer's log (the comparison then reports
/// the difference).
fn trim_to_rx_window(
    driver: &[Entry],
    observer: &[Entry],
    tx_ids: &BTreeSet<FrameKey>,
) -> (Vec<Entry>, (usize, usize)) {
    let is_rx = |e: &&Entry| !tx_ids.contains(&e.frame.key());
    let driver_rx: Vec<&Entry> = driver.iter().filter(is_rx).collect();
    let observer_rx: Vec<&Entry> = observer.iter().filter(is_rx).collect();
    let Some(first) = driver_rx.first() else {
        return (observer.to_vec(), (0, 0));
    };
    let start = observer_rx
        .iter()
        .position(|e| e.frame == first.frame && e.time_us == first.time_us)
        .or_else(|| observer_rx.iter().position(|e| e.frame == first.frame));
    let Some(start) = start else {
        return (observer.to_vec(), (0, 0));
    };
    let end = (start + driver_rx.len()).min(observer_rx.len());
    let mut rx_pos = 0usize;
    let mut kept = Vec::with_capacity(observer.len());
    for e in observer {
        if is_rx(&e) {
            let inside = (start..end).contains(&rx_pos);
            rx_pos += 1;
            if !inside {
                continue;
            }
        }
        kept.push(e.clone());
    }
    (kept, (start, observer_rx.len() - end))
}

/// Compares a driver's log with an observer's log of the same bus.
pub fn compare(driver: &[Entry], observer: &[Entry], options: &Options) -> Report {
    let (driver_sorted, observer_sorted);
    let (driver, observer) = match (&options.tx_ids, options.rx_by_stamp) {
        (Some(tx_ids), true) => {
            driver_sorted = received_by_stamp(driver, tx_ids);
            observer_sorted = received_by_stamp(observer, tx_ids);
            (&driver_sorted[..], &observer_sorted[..])
        }
        _ => (driver, observer),
    };
    let trimmed;
    let mut outside_window = (0, 0);
    let observer = match (&options.tx_ids, options.rx_window) {
        (Some(tx_ids), true) => {
            (trimmed, outside_window) = trim_to_rx_window(driver, observer, tx_ids);
            &trimmed[..]
        }
        _ => observer,
    };
    let mut report = Report {
        driver_frames: driver.len(),
        observer_frames: observer.len(),
        ids: Vec::new(),
        dt_tx: None,
        dt_rx: None,
        problems: Vec::new(),
        unlisted: 0,
        outside_window,
    };
    if (options.rx_window || options.rx_by_stamp) && options.tx_ids.is_none() {
        report.problem("the receive window and stamp order need the transmit ids".to_string());
    }
    let is_tx = |key: &FrameKey| options.tx_ids.as_ref().map(|tx| tx.contains(key));

    let mut groups: BTreeMap<FrameKey, (Vec<&Entry>, Vec<&Entry>)> = BTreeMap::new();
    for e in driver {
        groups.entry(e.frame.key()).or_default().0.push(e);
    }
    for e in observer {
        groups.entry(e.frame.key()).or_default().1.push(e);
    }

    let (mut dt_tx, mut dt_rx) = (Vec::new(), Vec::new());
    for (key, (d, o)) in &groups {
        let tx = is_tx(key);
        report.ids.push(IdCount {
            key: *key,
            tx,
            driver: d.len(),
            observer: o.len(),
        });
        let mut differing = 0usize;
        for (i, (de, oe)) in d.iter().zip(o.iter()).enumerate() {
            if de.frame != oe.frame {
                if differing == 0 {
                    report.problem(format!(
                        "id {key}, frame #{}: driver {}, observer {}",
                        i + 1,
                        de.frame,
                        oe.frame
                    ));
                }
                differing += 1;
                continue;
            }
            let dt = i128::from(de.time_us) - i128::from(oe.time_us);
            let dt = i64::try_from(dt).unwrap_or(if dt < 0 { i64::MIN } else { i64::MAX });
            if tx == Some(false) {
                dt_rx.push(dt);
            } else {
                dt_tx.push(dt);
            }
        }
        if differing > 1 {
            report.problem(format!(
                "id {key}: {differing} frames differ in all (first above)"
            ));
        }
        if d.len() != o.len() {
            let what = match (d.len(), o.len()) {
                (_, 0) => "the observer never saw this id".to_string(),
                (0, _) => "the driver neither sent nor received this id".to_string(),
                (a, b) if a > b => format!("the observer has {} fewer", a - b),
                (a, b) => format!("the driver's log has {} fewer", b - a),
            };
            report.problem(format!(
                "id {key}: driver {} frames, observer {}: {what}",
                d.len(),
                o.len()
            ));
        }
    }

    if let Some(tx_ids) = &options.tx_ids {
        for (sent, label) in [(true, "sent"), (false, "received")] {
            let pick = |log: &[Entry]| -> Vec<(usize, Entry)> {
                log.iter()
                    .enumerate()
                    .filter(|(_, e)| tx_ids.contains(&e.frame.key()) == sent)
                    .map(|(i, e)| (i, e.clone()))
                    .collect()
            };
            let (d, o) = (pick(driver), pick(observer));
            let first = d
                .iter()
                .zip(o.iter())
                .position(|((_, a), (_, b))| a.frame != b.frame);
            if let Some(p) = first
                && let (Some((di, de)), Some((oi, oe))) = (d.get(p), o.get(p))
            {
                report.problem(format!(
                    "order of the frames the driver {label}: #{} is {} (driver log line {}) \
                     but the observer saw {} (its line {}) in that place",
                    p + 1,
                    de.frame,
                    di + 1,
                    oe.frame,
                    oi + 1
                ));
            }
        }
        report.dt_tx = DtStats::of(dt_tx);
        report.dt_rx = DtStats::of(dt_rx);
    } else {
        report.dt_tx = DtStats::of(dt_tx);
    }

    if let Some(limit) = options.max_abs_dt_us {
        for (stats, label) in [(report.dt_tx, "sent"), (report.dt_rx, "received")] {
            if let Some(s) = stats
                && s.max_abs_us() > limit
            {
                report.problem(format!(
                    "time stamps of frames {label}: |driver − observer| up to {} µs > {limit} µs",
                    s.max_abs_us()
                ));
            }
        }
    }
    if driver.len() < options.min_frames {
        report.problem(format!(
            "the driver's log has {} frames, fewer than the {} required",
            driver.len(),
            options.min_frames
        ));
    }
    report
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::parse_log;

    fn log(text: &str) -> Vec<Entry> {
        parse_log(text).unwrap()
    }

    fn tx(ids: &[&str]) -> Options {
        Options {
            tx_ids: Some(ids.iter().map(|s| FrameKey::parse(s).unwrap()).collect()),
            ..Options::default()
        }
    }

    // The driver sends 201 and 060, the peer answers with 181. The driver logs
    // both its frames before reading the answer, the bus carried them
    // interleaved: equal per direction.
    const DRIVER: &str = "\
(1.000010) vcan0 201#0102
(1.000012) vcan0 060#01
(1.000030) vcan0 181#AA
(2.000010) vcan0 201#0304
(2.000012) vcan0 060#02
(2.000030) vcan0 181#BB
";
    const OBSERVER: &str = "\
(1.000011) vcan0 201#0102
(1.000020) vcan0 181#AA
(1.000013) vcan0 060#01
(2.000011) vcan0 201#0304
(2.000013) vcan0 060#02
(2.000030) vcan0 181#BB
";

    #[test]
    fn equal_traffic_passes_with_offsets() {
        let r = compare(&log(DRIVER), &log(OBSERVER), &tx(&["201", "060"]));
        assert!(r.ok(), "{r}");
        assert_eq!((r.driver_frames, r.observer_frames, r.ids.len()), (6, 6, 3));
        let t = r.dt_tx.unwrap();
        assert_eq!((t.count, t.min_us, t.max_us), (4, -1, -1));
        let rx = r.dt_rx.unwrap();
        assert_eq!((rx.count, rx.min_us, rx.max_us), (2, 0, 10));
        assert!(
            r.to_string()
                .contains("rx      181  driver      2  observer      2")
        );
    }

    #[test]
    fn changed_data_is_found() {
        let bad = OBSERVER.replace("201#0304", "201#0305");
        let r = compare(&log(DRIVER), &log(&bad), &tx(&["201", "060"]));
        assert!(!r.ok());
        assert!(r.problems[0].contains("id 201, frame #2: driver 201#0304, observer 201#0305"));
        assert!(
            r.problems
                .iter()
                .any(|p| p.contains("order of the frames the driver sent"))
        );
    }

    #[test]
    fn missing_and_extra_frames_are_found() {
        let missing: String = OBSERVER.lines().take(5).map(|l| format!("{l}\n")).collect();
        let r = compare(&log(DRIVER), &log(&missing), &Options::default());
        assert_eq!(r.problems.len(), 1, "{r}");
        assert!(r.problems[0].contains("driver 2 frames, observer 1: the observer has 1 fewer"));

        let extra = format!("{OBSERVER}(3.000000) vcan0 7FF#\n");
        let r = compare(&log(DRIVER), &log(&extra), &Options::default());
        assert!(r.problems[0].contains("id 7FF: driver 0 frames, observer 1: the driver neither"));

        let r = compare(&log(&extra), &log(OBSERVER), &Options::default());
        assert!(r.problems[0].contains("the observer never saw this id"));
    }

    /// Two injectors' frames with the same kernel stamp reached the two
    /// sockets in different orders: equal in stamp order, and a changed or
    /// missing frame is still found.
    #[test]
    fn received_frames_compare_in_stamp_order() {
        let driver = "\
(1.000010) vcan0 201#01
(1.000030) vcan0 181#AA
(1.000031) vcan0 182#CC
(1.000040) vcan0 181#BB
";
        let observer = "\
(1.000011) vcan0 201#01
(1.000031) vcan0 182#CC
(1.000030) vcan0 181#AA
(1.000040) vcan0 181#BB
";
        let mut opts = tx(&["201"]);
        assert!(!compare(&log(driver), &log(observer), &opts).ok());
        opts.rx_by_stamp = true;
        let r = compare(&log(driver), &log(observer), &opts);
        assert!(r.ok(), "{r}");
        let changed = observer.replace("181#AA", "181#AB");
        assert!(!compare(&log(driver), &log(&changed), &opts).ok());
        let missing = observer.replace("(1.000031) vcan0 182#CC\n", "");
        assert!(!compare(&log(driver), &log(&missing), &opts).ok());
    }

    #[test]
    fn reordered_frames_of_one_direction_are_found() {
        // Same frames per id, but 201 and 060 swapped on the bus: per-id
        // comparison cannot see it, the direction order does.
        let swapped = OBSERVER.replace(
            "(2.000011) vcan0 201#0304\n(2.000013) vcan0 060#02",
            "(2.000011) vcan0 060#02\n(2.000013) vcan0 201#0304",
        );
        let opts = tx(&["201", "060"]);
        assert!(compare(&log(DRIVER), &log(&swapped), &Options::default()).ok());
        let r = compare(&log(DRIVER), &log(&swapped), &opts);
        assert_eq!(r.problems.len(), 1, "{r}");
        assert!(r.problems[0].contains("driver sent: #3 is 201#0304 (driver log line 4)"));
        // Two frames of one id swapped: the per-id comparison finds it.
        let swapped_same_id = OBSERVER
            .replace("181#AA", "181#XX")
            .replace("181#BB", "181#AA")
            .replace("181#XX", "181#BB");
        let r = compare(&log(DRIVER), &log(&swapped_same_id), &Options::default());
        assert!(r.problems[0].contains("id 181, frame #1"), "{r}");
        assert!(r.problems[1].contains("2 frames differ"), "{r}");
    }

    #[test]
    fn time_offsets_and_minimum_are_bounded() {
        let late = OBSERVER.replace("(2.000030) vcan0 181#BB", "(2.500030) vcan0 181#BB");
        let opts = Options {
            max_abs_dt_us: Some(1_000),
            min_frames: 6,
            ..tx(&["201", "060"])
        };
        assert!(compare(&log(DRIVER), &log(OBSERVER), &opts).ok());
        let r = compare(&log(DRIVER), &log(&late), &opts);
        assert_eq!(r.problems.len(), 1, "{r}");
        assert!(r.problems[0].contains("received: |driver − observer| up to 500000 µs"));
        let r = compare(&[], &[], &opts);
        assert!(r.problems[0].contains("0 frames, fewer than the 6 required"));
    }

    #[test]
    fn receive_window_trims_only_the_ends() {
        // The peer sent 181#00 before the driver opened its socket and
        // 181#CC after its last read; candump saw both.
        let observer = format!(
            "(0.900000) vcan0 181#00\n{OBSERVER}(2.500000) vcan0 181#CC\n(2.600000) vcan0 182#01\n"
        );
        let opts = Options {
            rx_window: true,
            ..tx(&["201", "060"])
        };
        assert!(!compare(&log(DRIVER), &log(&observer), &tx(&["201", "060"])).ok());
        let r = compare(&log(DRIVER), &log(&observer), &opts);
        assert!(r.ok(), "{r}");
        assert_eq!(r.outside_window, (1, 2));
        assert_eq!(r.observer_frames, 6);
        assert!(r.to_string().contains("1 before, 2 after"));
        // A frame missing inside the window is still found.
        let gap = observer.replace("(1.000020) vcan0 181#AA\n", "");
        let r = compare(&log(DRIVER), &log(&gap), &opts);
        assert!(!r.ok());
        assert!(
            r.problems[0].contains("id 181, frame #1: driver 181#AA"),
            "{r}"
        );
        // The window starts at the frame with the driver's first stamp, not
        // at an earlier frame with equal data.
        let repeated = format!("(0.900000) vcan0 181#AA\n{OBSERVER}");
        let driver = DRIVER.replace("(1.000030) vcan0 181#AA", "(1.000020) vcan0 181#AA");
        let r = compare(&log(&driver), &log(&repeated), &opts);
        assert!(r.ok(), "{r}");
        assert_eq!(r.outside_window, (1, 0));
        // A sent frame is never trimmed.
        let extra_tx = format!("{OBSERVER}(2.500000) vcan0 201#FF\n");
        assert!(!compare(&log(DRIVER), &log(&extra_tx), &opts).ok());
        // Needs the direction.
        let r = compare(
            &log(DRIVER),
            &log(OBSERVER),
            &Options {
                rx_window: true,
                ..Options::default()
            },
        );
        assert!(r.problems[0].contains("need the transmit ids"));
    }

    #[test]
    fn problem_list_is_capped() {
        let d: String = (0..40)
            .map(|i| format!("(1.000000) vcan0 {i:03X}#00\n"))
            .collect();
        let r = compare(&log(&d), &[], &Options::default());
        assert_eq!((r.problems.len(), r.unlisted), (MAX_LISTED, 20));
        assert!(r.to_string().contains("... and 20 more"));
    }
}
