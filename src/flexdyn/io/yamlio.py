"""Safe YAML loading with YAML 1.2 numbers.

PyYAML implements YAML 1.1, in which ``1.0e4``, ``70e9`` or ``1e-5`` load as
*strings*. Engineers write exactly those, so :func:`load_yaml` uses a
``SafeLoader`` subclass whose float resolver follows YAML 1.2
(``[-+]?(\\.[0-9]+|[0-9]+(\\.[0-9]*)?)([eE][-+]?[0-9]+)?``). Real strings such as
``EI: stiff`` stay strings, so validation can reject them. Duplicate mapping keys
are an error (PyYAML silently keeps the last one).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from flexdyn.errors import InputError

__all__ = ["FlexdynLoader", "load_yaml", "loads_yaml"]


class FlexdynLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` with YAML 1.2 floats and duplicate-key detection."""

    def construct_mapping(self, node, deep=False):  # noqa: D102 - PyYAML hook
        if isinstance(node, yaml.MappingNode):
            seen = {}
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=True)
                try:
                    hash(key)
                except TypeError:
                    continue
                if key in seen:
                    line = key_node.start_mark.line + 1
                    raise yaml.constructor.ConstructorError(
                        None, None, f"duplicate key '{key}' (line {line})", key_node.start_mark)
                seen[key] = True
        return super().construct_mapping(node, deep=deep)


# Only plain numbers with a dot or an exponent become floats; integers stay ints.
_FLOAT_12_STRICT = re.compile(
    r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
        |[-+]?(?:[0-9][0-9_]*)[eE][-+]?[0-9]+
        |[-+]?\.[0-9_]+(?:[eE][-+]?[0-9]+)?
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""",
    re.X,
)
FlexdynLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float", _FLOAT_12_STRICT, list("-+0123456789."))


def loads_yaml(text: str, *, source: str = "<string>") -> Any:
    """Parse YAML text safely.

    Parameters
    ----------
    text : str
        The YAML document.
    source : str
        Name used in error messages.

    Raises
    ------
    InputError
        One-line message naming ``source`` and the line of the problem.
    """
    try:
        return yaml.load(text, Loader=FlexdynLoader)  # noqa: S506 - SafeLoader subclass
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else "YAML"
        problem = getattr(exc, "problem", None) or str(exc)
        raise InputError(f"not valid YAML: {problem}", source=source, item=where) from None


def load_yaml(path: str | Path) -> Any:
    """Read and parse a YAML file safely; errors name the file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("file not found", source=str(path)) from None
    except IsADirectoryError:
        raise InputError("is a directory, expected a YAML file", source=str(path)) from None
    except UnicodeDecodeError:
        raise InputError("not a UTF-8 text file", source=str(path)) from None
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror}", source=str(path)) from None
    return loads_yaml(text, source=str(path))
