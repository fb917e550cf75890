//! `candump-check`'s exit status and output on real files: 0 when the logs
//! agree, 1 when they do not, 2 for a malformed log or bad usage.

use std::path::PathBuf;
use std::process::Command;

const DRIVER: &str = "(1700000000.000010) vcan0 201#0102\n\
                      (1700000000.000020) vcan0 181#AA\n";
const OBSERVER: &str = "(1700000000.000012) vcan0 201#0102\n\
                        (1700000000.000020) vcan0 181#AA\n";

fn write(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("candump-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_candump-check"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn exit_status_follows_the_verdict() {
    let d = write("driver.log", DRIVER);
    let o = write("observer.log", OBSERVER);
    let bad = write("bad.log", &OBSERVER.replace("181#AA", "181#AB"));
    let broken = write("broken.log", "DROPCOUNT: dropped 3 CAN frames\n");
    let (d, o, bad, broken) = (
        d.to_str().unwrap(),
        o.to_str().unwrap(),
        bad.to_str().unwrap(),
        broken.to_str().unwrap(),
    );

    let (code, out, _) = run(&[
        d,
        o,
        "--tx-ids",
        "0x201",
        "--max-dt-us",
        "2",
        "--min-frames",
        "2",
    ]);
    assert_eq!(code, 0, "{out}");
    assert!(
        out.contains("sent:     1 frames, min -2 µs, p50 -2 µs, max -2 µs"),
        "{out}"
    );
    assert!(out.contains("candump-check: OK"));

    let (code, out, _) = run(&[d, o, "--max-dt-us", "1"]);
    assert_eq!(code, 1, "{out}");

    let (code, out, _) = run(&[d, bad, "--tx-ids", "0x201"]);
    assert_eq!(code, 1, "{out}");
    assert!(
        out.contains("MISMATCH: id 181, frame #1: driver 181#AA, observer 181#AB"),
        "{out}"
    );

    let (code, _, err) = run(&[d, broken]);
    assert_eq!(code, 2);
    assert!(
        err.contains("broken.log: line 1: expected `(SECONDS.MICROS) IFACE FRAME`"),
        "{err}"
    );

    let (code, _, err) = run(&[d]);
    assert_eq!(code, 2);
    assert!(err.contains("expected two log files"), "{err}");
    let (code, _, err) = run(&[d, o, "--tx-ids"]);
    assert_eq!(code, 2);
    assert!(err.contains("--tx-ids needs a value"), "{err}");
    let (code, _, err) = run(&[d, o, "--tx-ids", "0xZZ"]);
    assert_eq!(code, 2);
    assert!(err.contains("not hexadecimal"), "{err}");
}
