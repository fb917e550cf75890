"""A benchmark's executable, built as `cargo bench` builds it (shared by
tools/step-sizes.py, tools/step-fetch.py and tools/sim-instructions.py)."""
import json, subprocess, sys


def bench_exe(package, bench):
    """Builds `cargo bench -p PACKAGE --bench BENCH --no-run` and returns the
    path of its executable."""
    build = subprocess.run(
        ["cargo", "bench", "-p", package, "--bench", bench, "--no-run",
         "--message-format=json"],
        check=True, capture_output=True, text=True).stdout
    exe = None
    for line in build.splitlines():
        msg = json.loads(line)
        if msg.get("reason") == "compiler-artifact" and msg.get("executable") \
                and msg["target"]["name"] == bench:
            exe = msg["executable"]
    if exe is None:
        sys.exit(f"no {bench} benchmark executable in cargo's output")
    return exe


def controller_bench_exe():
    """Builds `cargo bench -p hydrac-codegen --bench controller --no-run` and
    returns the path of its executable."""
    return bench_exe("hydrac-codegen", "controller")
