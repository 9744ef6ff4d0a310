"""Safe YAML loading with YAML 1.2 numbers and booleans.

PyYAML implements YAML 1.1, in which ``1.0e4``, ``70e9`` or ``1e-5`` load as
*strings*, ``010`` is octal 8, ``1_000`` is 1000, ``1:30`` is 90 and ``yes``/``on``
are booleans. :func:`load_yaml` uses a ``SafeLoader`` subclass that follows YAML 1.2
(core schema) for decimal numbers and booleans instead:

* floats ``[-+]?(\\.[0-9]+|[0-9]+(\\.[0-9]*)?)([eE][-+]?[0-9]+)?``, ``.inf``, ``.nan``;
* integers ``[-+]?[0-9]+``, always decimal (``010`` is ten);
* booleans ``true``/``false`` (also ``True``, ``TRUE``...); ``yes``, ``no``, ``on``,
  ``off`` are strings.

Anything else is a string -- ``EI: stiff``, but also the YAML 1.1 forms ``1_000``
(digit separators), ``0x10``/``0o17`` (hexadecimal, octal) and ``1:30``
(sexagesimal) -- so a number field refuses it with one line naming the field.
Duplicate mapping keys are an error (PyYAML silently keeps the last one). A document
whose aliases expand to more than :data:`flexdyn.limits.MAX_YAML_NODES` nodes is refused
before it is built (an alias bomb of 1.3 kB can expand to millions of elements).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from flexdyn.errors import InputError

__all__ = ["FlexdynLoader", "load_yaml", "loads_yaml", "YAML11_NUMBER"]


class FlexdynLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` with YAML 1.2 floats and duplicate-key detection."""

    def construct_mapping(self, node, deep=False):  # noqa: D102 - PyYAML hook
        return _unique_mapping(self, node, deep)


def _unique_mapping(loader, node, deep):
    """``SafeConstructor.construct_mapping`` refusing duplicate keys."""
    if isinstance(node, yaml.MappingNode):
        seen = {}
        for key_node, _ in node.value:
            key = loader.construct_object(key_node, deep=True)
            try:
                hash(key)
            except TypeError:
                continue
            if key in seen:
                line = key_node.start_mark.line + 1
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key '{key}' (line {line})", key_node.start_mark)
            seen[key] = True
    return yaml.constructor.SafeConstructor.construct_mapping(loader, node, deep=deep)


# YAML 1.2 core schema for numbers and booleans: drop PyYAML's YAML 1.1 resolvers for
# these tags, then add the YAML 1.2 ones (only plain numbers with a dot or an exponent
# become floats; integers stay ints and are decimal).
FlexdynLoader.yaml_implicit_resolvers = {
    first: [(tag, rx) for tag, rx in resolvers
            if tag not in ("tag:yaml.org,2002:float", "tag:yaml.org,2002:int",
                           "tag:yaml.org,2002:bool")]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}
_FLOAT_12 = re.compile(
    r"""^(?:[-+]?(?:[0-9]+)\.[0-9]*(?:[eE][-+]?[0-9]+)?
        |[-+]?[0-9]+[eE][-+]?[0-9]+
        |[-+]?\.[0-9]+(?:[eE][-+]?[0-9]+)?
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""",
    re.X,
)
_INT_12 = re.compile(r"^[-+]?[0-9]+$")
_BOOL_12 = re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$")
FlexdynLoader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT_12,
                                    list("-+0123456789."))
FlexdynLoader.add_implicit_resolver("tag:yaml.org,2002:int", _INT_12, list("-+0123456789"))
FlexdynLoader.add_implicit_resolver("tag:yaml.org,2002:bool", _BOOL_12, list("tTfF"))


def _construct_int(loader, node):
    return int(loader.construct_scalar(node), 10)


def _construct_float(loader, node):
    text = loader.construct_scalar(node).lower()
    if text.endswith(".inf"):
        return float("-inf") if text.startswith("-") else float("inf")
    if text == ".nan":
        return float("nan")
    return float(text)


def _construct_bool(loader, node):
    return loader.construct_scalar(node).lower() == "true"


FlexdynLoader.add_constructor("tag:yaml.org,2002:int", _construct_int)
FlexdynLoader.add_constructor("tag:yaml.org,2002:float", _construct_float)
FlexdynLoader.add_constructor("tag:yaml.org,2002:bool", _construct_bool)

if getattr(yaml, "__with_libyaml__", False):
    class _FastLoader(yaml.CSafeLoader):
        """:class:`FlexdynLoader`'s schema on libyaml's parser (about ten times faster on
        long model files); a document it refuses is parsed again by
        :class:`FlexdynLoader`, whose messages are the ones flexdyn reports."""

        def construct_mapping(self, node, deep=False):  # noqa: D102 - PyYAML hook
            return _unique_mapping(self, node, deep)

    _FastLoader.yaml_implicit_resolvers = FlexdynLoader.yaml_implicit_resolvers
    for _tag, _fn in (("tag:yaml.org,2002:int", _construct_int),
                      ("tag:yaml.org,2002:float", _construct_float),
                      ("tag:yaml.org,2002:bool", _construct_bool)):
        _FastLoader.add_constructor(_tag, _fn)
else:  # pragma: no cover - PyYAML built without libyaml
    _FastLoader = None

#: the YAML 1.1 number forms that are strings here (used for a hint in error messages)
YAML11_NUMBER = re.compile(r"^[-+]?(?:0[xob][0-9a-fA-F_]+|[0-9][0-9_]*_[0-9_.eE+-]*"
                           r"|[0-9]+(?::[0-5]?[0-9])+(?:\.[0-9_]*)?)$")


def _expanded_size(root, limit: int) -> int:
    """Number of nodes of the document with every alias expanded, stopping past
    ``limit`` (memoized on the node graph, so the count itself is cheap)."""
    memo: dict[int, int] = {}

    def size(node):
        key = id(node)
        if key in memo:
            return memo[key]
        memo[key] = limit + 1       # a cycle (recursive alias) counts as too large
        if isinstance(node, yaml.MappingNode):
            n = 1 + sum(size(k) + size(v) for k, v in node.value)
        elif isinstance(node, yaml.SequenceNode):
            n = 1 + sum(size(v) for v in node.value)
        else:
            n = 1
        memo[key] = min(n, limit + 1)
        return memo[key]
    return size(root)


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
    from flexdyn.limits import MAX_YAML_NODES

    if _FastLoader is not None:
        try:
            return _load(_FastLoader, text, source, MAX_YAML_NODES)
        except (InputError, yaml.YAMLError, RecursionError):
            pass            # the pure-Python parser below gives the message
    return _load(FlexdynLoader, text, source, MAX_YAML_NODES)


def _load(cls, text, source, max_nodes):
    loader = cls(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        if _expanded_size(node, max_nodes) > max_nodes:
            raise InputError(f"the document expands (aliases included) to more than "
                             f"{max_nodes} nodes; flexdyn's limit on the size of a YAML "
                             f"document is {max_nodes} nodes", source=source)
        return loader.construct_document(node)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else "YAML"
        problem = getattr(exc, "problem", None) or str(exc)
        raise InputError(f"not valid YAML: {problem}", source=source, item=where) from None
    except RecursionError:
        raise InputError("the document nests too deeply", source=source) from None
    finally:
        loader.dispose()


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
