"""Run the benchmarks ``bench/bench_*.py`` (each prints its own table). Not part of make test.

Usage: ``.venv/bin/python bench/run_all.py [NAME ...] [--OPTION ...]``: NAME selects the
benchmarks whose file name contains it (all by default); options (``--quick``,
``--no-peer``) are passed on to each benchmark that reads them.
"""

import importlib.util
import sys
from pathlib import Path

here = Path(__file__).resolve().parent
sys.path.insert(0, str(here.parent))
args = sys.argv[1:]
only = [a for a in args if not a.startswith("-")]
options = [a for a in args if a.startswith("-")]
for path in sorted(here.glob("bench_*.py")):
    if only and not any(o in path.stem for o in only):
        continue
    print(f"\n=== {path.stem} ===", flush=True)
    sys.argv = [str(path), *options]      # each benchmark sees only the options
    spec = importlib.util.spec_from_file_location(path.stem, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    mod.main()
