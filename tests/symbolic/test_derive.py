"""Derivation objects (crlb.symbolic.derive) and comparisons (crlb.symbolic.compare):
read-only, identity equality, and no dependence on the check harness."""

import dataclasses
import pickle
import subprocess
import sys

import pytest
import sympy as sp

from crlb.errors import InvalidParameterError
from crlb.symbolic.compare import Comparison, compare
from crlb.symbolic.derive import Derivation, DerivationDraft, derive, eq


def test_derivation_is_read_only_and_compares_by_identity():
    d = derive("ins", n_steps=2, dim=1)
    assert isinstance(d.steps, tuple)
    with pytest.raises(dataclasses.FrozenInstanceError):
        d.result = 0
    with pytest.raises(TypeError):
        d.checks["new"] = True
    with pytest.raises(TypeError):
        d.values["F_INS"] = None
    other = derive("ins", n_steps=2, dim=1)
    assert d == d and d != other and len({d, other}) == 2  # hashable, identity equality


def test_derivation_pickles():
    d = derive("separation", n_links=2, n_params=1)
    back = pickle.loads(pickle.dumps(d))
    assert dict(back.checks) == dict(d.checks) and len(back.steps) == len(d.steps)
    assert back.seconds == d.seconds and str(back.result) == str(d.result)


def test_draft_finishes_into_a_derivation_that_does_not_follow_the_draft():
    x = sp.Symbol("x")
    draft = DerivationDraft("demo", "x squared")
    draft.add("square", eq(sp.Symbol("y"), x**2))
    draft.check("holds", True)
    draft.values["y"] = x**2
    d = draft.finish(x**2)
    draft.add("later", x)
    draft.check("later", False)
    assert isinstance(d, Derivation) and len(d.steps) == 1
    assert dict(d.checks) == {"holds": True} and d.values["y"] == x**2


def test_compare_scalars_and_matrices():
    x = sp.Symbol("x")
    c = compare("same", (x + 1) ** 2, x**2 + 2 * x + 1, at={x: 2})
    assert isinstance(c, Comparison) and c.equal and c.derived_value == 9.0 and c.where == ""
    c = compare("doubled", x, 2 * x, at={x: 3})
    assert (c.equal, c.paper_value, c.derived_value) == (False, 3.0, 6.0)
    assert (c.paper_text, c.derived_text) == ("x", "2*x")
    m = compare("matrix", sp.Matrix([[1, x]]), sp.Matrix([[1, -x]]), at={x: 2})
    assert (m.equal, m.paper_value, m.derived_value, m.where) == (False, 2.0, -2.0, "entry (0, 1)")
    same = compare("identity", sp.eye(2) * 3, sp.eye(2) * 3)
    assert same.equal and same.derived_value == 3.0 and same.where == "entry (0, 0)"
    a = sp.symbols("a0:80")
    long = compare("long", sum(a), 0, at=dict.fromkeys(a, 1))
    assert len(long.paper_text) == 160 and long.paper_text.endswith("...")
    with pytest.raises(InvalidParameterError, match="shape: the paper's matrix is"):
        compare("shape", sp.eye(2), sp.eye(3))


def test_symbolic_layer_does_not_import_the_check_harness():
    code = (
        "import sys\n"
        "from crlb.symbolic import THEOREMS, derive\n"
        "import crlb.symbolic.compare\n"
        "for t in THEOREMS:\n"
        "    derive(t)\n"
        "assert not [m for m in sys.modules if m.startswith('crlb.paper')], sys.modules\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
