"""The heading that makes good a track in a wind (``viz_sim.sim.guidance.wind_correction_s``).

With a wind the check is the wind triangle itself: airspeed along the heading plus the wind gives a
ground velocity along the track. In calm air the function takes a shortcut (no cos, sin, asin);
it must give the general formula's heading bit for bit, which here is evaluated in plain Python
with CPython's math (the cross wind of a calm is a signed zero, and its asin the same zero)."""

import math

import numpy as np
import pytest

from viz_sim.sim.guidance import wind_correction_s

TWO_PI = 2.0 * math.pi


def general(track, tas, wind_n, wind_e):
    """The correction as the general formula gives it (Python's floats, the step's mod)."""
    cross = wind_e * math.cos(track) - wind_n * math.sin(track)
    x = track - math.asin(min(max(cross / max(tas, 1.0), -1.0), 1.0))
    return x - TWO_PI * math.floor(x / TWO_PI)


@pytest.mark.parametrize("blowing", ["any", "north-south", "east-west"])
def test_the_heading_makes_good_the_track_in_a_wind(blowing):
    rng = np.random.default_rng(7)
    for _ in range(500):
        track, tas = rng.uniform(0, TWO_PI), rng.uniform(60.0, 250.0)
        wind_n, wind_e = rng.uniform(-50.0, 50.0, 2)
        wind_n, wind_e = {"any": (wind_n, wind_e), "north-south": (wind_n, 0.0), "east-west": (0.0, wind_e)}[blowing]
        hdg = wind_correction_s(track, tas, wind_n, wind_e)
        g_n, g_e = tas * math.cos(hdg) + wind_n, tas * math.sin(hdg) + wind_e
        assert abs(math.remainder(math.atan2(g_e, g_n) - track, TWO_PI)) < 1e-12
        assert g_n * math.cos(track) + g_e * math.sin(track) > 0.0  # (along it, not against it)


EDGES = [0.0, -0.0, 1e-300, -1e-300, math.pi, -math.pi, 0.5 * math.pi, 1.5 * math.pi, TWO_PI,
         math.nextafter(TWO_PI, 0.0), -1e-3, 7.0, -7.0, 100.0]


@pytest.mark.parametrize("wind_n, wind_e", [(0.0, 0.0), (-0.0, 0.0), (0.0, -0.0), (-0.0, -0.0)])
def test_calm_air_gives_the_general_formulas_heading_bit_for_bit(wind_n, wind_e):
    rng = np.random.default_rng(11)
    tracks = EDGES + list(rng.uniform(-10.0, 10.0, 2000))
    for track in tracks:
        for tas in (0.0, 0.5, 150.0):
            got, want = wind_correction_s(track, tas, wind_n, wind_e), general(track, tas, wind_n, wind_e)
            assert math.copysign(1.0, got) == math.copysign(1.0, want) and got == want, (track, tas)
