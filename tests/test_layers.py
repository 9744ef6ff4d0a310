"""The package's layers import downward only, and nothing switches on state kinds.

Allowed directions (an import of a lower layer is fine, of a higher one is not):
``errors, io, progress, limits, conventions`` < ``tmm`` < ``model`` < ``roots`` < ``analysis`` < ``lumped, control`` <
``feedforward, slew`` < ``optimize, cases`` < ``plotting`` < ``jobs, explore`` < ``cli``. In particular
``tmm`` imports nothing from ``model``, ``jobs`` nothing from ``cli``, ``slew`` nothing
from ``cases``, and numerical modules never import matplotlib at module level. The one
allowed upward import is a results object's ``plot()`` delegating to ``flexdyn.plotting``
inside the method.
"""

import ast
import pathlib
import re

import pytest

SRC = pathlib.Path(__file__).resolve().parents[1] / "src" / "flexdyn"

RANK = {"errors": 0, "io": 0, "progress": 0, "limits": 0, "conventions": 0, "tmm": 1, "model": 2, "roots": 3, "analysis": 4,
        "lumped": 5, "control": 5, "feedforward": 6, "slew": 6, "optimize": 7, "cases": 7, "plotting": 8,
        "notebook": 9, "jobs": 9, "explore": 9, "cli": 10, "__main__": 11}


def _layer(path):
    rel = path.relative_to(SRC)
    return rel.parts[0].removesuffix(".py")


def _imports(path):
    """``(module, at_module_level)`` of every absolute import."""
    tree = ast.parse(path.read_text())
    top = {id(n) for n in tree.body}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield node.module, id(node) in top
        elif isinstance(node, ast.Import):
            for a in node.names:
                yield a.name, id(node) in top


FILES = sorted(p for p in SRC.rglob("*.py") if _layer(p) in RANK)


@pytest.mark.parametrize("path", FILES, ids=lambda p: str(p.relative_to(SRC)))
def test_imports_go_downward(path):
    me = RANK[_layer(path)]
    for mod, top in _imports(path):
        if not mod.startswith("flexdyn."):
            continue
        target = mod.split(".")[1]
        if target not in RANK:
            continue
        if target == "plotting" and not top:
            continue          # plot() delegating to the plotting package
        assert RANK[target] <= me, f"{path.relative_to(SRC)} imports {mod} (a higher layer)"


@pytest.mark.parametrize("path", FILES, ids=lambda p: str(p.relative_to(SRC)))
def test_no_kind_switches_or_type_ladders_outside_the_elements(path):
    text = path.read_text()
    assert not re.search(r"\.name\s*==\s*[\"'](planar_bending|planar_frame|spatial)", text), \
        "switch on a state kind's name (read the kind's data instead)"
    if _layer(path) != "model":
        tree = ast.parse(text)
        for node in ast.walk(tree):
            if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "isinstance":
                arg = node.args[1] if len(node.args) > 1 else None
                names = [getattr(e, "id", getattr(e, "attr", "")) for e in
                         (arg.elts if isinstance(arg, ast.Tuple) else [arg])]
                elements = {"Beam", "TimoshenkoBeam", "PointMass", "RigidBody", "GroundSpring",
                            "Hinge", "Pin", "Support", "Joint", "Parallel", "Angle", "Member"}
                assert not elements.intersection(names), \
                    f"element-type isinstance outside the element classes: {names}"


@pytest.mark.parametrize("path", [p for p in FILES if _layer(p) in
                                  ("tmm", "model", "roots", "analysis", "lumped", "control",
                                   "feedforward", "slew")],
                         ids=lambda p: str(p.relative_to(SRC)))
def test_numerics_do_not_import_matplotlib_at_module_level(path):
    tree = ast.parse(path.read_text())
    for node in tree.body:
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            mods = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""]
            assert not any(m.startswith("matplotlib") for m in mods), \
                f"{path.relative_to(SRC)} imports matplotlib at module level"
