"""The open fleet in bada/: BADA 3 syntax that a second parser (pyBADA) reads the same, and every
type flies a physically plausible climb and descent."""

from pathlib import Path

import numpy as np
import pytest

from viz_sim.performance import bada3
from viz_sim.performance.coefficients import GlobalValues
from viz_sim.performance.profile import fly_profiles
from viz_sim.units import FPM, FT

FLEET = bada3.load_bada_dir(bada3._packaged_bada_dir())
STEMS = sorted(FLEET.models)


def test_fleet_size_and_provenance():
    assert FLEET.source == "open fleet"
    assert len(STEMS) >= 25
    for m in FLEET.models.values():
        text = " ".join(m.header)
        assert "OpenAP" in text and "NOT EUROCONTROL BADA" in text and "GPL-3.0" in text
    # every ICAO code in the synonym file resolves to a model
    for code in FLEET.synonyms:
        assert FLEET.resolve(code).code in FLEET.models


@pytest.mark.parametrize("stem", STEMS)
def test_pybada_reads_the_same_numbers(stem):
    parser = pytest.importorskip("pyBADA.bada3").Parser
    m = FLEET.models[stem]
    opf = parser.parseOPF(str(Path(m.file).parent), stem)
    row = opf.iloc[0]
    assert row["mass"]["reference"] == pytest.approx(m.mass_ref_kg)
    assert row["S"] == pytest.approx(m.wing_area_m2)
    assert row["Ct"][0] == pytest.approx(m.ctc1)
    assert row["HpDes"] * FT == pytest.approx(m.hp_des_m)


@pytest.fixture(scope="module")
def profiles():
    glob = GlobalValues.from_gpf(FLEET.gpf)
    models = [FLEET.models[s] for s in STEMS]
    return dict(zip(STEMS, zip(fly_profiles(models, glob, "climb"),
                               fly_profiles(models, glob, "descent"), strict=True), strict=True))


@pytest.mark.parametrize("stem", STEMS)
def test_every_type_climbs_and_descends_plausibly(stem, profiles):
    m = FLEET.models[stem]
    up, down = profiles[stem]
    assert up.h[-1] >= min(up.ceiling, 25000 * FT) - 1.0  # up to FL250 at least
    vv = up.vv / FPM
    assert 800 < vv.mean() < 4000 and vv.max() < 6000
    assert np.all(up.mach <= m.mmo + 1e-6) and np.all(up.cas <= m.vmo_ms + 1e-6)
    assert down.h[0] == pytest.approx(down.ceiling) and down.h[-1] == 0.0
    assert -5000 < (down.vv / FPM).min() and (down.vv / FPM).max() < -100
