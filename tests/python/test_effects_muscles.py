import numpy as np
import pytest

import sprintsim


def test_contact_force_pushes_up_and_its_jacobian_matches_differences():
    c = np.array([0.1, 0.015, 0.0])  # 5 mm into the floor (radius 0.02 m)
    v = np.array([0.3, -0.1, 0.0])
    w = np.zeros(3)
    r = sprintsim.smooth_contact(c, v, w)
    assert r["force"][1] > 0 and r["indentation"] == pytest.approx(0.005)
    h = 1e-7
    cp, cm = c.copy(), c.copy()
    cp[1] += h
    cm[1] -= h
    fd = (sprintsim.smooth_contact(cp, v, w)["force"] - sprintsim.smooth_contact(cm, v, w)["force"]) / (2 * h)
    np.testing.assert_allclose(r["jacobian"][:3, 1], fd, rtol=1e-5, atol=1e-3)


def test_drag_of_the_papers_athlete():
    assert sprintsim.drag_force(10.0, 1.79, 72.2) == pytest.approx(-27.454, abs=1e-3)
    assert sprintsim.drag_force(9.5, 1.8, 75.9, wind=9.5) == 0.0


def test_default_layout_writes_and_muscle_curves_hit_landmarks(tmp_path):
    p = tmp_path / "layout.xml"
    sprintsim.write_default_foot_layout(str(p))
    assert p.read_text().count("<Sphere ") == 6
    c = sprintsim.muscle_curves()
    assert c["active_force_length"] == pytest.approx(1.0, abs=2e-3)
    assert c["force_velocity"] == pytest.approx(1.0, abs=3e-3)
    assert c["passive_force_length"] == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(sprintsim.InputError, match="height"):
        sprintsim.drag_force(10.0, 17.9, 72.2)
