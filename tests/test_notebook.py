"""HTML of results objects in Jupyter (flexdyn.notebook): the tables show the results'
own numbers, figures are real PNGs, text is escaped."""

from __future__ import annotations

import base64
import html
import re
from html.parser import HTMLParser

import numpy as np
import pytest

from flexdyn.model import Beam, Chain, PointMass


class _Cells(HTMLParser):
    """Collects table cells per row, captions, and image sources."""

    def __init__(self):
        super().__init__()
        self.rows, self.images, self.captions = [], [], []
        self._cell = None
        self._cap = None

    def handle_starttag(self, tag, attrs):
        if tag == "tr":
            self.rows.append([])
        elif tag in ("td", "th"):
            self._cell = ""
        elif tag == "img":
            self.images.append(dict(attrs)["src"])
        elif tag == "caption":
            self._cap = ""

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self.rows[-1].append(self._cell)
            self._cell = None
        elif tag == "caption":
            self.captions.append(self._cap)
            self._cap = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data
        if self._cap is not None:
            self._cap += data


def _parse(text):
    p = _Cells()
    p.feed(text)
    return p


def _png(src):
    assert src.startswith("data:image/png;base64,")
    raw = base64.b64decode(src.split(",", 1)[1])
    assert raw[:8] == b"\x89PNG\r\n\x1a\n" and len(raw) > 2000
    return raw


@pytest.fixture(scope="module")
def cantilever():
    return Chain([Beam(length=1.0, EI=1.0, mass_per_length=1.0), PointMass(mass=0.2)],
                 left="clamped", right="free", name="tip <mass> & co")


def test_frequencies_table_shows_the_certified_values(cantilever):
    from flexdyn.analysis import natural_frequencies

    r = natural_frequencies(cantilever, count=5)
    p = _parse(r._repr_html_())
    head, *rows = p.rows
    assert head == ["mode", "f [Hz]", "omega [rad/s]", "+/- (rel.)", "mult."]
    assert len(rows) == 5
    for row, w, f in zip(rows, r.omega, r.hz):
        assert float(row[2]) == pytest.approx(w, rel=1e-14)   # 15 significant digits
        assert float(row[1]) == pytest.approx(f, rel=1e-14)
    # the model's name is escaped, the certificate shown
    assert "tip <mass> & co" in p.captions[0]
    assert "<mass>" not in r._repr_html_()
    assert html.escape(r.certificate) in r._repr_html_()


def test_eigenvalue_table_and_winding_number():
    from flexdyn.analysis.eigenvalues import eigenvalues

    beam = Chain([Beam(length=1.0, EI=1.0, mass_per_length=1.0, kelvin_voigt=0.01)],
                 left="clamped", right="free")
    ev = eigenvalues(beam, region=(-5.0, 0.0, 1.0, 30.0))   # modes 1 and 2 (zeta ~ 0.11)
    p = _parse(ev._repr_html_())
    rows = p.rows[1:]
    assert len(rows) == len(ev.values) == ev.winding_number == 2
    got = np.array([complex(float(a), float(b)) for a, b, *_ in rows])
    np.testing.assert_allclose(got, ev.values, rtol=1e-11)
    assert "winding number 2" in p.captions[0]


def test_frf_modes_response_and_modal_model_render(cantilever):
    from flexdyn.analysis.frf import frequency_response
    from flexdyn.analysis.impulse import impulse_response
    from flexdyn.analysis.modal_model import modal_model
    from flexdyn.analysis.modes import mode_shapes

    h = frequency_response(cantilever, input="right:V", output="right:w",
                           omega=np.geomspace(0.5, 200.0, 300))
    p = _parse(h._repr_html_())
    assert len(p.images) == 3 and all(_png(s) for s in p.images)   # Bode, Nyquist, Popov
    m = mode_shapes(cantilever, count=2)
    p = _parse(m._repr_html_())
    assert [float(r[2]) for r in p.rows[1:]] == pytest.approx([x.omega for x in m], rel=1e-11)
    assert len(p.images) == 1 and _png(p.images[0])
    t = impulse_response(cantilever, input="right:V", output="right:w", t_max=2.0)
    assert _png(_parse(t._repr_html_()).images[0])
    mm = modal_model(cantilever, inputs=["right:V"], outputs=["right:w"], modes=2)
    p = _parse(mm._repr_html_())
    assert f"{mm.n_states} states" in p.captions[0]
    np.testing.assert_allclose([float(r[1]) for r in p.rows[1:]], mm.eigenvalues.imag,
                               rtol=1e-9)


def test_unknown_objects_are_refused():
    from flexdyn.notebook import repr_html

    with pytest.raises(TypeError, match="no HTML view"):
        repr_html(object())
    assert re.match(r"<table", __import__("flexdyn.notebook").notebook.table_html(
        ["a"], [["<b>"]]))
