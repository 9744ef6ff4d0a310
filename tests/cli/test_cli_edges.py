"""Sharp edges of the command line (issue 15, ``probe_commands.sh d5``-``d8``): output
folders, signals, resource limits and user errors. Every case ends in one line on stderr
with the stated exit status; the messages are asserted verbatim."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from flexdyn.io.output import MARKER

ROOT = Path(__file__).resolve().parents[2]
CANT = ("name: cant\nboundary: {left: clamped, right: free}\n"
        "elements:\n  - {type: beam, length: 1.0, EI: 1.0, mass_per_length: 1.0}\n")
# the same arm with a second analysis set: a run writes other files than the default run
CANT_OTHER = CANT + "analyses:\n  frequencies: {count: 4}\n"
BOMB = "\n".join(
    ["name: bomb", "boundary: {left: clamped, right: free}", "elements:",
     "  - {type: beam, length: 1.0, EI: 1.0, mass_per_length: 1.0}",
     "  - &p0 {type: beam, length: 0.1, EI: 1.0, mass_per_length: 1.0}"]
    + [f"  - &p{k} {{type: parallel, branches: [" + ", ".join([f"[*p{k - 1}]"] * 9) + "]}"
       for k in range(1, 8)]) + "\n"
SLOW_SWEEP = ["sweep", str(ROOT / "examples" / "book_arm_controlled.yaml"), "--param",
              "elements[1].section.outer_radius=0.03:0.08:400", "--eigenvalues",
              "-400:10:-1.3:3000", "--workers", "2"]


def env():
    return dict(os.environ, MPLBACKEND="Agg", PYTHONUNBUFFERED="1")


def run(*args, cwd, timeout=120, stdout=subprocess.PIPE):
    return subprocess.run([sys.executable, "-m", "flexdyn", *map(str, args)], cwd=cwd,
                          env=env(), stdout=stdout, stderr=subprocess.PIPE, text=True,
                          timeout=timeout)


@pytest.fixture
def work(tmp_path):
    (tmp_path / "cant.yaml").write_text(CANT)
    (tmp_path / "cant_other.yaml").write_text(CANT_OTHER)
    (tmp_path / "bomb3.yaml").write_text(BOMB)
    (tmp_path / "notes").mkdir()
    (tmp_path / "notes" / "mine.txt").write_text("the user's file\n")
    (tmp_path / "afile").write_text("x\n")
    ff = (ROOT / "examples" / "macchelli_link.yaml").read_text()
    assert "  settle: 2.0 " in ff
    (tmp_path / "ff.yaml").write_text(ff.replace("  settle: 2.0 ", "  settle: 1.0e9 "))
    return tmp_path


def one_line(r):
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    return lines[0]


FRF = ["frf", "cant.yaml", "--input", "right:V", "--output", "right:w", "--omega", "1:100:10"]
LIMIT = "flexdyn's limit on"
# (arguments, the exact line on stderr); every case exits with status 2
BAD_INPUT = [
    # limits before allocation (d6)
    (["frequencies", "cant.yaml", "--count", "1000000000"],
     "flexdyn frequencies: error: argument --count: got 1000000000; "
     f"{LIMIT} the number of frequencies is 100000"),
    (["modes", "cant.yaml", "--mode", "1000000"],
     f"flexdyn modes: error: argument --mode: got 1000000; {LIMIT} the mode number is 1000"),
    (["modes", "cant.yaml", "--mode", "1", "--points", "1000000"],
     "flexdyn modes: error: argument --points: got 1000000; "
     f"{LIMIT} the points per member is 10000"),
    (FRF[:-1] + ["1:100:100000000"],
     f"flexdyn frf: error: --omega: got 100000000; {LIMIT} the points of a frequency grid is "
     "100000"),
    (["export-ss", "cant.yaml", "--modes", "1000", "--input", "right:V", "--output", "right:w",
      "ss.npz"],
     f"flexdyn export-ss: error: argument --modes: got 1000; {LIMIT} the modes of a modal "
     "model is 200"),
    (["frequencies", "bomb3.yaml", "--count", "3"],
     "flexdyn frequencies: error: bomb3.yaml: the document expands (aliases included) to more "
     "than 1000000 nodes; flexdyn's limit on the size of a YAML document is 1000000 nodes"),
    (["lumped", str(ROOT / "examples/lumped/quarter_car.yaml"), "--points", "1000000000",
      "--out", "lp"],
     "flexdyn lumped: error: argument --points: got 1000000000; "
     f"{LIMIT} the frequency points of the receptance figure is 100000"),
    (["feedforward", "ff.yaml", "--out", "ffo"],
     "flexdyn feedforward: error: ff.yaml: simulation: field 'settle': (reference.duration + "
     "settle) / design.sampling_time: got 200000000300; "
     f"{LIMIT} the samples of a simulation is 100000"),
    # tracebacks that became one line (d7)
    (FRF + ["--plot", "/nonexistent/p.png"],
     "flexdyn frf: error: /nonexistent/p.png: --plot: the folder '/nonexistent' does not exist"),
    (FRF + ["--plot", "p.xyz"],
     "flexdyn frf: error: p.xyz: --plot: unknown file type '.xyz'; expected .eps, .jpeg, .jpg, "
     ".pdf, .png, .ps, .svg, .svgz, .tif, .tiff, .webp"),
    (FRF + ["--plot", "notes"], "flexdyn frf: error: notes: --plot: is a folder; give a file name"),
    (["modes", "cant.yaml", "--mode", "1", "--plot", "/nonexistent/m.png"],
     "flexdyn modes: error: /nonexistent/m.png: --plot: the folder '/nonexistent' does not "
     "exist"),
    (["export-ss", "cant.yaml", "--modes", "3", "--input", "right:V", "--output", "right:w",
      "/nonexistent/ss.npz"],
     "flexdyn export-ss: error: /nonexistent/ss.npz: FILE: the folder '/nonexistent' does not "
     "exist"),
    (["export-ss", "cant.yaml", "--modes", "3", "--input", "right:V", "--output", "right:w",
      "ss.mat"],
     "flexdyn export-ss: error: ss.mat: FILE: unknown file type '.mat'; expected .json, .npz"),
    (SLOW_SWEEP[:-2] + ["--scheduler", "notaurl"],
     "flexdyn sweep: error: argument --scheduler: expected a scheduler address like "
     "tcp://HOST:PORT, got 'notaurl'"),
    (SLOW_SWEEP[:-1] + ["0"],
     "flexdyn sweep: error: argument --workers: expected a positive integer, got '0'"),
    (SLOW_SWEEP[:-1] + ["-2"],
     "flexdyn sweep: error: argument --workers: expected a positive integer, got '-2'"),
    (["impulse", "cant.yaml", "--input", "right:V", "--output", "right:w", "--t-max", "0"],
     "flexdyn impulse: error: argument --t-max: expected a positive number, got '0'"),
    # output folders (d5)
    (["run", "cant.yaml", "--out", "notes"],
     f"flexdyn run: error: notes: --out: the folder is not empty and was not written by "
     f"flexdyn (no {MARKER} file); choose a new or empty folder (nothing was changed in it)"),
    (["run", "cant.yaml", "--out", "afile"],
     "flexdyn run: error: afile: --out: exists and is not a folder"),
    (["run", "cant.yaml", "--out", "/proc/flexdyn-out"],
     "flexdyn run: error: /proc/flexdyn-out: --out: cannot write into '/proc': Permission "
     "denied" if os.geteuid() != 0 else
     "flexdyn run: error: /proc/flexdyn-out: --out: cannot write into '/proc': No such file or "
     "directory"),
    (["sweep", "cant.yaml", "--param", "elements[0].EI=1:2:2", "--eigenvalues", "-1:1:-1:1",
      "--out", "notes"],
     f"flexdyn sweep: error: notes: --out: the folder is not empty and was not written by "
     f"flexdyn (no {MARKER} file); choose a new or empty folder (nothing was changed in it)"),
    (["case", "inverted-pendulum", "--out", "notes"],
     f"flexdyn case: error: notes: --out: the folder is not empty and was not written by "
     f"flexdyn (no {MARKER} file); choose a new or empty folder (nothing was changed in it)"),
]


@pytest.mark.parametrize("args,line", BAD_INPUT, ids=[" ".join(a[:2] + a[-2:])[:60]
                                                      for a, _ in BAD_INPUT])
def test_bad_input_one_exact_line_exit_2(work, args, line):
    before = {p: p.read_bytes() for p in work.rglob("*") if p.is_file()}
    r = run(*args, cwd=work, timeout=60)
    assert r.returncode == 2, r.stderr
    assert one_line(r) == line
    after = {p: p.read_bytes() for p in work.rglob("*") if p.is_file()}
    assert after == before                         # nothing written, the user's files untouched
    assert not [p for p in work.iterdir() if ".staging-" in p.name]


def test_stdout_to_a_full_device_is_one_line(work):
    with open("/dev/full", "w") as full:
        r = run("frequencies", "cant.yaml", "--count", "3", cwd=work, stdout=full)
    assert r.returncode == 2
    assert one_line(r) == ("flexdyn frequencies: error: cannot write the output: No space left "
                           "on device")


def test_unwritable_existing_out_is_refused_before_the_work(work):
    """d5 case 4 (``chattr +i``): an existing folder flexdyn cannot write into."""
    ro = work / "ro"
    ro.mkdir()
    if os.geteuid() == 0:
        made = subprocess.run(["chattr", "+i", str(ro)], capture_output=True).returncode == 0
        if not made:
            pytest.skip("root without chattr: no way to make a folder unwritable here")
        reason = "Operation not permitted"
    else:
        ro.chmod(0o555)
        reason = "Permission denied"
    try:
        t = time.perf_counter()
        r = run("run", "cant.yaml", "--out", "ro", cwd=work, timeout=60)
        elapsed = time.perf_counter() - t
    finally:
        if os.geteuid() == 0:
            subprocess.run(["chattr", "-i", str(ro)])
        else:
            ro.chmod(0o755)
    assert r.returncode == 2
    assert one_line(r) == f"flexdyn run: error: ro: --out: cannot write into 'ro': {reason}"
    assert list(ro.iterdir()) == []
    print(f"refused after {elapsed:.2f} s")


def test_a_folder_flexdyn_made_is_replaced_as_a_whole(work):
    """d5 case 1: no file of an earlier run survives the next run into the same folder."""
    r = run("run", "cant.yaml", "--out", "o1", cwd=work)
    assert r.returncode == 0, r.stderr
    first = {p.name for p in (work / "o1").iterdir()}
    assert {MARKER, "report.md", "modes.png", "frf1_bode.png"} <= first
    (work / "o1" / "stale.png").write_text("from an earlier run")
    r = run("run", "cant_other.yaml", "--out", "o1", cwd=work)
    assert r.returncode == 0, r.stderr
    second = {p.name for p in (work / "o1").iterdir()}
    assert second == {MARKER, "geometry.png", "frequencies.json", "frequencies.csv", "report.md"}
    assert not [p for p in work.iterdir() if p.name.startswith(".o1.")]


def test_an_empty_existing_folder_is_used(work):
    (work / "empty").mkdir()
    r = run("run", "cant_other.yaml", "--out", "empty", cwd=work)
    assert r.returncode == 0, r.stderr
    assert (work / "empty" / MARKER).is_file() and (work / "empty" / "report.md").is_file()


def _wait_for(predicate, timeout=120.0):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if predicate():
            return True
        time.sleep(0.05)
    return False


def _children(pid):
    """Process ids of the children of ``pid`` (Linux /proc)."""
    out = []
    for task in Path(f"/proc/{pid}/task").glob("*"):
        try:
            out += [int(c) for c in (task / "children").read_text().split()]
        except OSError:
            pass
    return out


def _alive(pid):
    try:
        state = Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0]
    except OSError:
        return False
    return state != "Z"


def test_two_runs_into_one_folder_do_not_mix(work):
    """d5 case 2: while one command writes into a folder, a second one is refused; the
    folder then holds exactly the first command's files."""
    a = subprocess.Popen([sys.executable, "-m", "flexdyn", *SLOW_SWEEP, "--out", "o2"],
                         cwd=work, env=env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    try:
        assert _wait_for(lambda: any(".o2.staging-" in p.name for p in work.iterdir()))
        b = run("run", "cant.yaml", "--out", "o2", cwd=work)
        assert b.returncode == 2
        assert one_line(b) == ("flexdyn run: error: o2: --out: another flexdyn command is "
                               "writing into this folder; wait for it to end or choose another "
                               "folder")
    finally:
        workers = _children(a.pid)
        a.send_signal(signal.SIGTERM)
        try:
            a.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            for pid in [a.pid, *workers]:
                os.kill(pid, signal.SIGKILL)
            raise
    assert a.returncode == 143
    assert not (work / "o2").exists()          # the first command made it and was stopped


@pytest.mark.parametrize("sig,status,name", [(signal.SIGTERM, 143, "SIGTERM"),
                                             (signal.SIGINT, 130, "SIGINT")])
def test_a_signal_leaves_no_staging_folder_and_no_worker(work, sig, status, name):
    """d5 case 3: ``timeout`` and CI send SIGTERM; Ctrl-C sends SIGINT to the process group.
    The command ends with one line, the staging folder is removed and the worker pool is
    terminated (the pipes close: ``communicate`` returns)."""
    # a foreground job of a terminal has SIGINT at its default; the test runner's workers
    # (and background jobs of a non-interactive shell) ignore it, and an ignored SIGINT is
    # inherited -- Python then installs no KeyboardInterrupt handler
    p = subprocess.Popen([sys.executable, "-m", "flexdyn", *SLOW_SWEEP, "--out", "o3"],
                         cwd=work, env=env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, start_new_session=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert _wait_for(lambda: len(_children(p.pid)) >= 2 and any(
        ".o3.staging-" in q.name for q in work.iterdir()))
    workers = _children(p.pid)
    if sig == signal.SIGINT:
        os.killpg(p.pid, sig)              # as a terminal does: the whole process group
    else:
        p.send_signal(sig)
    t = time.perf_counter()
    try:
        out, err = p.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        for pid in [p.pid, *workers]:       # leave nothing running behind a failed test
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        raise
    elapsed = time.perf_counter() - t
    assert p.returncode == status
    assert err.strip().splitlines() == [f"flexdyn sweep: {'terminated' if status == 143 else 'interrupted'} "
                                        f"({name}); no output was written"]
    assert out == ""
    assert not [q for q in work.iterdir() if ".o3." in q.name] and not (work / "o3").exists()
    assert _wait_for(lambda: not any(_alive(w) for w in workers), timeout=10)
    print(f"{name}: ended {elapsed:.2f} s after the signal")


def test_progress_lines_on_stderr_keep_stdout_clean(work):
    r = run("impulse", "cant.yaml", "--input", "right:V", "--output", "right:w", "--t-max",
            "1", "--step", "--json", "--progress", cwd=work)
    assert r.returncode == 0, r.stderr
    json.loads(r.stdout)
    lines = r.stderr.strip().splitlines()
    assert [ln.split(":")[0] for ln in lines] == ["flexdyn impulse"] * 2
    assert "model cant loaded (1 elements)" in lines[0]
    assert lines[1].startswith("flexdyn impulse: inverse FFT of ")


def test_sweep_progress_one_line_per_value(tmp_path):
    model = tmp_path / "kv.yaml"
    model.write_text(CANT.replace("mass_per_length: 1.0}", "mass_per_length: 1.0, "
                                  "kelvin_voigt: 0.01}"))
    r = run("sweep", model, "--param", "elements[0].EI=1:2:3", "--eigenvalues",
            "-5:1:-1:30", "--workers", "1", "--progress", "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stderr.strip().splitlines() == [f"sweep elements[0].EI: {k}/3 done"
                                             for k in (1, 2, 3)]
    assert len(json.loads(r.stdout)["steps"]) == 3
