"""Transfer-matrix / dynamic-stiffness core (batched over the Laplace variable).

Conventions (used everywhere in flexdyn, documented once here)
---------------------------------------------------------------
Planar bending in the x-z plane, x along the arm from the left end.

* State at a cut: ``z = [w, psi, M, V]`` -- transverse deflection ``w`` (m, positive
  +z), cross-section rotation ``psi`` (rad; equals ``dw/dx`` for Euler-Bernoulli),
  bending moment ``M = EI dpsi/dx`` (N m) and shear force ``V = kGA (dw/dx - psi)``
  (N; ``V = -EI d3w/dx3`` for Euler-Bernoulli).
* Field equations of a uniform member, Laplace variable ``s``::

      w'   = psi + V / kGA
      psi' = M / EI
      M'   = rhoI s^2 psi - V
      V'   = rhoA s^2 w

  so ``EI w'''' + rhoA s^2 w = 0`` in the Euler-Bernoulli limit.
* A force ``F`` (+z) applied at a station makes ``V`` jump by ``-F``; a couple ``C``
  (positive in the sense of ``psi``) makes ``M`` jump by ``-C``. Hence a point mass
  ``m`` gives ``V+ = V- + m s^2 w`` and a ground spring ``k`` gives ``V+ = V- + k w``.
* Forces applied *on* a member at its ends, work-conjugate to
  ``u = [w_a, psi_a, w_b, psi_b]``, are ``p = [-V_a, -M_a, V_b, M_b]``; the member's
  dynamic stiffness ``D(s)`` is the symmetric 4x4 matrix with ``p = D u``.
* Batch axis first: arrays of shape ``(n_s, 4, 4)`` (or ``(n_members, n_s, 4, 4)``).

Undamped natural frequencies use ``s = i omega`` so every matrix is real symmetric;
the Wittrick-Williams count then gives the number of natural frequencies below
``omega`` exactly (see :mod:`flexdyn.tmm.sweep`).
"""

from flexdyn.tmm.laplace import Laplace

__all__ = ["Laplace"]
