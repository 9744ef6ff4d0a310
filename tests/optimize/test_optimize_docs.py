"""Every Python code block of docs/optimize.md runs (and its assertions hold)."""

import re
from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parents[2] / "docs" / "optimize.md"
BLOCKS = re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.S)


@pytest.mark.parametrize("code", BLOCKS)
def test_docs_python_blocks_run(code):
    exec(compile(code, str(DOC), "exec"), {})


def test_there_are_blocks():
    assert BLOCKS
