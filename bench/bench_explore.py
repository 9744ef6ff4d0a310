"""``flexdyn explore``: server time from an edit to each updated panel, against the command
line (what a user runs without the explorer), measured side by side in one run.

For each model, the explorer (``flexdyn explore MODEL --no-browser --port 0``) receives
``EDITS`` edits of one field over its websocket; for each edit the server reports the
time from the edit's arrival to each result (``server_seconds``: validation, the child
process, the analysis, JSON). The peer is the command line for the same edited model
file, one process per analysis, as a user would run it (``flexdyn frequencies`` or
``flexdyn eigenvalues``, ``flexdyn modes``, ``flexdyn frf``). The issue's target: the
frequencies, modes and Bode of ``examples/book_arm_controlled.yaml`` in under 300 ms.

Run: ``python bench/run_all.py explore``.
"""

from __future__ import annotations

import json
import re
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
EDITS = 5
TARGET = 0.300
CASES = [
    # model, field edited, values, CLI lines for the same analyses ({m} = model file)
    ("examples/book_arm_controlled.yaml", "elements[2].mass", [7.0, 7.5, 8.5, 9.0, 8.0],
     {"spectrum": ["eigenvalues", "{m}", "--region=-400:10:-1.3:3000", "--json"],
      "frf": ["frf", "{m}", "--input", "right:V", "--output", "right:w",
              "--omega", "1:6000:400", "--log", "--json"]}),
    ("examples/book_arm.yaml", "elements[2].mass", [7.0, 7.5, 8.5, 9.0, 8.0],
     {"frequencies": ["frequencies", "{m}", "--count", "8", "--json"],
      "modes": ["modes", "{m}", "--mode", "4", "--points", "41", "--json"],
      "frf": ["frf", "{m}", "--input", "right:V", "--output", "right:w",
              "--omega", "1:20000:400", "--log", "--json"]}),
]
PANELS = ("frf", "frequencies", "spectrum", "modes", "response")


def _start(model):
    proc = subprocess.Popen([sys.executable, "-m", "flexdyn", "explore", model, "--no-browser",
                             "--port", "0"], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, text=True)
    line = proc.stdout.readline()
    url = re.search(r"(http://\S+/)", line).group(1)
    return proc, url.replace("http://", "ws://") + "ws"


def _until_done(ws, timeout=120.0):
    """Results of one update: {panel: server_seconds}; errors as strings."""
    out, end = {}, time.monotonic() + timeout
    while time.monotonic() < end:
        m = json.loads(ws.recv(timeout=end - time.monotonic()))
        if m["type"] == "result":
            out[m["panel"]] = m["server_seconds"]
            out[m["panel"] + ":analysis"] = m["data"]["seconds"]
        elif m["type"] == "panel-error":
            out[m["panel"]] = m["message"]
        elif m["type"] == "done" and m["channel"] == "update" and out:
            return out
    raise TimeoutError("no complete update")


def _explorer_times(model, path, values):
    from websockets.sync.client import connect

    proc, ws_url = _start(model)
    try:
        with connect(ws_url, max_size=2**25) as ws:
            _until_done(ws)                       # the first computation (warm-up)
            rows = []
            for v in values:
                ws.send(json.dumps({"op": "edit", "path": path, "value": repr(v)}))
                rows.append(_until_done(ws))
    finally:
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=30)
    return rows


def _cli_times(model, path, values, commands):
    from flexdyn.analysis.sweep import set_path
    from flexdyn.io.yamlio import load_yaml

    data = load_yaml(ROOT / model)
    times = {k: [] for k in commands}
    with tempfile.TemporaryDirectory() as tmp:
        for i, v in enumerate(values[:3]):
            f = Path(tmp) / f"edit{i}.yaml"
            f.write_text(yaml.safe_dump(set_path(data, path, v), sort_keys=False))
            for panel, cmd in commands.items():
                args = [a.format(m=f) for a in cmd]
                t = time.perf_counter()
                subprocess.run([sys.executable, "-m", "flexdyn", *args], cwd=ROOT,
                               capture_output=True, check=True)
                times[panel].append(time.perf_counter() - t)
    return {k: statistics.median(v) for k, v in times.items()}


def main():
    print(f"server time from an edit to each panel (median of {EDITS} edits; the CLI: "
          "median of 3 processes on the same edited file)")
    print("explorer: server time from the edit's arrival to the panel (panels are computed "
          "in this order, one after the other); analysis: the analysis call alone")
    print(f"{'model':36} {'panel':12} {'explorer [s]':>12} {'analysis [s]':>12} "
          f"{'CLI [s]':>9} {'CLI/explorer':>12} {'< 0.3 s':>8}")
    for model, path, values, commands in CASES:
        rows = _explorer_times(model, path, values)
        cli = _cli_times(model, path, values, commands)
        for panel in PANELS:
            got = [r[panel] for r in rows if panel in r]
            if not got:
                continue
            if isinstance(got[0], str):
                print(f"{model:36} {panel:12} {'n/a':>12}   ({got[0][:60]}...)")
                continue
            med = statistics.median(got)
            ana = statistics.median(r[panel + ":analysis"] for r in rows if panel in r)
            c = cli.get(panel)
            print(f"{model:36} {panel:12} {med:12.3f} {ana:12.3f} "
                  + (f"{c:9.3f} {c / med:12.1f}" if c else f"{'-':>9} {'-':>12}")
                  + f" {'yes' if med < TARGET else 'no':>8}")
        # the measure: frequencies (or the damped spectrum), modes and Bode all shown
        last = [max(r[p] for p in ("frequencies", "spectrum", "modes", "frf")
                    if p in r and not isinstance(r[p], str)) for r in rows]
        med = statistics.median(last)
        print(f"{model:36} {'all three':12} {med:12.3f} {'':12} {'':9} {'':12} "
              f"{'yes' if med < TARGET else 'no':>8}")


if __name__ == "__main__":
    main()
