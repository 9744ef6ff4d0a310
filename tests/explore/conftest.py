"""Fixtures of the explorer's tests: a real ``flexdyn explore`` server, a websocket
client with time limits, and Debian's Chromium driven by Playwright.

Browsers cannot be downloaded here, so Playwright drives the system Chromium
(``apt-get install -y chromium``; ``.ci/run`` installs it when missing). Set
``FLEXDYN_CHROMIUM`` to use another executable, ``FLEXDYN_SCREENSHOTS=DIR`` to keep the
tests' screenshots (the README's picture is made that way).
"""

from __future__ import annotations

import json
import os
import queue
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CHROMIUM = os.environ.get("FLEXDYN_CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync"]
START_TIMEOUT = 60.0


class Server:
    """``flexdyn explore MODEL --no-browser --port 0`` in a child process (cwd: the repo)."""

    def __init__(self, model, *args, env=None):
        self.model = str(model)
        cmd = [sys.executable, "-m", "flexdyn", "explore", self.model, "--no-browser",
               "--port", "0", *args]
        self.proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True,
                                     env={**os.environ, **(env or {})})
        self._lines = queue.Queue()
        threading.Thread(target=self._read, args=(self.proc.stdout,), daemon=True).start()
        self.stderr_lines = []
        threading.Thread(target=self._collect, args=(self.proc.stderr,), daemon=True).start()
        try:
            line = self._lines.get(timeout=START_TIMEOUT)
        except queue.Empty:
            self.proc.kill()
            raise RuntimeError("the explorer did not start: " + "".join(self.stderr_lines))
        m = re.search(r"at (http://(\S+?):(\d+)/)", line or "")
        if not m:
            self.proc.kill()
            raise RuntimeError(f"unexpected first line {line!r}: " + "".join(self.stderr_lines))
        self.first_line = line
        self.url, self.host, self.port = m.group(1), m.group(2), int(m.group(3))
        self.ws_url = self.url.replace("http://", "ws://") + "ws"

    def _read(self, stream):
        for line in stream:
            self._lines.put(line)
        self._lines.put(None)

    def _collect(self, stream):
        for line in stream:
            self.stderr_lines.append(line)

    def stop(self, timeout=20.0):
        """Ctrl-C; returns ``(returncode, rest of stdout, stderr)``."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
                raise AssertionError("the explorer did not stop on Ctrl-C within "
                                     f"{timeout} s")
        out = []
        while True:
            try:
                line = self._lines.get(timeout=2.0)
            except queue.Empty:
                break
            if line is None:
                break
            out.append(line)
        time.sleep(0.05)
        return self.proc.returncode, "".join(out), "".join(self.stderr_lines)


@pytest.fixture
def start_server():
    """``start_server(model, *args)`` -> a running :class:`Server` (stopped afterwards)."""
    servers = []

    def start(model, *args, env=None):
        s = Server(model, *args, env=env)
        servers.append(s)
        return s
    yield start
    for s in servers:
        if s.proc.poll() is None:
            s.stop()


class Client:
    """A websocket client that waits with a time limit.

    Every message is kept in ``messages``; ``wait`` returns the first message not yet
    returned (received earlier or arriving within ``timeout``) that ``pred`` accepts.
    ``mark()`` forgets the unreturned ones (call it before an action whose answers the
    test wants).
    """

    def __init__(self, url, **kw):
        from websockets.sync.client import connect

        self._cm = connect(url, open_timeout=20, max_size=2**25, **kw)
        self.ws = self._cm.__enter__()
        self.messages = []
        self.backlog = []

    def send(self, **msg):
        self.ws.send(json.dumps(msg))

    def send_raw(self, text):
        self.ws.send(text)

    def mark(self):
        self.backlog = []

    def wait(self, pred, timeout=60.0):
        for i, msg in enumerate(self.backlog):
            if pred(msg):
                del self.backlog[i]
                return msg
        end = time.monotonic() + timeout
        while True:
            left = end - time.monotonic()
            if left <= 0:
                raise AssertionError(f"no expected message within {timeout} s; got "
                                     f"{[m.get('type') for m in self.messages[-20:]]}")
            try:
                msg = json.loads(self.ws.recv(timeout=left))
            except TimeoutError:
                continue
            self.messages.append(msg)
            if pred(msg):
                return msg
            self.backlog.append(msg)

    def result(self, panel, timeout=60.0):
        """The next result of ``panel`` (a panel error fails with its message)."""
        m = self.wait(lambda m: m.get("type") in ("result", "panel-error")
                      and m.get("panel") == panel, timeout)
        if m["type"] == "panel-error":
            raise AssertionError(f"{panel}: {m['message']}")
        return m["data"]

    def close(self):
        self._cm.__exit__(None, None, None)


@pytest.fixture
def connect():
    clients = []

    def make(url, **kw):
        c = Client(url, **kw)
        clients.append(c)
        return c
    yield make
    for c in clients:
        c.close()


def cli_json(*args, cwd=ROOT):
    """``flexdyn ARGS`` (the command line's ``main``, in this process, from ``cwd``):
    (exit status, parsed JSON stdout or None, stderr)."""
    import contextlib
    import io

    from flexdyn.cli import main

    out, err = io.StringIO(), io.StringIO()
    old = os.getcwd()
    os.chdir(cwd)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                status = main([str(a) for a in args])
            except SystemExit as exc:       # argparse usage errors
                status = exc.code
    finally:
        os.chdir(old)
    text = out.getvalue()
    return status, (json.loads(text) if text.strip().startswith("{") else None), err.getvalue()


# ---------------------------------------------------------------- Playwright
@pytest.fixture(scope="session")
def browser_type_launch_args(browser_type_launch_args):
    if not Path(CHROMIUM).exists():
        pytest.fail(f"Chromium is not installed at {CHROMIUM}: apt-get install -y chromium "
                    "(.ci/run does this), or set FLEXDYN_CHROMIUM", pytrace=False)
    return {**browser_type_launch_args, "executable_path": CHROMIUM, "args": CHROMIUM_ARGS,
            "headless": True}


@pytest.fixture(scope="session")
def browser_context_args(browser_context_args):
    return {**browser_context_args, "viewport": {"width": 1500, "height": 1300},
            "accept_downloads": True}


@pytest.fixture
def shot(tmp_path):
    """``shot(page, name)``: a full-page screenshot (kept in $FLEXDYN_SCREENSHOTS if set)."""
    keep = os.environ.get("FLEXDYN_SCREENSHOTS")

    def take(page, name):
        path = Path(keep) / f"{name}.png" if keep else tmp_path / f"{name}.png"
        path.parent.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(path), full_page=True)
        assert path.stat().st_size > 10_000   # a rendered page, not a blank one
        return path
    return take
