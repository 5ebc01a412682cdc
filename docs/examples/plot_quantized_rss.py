"""
Proximity and quantized RSS: the bound against the number of levels
===================================================================

Twenty sensors and four anchors in a 60 m field report the RSS of each
neighbour (path-loss exponent 3, shadowing 4 dB) only through its level among
uniform thresholds over [-70, 20] dB, which cover every link's mean +-6 sigma.
Left: the mean RMSE bound against the number of levels, from proximity (one
threshold at -40 dB) to the unquantized RSS bound it tends to; the gap
quarters when the levels double (``delta^2 / 24`` of the bound, ``delta`` the
level width in units of sigma). Right: the information ``I(d)`` of one link
against its length: unlike ``g`` of an additive noise it depends on the
distance, so the separation ``F = g F_G`` does not hold for these links.
See :doc:`/guide/quantized_rss`.
"""

import numpy as np
from matplotlib.figure import Figure

import crlb
from crlb.quantized import quantized_information

SIGMA, N_P = 4.0, 3.0
G = crlb.random_network(20, 4, radius=30.0, size=60.0, rng=5)


def with_links(**attrs):
    H = G.copy()
    for u, v in H.edges:
        H.edges[u, v].update(path_loss_exponent=N_P, **attrs)
    return H


rss = crlb.network_bounds(with_links(modality="rss"), crlb.Gaussian(SIGMA)).rmse.mean()
prox = crlb.network_bounds(
    with_links(modality="proximity", threshold=-40.0, sigma_db=SIGMA), None
).rmse.mean()
levels = 2 ** np.arange(1, 9)
mean_rmse = [
    crlb.network_bounds(
        with_links(
            modality="qrss", thresholds=np.linspace(-70.0, 20.0, n + 1).tolist(), sigma_db=SIGMA
        ),
        None,
    ).rmse.mean()
    for n in levels
]

fig = Figure(figsize=(9, 3.6), layout="constrained")
ax_k, ax_d = fig.subplots(1, 2)
ax_k.plot(levels + 1, mean_rmse, "o-", label="quantized RSS, uniform levels")
ax_k.plot([2], [prox], "s", label="proximity (one threshold)")
ax_k.axhline(rss, color="k", ls="--", label="unquantized RSS")
ax_k.set(xscale="log", xlabel="number of levels K", ylabel="mean RMSE bound [m]")
ax_k.legend()

d = np.geomspace(1.0, 100.0, 400)
mu = -10.0 * N_P * np.log10(d)
for thresholds, label in (
    ([-40.0], "proximity at -40 dB"),
    ([-50.0, -40.0, -30.0], "4 levels"),
    (np.linspace(-70.0, 20.0, 65).tolist(), "64 levels"),
):
    tau = np.tile(thresholds, (d.size, 1))
    ax_d.plot(d, SIGMA**2 * quantized_information(mu, SIGMA, tau), label=label)
ax_d.set(xscale="log", xlabel="link length d [m]", ylabel="sigma_dB^2 I(d)", ylim=(0, 1.05))
ax_d.legend()

# %%
# The gap to the RSS bound for the last doublings of the number of levels:
gaps = np.array(mean_rmse) - rss
print(np.round(gaps[-4:], 5), np.round(gaps[-4:-1] / gaps[-3:], 2))
