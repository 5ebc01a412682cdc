"""The command table: every ``crlb`` command, its family module and the two functions behind it.

A command is a name, a one-line help, the module of its family (in
:mod:`crlb.cli`), and the names of two functions there: ``add(parser)``
declares the command's arguments on an :class:`argparse.ArgumentParser`, and
``run(args)`` takes the parsed arguments, calls the library and prints
(returning an exit status, or None for 0).

=================  ============================================  ========================
family module      commands                                      library
=================  ============================================  ========================
``_theory``        ``g``, ``bound``, ``mobile``, ``derive``      top level, crlb.symbolic
``_paper``         ``check``, ``reproduce``, ``demo``            crlb.paper
``_gnss``          ``sky``, ``skyplot``                          crlb.gnss
``_vehicular``     ``simulate``                                  crlb.vehicular
``_design``        ``design``, ``placement``, ``bound-map``      crlb.design
``_scaling``       ``scaling``                                   crlb.scaling
=================  ============================================  ========================

Shared flags and output helpers are in ``_common``. The table names the
functions rather than importing them, so ``crlb --help`` imports no family
module and ``crlb g`` only ``_theory``; each family module in turn imports
the library inside its ``run`` functions. :data:`COMMANDS` lists the commands
in the order ``crlb --help`` shows them; adding a command means writing its
two functions and adding one entry here (``tests/cli/test_commands.py``
checks that every entry resolves).

Examples
--------
>>> BY_NAME["g"].family
'_theory'
>>> [c.name for c in COMMANDS if c.family == "_gnss"]
['sky', 'skyplot']
>>> BY_NAME["g"].functions()[1].__name__
'run_g'
"""

from __future__ import annotations

import argparse
import importlib
from collections.abc import Callable
from dataclasses import dataclass

__all__ = ["BY_NAME", "COMMANDS", "Command"]

AddArguments = Callable[[argparse.ArgumentParser], None]
Run = Callable[[argparse.Namespace], int | None]


@dataclass(frozen=True)
class Command:
    """One ``crlb`` command.

    Attributes
    ----------
    name : str
        What the user types (``crlb NAME``).
    family : str
        The module of :mod:`crlb.cli` that implements it (``"_theory"``).
    add, run : str
        Names of its two functions in that module: ``add(parser)`` declares
        the arguments, ``run(args)`` runs the command and returns the exit
        status (None means 0).
    help : str
        One line, shown by ``crlb --help`` and as the command's description.
    """

    name: str
    family: str
    add: str
    run: str
    help: str

    def functions(self) -> tuple[AddArguments, Run]:
        """The ``add`` and ``run`` functions (importing the family module)."""
        module = importlib.import_module(f"{__package__}.{self.family}")
        return getattr(module, self.add), getattr(module, self.run)


# One entry per command, in the order of `crlb --help`.
# fmt: off
COMMANDS: tuple[Command, ...] = (
    #       name         family        add              run
    Command("g",         "_theory",    "add_g",         "run_g",
            "Fisher information g(p) of a LOS/NLOS noise mixture (Theorem 1)"),
    Command("bound",     "_theory",    "add_bound",     "run_bound",
            "per-agent CRLB of a network given as networkx node-link JSON"),
    Command("demo",      "_paper",     "add_demo",      "run_demo",
            "short demo: g(p) of a LOS/NLOS mixture and the bounds of a random network"),
    Command("check",     "_paper",     "add_check",     "run_check",
            "run the paper checks (every theorem against exact computation)"),
    Command("sky",       "_gnss",      "add_sky",       "run_sky",
            "satellites seen from a receiver: azimuth, elevation, DOP, visibility"),
    Command("skyplot",   "_gnss",      "add_skyplot",   "run_skyplot",
            "draw the sky plot (the paper's Fig. 6) as PNG and PDF"),
    Command("reproduce", "_paper",     "add_reproduce", "run_reproduce",
            "regenerate the paper's results: every check and figure, with an index"),
    Command("derive",    "_theory",    "add_derive",    "run_derive",
            "print a symbolic derivation (sympy) of one of the paper's results"),
    Command("mobile",    "_theory",    "add_mobile",    "run_mobile",
            "full (smoothing) and causal (filtering) CRLB of a mobile network over time"),
    Command("simulate",  "_vehicular", "add_simulate",  "run_simulate",
            "run the cooperative particle filter on the paper's road scenario"),
    Command("design",    "_design",    "add_design",    "run_design",
            "how many anchors for a target accuracy: scaling law vs exact Monte Carlo"),
    Command("placement", "_design",    "add_placement", "run_placement",
            "greedy anchor placement from candidate sites"),
    Command("bound-map", "_design",    "add_bound_map", "run_bound_map",
            "map of the single-agent CRLB over the field for an anchor layout"),
    Command("scaling",   "_scaling",   "add_scaling",   "run_scaling",
            "a scaling law (Theorem 2 anchors, Theorem 3 agents) vs exact Monte Carlo"),
)
# fmt: on

BY_NAME: dict[str, Command] = {c.name: c for c in COMMANDS}
