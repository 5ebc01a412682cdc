"""
g(p) of the LOS/NLOS mixture (Fig. 5)
=====================================

The noise enters every bound through one scalar, ``g(p)`` (Theorem 1). For the
paper's mixture (LOS Gaussian with ``sigma = 1 m``, NLOS ex-Gaussian with excess
delay ``tau``) this draws ``1/g`` against the LOS fraction ``alpha`` next to
``sigma^2/alpha`` (keep only the LOS readings, as if their labels were known),
and the derivative ``dg/dalpha`` of Fig. 5(b). See :doc:`/guide/noise`.
"""

import numpy as np
from matplotlib.figure import Figure

import crlb

alpha = np.linspace(0.0, 1.0, 201)
los = crlb.Gaussian(1.0)

fig = Figure(figsize=(9, 3.6), layout="constrained")
ax_g, ax_dg = fig.subplots(1, 2)
for tau in (1.0, 3.0, 5.0):
    g, dg = crlb.los_nlos_information(alpha, los, crlb.ExGaussian(1.0, tau=tau), derivative=True)
    ax_g.plot(alpha, 1.0 / g, label=f"1/g, tau = {tau:g} m")
    ax_dg.plot(alpha, dg, label=f"tau = {tau:g} m")
with np.errstate(divide="ignore"):
    ax_g.plot(alpha, 1.0 / alpha, "k--", label="sigma^2 / alpha")
ax_g.set(xlabel="LOS fraction alpha", ylabel="[m^2]", yscale="log", ylim=(0.8, 30))
ax_g.legend()
ax_dg.set(xlabel="LOS fraction alpha", ylabel="dg/dalpha [1/m^2]", yscale="log", ylim=(1e-3, 100))
ax_dg.legend()

# %%
# ``dg/dalpha`` vanishes at ``alpha = 0`` (here to round-off) and is
# ``2 tau^2/sigma^4 = 50`` at ``alpha = 1``:
g, dg = crlb.los_nlos_information([0.0, 1.0], los, crlb.ExGaussian(1.0, tau=5.0), derivative=True)
print(dg)
