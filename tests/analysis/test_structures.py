"""Certified frequencies of branched and closed-loop structures against independent references.

References (none shares code with flexdyn):

* ``tests/reference/mp_graph.py`` -- 40-digit exact dynamic stiffness of planar frame
  graphs with its own Wittrick-Williams count (closed-form member stiffness and
  clamped-clamped counts, mp LDL^T): containment of every reference frequency in
  flexdyn's enclosure, values to 1e-12, rigid-body modes;
* ``tests/reference/hub_beam.py`` -- the closed-form rotational family of a hub with
  three appendages (each a beam pinned at the hub with a third of the hub inertia) and
  the axial family (clamped-free rods), to 1e-12 (issue 14's acceptance);
* ``tests/reference/opensees_peer.py`` -- OpenSees (elasticBeamColumn, consistent mass),
  8..64 elements per member with Richardson extrapolation: agreement to its own error
  estimate;
* ``tests/reference/mp_frame.py``-style chains: the chain form of the same model
  (flexdyn's chain sweeps) to 1e-14 (a chain is the special case of a path graph).

Bugs caught: a member rotated the wrong way (the portal's sway modes move), a loop tied
with the wrong sign, a rigid-body mode missed by the kinematics, a node's point inertia
on the wrong DOF, a pivot's sign wrong at a double root of the symmetric spacecraft.
"""

from __future__ import annotations

import mpmath as mp
import numpy as np
import pytest

from flexdyn.analysis import natural_frequencies
from flexdyn.model import Angle, Beam, Chain
from flexdyn.model.structure_file import structure_from_dict
from tests.reference import graph_cases as gc
from tests.reference import hub_beam, mp_graph, opensees_peer

N = 10


def structure_of(name):
    """The flexdyn structure for ``graph_cases.CASES[name]`` (its plain data)."""
    case = gc.case(name)
    members = [{"from": a, "to": b, "direction_deg": float(th),
                "elements": [{"type": "beam", "length": float(L), "EI": float(EI),
                              "EA": float(EA), "mass_per_length": float(rho)}]}
               for a, b, th, L, EA, EI, rho in case["members"]]
    nodes = {n: {k: float(v) for k, v in d.items()} for n, d in case["nodes"].items()}
    if "origin" in case:              # positions follow from the first node listed
        first = case["origin"][0]
        nodes = {first: nodes.pop(first), **nodes}
    return structure_from_dict({"name": name, "nodes": nodes, "members": members,
                                "supports": case["supports"]})


@pytest.mark.parametrize("name", sorted(gc.CASES))
def test_enclosures_contain_the_40_digit_reference(name):
    s = structure_of(name)
    f = natural_frequencies(s, count=N)
    ref = mp_graph.case_frequencies(name, N)
    assert f.rigid_body_modes == mp_graph.case_rigid_modes(name) == gc.CASES[name]["rigid"]
    for k, r in enumerate(ref):
        assert mp.mpf(f.lower[k]) <= r <= mp.mpf(f.upper[k]), (k, f.lower[k], r, f.upper[k])
    np.testing.assert_allclose(f.omega, [float(r) for r in ref], rtol=1e-12)
    # multiplicities: the reference repeats coincident roots as flexdyn does
    more = mp_graph.case_frequencies(name, N + 3)
    assert list(f.multiplicity) == [sum(1 for q in more if abs(q / r - 1) < 1e-20)
                                    for r in ref]


def test_spacecraft_contains_the_hub_beam_families():
    """Issue 14: each appendage a beam pinned at the hub with a third of its inertia
    (rotational family), and the appendages stretching alike (axial family), to 1e-12;
    three rigid-body modes."""
    s = structure_of("tri_spacecraft")
    fam = hub_beam.spacecraft_families(gc.TRI_SPACECRAFT_HUB, n=4)
    top = float(fam["rotational"][-1]) * 1.001
    f = natural_frequencies(s, omega_max=top)
    assert f.rigid_body_modes == 3
    for w in fam["rotational"] + fam["axial"]:
        k = int(np.argmin(np.abs(f.omega - float(w))))
        assert abs(f.omega[k] / float(w) - 1) < 1e-12
        assert mp.mpf(f.lower[k]) <= w <= mp.mpf(f.upper[k])
        assert f.multiplicity[k] == 1        # the symmetric families are simple


@pytest.mark.skipif(not opensees_peer.available(), reason=str(opensees_peer.why_unavailable()))
@pytest.mark.parametrize("name", ["two_bay_portal", "triangle_pinned", "tri_spacecraft",
                                  "two_bay_portal_roller_x"])
def test_agrees_with_converged_opensees(name):
    """OpenSees' converged values (8..64 elements per member, Richardson) agree with
    flexdyn within OpenSees' own error estimate (x4, and at least 1e-9)."""
    s = structure_of(name)
    f = natural_frequencies(s, count=8)
    os = opensees_peer.converged_frequencies(gc.case(name), n_modes=8)
    assert os.n_rigid == f.rigid_body_modes
    for w, o, e in zip(f.omega, os.frequencies, os.errors):
        assert abs(o / w - 1) <= max(4.0 * e, 1e-9), (w, o, e)


@pytest.mark.parametrize("name", sorted(gc.MP_FRAME_ITEMS))
def test_chain_cases_give_the_chain_form_to_1e_14(name):
    """The clamped-free chains of ``graph_cases`` in the chain form: a corner ``+theta``
    of mp_frame adds ``+theta`` to the direction (from +x toward +z), which is a chain
    ``angle`` of ``-theta`` (right-handed about y; see README, the sense of turns)."""
    els = []
    for it in gc.MP_FRAME_ITEMS[name]:
        if it[0] == "member":
            L, EA, EI, rho = it[1:]
            els.append(Beam(length=L, EI=EI, EA=EA, mass_per_length=rho))
        else:
            els.append(Angle(angle_deg=-it[1]))
    case = gc.case(name)
    th0 = case["members"][0][2]
    if th0:
        els.insert(0, Angle(angle_deg=-th0))
    ch = Chain(els, left="clamped", right="free", state="planar_frame")
    f1 = natural_frequencies(ch, count=N)
    f2 = natural_frequencies(structure_of(name), count=N)
    np.testing.assert_allclose(f2.omega, f1.omega, rtol=1e-14)


@pytest.mark.parametrize("name, inp, out", [("tri_spacecraft", "a:w", "b:w"),
                                            ("triangle_pinned", "b:u", "c:psi"),
                                            ("two_bay_portal", "top0:u", "top2:w")])
def test_node_frf_against_the_40_digit_dynamic_stiffness(name, inp, out):
    """H = (K(omega)^-1)[out, in] of the reference's assembled exact dynamic stiffness
    (its DOFs U, W, psi are flexdyn's u, w, psi), at frequencies between resonances."""
    from flexdyn.analysis.structure import node_response

    s = structure_of(name)
    f = natural_frequencies(s, count=4)
    omega = np.concatenate([[0.37 * f.omega[0]], 0.5 * (f.omega[:-1] + f.omega[1:]) * 1.013])
    h = node_response(s, input=inp, output=out, omega=omega).response
    name_of = {"u": "U", "w": "W", "psi": "psi"}
    for w, hk in zip(omega, h):
        with mp.workdps(40):
            K, labels = mp_graph.dynamic_stiffness(gc.case(name), w)
            i = labels.index((inp.split(":")[0], name_of[inp.split(":")[1]]))
            o = labels.index((out.split(":")[0], name_of[out.split(":")[1]]))
            e = mp.matrix(len(labels), 1)
            e[i] = 1
            ref = mp.lu_solve(K, e)[o]
        assert abs(hk.real - float(ref)) <= 1e-11 * abs(float(ref)) + 1e-300, (w, hk, ref)
        assert hk.imag == 0.0


def spatial_structure_of(name):
    """The flexdyn spatial structure for ``graph_cases.SPATIAL_CASES[name]``."""
    case = gc.spatial_case(name)
    members = []
    for a, b, d, L, EA, GJ, EIy, EIz, rho, rip, roll in case["members"]:
        members.append({"from": a, "to": b, "direction": [float(x) for x in d],
                        "roll_deg": float(roll),
                        "elements": [{"type": "beam", "length": float(L), "EI": float(EIy),
                                      "EI_z": float(EIz), "EA": float(EA), "GJ": float(GJ),
                                      "mass_per_length": float(rho),
                                      "polar_inertia_per_length": float(rip)}]})
    nodes = {}
    for n, dd in case["nodes"].items():
        spec = {}
        if "mass" in dd:
            spec["mass"] = float(dd["mass"])
        if "inertia" in dd:
            J = dd["inertia"]
            spec["inertia"] = [float(x) for x in J] if isinstance(J, (tuple, list)) else float(J)
        nodes[n] = spec
    return structure_from_dict({"name": name, "state": "spatial", "nodes": nodes,
                                "members": members, "supports": case["supports"]})


@pytest.mark.parametrize("name", sorted(gc.SPATIAL_CASES))
def test_spatial_enclosures_contain_the_40_digit_reference(name):
    """Space frames (skew member with roll, a tripod with anisotropic inertia, the portal
    and the spacecraft in space) against ``tests/reference/mp_graph3d.py``."""
    from tests.reference import mp_graph3d

    s = spatial_structure_of(name)
    f = natural_frequencies(s, count=N)
    case = gc.spatial_case(name)
    ref = mp_graph3d.frequencies(case, N)
    assert f.rigid_body_modes == mp_graph3d.rigid_modes(case) == case["rigid"]
    for k, r in enumerate(ref):
        assert mp.mpf(f.lower[k]) <= r <= mp.mpf(f.upper[k]), (k, f.lower[k], r, f.upper[k])
    np.testing.assert_allclose(f.omega, [float(r) for r in ref], rtol=1e-12)
