"""
A symbolic derivation of the separation principle
=================================================

:func:`crlb.symbolic.derive` proves Theorem 1 for a two-link example with
sympy, taking the expectation by explicit rules, and verifies each identity
on the way. See :doc:`/guide/symbolic`.
"""

from crlb.symbolic import derive

d = derive("separation")
print(d.text())
