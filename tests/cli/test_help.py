"""``flexdyn --help`` and every subcommand's ``--help`` explain every option.

Bug caught: an option added without a help text (``--json``, ``--normalize``, impulse's
``--input``/``--output``/``--plot`` had none), a top description that is not a sentence."""

import argparse
import subprocess
import sys

import pytest

from flexdyn.cli import build_parser


def _subparsers():
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices


def test_top_description_is_a_sentence():
    desc = build_parser().description
    assert desc[0].isupper() or desc.startswith("flexdyn ")
    assert desc.endswith(".") and len(desc.split()) >= 8, desc
    assert "``" not in desc


@pytest.mark.parametrize("name", sorted(_subparsers()))
def test_every_option_has_a_help_text(name):
    parser = _subparsers()[name]
    missing = [a.option_strings or [a.dest] for a in parser._actions
               if not isinstance(a, argparse._HelpAction) and not (a.help and a.help.strip())]
    assert not missing, f"flexdyn {name}: options without help: {missing}"


def test_help_runs_and_lists_the_frame_quantities():
    r = subprocess.run([sys.executable, "-m", "flexdyn", "frf", "--help"], capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 0
    text = " ".join(r.stdout.split())
    assert "N, Vy, Vz, T, My, Mz" in text and "u, w, psi, N, V, M" in text
