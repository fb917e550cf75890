//! Checks a driver's own `candump -L` log against an independent observer's
//! (can-utils `candump -L`) of the same bus; see `vcan_smoke::check`.
//!
//! ```text
//! candump-check DRIVER_LOG OBSERVER_LOG [--tx-ids 0x201,0x060,...]
//!               [--max-dt-us US] [--min-frames N] [--rx-window] [--rx-by-stamp]
//! ```
//!
//! `--rx-window`: compare the received frames only over the span the driver
//! was reading (see `vcan_smoke::check::Options::rx_window`). `--rx-by-stamp`:
//! compare them in kernel time stamp order, for several concurrent senders
//! (`Options::rx_by_stamp`).
//!
//! Prints per-id counts, time stamp offsets and every mismatch. Exit status:
//! 0 the logs agree, 1 they do not, 2 usage error or unreadable log.

use std::collections::BTreeSet;
use std::process::ExitCode;

use vcan_smoke::check::{Options, compare};
use vcan_smoke::log::{FrameKey, parse_log};

const USAGE: &str = "usage: candump-check DRIVER_LOG OBSERVER_LOG [--tx-ids ID,ID,...] \
                     [--max-dt-us US] [--min-frames N] [--rx-window] [--rx-by-stamp]";

fn run(args: &[String]) -> Result<bool, String> {
    let mut files = Vec::new();
    let mut options = Options::default();
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        let mut value = || {
            it.next()
                .ok_or_else(|| format!("{arg} needs a value\n{USAGE}"))
        };
        match arg.as_str() {
            "--tx-ids" => {
                let ids = value()?
                    .split(',')
                    .filter(|s| !s.trim().is_empty())
                    .map(|s| FrameKey::parse(s.trim()))
                    .collect::<Result<BTreeSet<_>, _>>()?;
                options.tx_ids = Some(ids);
            }
            "--max-dt-us" => {
                let v = value()?;
                options.max_abs_dt_us = Some(
                    v.parse()
                        .map_err(|_| format!("--max-dt-us {v}: not an integer"))?,
                );
            }
            "--min-frames" => {
                let v = value()?;
                options.min_frames = v
                    .parse()
                    .map_err(|_| format!("--min-frames {v}: not an integer"))?;
            }
            "--rx-window" => options.rx_window = true,
            "--rx-by-stamp" => options.rx_by_stamp = true,
            flag if flag.starts_with("--") => {
                return Err(format!("unknown option {flag}\n{USAGE}"));
            }
            file => files.push(file.to_string()),
        }
    }
    let [driver_path, observer_path] = files.as_slice() else {
        return Err(format!("expected two log files\n{USAGE}"));
    };
    let read = |path: &String| -> Result<_, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
        parse_log(&text).map_err(|e| format!("{path}: {e}"))
    };
    let (driver, observer) = (read(driver_path)?, read(observer_path)?);
    let report = compare(&driver, &observer, &options);
    print!("{report}");
    if report.ok() {
        println!("candump-check: OK: {driver_path} and {observer_path} agree frame by frame");
    }
    Ok(report.ok())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(msg) => {
            eprintln!("candump-check: {msg}");
            ExitCode::from(2)
        }
    }
}
