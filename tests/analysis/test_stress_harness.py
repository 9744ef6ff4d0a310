"""Stress harness: certified enclosures against an independent multiprecision reference.

Random planar chains -- Euler-Bernoulli and Timoshenko members (slender and stubby) of
lengths from 1e-4 to 1 of the total, point masses, rigid bodies with offset centres,
springs to ground, hinges, pins, supports, controlled joints (motor inertia, gear, flexible
shaft) and parallel elements with point elements anywhere in their branches -- are built
twice from the same random numbers: as flexdyn elements, and as plain tuples for
:mod:`tests.reference.mp_chain`, which shares no code with flexdyn (its own transfer
matrices, joint mechanics and parallel condensation, in 40+ digit mpmath).

Asserted, for every reported enclosure ``[lower, upper]`` of multiplicity ``m``: the
reference determinant (entire in omega) changes sign across it ``m`` times modulo 2 --
the true eigenvalue is inside (containment, not a tolerance); and it does not change
sign between consecutive enclosures (nothing skipped). The default run checks 203
different chains (200 of up to 12 elements, 3 of 50-200); ``make test-slow`` 5000 of up
to 24 (ten shards of 500, no two alike) and 20 of 300-2000, on other seeds.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, assume, given, settings, strategies as st

from flexdyn.analysis.frequencies import natural_frequencies
from flexdyn.errors import ModelError, NumericalError
from flexdyn.model import (Beam, Chain, Controller, GroundSpring, Hinge, Joint, Parallel, Pin,
                           PointMass, RigidBody, Support, TimoshenkoBeam)
from tests.reference import mp_chain

BCS = ["clamped", "free", "pinned", "sliding"]


def _member(rnd, L):
    EI = 0.5 + 2.0 * rnd.random()
    rhoA = 0.5 + 2.0 * rnd.random()
    if rnd.random() < 0.3:
        # Timoshenko: slender (kGA L^2/EI ~ 1e4) or stubby (~ 30)
        ratio = 10 ** rnd.uniform(1.5, 4.0)
        kGA = ratio * EI / L**2
        rhoI = rhoA * (EI / kGA) * rnd.uniform(0.2, 2.0)
        return (TimoshenkoBeam(length=L, EI=EI, kGA=kGA, mass_per_length=rhoA,
                               rotary_inertia_per_length=rhoI),
                ("timo", L, EI, kGA, rhoA, rhoI))
    return Beam(length=L, EI=EI, mass_per_length=rhoA), ("beam", L, EI, rhoA)


def _point(rnd, scale_m, scale_L, in_branch=False):
    r = rnd.random()
    if r < 0.25:
        m, J = scale_m * rnd.uniform(0.05, 1.0), scale_m * scale_L**2 * rnd.uniform(0.0, 0.1)
        return PointMass(mass=m, inertia=J), ("mass", m, J)
    if r < 0.4:
        k, kr = 10 ** rnd.uniform(-1, 3), 10 ** rnd.uniform(-2, 2)
        return GroundSpring(k=k, k_rot=kr), ("spring", k, kr)
    if r < 0.55:
        m = scale_m * rnd.uniform(0.05, 0.5)
        Jcg = m * scale_L**2 * rnd.uniform(0.0, 0.05)
        L = scale_L * rnd.uniform(0.0, 0.2)
        cg = L * rnd.uniform(-0.5, 1.5)
        return RigidBody(mass=m, inertia_cg=Jcg, length=L, cg=cg), ("rigid", m, Jcg, L, cg)
    if r < 0.7:
        k = 10 ** rnd.uniform(-1, 3)
        return Hinge(k_rot=k), ("hinge", k)
    if r < 0.85 or in_branch:
        kp = 10 ** rnd.uniform(0, 3)
        Jm = 10 ** rnd.uniform(-4, -1) if rnd.random() < 0.7 else 0.0
        n = rnd.uniform(1.0, 10.0)
        ks = 10 ** rnd.uniform(1, 4) if rnd.random() < 0.5 else None
        j = Joint(controller=Controller.pid(kp=kp), to="link", motor_inertia=Jm, gear_ratio=n,
                  shaft_stiffness=ks if ks is not None else math.inf)
        return j, ("joint", "link", kp, Jm, n, ks)
    if r < 0.93:
        return Pin(), ("pin",)
    return Support(), ("support",)


def build(rnd, n_members, *, parallel=True):
    """A random chain as (flexdyn Chain, mp reference description)."""
    lengths = np.array([10 ** rnd.uniform(-4, 0) for _ in range(n_members)])
    lengths = lengths / lengths.sum()
    els, ref = [], []
    for i, L in enumerate(lengths):
        if parallel and rnd.random() < 0.06:
            branches, rbranches = [], []
            for _ in range(2):
                b, rb = [], []
                # point elements before, between and after the branch's members
                parts = [float(L * f) for f in np.diff(np.sort(
                    np.concatenate([[0.0, 1.0], [rnd.random()]])))]
                for pl in parts:
                    if rnd.random() < 0.5:
                        e, re = _point(rnd, L, L, in_branch=True)
                        b.append(e)
                        rb.append(re)
                    e, re = _member(rnd, pl)
                    b.append(e)
                    rb.append(re)
                if rnd.random() < 0.4:
                    e, re = _point(rnd, L, L, in_branch=True)
                    b.append(e)
                    rb.append(re)
                branches.append(b)
                rbranches.append(rb)
            els.append(Parallel(branches=branches))
            ref.append(("parallel", rbranches))
        else:
            e, re = _member(rnd, float(L))
            els.append(e)
            ref.append(re)
        if i < n_members - 1 and rnd.random() < 0.4:
            e, re = _point(rnd, float(L) * 2, float(L))
            els.append(e)
            ref.append(re)
    left, right = rnd.choice(BCS), rnd.choice(BCS)
    if left == "free" and right == "free" and rnd.random() < 0.5:
        right = "clamped"
    return Chain(els, left=left, right=right), (left, right, ref)


#: refusals seen (an honest "numerical trouble" is allowed, a wrong number is not)
REFUSED = []


def check(chain, ref, count):
    try:
        res = natural_frequencies(chain, count=count)
    except NumericalError as exc:     # honest refusal is allowed, a wrong number is not
        REFUSED.append(str(exc))
        return None
    lo, hi, m = res.lower, res.upper, res.multiplicity
    signs = {}

    def sign(x):         # each point's reference sign once (it is the costly part)
        x = float(x)
        if x not in signs:
            signs[x] = mp_chain.sign(ref, x)
        return signs[x]

    if len(lo):         # no root between (almost) zero and the first enclosure
        assert sign(lo[0] * 1e-3) == sign(lo[0]), \
            (lo[0], "root skipped below the first enclosure")
    i = 0
    prev_upper = None
    while i < len(lo):
        k = int(m[i])
        a, b = lo[i], hi[i]
        sa, sb = sign(a), sign(b)
        assert sa != 0 and sb != 0
        assert sa * sb == (-1) ** k, (i, a, b, k, "reference root not inside the enclosure")
        if prev_upper is not None:
            assert sign(prev_upper) == sa, (i, prev_upper, a, "root skipped")
        prev_upper = b
        i += k
    return res


def _run(seed, n, count, parallel=True):
    import random

    rnd = random.Random(seed)
    try:
        chain, ref = build(rnd, n, parallel=parallel)
    except ModelError:
        return None          # an invalid random chain (e.g. a pin at a free end)
    return check(chain, ref, count)


# a failing example is named by its seed; shrinking long chains costs minutes
NO_SHRINK = (Phase.explicit, Phase.reuse, Phase.generate)


def test_enclosures_contain_the_reference():
    """200 different chains of up to 12 elements."""
    assert _distinct(200, seeds=(0, 10**9), n_max=12, count_max=6) == 200


@settings(max_examples=3, deadline=None, suppress_health_check=[HealthCheck.too_slow],
          derandomize=True, phases=NO_SHRINK)
@given(seed=st.integers(0, 10**9), n=st.integers(50, 200))
def test_long_chains_contain_the_reference(seed, n):
    _run(seed, n, 4, parallel=False)


def _distinct(examples, *, seeds, n_max, count_max, offset=0):
    """``examples`` different random chains of 1 to ``n_max`` elements checked (their
    lowest 1 to ``count_max`` frequencies); returns how many were.

    A chain is its ``(seed, n)``: a pair drawn again (hypothesis repeats some: about a
    third of 500 draws), an invalid random chain and an honest refusal do not count
    (``assume``). The chain's random generator gets ``seed + offset``."""
    seen, checked = set(), []

    @settings(max_examples=examples, deadline=None, derandomize=True, phases=NO_SHRINK,
              database=None, suppress_health_check=[HealthCheck.too_slow,
                                                    HealthCheck.filter_too_much])
    @given(seed=st.integers(*seeds), n=st.integers(1, n_max), count=st.integers(1, count_max))
    def run(seed, n, count):
        assume((seed, n) not in seen)
        res = _run(seed + offset, n, count)
        seen.add((seed, n))
        assume(res is not None)
        checked.append((seed, n))

    run()
    return len(checked)


@pytest.mark.slow
@pytest.mark.parametrize("shard", range(10))
def test_enclosures_contain_the_reference_slow(shard):
    """5000 different chains of up to 24 elements, in ten shards of 500 so that `make
    test-slow` spreads them over its workers (about one CPU hour in all: 300-410 s a shard,
    all ten passed at 8a5fa98 in 30.5 minutes on two cores)."""
    assert _distinct(500, seeds=(10**9 + 1, 2 * 10**9), n_max=24, count_max=8,
                     offset=shard * 10**9) == 500


@pytest.mark.slow
@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow],
          derandomize=True, phases=NO_SHRINK, database=None)
@given(seed=st.integers(10**9 + 1, 2 * 10**9), n=st.integers(300, 2000))
def test_long_chains_contain_the_reference_slow(seed, n):
    """20 chains of 300 to 2000 elements."""
    _run(seed, n, 4, parallel=False)


@pytest.mark.parametrize("to", ["link", "ground"])
def test_a_joint_with_a_flexible_shaft_keeps_its_motor_mode(to):
    """Motor inertia behind a shaft: held at the joint, the motor vibrates at
    ``omega_p^2 = (kp + ks / n^2) / Jm`` (39.4 rad/s here), a natural frequency of the
    network behind ``Z`` that the count must include (its ``J0``); without it every mode
    above omega_p was missed (seed 139 of the long harness found it)."""
    kp, Jm, n, ks = 10.0, 0.01, 3.0, 50.0
    joint = Joint(controller=Controller.pid(kp=kp), to=to, motor_inertia=Jm, gear_ratio=n,
                  shaft_stiffness=ks)
    beam = Beam(length=0.5, EI=1.0, mass_per_length=1.0)
    if to == "link":
        chain = Chain([beam, joint, beam], left="clamped", right="free")
        ref = ("clamped", "free", [("beam", 0.5, 1.0, 1.0), ("joint", "link", kp, Jm, n, ks),
                                   ("beam", 0.5, 1.0, 1.0)])
    else:
        chain = Chain([joint, beam, beam], left="pinned", right="free")
        ref = ("pinned", "free", [("joint", "ground", kp, Jm, n, ks), ("beam", 0.5, 1.0, 1.0),
                                  ("beam", 0.5, 1.0, 1.0)])
    res = check(chain, ref, 6)
    assert res.omega[-1] > 2 * math.sqrt((kp + ks / n**2) / Jm)


@pytest.mark.parametrize("where", ["after", "before"])
def test_a_ground_spring_inside_a_parallel_branch_restrains_the_chain(where):
    """A free-free beam with a parallel element whose second branch holds a ground spring:
    one rigid-body mode (rotation about the spring), not two; the frequencies are the
    reference's (seed 1_106_400_224 of the slow harness found the spring ignored: a
    certified spectrum that skipped its lowest mode)."""
    k = 3.0
    b = Beam(length=1.0, EI=1.0, mass_per_length=1.0)
    g = GroundSpring(k=k, k_rot=0.0)
    branch = [b, g] if where == "after" else [g, b]
    chain = Chain([b, Parallel(branches=[[b], branch])], left="free", right="free")
    rb, rg = ("beam", 1.0, 1.0, 1.0), ("spring", k, 0.0)
    ref = ("free", "free", [rb, ("parallel", [[rb], [rb, rg] if where == "after" else [rg, rb]])])
    assert chain.rigid_body_modes() == 1
    res = check(chain, ref, 4)
    assert res is not None and res.rigid_body_modes == 1


@pytest.mark.parametrize("left, right", [("pinned", "free"), ("free", "pinned")])
def test_branches_whose_lengths_add_up_differently_keep_the_rigid_body_mode(left, right):
    """A pinned-free chain with a parallel element of two two-member branches of equal
    length: it turns about its pin (one rigid-body mode).
    The branches' lengths, summed from the chain's start, differ in the last bit
    (0.569532962166824 + 0.3578112847766043 + 0.0699798487199012 vs + 0.2405578807368595
    + 0.187233252759646: 1.1e-16), and that bit, taken as a kinematic constraint, removed
    the mode: no count near zero matched 0 rigid-body modes and the chain was refused
    (8 of the 67 refusals among 1173 random chains of the slow harness's kind, seed
    1_399_675_762 among them). Against the independent reference: containment."""
    L0, a1, a2, c1, c2 = (0.569532962166824, 0.3578112847766043, 0.0699798487199012,
                          0.2405578807368595, 0.187233252759646)
    assert (L0 + a1) + a2 != (L0 + c1) + c2            # the case needs the last bit
    beam = lambda L: Beam(length=L, EI=1.0, mass_per_length=1.0)  # noqa: E731
    rb = lambda L: ("beam", L, 1.0, 1.0)  # noqa: E731
    chain = Chain([beam(L0), Parallel(branches=[[beam(a1), beam(a2)], [beam(c1), beam(c2)]]),
                   beam(0.4)], left=left, right=right)
    ref = (left, right, [rb(L0), ("parallel", [[rb(a1), rb(a2)], [rb(c1), rb(c2)]]),
                             rb(0.4)])
    assert chain.rigid_body_modes() == 1
    res = check(chain, ref, 4)
    assert res is not None and res.rigid_body_modes == 1


@pytest.mark.parametrize("left", ["sliding", "pinned"])
@pytest.mark.parametrize("kind", ["timo", "beam"])
def test_a_short_stiff_member_at_a_sliding_or_pinned_end_keeps_its_digits(left, kind):
    """A member of 1e-4 of the chain at a sliding or pinned end (stiffness ``EI/h^3`` about
    1e12, ``kGA/h`` 1e11) was condensed in stiffness form against the motion the end
    allows, and the digits of the result went with it: enclosures 5e-2 wide at a sliding
    end (the first frequency 9e-5 off, inside them), 7e-8 at a pinned one. The first
    member now enters by its transfer matrix (``SweepState.member_transfer_start``).
    Reference: the independent multiprecision determinant (containment); and the
    enclosures below 1e-8 (measured 3.7e-13 and 4e-9)."""
    L, EI, rhoA = 1e-4, 1.5, 1.0
    if kind == "timo":
        kGA = 1e3 * EI / L**2
        rhoI = rhoA * EI / kGA
        first = TimoshenkoBeam(length=L, EI=EI, kGA=kGA, mass_per_length=rhoA,
                               rotary_inertia_per_length=rhoI)
        rfirst = ("timo", L, EI, kGA, rhoA, rhoI)
    else:
        first, rfirst = Beam(length=L, EI=EI, mass_per_length=rhoA), ("beam", L, EI, rhoA)
    chain = Chain([first, Beam(length=1.0, EI=1.0, mass_per_length=1.0)], left=left,
                  right="pinned")
    res = check(chain, (left, "pinned", [rfirst, ("beam", 1.0, 1.0, 1.0)]), 4)
    assert res is not None and len(res.omega) == 4
    assert res.max_relative_uncertainty < 1e-8


def test_a_search_that_finds_no_certain_count_near_zero_says_so():
    """A harness chain (seed 211, 20 elements, a parallel element of 2e-4 of the chain)
    whose counts near zero are uncertain below every point where they are certain: the
    search for a low bound went down from certain counts and up from uncertain ones for
    its 40 counts, then blamed an inconsistency with the kinematics (``inconsistent-count``,
    "check for extremely soft springs"). It is uncertainty: refused as such, or solved
    (containment) once the parallel element is handled better."""
    import random

    chain, ref = build(random.Random(211), 20)
    before = len(REFUSED)
    res = check(chain, ref, 4)
    if res is None:
        assert len(REFUSED) == before + 1
        assert REFUSED[-1].startswith("uncertain-count: the count near zero frequency "
                                      "cannot be certified: no count below"), REFUSED[-1]


@pytest.mark.parametrize("left, rigid", [("clamped", 0), ("pinned", 1)])
def test_a_short_parallel_element_of_stiff_members_is_certified(left, rigid):
    """A parallel element of 1e-4 of the chain (stubby Timoshenko members, ``kGA L^2/EI =
    30``; a point mass and a joint with motor inertia in the second branch) between two
    beams: in stiffness form its branches' Schur complements cancel (``EI/h^3`` about
    1e12) and no count near zero was certain -- the chain was refused. By its transfer
    matrix (:mod:`flexdyn.tmm.short_parallel`) it is certified, containment against the
    independent reference, enclosures below 1e-6 relative (measured 1.9e-8 clamped, 3.3e-10
    pinned)."""
    h = 1e-4

    def timo(L):
        return (TimoshenkoBeam(length=L, EI=1.0, kGA=30.0 / L**2, mass_per_length=1.0,
                               rotary_inertia_per_length=1e-9),
                ("timo", L, 1.0, 30.0 / L**2, 1.0, 1e-9))

    def beam(L):
        return Beam(length=L, EI=1.0, mass_per_length=1.0), ("beam", L, 1.0, 1.0)

    mass = (PointMass(mass=1e-4, inertia=1e-12), ("mass", 1e-4, 1e-12))
    joint = (Joint(controller=Controller.pid(kp=5.0), to="link", motor_inertia=1e-3,
                   gear_ratio=3.0), ("joint", "link", 5.0, 1e-3, 3.0, None))
    branches = [[timo(0.4 * h), beam(0.6 * h)], [mass, beam(0.5 * h), joint, timo(0.5 * h)]]
    (a, ra), (b, rb) = beam(0.6), beam(0.4)
    chain = Chain([a, Parallel(branches=[[e for e, _ in br] for br in branches]), b],
                  left=left, right="free")
    ref = (left, "free", [ra, ("parallel", [[r for _, r in br] for br in branches]), rb])
    res = check(chain, ref, 4)
    assert res is not None and res.rigid_body_modes == rigid
    assert res.max_relative_uncertainty < 1e-6


def test_a_short_parallel_element_at_a_sliding_start_is_certified():
    """A harness chain (seed 1_554_008_032, 15 elements) that begins, at a sliding end, with
    a parallel element of 2e-4 of the chain (stiff Timoshenko members, joints with motor
    inertia and a flexible shaft, point masses): refused while the element entered only
    from the station's full displacements; entered like a first member (its transfer
    matrix against the motion the end allows) it was certified but 93% wide, because the
    uncertified counts, still in stiffness form, put the first mode at 1.95 instead of
    2.05 rad/s. Containment against the reference, enclosure below 1e-6 (measured
    1.8e-10)."""
    res = _run(1_554_008_032, 15, 1)
    assert res is not None and res.max_relative_uncertainty < 1e-6


#: two chains of the slow harness (shards 0 and 2) whose counts were certain at no
#: frequency (a parallel element of about 2e-3 of the chain: branch members of 5e-6 to
#: 1.5e-3 with kGA up to 5e10, condensed in stiffness form); since the short parallel
#: element enters certified counts by its transfer matrix (:mod:`flexdyn.tmm.short_parallel`)
#: they are certified
NOWHERE_CERTAIN = [(1_375_978_267, 13, 0), (3_103_512_931, 22, 1)]


@pytest.mark.parametrize("seed, n, rigid", NOWHERE_CERTAIN)
def test_chains_whose_counts_were_nowhere_certain_are_certified(seed, n, rigid):
    """Containment against the independent reference, the rigid-body modes from the
    kinematics."""
    import random

    chain, ref = build(random.Random(seed), n)
    assert chain.program.rigid_body_modes() == rigid
    res = check(chain, ref, 3)
    assert res is not None and res.rigid_body_modes == rigid


@pytest.mark.parametrize("seed, n, rigid", NOWHERE_CERTAIN)
def test_a_chain_whose_count_is_nowhere_certain_is_refused_after_a_few_counts(seed, n, rigid):
    """The same chains with every count reported uncertain (as they were): the search for
    a low bound climbed by factors of four while each count cost more (31 s at 4.5e5
    rad/s, where the count was 2167), for hours. It stops once the count it cannot
    certify is past the first few modes: an honest refusal after at most 24 counts
    (measured 14 for both -- the old climb took up to 40, each dearer). The reference
    confirms the modes below the point where it stopped: its determinant changes sign
    below it."""
    import random

    chain, ref = build(random.Random(seed), n)
    prog = chain.program
    calls = []
    original = type(prog).count_below

    def counted(self, w, **kw):
        calls.append(w)
        assert len(calls) <= 24, "the low-bound search does not stop"
        out = original(self, w, **kw)
        if not kw.get("certify"):
            return out
        return (out[0], np.zeros_like(out[1])) + tuple(np.full_like(o, np.inf, dtype=float)
                                                       for o in out[2:])

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(type(prog), "count_below", counted)
        with pytest.raises(NumericalError) as info:
            natural_frequencies(chain, count=3)
    assert info.value.status == "uncertain-count", len(calls)
    assert prog.rigid_body_modes() == rigid
    stop = float(np.ravel(calls[-1])[0])
    assert mp_chain.sign(ref, stop * 1e-3) != mp_chain.sign(ref, stop) or \
        mp_chain.sign(ref, stop / 2) != mp_chain.sign(ref, stop)
