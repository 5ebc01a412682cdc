"""
Score correlation of a link whose LOS/NLOS state persists
=========================================================

With a Markov chain on the LOS/NLOS state (persistence ``rho``), a link's
readings carry information jointly: ``F = sum_{t t'} c_{t t'} J_t^T J_t'``.
Left: the correlation ``c_{t, t+k}`` in the middle of a 40-step run against
the lag ``k``; the diagonal grows with ``rho`` while the neighbouring scores
anticorrelate. Right: the information of a run with a fixed geometry, per
reading, against the run length, between the i.i.d. mixture's ``g`` and the
genie that knows the states. See :doc:`/guide/motion_persistence`.
"""

import numpy as np
from matplotlib.figure import Figure

from crlb.noise import ExGaussian, Gaussian
from crlb.persistence import genie_information, score_correlation

los, nlos = Gaussian(1.0), ExGaussian(1.0, tau=5.0)
genie = genie_information(los, nlos, alpha=0.5)
fig = Figure(figsize=(9, 3.6), layout="constrained")
ax_c, ax_n = fig.subplots(1, 2)
lags = np.arange(8)
lengths = np.array([1, 2, 5, 10, 20, 40])
for rho in (0.0, 0.5, 0.9, 0.99):
    r = score_correlation(los, nlos, alpha=0.5, rho=rho, length=40, n_sequences=3000, rng=1,
                          simulate_independent=True)  # fmt: skip
    ax_c.errorbar(lags, r.c[20, 20 + lags], 2 * r.se[20, 20 + lags], fmt="o-", ms=3,
                  label=f"rho = {rho:g}")  # fmt: skip
    per = [score_correlation(los, nlos, alpha=0.5, rho=rho, length=int(n), n_sequences=3000,
                             rng=2).total / n for n in lengths]  # fmt: skip
    ax_n.plot(lengths, per, "o-", ms=3, label=f"rho = {rho:g}")
    print(f"rho = {rho:g}: c_0 = {r.c[20, 20]:.3f}, c_1 = {r.c[20, 21]:.3f} 1/m^2")
ax_c.axhline(0.0, color="k", lw=0.8)
ax_c.set(xlabel="lag k [steps]", ylabel="c(t, t+k) [1/m^2]")
ax_c.legend()
ax_n.axhline(genie, color="k", ls="--", lw=1.0, label="genie (states known)")
ax_n.set(xscale="log", xlabel="run length n [steps]",
         ylabel="information per reading [1/m^2]")  # fmt: skip
ax_n.legend(fontsize=8)
