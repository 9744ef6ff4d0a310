"""Reading and writing files (YAML with safe loading, JSON/CSV results)."""

from flexdyn.io.yamlio import load_yaml, loads_yaml

__all__ = ["load_yaml", "loads_yaml"]
