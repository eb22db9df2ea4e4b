"""Coulomb friction through the Python module: the closed form of the Coulomb oscillator (doc/scene-format.md,
"Friction"), the events' friction flag, and the energy balance with the friction work."""
import math

import numpy as np

import clunk

SCENE = """
[[inertia]]
name = "J1"
J = 0.01
[[element]]
name = "k1"
from = "J1"
to = "ground"
k = 1000.0
friction = 1.0
[time]
t_end = 0.2
[initial]
type = "given"
theta = [0.0105]
"""


def test_coulomb_oscillator_in_python():
    J, k, Tf, A = 0.01, 1000.0, 1.0, 0.0105
    sol = clunk.simulate(clunk.parse_scene(SCENE, "coulomb.toml"))
    ev = sol.events
    assert ev.dtype.names == ("t_s", "element", "from", "to", "friction")
    assert bool(np.all(ev["friction"]))
    # stick -> slip- at 0, a reversal every pi/omega, stuck for good at the fifth turning point
    assert [(int(e["from"]), int(e["to"])) for e in ev] == [(0, -1), (-1, 1), (1, -1), (-1, 1), (1, -1), (-1, 0)]
    half = math.pi / math.sqrt(k / J)
    assert np.max(np.abs(ev["t_s"][1:] - half * np.arange(1, 6))) < 1e-12
    e = sol.energy_balance()
    d = Tf / k
    assert abs(e["friction_J"] - Tf * sum(2.0 * (A - (2 * i + 1) * d) for i in range(5))) < 1e-12
    assert abs(e["residual_J"]) < 1e-9 * e["friction_J"]
    assert e["dissipated_J"] == 0.0


def test_friction_parameter_path():
    sc = clunk.paper_scene().with_parameters({"element.k12.friction": 5.0})
    sol = clunk.simulate(sc)
    assert sol.energy_balance()["friction_J"] > 0.0
