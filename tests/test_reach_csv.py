"""asmm.export.reach_csv: the trajectory of one reach as CSV."""

import csv
from types import SimpleNamespace

import numpy as np
import pytest

from asmm.character.arm import human_arm
from asmm.control import GSMM
from asmm.errors import InvalidInputError
from asmm.export import write_trajectory


def test_the_trajectory_has_a_row_per_step_with_the_end_point_and_distance(tmp_path):
    arm = human_arm()
    q0 = np.zeros(arm.n_dof)
    result = GSMM(arm).reach(arm.forward(np.full(arm.n_dof, 0.3)), q0)
    path = write_trajectory(tmp_path / "t.csv", arm, result)
    with open(path, newline="") as handle:
        rows = list(csv.reader(handle))
    assert rows[0][:2] == ["step", "time_s"] and rows[0][-4:] == ["x_m", "y_m", "z_m", "distance_m"]
    assert len(rows) == 1 + result.steps + 1
    last = rows[-1]
    assert float(last[-1]) == pytest.approx(result.distance[-1], rel=1e-8)
    assert np.allclose([float(v) for v in last[-4:-1]], arm.forward(result.q[-1]), atol=1e-8)


def test_a_result_of_another_chain_is_refused(tmp_path):
    arm = human_arm()
    wrong = SimpleNamespace(q=np.zeros((3, 2)), steps=2, dt=0.02, distance=np.zeros(3))
    with pytest.raises(InvalidInputError, match="result must be a ReachResult of the chain's 7 joints"):
        write_trajectory(tmp_path / "t.csv", arm, wrong)
    assert not (tmp_path / "t.csv").exists()
