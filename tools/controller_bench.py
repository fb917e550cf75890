"""The controller benchmark's executable, built as `cargo bench` builds it
(shared by tools/step-sizes.py and tools/step-fetch.py)."""
import json, subprocess, sys


def controller_bench_exe():
    """Builds `cargo bench -p hydrac-codegen --bench controller --no-run` and
    returns the path of its executable."""
    build = subprocess.run(
        ["cargo", "bench", "-p", "hydrac-codegen", "--bench", "controller", "--no-run",
         "--message-format=json"],
        check=True, capture_output=True, text=True).stdout
    exe = None
    for line in build.splitlines():
        msg = json.loads(line)
        if msg.get("reason") == "compiler-artifact" and msg.get("executable") \
                and msg["target"]["name"] == "controller":
            exe = msg["executable"]
    if exe is None:
        sys.exit("no controller benchmark executable in cargo's output")
    return exe
