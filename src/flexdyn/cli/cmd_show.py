"""``flexdyn show``: the undeformed geometry of a model -- a table of nodes and members,
its :class:`flexdyn.model.layout.Layout` as JSON, a drawing."""

from __future__ import annotations

import json

__all__ = ["register", "load_layout"]

_PLOT_HELP = ("draw the geometry into FILE (the suffix picks the format: .png, .pdf, .svg, "
              "...; the folder must exist)")


def register(sub):
    p = sub.add_parser("show", help="preview of the undeformed geometry (nodes, members, "
                                    "supports)",
                       description="The model's undeformed geometry: nodes with their global "
                                   "coordinates, members with their ends, length and "
                                   "direction, supports; with --plot a drawing (x to the "
                                   "right, z up; spatial models in 3-D). A chain's positive "
                                   "angle about y turns the arm toward -z (clockwise in the "
                                   "drawing); directions are printed from +x toward +z "
                                   "(counterclockwise).")
    p.add_argument("model", help="model file (YAML; see the README's tour)")
    p.add_argument("--plot", metavar="FILE", help=_PLOT_HELP)
    p.add_argument("--json", action="store_true",
                   help="print the layout as one JSON object (name, state, nodes, members, "
                        "supports) instead of the table")
    p.set_defaults(func=_show)


def load_layout(path):
    """The :class:`~flexdyn.model.layout.Layout` of the model file ``path``.

    Raises
    ------
    InputError
        The file is not a model (one line naming the file).
    """
    from flexdyn.errors import ModelError
    from flexdyn.io.yamlio import load_yaml
    from flexdyn.model.files import chain_from_dict, file_kind
    from flexdyn.model.layout import chain_layout

    data = load_yaml(path)
    kind = file_kind(data)
    if kind == "chain":
        return chain_layout(chain_from_dict(data, source=str(path)))
    if kind == "structure":
        from flexdyn.model.structure_file import structure_from_dict

        return structure_from_dict(data, source=str(path)).layout()
    raise ModelError("is not a model file (a chain model has 'elements:', a structure "
                     "'nodes:' and 'members:'); slew problems, "
                     "studies and lumped systems have no geometry to show", source=str(path))


def _show(args):
    if args.plot:
        from flexdyn.io.output import check_output_file
        from flexdyn.plotting import FIGURE_SUFFIXES

        check_output_file(args.plot, item="--plot", suffixes=FIGURE_SUFFIXES)
    layout = load_layout(args.model)
    if args.plot:
        layout.plot(path=args.plot)
    if args.json:
        print(json.dumps(layout.to_dict()))
    else:
        print(layout.table())
    return 0
