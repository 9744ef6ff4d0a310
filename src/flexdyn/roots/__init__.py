"""Certified root finding: real eigenvalues by counting, complex eigenvalues by the argument principle."""

from flexdyn.roots.real import Bracket, bisect_by_count

__all__ = ["Bracket", "bisect_by_count"]
