"""Results in Jupyter: HTML tables and inline figures for flexdyn's results objects.

Each results class has a ``_repr_html_`` that calls :func:`repr_html`, so a result at
the end of a notebook cell renders without extra code:

* :class:`~flexdyn.analysis.frequencies.NaturalFrequencies` -- a table of the certified
  frequencies (Hz and rad/s to 15 significant digits, enclosure, multiplicity) with the
  certificate;
* :class:`~flexdyn.analysis.eigenvalues.Eigenvalues` -- a table (Re s, Im s, |s| in Hz,
  damping ratio, multiplicity), the region, the winding number and the certificate;
* :class:`~flexdyn.analysis.frf.FrequencyResponse` -- a summary and its Bode, Nyquist and
  modified polar (Popov) plots;
* :class:`~flexdyn.analysis.modes.ModeShapes` -- a table (frequency, Rayleigh check) and
  the mode shapes (or the deformed arm of a frame);
* :class:`~flexdyn.analysis.modal_model.ModalModel` -- its size, inputs, outputs and the
  modes it keeps;
* :class:`~flexdyn.analysis.impulse.TimeResponse` and
  :class:`~flexdyn.analysis.sweep.Sweep` -- a summary and the figure.

Figures are the results' own ``.plot()`` (:mod:`flexdyn.plotting`), embedded as PNG.
Nothing here is imported unless a notebook asks for HTML.
"""

from __future__ import annotations

import base64
import html
import io

import numpy as np

__all__ = ["repr_html", "figure_html", "table_html"]

TWO_PI = 2.0 * np.pi
_STYLE = ("border-collapse:collapse;font-variant-numeric:tabular-nums;"
          "font-family:system-ui,sans-serif;font-size:12px")


def _e(text) -> str:
    return html.escape(str(text), quote=True)


def _num(x, digits=15) -> str:
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return "–"
    return f"{float(x):.{digits}g}"


def table_html(head, rows, *, caption=None, css_class="flexdyn") -> str:
    """An HTML table (cells escaped); ``rows`` are sequences of already formatted cells."""
    out = [f'<table class="{_e(css_class)}" style="{_STYLE}">']
    if caption:
        out.append(f'<caption style="caption-side:top;text-align:left;font-weight:600">'
                   f"{_e(caption)}</caption>")
    out.append("<thead><tr>" + "".join(f'<th style="padding:2px 8px">{_e(h)}</th>'
                                       for h in head) + "</tr></thead><tbody>")
    for r in rows:
        out.append("<tr>" + "".join(f'<td style="padding:1px 8px;text-align:right">{_e(c)}'
                                    "</td>" for c in r) + "</tr>")
    out.append("</tbody></table>")
    return "".join(out)


def figure_html(fig, *, dpi=90, alt="figure") -> str:
    """A matplotlib figure as an inline PNG ``<img>`` (the figure is closed)."""
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    try:
        fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    finally:
        plt.close(fig)
    data = base64.b64encode(buf.getvalue()).decode("ascii")
    return f'<img alt="{_e(alt)}" src="data:image/png;base64,{data}"/>'


def _note(text) -> str:
    return f'<p style="font-size:12px;color:#444;margin:2px 0">{_e(text)}</p>'


def _frequencies(r) -> str:
    rows = [(i, _num(f), _num(w), f"{(hi - lo) / (2 * w):.1e}", int(m))
            for i, (w, f, lo, hi, m) in enumerate(zip(r.omega, r.hz, r.lower, r.upper,
                                                      r.multiplicity), start=1)]
    cap = (f"{r.model_name}: {r.omega.size} natural frequencies (+{r.rigid_body_modes} "
           f"rigid-body), complete below {r.bound:.6g} rad/s")
    return (table_html(["mode", "f [Hz]", "omega [rad/s]", "+/- (rel.)", "mult."], rows,
                       caption=cap, css_class="flexdyn-frequencies")
            + _note(f"certified: {r.certificate}"))


def _eigenvalues(r) -> str:
    rows = [(_num(v.real, 12), _num(v.imag, 12), _num(abs(v) / TWO_PI, 10),
             _num(z, 6), int(m)) for v, z, m in zip(r.values, r.zeta, r.multiplicity)]
    x0, x1, y0, y1 = r.region
    cap = (f"{r.model_name}: {len(r.values)} eigenvalue(s) in Re [{x0:g}, {x1:g}] x "
           f"Im [{y0:g}, {y1:g}]; winding number {r.winding_number}")
    return (table_html(["Re s [1/s]", "Im s [rad/s]", "|s| [Hz]", "zeta", "mult."], rows,
                       caption=cap, css_class="flexdyn-eigenvalues")
            + _note(f"certified: {r.certificate}"))


def _frf(r) -> str:
    head = (f"<b>{_e(r.model_name)}</b>: frequency response {_e(r.label)} "
            f"[{_e(r.units)}], {r.omega.size} frequencies from {r.omega[0]:.4g} to "
            f"{r.omega[-1]:.4g} rad/s (exact: dynamic stiffness, no modal truncation)")
    figs = "".join(figure_html(r.plot(kind), alt=kind) for kind in ("bode", "nyquist",
                                                                    "popov"))
    return f"<div>{head}</div><div>{figs}</div>"


def _modes(r) -> str:
    rows = [(m.number, _num(m.omega / TWO_PI, 12), _num(m.omega, 12),
             f"{m.rayleigh_error:.1e}") for m in r]
    tab = table_html(["mode", "f [Hz]", "omega [rad/s]", "Rayleigh check"], rows,
                     caption=f"{r.model_name}: mode shapes", css_class="flexdyn-modes")
    return tab + figure_html(r.plot(), alt="mode shapes")


def _modal_model(r) -> str:
    rows = [(_num(v.real, 10), _num(v.imag, 10), _num(abs(v) / TWO_PI, 8))
            for v in r.eigenvalues]
    cap = (f"{r.model_name}: modal state-space model, {r.n_states} states, inputs "
           f"{', '.join(r.inputs)}, outputs {', '.join(r.outputs)}; "
           f"{r.rigid_body_modes} rigid-body mode(s), modes up to {r.truncation:.6g} rad/s "
           "(static correction in D)")
    return table_html(["Re s [1/s]", "Im s [rad/s]", "|s| [Hz]"], rows, caption=cap,
                      css_class="flexdyn-modal-model")


def _time_response(r) -> str:
    text = (f"<b>{_e(r.model_name)}</b>: {_e(r.kind)} response {_e(r.label)} "
            f"[{_e(r.units)}] to t = {r.t[-1]:.6g} s; error estimate "
            f"{r.error_estimate:.2e}" + (f" (UNSAFE: {_e(r.unsafe)})" if r.unsafe else ""))
    return f"<div>{text}</div>" + figure_html(r.plot(), alt=r.kind)


def _sweep(r) -> str:
    rows = [(_num(v, 8), int(w), len(e)) for v, e, w in zip(r.values, r.eigenvalues,
                                                             r.winding_numbers)]
    tab = table_html([r.path, "winding number", "eigenvalues"], rows,
                     caption=f"{r.model_name}: sweep of {r.path}", css_class="flexdyn-sweep")
    return tab + figure_html(r.plot(), alt="root locus")


_RENDERERS = {
    "NaturalFrequencies": _frequencies, "Eigenvalues": _eigenvalues,
    "FrequencyResponse": _frf, "ModeShapes": _modes, "ModalModel": _modal_model,
    "TimeResponse": _time_response, "Sweep": _sweep,
}


def repr_html(obj) -> str:
    """HTML of a flexdyn results object (tables and inline figures) for Jupyter."""
    for cls in type(obj).__mro__:
        if cls.__name__ in _RENDERERS and cls.__module__.startswith("flexdyn."):
            return _RENDERERS[cls.__name__](obj)
    raise TypeError(f"no HTML view for {type(obj).__name__}")
