"""Worked cases of Gans (2015), *Mechanical Systems*, reproduced with flexdyn.

Values, parameters and the book's misprints: ``docs/sources.md`` (Gans 2015).
Each case is a function returning a :class:`~flexdyn.cases.gans.result.CaseResult`
(key numbers, figure makers, underlying results); ``flexdyn case NAME`` prints the
numbers and writes the figures.

Modules: :mod:`.systems` (plants S1–S4 from their energies), :mod:`.servo_maglev` (S1, S2),
:mod:`.crane` (S3, S4, §9.3, §10.3.3), :mod:`.vibration` (building, accelerometer chain,
quarter car, pendulums), :mod:`.chain3` (computed torque).
"""

from __future__ import annotations

import importlib

__all__ = ["CASES", "case_names", "run_case"]

#: name -> (module, function, one-line description)
CASES = {
    "servo": ("servo_maglev", "servo_case",
              "S1 servo: motor data, Ex. 8.5 move, Ex. 9.1 observer, Ex. 10.1 tracking"),
    "maglev": ("servo_maglev", "maglev_case",
               "S2 magnetic suspension: Ex. 3.16, Table 8.2, Ex. 8.6, Ex. 11.2"),
    "crane-move": ("crane", "crane_move_case",
                   "S3 crane: Table 3.1 eigenvalues, 5 m move with/without tanh limiting"),
    "inverted-pendulum": ("crane", "inverted_pendulum_case",
                          "S4 inverted pendulum on a cart: Ex. 8.7 strategies A, B, C"),
    "crane-observer": ("crane", "crane_observer_case",
                       "§9.3 high-inductance crane with a position observer"),
    "crane-quintic": ("crane", "crane_quintic_case",
                      "§10.3.3 crane tracking a quintic move by reference input"),
    "building": ("vibration", "building_case", "ten-storey building, Tables 4.2 and 4.3"),
    "accelerometer": ("vibration", "accelerometer_case",
                      "four-DOF chain with an accelerometer, Table 5.1"),
    "quarter-car": ("vibration", "quarter_car_case", "quarter car eigenvalues and FRF"),
    "double-pendulum": ("vibration", "double_pendulum_case",
                        "double pendulum modes, Ex. 6.10, nonlinear vs linear"),
    "triple-pendulum": ("vibration", "triple_pendulum_case", "triple pendulum modes"),
    "three-link": ("chain3", "three_link_case",
                   "planar three-link chain, computed torque (Ex. 11.4, 11.6)"),
}


def case_names() -> list[str]:
    """Names accepted by :func:`run_case` and ``flexdyn case``."""
    return list(CASES)


def run_case(name: str):
    """Compute a case by name; raises :class:`~flexdyn.errors.InputError` for unknown names."""
    from flexdyn.errors import InputError

    if name not in CASES:
        raise InputError(f"unknown case '{name}' (flexdyn case --list shows: "
                         f"{', '.join(CASES)})", item="case")
    module, func, _ = CASES[name]
    return getattr(importlib.import_module(f"flexdyn.cases.gans.{module}"), func)()
