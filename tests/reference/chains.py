"""Random chains for property tests and cross-checks (seeded, reproducible)."""

import random

from flexdyn.model import (Beam, Chain, GroundSpring, Hinge, Pin, PointMass, RigidBody,
                           Support, TimoshenkoBeam)


def random_chain(seed, *, n=20, left="clamped", right="free", timoshenko=False,
                 releases=True):
    """``n`` members with random point elements, releases and rigid bodies between."""
    rnd = random.Random(seed)
    els = []
    for i in range(n):
        length = 0.05 + 0.05 * rnd.random()
        if timoshenko and rnd.random() < 0.5:
            els.append(TimoshenkoBeam(length=length, EI=1 + rnd.random(),
                                      kGA=200 + 100 * rnd.random(),
                                      mass_per_length=1 + rnd.random(),
                                      rotary_inertia_per_length=0.002))
        else:
            els.append(Beam(length=length, EI=1 + rnd.random(), mass_per_length=1 + rnd.random()))
        if i == n - 1:
            break
        r = rnd.random()
        if r < 0.15:
            els.append(PointMass(mass=0.2, inertia=0.01))
        elif r < 0.25 and releases:
            els.append(Support())
        elif r < 0.35 and releases:
            els.append(Pin())
        elif r < 0.45:
            els.append(Hinge(k_rot=20.0))
        elif r < 0.5:
            els.append(RigidBody(mass=0.3, inertia_cg=0.01, length=0.05, cg=0.02))
        elif r < 0.55:
            els.append(GroundSpring(k=100.0, k_rot=1.0))
    return Chain(els, left=left, right=right)
