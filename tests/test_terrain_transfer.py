"""Issue 19: a terrain is a property of the ground, so the shipped firm-ground terrains carry
across robots (doc/fidelity.md, "The terrain parameterisation")."""

import pytest

from skidsteer.calibration.fits import fit_equivalent
from skidsteer.calibration.logs import load_steady_csv
from skidsteer.calibration.prediction import predict
from skidsteer.model.robot import Robot
from skidsteer.model.terrain import apply_terrain, get_terrain


def test_firm_grounds_share_one_friction_pair():
    # model/terrains/{asphalt,tile,grass}.toml: one pair fitted on all four DRIVE sets
    pairs = {(get_terrain(n).friction, get_terrain(n).friction_lateral)
             for n in ("asphalt", "tile", "grass")}
    assert pairs == {(1.018, 1.279)}


@pytest.mark.parametrize("robot, data, terrain", [
    ("warthog", "warthog_asphalt", "tile"),        # the Husky's ground on the Warthog
    ("husky", "husky_deflated_tile", "asphalt"),   # the Warthog's ground on the Husky
])
def test_a_terrain_carries_to_the_other_robot(robot, data, terrain):
    # issue 19 goal: yaw RMSE from dimensions and terrain <= 1.15 x a constant b_eq fitted
    # on the data (DRIVE warthog_asphalt, husky_deflated_tile; lidar-pose columns). The
    # tile-only fit of the Husky (mu_x 0.14, mu_y 0.31) lost 2.43 x on the Warthog. The pair
    # was fitted with these sets among the four; the LOO of doc/fidelity.md leaves each out
    w = load_steady_csv(data).moving()
    const = fit_equivalent(w, robust=False).rmse["yaw_rate"]
    p = predict(apply_terrain(Robot.preset(robot), terrain), w)
    assert p.n_failed == 0
    assert p.rmse(w)["yaw_rate"] <= 1.15 * const
    old_tile = get_terrain("tile").replace(friction=0.1402, friction_lateral=0.3073,
                                           rolling_resistance=0.005691)
    if terrain == "tile":
        old = predict(apply_terrain(Robot.preset(robot), old_tile), w)
        assert old.rmse(w)["yaw_rate"] > 2.0 * const
