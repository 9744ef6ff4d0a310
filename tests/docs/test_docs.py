"""Every code block of README.md and docs/*.md runs as written.

* ``python`` blocks run in a fresh interpreter in a scratch folder.
* ``yaml`` blocks are parsed; a block whose first line is ``# NAME.yaml`` is a model file
  the commands of the same document use: it must load, and it is written into the scratch
  folder under that name.
* ``sh`` blocks: every command runs in the scratch folder (``examples/`` and ``bench/``
  linked in), first without its optional ``[...]`` parts, then once more with the first
  alternative of every optional group. ``flexdyn ...`` runs the installed command, and
  ``python``/``.venv/bin/python`` this interpreter. A command that cannot run here must be
  listed in ``NOT_RUN`` with the reason; slow ones in ``SLOW`` (``make test-slow``).
* A plain block whose lines start with ``$ `` is a transcript: each command's combined
  output must equal the lines that follow it.

Bug caught: documentation that does not run (an import the package does not export, a
command whose options changed, an example path that moved, a message that changed).
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
FENCE = re.compile(r"^```(\w*)[ \t]*\n(.*?)^```[ \t]*$", re.S | re.M)
OPTIONAL = re.compile(r"\[\s*(-[^\]]*)\]")

# commands (as written, optional parts included) that the suite does not run, and why
NOT_RUN = {
    "make demo": "the suite runs under `make test`; the demo's command is run by "
                 "test_make_demo_command_runs below",
    "make test": "the suite itself",
    "make test-slow": "the slow suite itself",
}
# commands that take longer than a few seconds: run by `make test-slow`
SLOW = {
    "flexdyn sweep examples/book_arm_controlled.yaml --param "
    "'elements[1].section.outer_radius=0.03:0.08:11' --eigenvalues -400:10:-1.3:3000 "
    "--out out/locus [--workers 2 | --scheduler tcp://host:8786]",
    "flexdyn run examples/book_arm_controlled.yaml --out out/book9",
    "flexdyn run examples/book_arm_five.yaml --out out/book5",
    "flexdyn run examples/two_link_arm_90.yaml --out out/arm90",
    "flexdyn run examples/two_link_arm_45.yaml --out out/arm45",
    "flexdyn run examples/spatial_arm.yaml --out out/spatial",
    "flexdyn case inverted-pendulum --out out/pendulum",
    "flexdyn feedforward examples/macchelli_link.yaml --out out/ff",
    "flexdyn feedforward examples/macchelli_link.yaml --out out/ff --json",
    "flexdyn slew examples/slew/wojdakowski_p4.yaml --json",
    "flexdyn slew-study thesis --out out/thesis",
    ".venv/bin/python bench/run_all.py feedforward",
    ".venv/bin/python bench/bench_slew.py [--quick] [--no-peer]",
    ".venv/bin/python examples/lumped/crane_design.py",
    # two minutes (the slew's 600-interval refinement and the exact-arm check); also run
    # with its report checked by tests/cases/test_arm_study.py (slow)
    "flexdyn arm-study examples/book_arm_slew.yaml --out out/book_study",
    # about a minute on an idle machine, two when it is shared (the README and
    # docs/optimize.md show the same command); its result is checked in the default suite
    # by tests/optimize/test_book_study.py
    "flexdyn optimize examples/book_arm_optimize.yaml --out out/book_opt",
}
# commands whose variants are chosen here: the full slew benchmark (with its peer) is
# `make bench`'s job; the suite runs its quick form
VARIANTS = {
    ".venv/bin/python bench/bench_slew.py [--quick] [--no-peer]":
        [".venv/bin/python bench/bench_slew.py --quick --no-peer"],
}
# placeholders a document uses in a generic command (not runnable as written)
PLACEHOLDER = re.compile(r"\b(PROBLEM|MODEL|CONFIG|NAME|STUDY)\.yaml\b")


def _blocks():
    for doc in DOCS:
        text = doc.read_text(encoding="utf-8")
        for m in FENCE.finditer(text):
            line = text.count("\n", 0, m.start()) + 1
            yield doc, line, m.group(1), m.group(2)


def _commands(body):
    """Shell commands of a block: continuation lines joined, comments removed."""
    joined = re.sub(r"\\\n\s*", " ", body)
    out = []
    for raw in joined.splitlines():
        cmd = raw.split(" #")[0].strip() if not raw.lstrip().startswith("#") else ""
        if cmd:
            out.append(" ".join(cmd.split()))
    return out


def _variants(cmd):
    """The command without its optional parts, then with the first alternative of each."""
    base = " ".join(OPTIONAL.sub("", cmd).split())
    groups = OPTIONAL.findall(cmd)
    if not groups:
        return [base]
    first = " ".join(OPTIONAL.sub(lambda m: m.group(1).split("|")[0], cmd).split())
    return [base, first]


def _files(doc):
    """Named model files (``# NAME.yaml`` yaml blocks) of one document."""
    out = {}
    for d, _, lang, body in _blocks():
        if d == doc and lang == "yaml":
            m = re.match(r"#\s*(\S+\.ya?ml)\s*\n", body)
            if m:
                out[m.group(1)] = body
    return out


def _scratch(tmp_path, doc):
    for name in ("examples", "bench"):
        (tmp_path / name).symlink_to(ROOT / name)
    for name, body in _files(doc).items():
        (tmp_path / name).write_text(body, encoding="utf-8")
    return tmp_path


def _argv(cmd):
    words = shlex.split(cmd)
    if words[0] == "flexdyn":
        return [sys.executable, "-m", "flexdyn", *words[1:]]
    if words[0] in ("python", ".venv/bin/python"):
        return [sys.executable, *words[1:]]
    raise AssertionError(f"unknown program in a documented command: {cmd!r}")


def _run(argv, cwd, timeout=900):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run(argv, cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=timeout)


def _cases():
    cases = []
    for doc, line, lang, body in _blocks():
        where = f"{doc.name}:{line}"
        if lang in ("sh", "bash", "console"):
            for cmd in _commands(body):
                if cmd in NOT_RUN or PLACEHOLDER.search(cmd):
                    continue
                marks = [pytest.mark.slow] if cmd in SLOW else []
                cases.append(pytest.param(doc, cmd, id=f"{where} {cmd[:60]}", marks=marks))
    return cases


@pytest.mark.parametrize("doc,cmd", _cases())
def test_shell_command_runs(doc, cmd, tmp_path):
    cwd = _scratch(tmp_path, doc)
    for variant in VARIANTS.get(cmd) or _variants(cmd):
        r = _run(_argv(variant), cwd)
        assert r.returncode == 0, f"{variant}\n{r.stderr[-3000:]}"


@pytest.mark.parametrize("doc,line,body", [
    pytest.param(doc, line, body, id=f"{doc.name}:{line}")
    for doc, line, lang, body in _blocks() if lang == "python"])
def test_python_block_runs(doc, line, body, tmp_path):
    cwd = _scratch(tmp_path, doc)
    r = _run([sys.executable, "-c", body], cwd, timeout=300)
    assert r.returncode == 0, f"{doc.name}:{line}\n{r.stderr[-3000:]}"


@pytest.mark.parametrize("doc,line,body", [
    pytest.param(doc, line, body, id=f"{doc.name}:{line}")
    for doc, line, lang, body in _blocks() if lang == "yaml"])
def test_yaml_block_loads(doc, line, body):
    from flexdyn.io.yamlio import loads_yaml
    from flexdyn.model import chain_from_dict

    data = loads_yaml(body, source=f"{doc.name}:{line}")
    if isinstance(data, dict) and "elements" in data:
        if data.get("name") == "bad":     # the README's example of a bad file
            with pytest.raises(ValueError):
                chain_from_dict(data, source="bad_arm.yaml")
        else:
            chain_from_dict(data, source=f"{doc.name}:{line}")


@pytest.mark.parametrize("doc,line,body", [
    pytest.param(doc, line, body, id=f"{doc.name}:{line}")
    for doc, line, lang, body in _blocks() if lang == "" and body.startswith("$ ")])
def test_transcript(doc, line, body, tmp_path):
    cwd = _scratch(tmp_path, doc)
    chunks = re.split(r"^\$ ", body, flags=re.M)[1:]
    for chunk in chunks:
        cmd, _, expected = chunk.partition("\n")
        r = _run(_argv(cmd), cwd, timeout=300)
        assert (r.stdout + r.stderr).strip() == expected.strip(), cmd


@pytest.mark.slow
def test_make_demo_command_runs(tmp_path):
    """The command of the Makefile's ``demo`` target, as written there."""
    text = (ROOT / "Makefile").read_text()
    recipe = re.search(r"^demo:.*\n\t(.+)$", text, re.M).group(1)
    cmd = recipe.replace("$(BIN)/flexdyn", "flexdyn")
    assert cmd.startswith("flexdyn run "), cmd
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    r = _run(_argv(cmd), tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "out" / "demo" / "report.md").is_file()


def test_every_command_is_run_or_excused():
    """No stale entry: each NOT_RUN / SLOW command is still in the documents."""
    documented = {c for _, _, lang, body in _blocks() if lang in ("sh", "bash", "console")
                  for c in _commands(body)}
    assert set(NOT_RUN) <= documented, set(NOT_RUN) - documented
    assert SLOW <= documented, SLOW - documented
    assert set(VARIANTS) <= documented, set(VARIANTS) - documented
    for cmd in documented - set(NOT_RUN):
        if not PLACEHOLDER.search(cmd):
            _argv(cmd)     # every documented program is one the suite knows how to run
