"""``flexdyn explore``: an interactive explorer of a model in the web browser.

A local web application (Starlette on uvicorn, one websocket per page, plotly.js
served from the installed plotly package): the model as an editable table with
sliders, the certified natural frequencies, animated mode shapes, Bode, Nyquist and
modified polar plots, certified eigenvalues in a rectangle dragged on the s-plane
(with the winding number), a parameter sweep traced as a root locus, impulse and step
responses, the edited model saved as YAML and the equivalent command lines.

Modules: :mod:`~flexdyn.explore.model_state` (the edited model, its fields, validation),
:mod:`~flexdyn.explore.compute` (the analyses as JSON-ready data, public API only),
:mod:`~flexdyn.explore.worker` and :mod:`~flexdyn.explore.jobs` (computations in child
processes, stale ones stopped), :mod:`~flexdyn.explore.protocol` (validated messages),
:mod:`~flexdyn.explore.app` (routes), :mod:`~flexdyn.explore.server` (binding, serving).
"""

__all__ = ["serve"]


def serve(model, **kw):
    """Serve the explorer for a model file (see :func:`flexdyn.explore.server.serve`)."""
    from flexdyn.explore.server import serve as _serve

    return _serve(model, **kw)
