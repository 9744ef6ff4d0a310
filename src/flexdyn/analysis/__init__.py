"""Analyses of chains: functions taking a model and returning immutable results objects."""

from flexdyn.analysis.frequencies import NaturalFrequencies, natural_frequencies

__all__ = ["natural_frequencies", "NaturalFrequencies"]
