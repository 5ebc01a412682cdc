"""Valid input files of every reader: the seeds the byte fuzzing mutates."""

from __future__ import annotations

NETWORK = b"""{"directed": false, "multigraph": false, "graph": {"torus": [100.0, Infinity]},
 "nodes": [{"id": "a", "pos": [0.0, 0.0], "anchor": true}, {"id": "b", "pos": [10.0, 0.0],
 "anchor": true}, {"id": 1, "pos": [3.0, 4.0]}, {"id": 2, "pos": [6.0, 1.0]}],
 "edges": [{"source": "a", "target": 1}, {"source": 1, "target": 2, "link_class": "veh"},
 {"source": 2, "target": "b", "modality": "rss", "path_loss_exponent": 2.5}]}
"""

MOBILE = b"""{"sigma_ins": 1.0, "dt": 0.1, "graphs": [
 {"nodes": [{"id": "car", "pos": [0.0, 0.0]}, {"id": "m", "pos": [10.0, 0.0], "anchor": true}],
  "edges": [{"source": "car", "target": "m"}]},
 {"nodes": [{"id": "car", "pos": [1.0, 0.0]}, {"id": "m", "pos": [10.0, 0.0], "anchor": true}],
  "edges": []}]}
"""

NOISE_TOML = b"""[veh]
type = "los_nlos"
alpha = 0.5
los = { type = "gaussian", sigma = 1.0 }
nlos = { type = "exgaussian", sigma = 1.0, tau = 5.0 }

[sat]
type = "mixture"
weights = [0.3, 0.7]
components = [{ type = "gaussian", sigma = 10.0, loc = 1.0 },
              { type = "uniform", low = -1.0, high = 1.0 }]
"""

NOISE_JSON = b"""{"veh": {"type": "los_nlos", "alpha": 0.5,
 "los": {"type": "gaussian", "sigma": 1.0}, "nlos": {"type": "exgaussian", "sigma": 1.0, "tau": 5}},
 "sat": {"type": "gaussian", "sigma": 10}}
"""

CONFIG_TOML = b"""seed = 1
burn_in = 2
baseline = false
[scenario]
sigma_r = 2.0
n_steps = 5
vehicles_per_lane = 2
mask_deg = [55.0, 85.0]
constellation = "gps+galileo"
lat = 45.0
[filter]
n_particles = 100
"""

CONFIG_JSON = b"""{"seed": 1, "burn_in": 2, "scenario": {"sigma_r": 2.0, "n_steps": 5,
 "lane_directions": [1, 1, -1, -1], "mask_deg": [30, 30]}, "filter": {"n_particles": 50}}
"""

CONFIG_YAML = b"""seed: 1
burn_in: 2
scenario:
  sigma_r: 2.0
  n_steps: 5
  alpha: 0.25
  mask_deg: [55.0, 85.0]
filter:
  n_particles: 100
  use_neighbour_covariance: true
"""

YUMA = b"""******** Week 1011 almanac for PRN-01 ********
ID:                         01
Health:                     000
Eccentricity:               0.8266448975E-002
Time of Applicability(s):  319488.0000
Orbital Inclination(rad):   0.9741820631
Rate of Right Ascen(r/s):  -0.7988904198E-008
SQRT(A)  (m 1/2):           5153.613281
Right Ascen at Week(rad):  -0.4742011737E+000
Argument of Perigee(rad):   0.690451644
Mean Anom(rad):             0.8327879083E+000
Af0(s):                    -0.1430511475E-003
Af1(s/s):                  -0.7275957614E-011
week:                        1011

******** Week 1011 almanac for PRN- 2 ********
ID:                          2
Health:                     063
Eccentricity:               0.1873779297E-001
Time of Applicability(s):  319488.0000
Orbital Inclination(rad):   0.9561012306
Rate of Right Ascen(r/s):  -0.8080331321E-008
SQRT(A)  (m 1/2):           5153.611328
Right Ascen at TOA(rad):    0.2741286345E+001
Argument of Perigee(rad):  -1.868440213
Mean Anom(rad):            -0.2620138532E+001
Af0(s):                     0.6103515625E-004
Af1(s/s):                   0.0000000000E+000
week:                        1011
"""

POINTS = b"[[0.0, 0.0], [10.0, 0.0], [5.0, 8.5]]\n"
