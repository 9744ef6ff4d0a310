"""Self-tests of the frame-graph references: mp_graph, hub_beam, opensees_peer.

mp_graph against closed forms, against mp_frame (chains), against itself (invariances,
interlacing), the hub closed form against the spacecraft's spectrum, and OpenSees
(converged) against mp_graph on the two-bay portal. No flexdyn here.
"""

from __future__ import annotations

import random

import mpmath as mp
import pytest

from tests.reference import graph_cases as C
from tests.reference import hub_beam as H
from tests.reference import mp_frame
from tests.reference import mp_graph as G
from tests.reference import opensees_peer as P

mp.mp.dps = 40



@pytest.fixture(autouse=True)
def _forty_digits():
    """Every test at the module's 40 digits, whatever precision another test module left
    behind (mpmath's precision is global)."""
    with mp.workdps(40):
        yield


def _one(theta=30.0, L=1.0, EA=100.0, EI=1.0, rhoA=1.0, supports=None):
    return dict(nodes={"a": {}, "b": {}}, members=[("a", "b", theta, L, EA, EI, rhoA)],
                supports={"a": "clamped"} if supports is None else supports)


def _rel(a, b):
    return abs(a - b) / abs(b)


# ----------------------------------------------------------------------- member matrix
def _member_from_general_solution(L, EA, EI, rhoA, omega):
    """K = B D^-1 from w = A cos + B sin + C cosh + D sinh and u = a cos + b sin (60 digits)."""
    with mp.workdps(60):
        L, EA, EI, rhoA, omega = (mp.mpf(v) for v in (L, EA, EI, rhoA, omega))
        b = (rhoA * omega**2 / EI) ** mp.mpf(0.25)
        # n-th x-derivatives of cos, sin, cosh, sinh (b x)
        fns = [lambda x, n: b**n * mp.cos(b * x + n * mp.pi / 2),
               lambda x, n: b**n * mp.sin(b * x + n * mp.pi / 2),
               lambda x, n: b**n * (mp.cosh(b * x) if n % 2 == 0 else mp.sinh(b * x)),
               lambda x, n: b**n * (mp.sinh(b * x) if n % 2 == 0 else mp.cosh(b * x))]
        D = mp.matrix([[f(x, n) for f in fns] for x, n in ((0, 0), (0, 1), (L, 0), (L, 1))])
        B = mp.matrix([[s * EI * f(x, n) for f in fns]
                       for x, n, s in ((0, 3, 1), (0, 2, -1), (L, 3, -1), (L, 2, 1))])
        Kb = B * mp.inverse(D)
        k = omega * mp.sqrt(rhoA / EA)
        Dr = mp.matrix([[1, 0], [mp.cos(k * L), mp.sin(k * L)]])
        # forces (-EA u'(0), EA u'(L)) of u = a cos kx + b sin kx
        Br = mp.matrix([[0, -EA * k], [-EA * k * mp.sin(k * L), EA * k * mp.cos(k * L)]])
        Kr = Br * mp.inverse(Dr)
        return Kr, Kb


@pytest.mark.parametrize("omega", [0.3, 7.0, 40.0, 333.0])
def test_member_stiffness_is_B_D_inverse(omega):
    L, EA, EI, rhoA = 0.9, 150.0, 2.0, 1.3
    K = G.member_stiffness_local(L, EA, EI, rhoA, omega)
    Kr, Kb = _member_from_general_solution(L, EA, EI, rhoA, omega)
    ia, ib = (0, 3), (1, 2, 4, 5)
    scale = max(abs(K[i][j]) for i in range(6) for j in range(6))
    for i in range(2):
        for j in range(2):
            assert abs(K[ia[i]][ia[j]] - Kr[i, j]) < 1e-30 * scale
    for i in range(4):
        for j in range(4):
            assert abs(K[ib[i]][ib[j]] - Kb[i, j]) < 1e-30 * scale
    # rod and bending are uncoupled in the member's axes
    assert all(K[i][j] == 0 for i in ia for j in ib)


def test_member_stiffness_static_limit():
    # K(omega) = K0 - omega^2 M + O(omega^4): at omega = 1e-12 within 1e-20 of K0, which
    # needs the extra digits taken for small lambda (1 - cC ~ 1e-24 here)
    K0 = G.member_stiffness_local(0.7, 100.0, 3.0, 2.0, 0)
    Ke = G.member_stiffness_local(0.7, 100.0, 3.0, 2.0, mp.mpf("1e-12"))
    assert max(abs(K0[i][j] - Ke[i][j]) for i in range(6) for j in range(6)) < 1e-20
    # and the consistent-mass term: (K0 - K(omega)) / omega^2 -> M (rhoA L / 420 [156, ...])
    w = mp.mpf("1e-6")
    Kw = G.member_stiffness_local(0.7, 100.0, 3.0, 2.0, w)
    assert abs((K0[1][1] - Kw[1][1]) / w**2 - 2 * mp.mpf(0.7) * 156 / 420) < 1e-9
    assert abs((K0[0][3] - Kw[0][3]) / w**2 - 2 * mp.mpf(0.7) / 6) < 1e-9


def test_beam_clamped_count_against_the_roots():
    roots = [mp.findroot(lambda x: mp.cos(x) - 1 / mp.cosh(x), (n + mp.mpf(1) / 2) * mp.pi)
             for n in range(1, 16)]
    assert mp.nstr(roots[0], 10) == "4.730040745"
    for lam in mp.linspace(mp.mpf("0.001"), 48, 1500):
        assert G.beam_clamped_count(lam) == sum(1 for r in roots if r < lam), lam
    for r in roots[:6]:                         # just below / above each root
        n = roots.index(r) + 1
        assert G.beam_clamped_count(r * (1 - mp.mpf(10) ** -30)) == n - 1
        assert G.beam_clamped_count(r * (1 + mp.mpf(10) ** -30)) == n


def test_bunch_kaufman_inertia():
    rnd = random.Random(3)
    for trial in range(40):
        n = rnd.randint(1, 9)
        A = [[mp.mpf(0)] * n for _ in range(n)]
        for i in range(n):
            for j in range(i, n):
                v = mp.mpf(rnd.choice([0, 0, rnd.uniform(-3, 3)]))
                A[i][j] = A[j][i] = v
        ev = mp.eigsy(mp.matrix(A), eigvals_only=True)
        if min(abs(e) for e in ev) < 1e-20:
            continue
        neg, det = G.ldl_inertia(A)
        assert neg == sum(1 for e in ev if e < 0)
        assert _rel(det, mp.fprod(ev)) < 1e-30


# ----------------------------------------------------------------------- closed forms
def test_cantilever_as_a_one_member_graph():
    s = _one(theta=30.0)
    assert G.rigid_modes(s) == 0
    f = G.frequencies(s, 6)
    bend = [mp.findroot(lambda x: mp.cos(x) + 1 / mp.cosh(x), g)
            for g in (1.875, 4.694, 7.855, 10.996)]
    assert _rel(bend[0], mp.mpf("1.8751040687119611")) < 1e-16
    assert _rel(bend[1], mp.mpf("4.6940911329741745")) < 1e-16
    axial = [(2 * j - 1) * mp.pi / 2 * 10 for j in (1, 2, 3)]   # sqrt(EA/rhoA) = 10
    expect = sorted([b**2 for b in bend] + axial)[:6]
    for w, e in zip(f, expect):
        assert _rel(w, e) < 1e-24
    assert _rel(f[0] ** mp.mpf(0.5), mp.mpf("1.8751040687119611")) < 1e-16


def test_free_free_member_rod_and_beam():
    s = _one(theta=-45.0, L=2.0, EA=30.0, EI=0.5, rhoA=1.2, supports={})
    assert G.rigid_modes(s) == 3
    f = G.frequencies(s, 8)
    c = mp.sqrt(mp.mpf(30) / mp.mpf(1.2))           # the float 1.2 the structure holds
    axial = [j * mp.pi / 2 * c for j in range(1, 9)]
    lam = [mp.findroot(lambda x: mp.cos(x) - 1 / mp.cosh(x), (n + mp.mpf(1) / 2) * mp.pi)
           for n in range(1, 8)]
    bend = [(x / 2) ** 2 * mp.sqrt(mp.mpf("0.5") / mp.mpf(1.2)) for x in lam]
    expect = sorted(axial + bend)[:8]
    for w, e in zip(f, expect):
        assert _rel(w, e) < 1e-24


def test_point_mass_and_inertia_at_a_tip():
    # a rod tip mass: tan(kL) kL = (rhoA L / m) (clamped rod with tip mass m); the same
    # node's mass also loads the bending; check the lowest axial root is in the spectrum
    s = _one(theta=0.0, L=1.0, EA=100.0, EI=1e-3, rhoA=1.0)
    s["nodes"]["b"] = dict(mass=0.5)
    f = G.frequencies(s, 20)
    x = mp.findroot(lambda x: x * mp.tan(x) - 2, 1.08)       # rhoA L / m = 2
    w = x * 10
    assert min(_rel(v, w) for v in f) < 1e-24


# ----------------------------------------------------------------------- chains
@pytest.mark.parametrize("name", sorted(C.MP_FRAME_ITEMS))
def test_chains_agree_with_mp_frame(name):
    items = C.MP_FRAME_ITEMS[name]
    f = G.case_frequencies(name, 12)
    tol = mp.mpf(10) ** -24
    for w in f:          # mp_frame's determinant changes sign within w (1 -+ 1e-24)
        lo, hi = mp_frame.determinant(items, w * (1 - tol)), mp_frame.determinant(items, w * (1 + tol))
        assert mp.sign(lo) != mp.sign(hi), (name, w)


def test_corner_sign_matters_only_relatively():
    # U (0, 90, 180) and Z (0, 90, 0) frames differ: the agreement of both with mp_frame
    # pins mp_frame's corner +theta to direction + theta here
    u, z = G.case_frequencies("u_frame", 12), G.case_frequencies("z_frame", 12)
    assert _rel(u[0], z[0]) > 0.1
    mirrored = C.case("u_frame")
    mirrored["members"] = [m[:2] + (-m[2],) + m[3:] for m in mirrored["members"]]
    assert all(_rel(a, b) < 1e-24 for a, b in zip(G.frequencies(mirrored, 12), u))


def test_direction_of_a_straight_chain_does_not_matter():
    a, b = G.case_frequencies("straight_chain"), G.case_frequencies("straight_chain_37")
    assert all(_rel(x, y) < 1e-24 for x, y in zip(a, b))


def test_a_member_of_several_elements():
    # the straight chain as ONE member of three elements equals the three-member chain
    one = dict(nodes={"n0": {}, "n3": {}},
               members=[("n0", "n3", 0, [p for p in C._CHAIN_PROPS])],
               supports={"n0": "clamped"})
    assert G.positions(one)["n3"] == pytest.approx((1.2, 0.0))
    assert all(_rel(x, y) < 1e-24 for x, y in
               zip(G.frequencies(one, 12), G.case_frequencies("straight_chain", 12)))
    with pytest.raises(ValueError, match="unknown nodes"):
        G.frequencies(dict(one, supports={"nx": "clamped"}), 2)


def test_splitting_a_member_changes_nothing():
    s = C.case("l_frame")
    a, b, th, L, EA, EI, rhoA = s["members"][0]
    s["nodes"]["mid"] = {}
    s["members"][0:1] = [(a, "mid", th, L / 2, EA, EI, rhoA), ("mid", b, th, L / 2, EA, EI, rhoA)]
    assert all(_rel(x, y) < 1e-24
               for x, y in zip(G.frequencies(s, 12), G.case_frequencies("l_frame", 12)))


# ----------------------------------------------------------------------- graphs
@pytest.mark.parametrize("name", sorted(C.CASES))
def test_rigid_counts_from_the_static_nullspace(name):
    assert G.case_rigid_modes(name) == C.CASES[name]["rigid"]


def test_positions_and_loop_closure():
    p = G.positions(C.CASES["two_bay_portal"])
    for i, x in enumerate((0, 4, 8)):
        assert p[f"base{i}"] == pytest.approx((x, 0)) and p[f"top{i}"] == pytest.approx((x, 3))
    t = G.positions(C.CASES["triangle_free"])
    assert t["c"] == pytest.approx((0.5, 3**0.5 / 2))
    bad = C.case("triangle_free")
    bad["members"][2] = ("c", "a", 250, 1.0, 1000.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="does not close"):
        G.positions(bad)


def test_supports_interlace():
    # roller_x / roller_z fix one DOF at base2, clamped three: each added constraint moves
    # each frequency up by at most one index (Rayleigh)
    cl = G.case_frequencies("two_bay_portal", 12)
    first = {}
    for name in ("two_bay_portal_roller_x", "two_bay_portal_roller_z"):
        ro = G.frequencies(C.CASES[name], 8)
        for k in range(6):
            assert ro[k] <= cl[k] <= ro[k + 2]
        first[name] = ro[0]
    assert _rel(first["two_bay_portal_roller_x"], first["two_bay_portal_roller_z"]) > 0.1


def test_roller_x_fixes_U_and_psi_sign():
    # the DOFs that remain at a roller_x node are W and psi (U is the fixed one)
    _, labels = G.dynamic_stiffness(C.CASES["two_bay_portal_roller_x"], 10.0)
    assert ("base2", "U") not in labels and ("base2", "W") in labels
    _, labels = G.dynamic_stiffness(C.CASES["two_bay_portal_roller_z"], 10.0)
    assert ("base2", "W") not in labels and ("base2", "U") in labels
    # psi from +X toward +Z: a cantilever along +X bending up (W > 0) turns psi > 0 at the
    # tip; one along +Z bending toward +X (U > 0) turns psi < 0
    for theta, dof, sign in ((0.0, "W", 1), (90.0, "U", -1)):
        s = _one(theta=theta)
        v = G.mode_shape(s, G.frequencies(s, 1)[0])
        assert mp.sign(v[("b", dof)]) * mp.sign(v[("b", "psi")]) == sign


def test_triangle_free_is_the_pinned_one_plus_translations():
    # same members; pinning removes two rigid translations and keeps the rotation
    assert G.case_rigid_modes("triangle_free") == 3 and G.case_rigid_modes("triangle_pinned") == 1
    fr, pi = G.case_frequencies("triangle_free", 12), G.case_frequencies("triangle_pinned", 12)
    for k in range(10):                          # interlacing (two constraints)
        assert pi[k] <= fr[k] <= pi[k + 2]


# ----------------------------------------------------------------------- hub closed form
def test_hub_frequency_equation_is_the_determinant():
    for mu in (0, mp.mpf("0.5"), 7):
        for lam in H.rotational_lambdas(mu, 4):
            assert abs(H.determinant4(lam, mu)) < 1e-30 * mp.cosh(lam) ** 2
        # and its value elsewhere: det = 2 cosh(lam) * frequency_function
        assert _rel(H.determinant4(3, mu), 2 * mp.cosh(3) * H.frequency_function(3, mu)) < 1e-35


def test_hub_limits():
    pinned = H.rotational_lambdas(0, 3)
    assert all(abs(mp.tan(x) - mp.tanh(x)) < 1e-30 for x in pinned)
    clamped = H.rotational_lambdas(mp.mpf(10) ** 30, 2)
    assert _rel(clamped[0], mp.mpf("1.8751040687119611")) < 1e-16
    assert _rel(clamped[1], mp.mpf("4.6940911329741745")) < 1e-16


def test_hub_families_are_in_the_spacecraft_spectrum():
    fam = H.spacecraft_families(C.TRI_SPACECRAFT_HUB, n=3)
    f = G.case_frequencies("tri_spacecraft", 12)
    singles = fam["rotational"] + fam["axial"]
    singles = [w for w in singles if w <= f[-1]]
    assert len(singles) == 4                      # 2 rotational + 2 axial below f[11]
    for w in singles:                             # each once, to 40-digit bisection accuracy
        assert sum(1 for x in f if _rel(x, w) < 1e-24) == 1, w
    # every other root is double (the hub-translating pairs of the 3-fold symmetry)
    rest = [x for x in f if min(_rel(x, w) for w in singles) > 1e-20]
    i = 0
    while i + 1 < len(rest):
        assert _rel(rest[i], rest[i + 1]) < 1e-24
        i += 2


# ----------------------------------------------------------------------- OpenSees peer
@pytest.mark.skipif(not P.available(), reason=f"OpenSees peer: {P.why_unavailable()}")
def test_opensees_converged_matches_mp_graph_on_the_portal():
    ref = G.case_frequencies("two_bay_portal", 12)
    r = P.converged_frequencies(C.CASES["two_bay_portal"], 12)
    assert r.n_rigid == 0
    for x, e, w in zip(r.frequencies, r.errors, ref):
        w = float(w)
        assert abs(x - w) <= 2 * e + 1e-10 * w, (x, e, w)
        assert e < 2e-5 * w                       # and the estimate itself is small
    # the finest mesh converges from above (consistent mass: Rayleigh-Ritz)
    assert all(f >= float(w) * (1 - 1e-12) for f, w in zip(r.levels[64], ref))


@pytest.mark.skipif(not P.available(), reason=f"OpenSees peer: {P.why_unavailable()}")
def test_opensees_counts_the_rigid_modes_of_the_free_triangle():
    r = P.converged_frequencies(C.CASES["triangle_free"], 6, levels=(4, 8, 16, 32))
    assert r.n_rigid == 3
    ref = G.case_frequencies("triangle_free", 12)
    for x, e, w in zip(r.frequencies, r.errors, ref):
        assert abs(x - float(w)) <= 2 * e + 1e-10 * float(w)


@pytest.mark.slow
@pytest.mark.skipif(not P.available(), reason=f"OpenSees peer: {P.why_unavailable()}")
@pytest.mark.parametrize("name", sorted(C.CASES))
def test_opensees_converged_matches_mp_graph_on_every_case(name):
    ref = G.case_frequencies(name, 12)
    r = P.converged_frequencies(C.CASES[name], 12)
    assert r.n_rigid == C.CASES[name]["rigid"]
    for x, e, w in zip(r.frequencies, r.errors, ref):
        assert abs(x - float(w)) <= 2 * e + 1e-10 * float(w), (name, x, e, w)
