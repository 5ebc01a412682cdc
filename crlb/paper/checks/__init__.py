"""Scripts that check the paper's claims against exact computation.

One module ``check_<claim>.py`` per claim: its docstring states the claim in the
paper's notation, and ``main(quick=False, out=None)`` computes both sides,
prints a table and returns a :class:`crlb.paper.CheckResult`. ``crlb check``
runs them all; the test suite runs each at its quick size and asserts on the
result.
"""
