"""Self-tests of the spatial frame-graph reference mp_graph3d (no flexdyn here)."""

from __future__ import annotations

import mpmath as mp
import pytest

from tests.reference import graph_cases as C
from tests.reference import mp_graph as G
from tests.reference import mp_graph3d as S

mp.mp.dps = 40



@pytest.fixture(autouse=True)
def _forty_digits():
    """Every test at 40 digits, whatever precision another test module left behind."""
    with mp.workdps(40):
        yield


def _rel(a, b):
    return abs(a - b) / abs(b)


def _cf(n):
    return [mp.findroot(lambda x: mp.cos(x) + 1 / mp.cosh(x), g)
            for g in (1.875, 4.694, 7.855, 10.996)[:n]]


def test_skew_cantilever_is_four_uncoupled_closed_forms():
    # EA 100, GJ 3, EIy 1, EIz 2, rhoA 1, rhoIp 0.05; direction (1, 2, 3), roll 30
    s = dict(nodes={"a": {}, "b": {}},
             members=[("a", "b", (1, 2, 3), 1.0, 100.0, 3.0, 1.0, 2.0, 1.0, 0.05, 30.0)],
             supports={"a": "clamped"})
    assert S.rigid_modes(s) == 0
    f = S.frequencies(s, 8)
    ex = [b**2 * mp.sqrt(EI) for b in _cf(3) for EI in (1, 2)]
    ex += [(2 * j - 1) * mp.pi / 2 * 10 for j in (1, 2)]
    ex += [(2 * j - 1) * mp.pi / 2 * mp.sqrt(3 / mp.mpf(0.05)) for j in (1, 2, 3)]
    for w, e in zip(f, sorted(ex)):
        assert _rel(w, e) < 1e-24


def test_member_axes_convention():
    x, y, z = S.member_axes((1, 0, 0))
    assert (y, z) == ([0, 1, 0], [0, 0, 1])
    x, y, z = S.member_axes((0, 0, 2))                  # vertical: up = global X
    assert z == [1, 0, 0] and y == [0, -1, 0]
    x, y, z = S.member_axes((1, 0, 0), 90)              # roll: y -> z0, z -> -y0
    assert max(abs(a - b) for a, b in zip(y, (0, 0, 1))) < 1e-35
    assert max(abs(a - b) for a, b in zip(z, (0, -1, 0))) < 1e-35


def test_planar_structure_embedded_in_the_XZ_plane():
    # out-of-plane bending 3x stiffer: the in-plane spectrum must still be the planar one,
    # which also checks that a vertical member bends in plane with EIy (up = X rule)
    s3 = S.from_planar(C.CASES["l_frame"], EI_out=3.0)
    f3 = S.frequencies(s3, 7)
    f2 = G.case_frequencies("l_frame", 12)
    inplane = [w for w in f2 if w < f3[-1]]
    assert len(inplane) >= 3
    for w in inplane:
        assert min(_rel(x, w) for x in f3) < 1e-24
    assert len(f3) > len(inplane)                        # and out-of-plane modes besides


def test_planar_structure_embedded_in_the_XY_plane():
    # in-plane bending now through (v, rz) and EIz (horizontal members: local y in the
    # plane). NB a spectrum cannot see a sign flip of every rotation (a similarity), so
    # neither embedding checks rz = +v' / ry = -w'; the rotation test below does (it fails
    # when either is flipped: checked by mutation)
    s3 = S.from_planar(C.CASES["triangle_pinned"], EI_out=3.0, plane="XY")
    f3 = S.frequencies(s3, 6)
    f2 = G.case_frequencies("triangle_pinned", 12)
    inplane = [w for w in f2 if w < f3[-1]]
    assert len(inplane) >= 2
    for w in inplane:
        assert min(_rel(x, w) for x in f3) < 1e-24


def test_free_spatial_structures_have_six_rigid_modes():
    assert S.rigid_modes(S.from_planar(C.CASES["triangle_free"])) == 6
    assert S.rigid_modes(S.from_planar(C.CASES["triangle_pinned"])) == 1   # turns about Y


def _rot(a, b, c):
    """Rotation matrix Rz(a) Ry(b) Rx(c) (degrees), mpf."""
    a, b, c = (mp.radians(v) for v in (a, b, c))
    Rz = mp.matrix([[mp.cos(a), -mp.sin(a), 0], [mp.sin(a), mp.cos(a), 0], [0, 0, 1]])
    Ry = mp.matrix([[mp.cos(b), 0, mp.sin(b)], [0, 1, 0], [-mp.sin(b), 0, mp.cos(b)]])
    Rx = mp.matrix([[1, 0, 0], [0, mp.cos(c), -mp.sin(c)], [0, mp.sin(c), mp.cos(c)]])
    return Rz * Ry * Rx


def _tripod(Q=None):
    """Clamped a; a->b along X, b->c along Y, b->d along (0, 1, 1): isotropic sections; node
    c with anisotropic inertia about tilted axes; all rotated by Q."""
    Q = Q if Q is not None else mp.eye(3)

    def rot(v):
        w = Q * mp.matrix([mp.mpf(x) for x in v])
        return tuple(mp.nstr(w[i], 50) for i in range(3))

    axes0 = [(1, 0, 0), (0, mp.sqrt(mp.mpf(1) / 2), mp.sqrt(mp.mpf(1) / 2)),
             (0, -mp.sqrt(mp.mpf(1) / 2), mp.sqrt(mp.mpf(1) / 2))]
    sec = (100.0, 0.8, 1.0, 1.0, 1.0, 0.02)
    return dict(nodes={"a": {}, "b": dict(mass=0.3), "d": {},
                       "c": dict(mass=0.5, inertia=(0.01, 0.02, 0.05),
                                 axes=[rot(v) for v in axes0])},
                members=[("a", "b", rot((1, 0, 0)), 1.0, *sec, 0.0),
                         ("b", "c", rot((0, 1, 0)), 0.8, *sec, 0.0),
                         ("b", "d", rot((0, 1, 1)), 0.5, *sec, 0.0)],
                supports={"a": "clamped"})


def test_spectrum_is_invariant_under_a_global_rotation():
    with mp.workdps(60):
        Q = _rot(20, 35, -50)
    f0 = S.frequencies(_tripod(), 3)
    f1 = S.frequencies(_tripod(Q), 3)
    assert all(_rel(a, b) < 1e-24 for a, b in zip(f0, f1))
    # and the inertia's axes matter (not a trivially isotropic check)
    s = _tripod()
    s["nodes"]["c"]["axes"] = None
    assert max(_rel(a, b) for a, b in zip(S.frequencies(s, 3), f0)) > 1e-6


def test_roll_90_swaps_EIy_and_EIz():
    def frame(EIy, EIz, roll):
        return dict(nodes={"a": {}, "b": {}, "c": dict(mass=0.2)},
                    members=[("a", "b", (1, 0, 0), 1.0, 100.0, 1.0, EIy, EIz, 1.0, 0.02, roll),
                             ("b", "c", (0, 1, 0), 0.6, 100.0, 1.0, 1.0, 1.0, 1.0, 0.02, 0.0)],
                    supports={"a": "clamped"})
    f_roll = S.frequencies(frame(1.0, 2.0, 90.0), 4)
    f_swap = S.frequencies(frame(2.0, 1.0, 0.0), 4)
    f_same = S.frequencies(frame(1.0, 2.0, 0.0), 4)
    assert all(_rel(a, b) < 1e-24 for a, b in zip(f_roll, f_swap))
    assert max(_rel(a, b) for a, b in zip(f_roll, f_same)) > 1e-3


def test_spatial_cases_rigid_counts():
    from tests.reference import graph_cases
    for name, s in graph_cases.SPATIAL_CASES.items():
        if name != "tri_spacecraft_3d":                  # 24 DOFs: eigsy, still quick
            assert S.case_rigid_modes(name) == s["rigid"], name
    assert S.case_rigid_modes("tri_spacecraft_3d") == 6


def test_portal_3d_contains_the_planar_portal():
    f3 = S.case_frequencies("portal_3d", 8)            # 44.1 .. 402.06: three in-plane
    f2 = G.case_frequencies("two_bay_portal", 12)
    inplane = [w for w in f2 if w <= f3[-1] * (1 + mp.mpf("1e-20"))]
    assert len(inplane) >= 3
    for w in inplane:
        assert min(_rel(x, w) for x in f3) < 1e-24


# ----------------------------------------------------------------------- OpenSees 3-D
from tests.reference import opensees_peer as P  # noqa: E402


@pytest.mark.skipif(not P.available(), reason=f"OpenSees peer: {P.why_unavailable()}")
def test_opensees_3d_matches_on_the_tripod():
    # roll, anisotropic sections, torsion, point masses, anisotropic (axis-aligned) inertia
    ref = S.case_frequencies("tripod", 6)
    r = P.converged_frequencies3d(C.SPATIAL_CASES["tripod"], 6)
    assert r.n_rigid == 0
    for x, e, w in zip(r.frequencies, r.errors, ref):
        assert abs(x - float(w)) <= 2 * e + 1e-10 * float(w), (x, e, w)
        assert e < 1e-5 * float(w)


@pytest.mark.slow
@pytest.mark.skipif(not P.available(), reason=f"OpenSees peer: {P.why_unavailable()}")
@pytest.mark.parametrize("name", sorted(C.SPATIAL_CASES))
def test_opensees_3d_matches_on_every_spatial_case(name):
    ref = S.case_frequencies(name, 12)
    r = P.converged_frequencies3d(C.SPATIAL_CASES[name], 12)
    assert r.n_rigid == C.SPATIAL_CASES[name]["rigid"]
    for x, e, w in zip(r.frequencies, r.errors, ref):
        assert abs(x - float(w)) <= 2 * e + 1e-10 * float(w), (name, x, e, w)
