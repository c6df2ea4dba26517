import json
import os

import pytest

from asmm.control import LoopParameters
from asmm.errors import InvalidInputError
from asmm.experiments import QUICK, ReproduceSettings, run_protocol


def test_same_seed_same_results_serial_or_parallel():
    settings = ReproduceSettings(**{**QUICK, "runs": 2, "n_targets": 25})
    serial = run_protocol(settings, workers=1).to_json()
    again = run_protocol(settings, workers=1).to_json()
    parallel = run_protocol(settings, workers=2).to_json()
    dump = lambda r: json.dumps(r, sort_keys=True)  # noqa: E731
    assert dump(serial) == dump(again) == dump(parallel)
    other = run_protocol(ReproduceSettings(**{**QUICK, "runs": 2, "n_targets": 25, "seed": 1}), workers=1).to_json()
    assert dump(other["records"]) != dump(serial["records"])


def test_error_rate_falls_with_more_samples():
    settings = ReproduceSettings(runs=2, n_targets=60, sizes=(200, 4000), w_sweep=(), fig9_tries=0)
    records = run_protocol(settings, workers=1).records
    mean = lambda n: sum(r["error_rate"] for r in records if r["controller"] == "asmm" and r["n_samples"] == n) / 2  # noqa: E731
    assert mean(4000) < mean(200)


def _iiwa():
    # an optional extra (asmm[urdf]/asmm[live]/bvhio), in the test extra that .ci/run installs: skipped only where it was not installed
    pybullet_data = pytest.importorskip("pybullet_data")
    pytest.importorskip("yourdfpy")
    return os.path.join(pybullet_data.getDataPath(), "kuka_iiwa/model.urdf")


def test_a_urdf_robot_same_results_serial_or_parallel():
    tiny = dict(runs=2, n_targets=8, sizes=(100, 200), w_sweep=(2.0,), w_sweep_samples=100, fig9_tries=3)
    settings = ReproduceSettings(**tiny, urdf=_iiwa(), tip="lbr_iiwa_link_7")
    assert settings.chain() is settings.chain()  # loaded once per process
    serial = run_protocol(settings, workers=1).to_json()
    parallel = run_protocol(settings, workers=2).to_json()
    assert json.dumps(serial, sort_keys=True) == json.dumps(parallel, sort_keys=True)
    s, chain = serial["settings"], serial["chain"]
    assert (s["urdf"], s["tip"], s["base"], s["height"]) == (_iiwa(), "lbr_iiwa_link_7", None, None)
    assert s["learning"]["joint_scale"] == "sensitivity" and s["loop"]["tolerance"] == "5%"  # a robot's defaults
    assert chain["name"] == "lbr_iiwa" and chain["n_dof"] == 7
    assert chain["tolerance"] == pytest.approx(0.05 * chain["reach"]) and 0.9 < chain["reach"] < 1.3
    assert {r["controller"] for r in serial["records"]} == {"asmm", "gsmm"}


def test_the_arm_keeps_its_defaults():
    settings = ReproduceSettings(**QUICK)
    assert (settings.height, settings.urdf, settings.loop, settings.learning.joint_scale) == (
        1.75, None, LoopParameters(), "uniform")
    chosen = ReproduceSettings(**QUICK, urdf=_iiwa(), tip="lbr_iiwa_link_7", loop=LoopParameters(tolerance=0.03))
    assert chosen.loop.tolerance == 0.03 and chosen.learning.joint_scale == "sensitivity"


@pytest.mark.parametrize(
    "chain, message",
    [
        (dict(height=1.8, tip="lbr_iiwa_link_7", urdf="IIWA"), "height is the arm preset's body height"),
        (dict(urdf="IIWA"), "tip must name a link of the URDF robot, got None"),
        (dict(urdf="IIWA", tip="no_link"), "tip must be a link of"),
        (dict(tip="lbr_iiwa_link_7"), "tip must be given with urdf"),
        (dict(urdf="/no/such.urdf", tip="lbr_iiwa_link_7"), "path must be an existing URDF file"),
    ],
)
def test_a_bad_chain_is_refused(chain, message):
    if chain.get("urdf") == "IIWA":
        chain = {**chain, "urdf": _iiwa()}
    with pytest.raises(InvalidInputError, match=message):
        ReproduceSettings(**QUICK, **chain)


def test_the_paper_protocol_is_unchanged_by_online_learning_and_the_mlp_option():
    """The records of a small protocol are those the code gave before online learning existed."""
    import json
    from pathlib import Path

    from asmm.experiments import QUICK

    settings = ReproduceSettings(**{**QUICK, "w_sweep": (2.0,), "fig9_tries": 0, "runs": 1, "n_targets": 30})
    reference = json.loads((Path(__file__).parent / "data" / "protocol_reference_records.json").read_text())
    records = json.loads(json.dumps(run_protocol(settings).records))
    # another CPU may sum in another order: the floats agree to 1e-12, relative, not to the bit
    assert len(records) == len(reference)
    for record, expected in zip(records, reference):
        assert record.keys() == expected.keys()
        for key, value in expected.items():
            if isinstance(value, float):
                assert record[key] == pytest.approx(value, rel=1e-12, abs=1e-15), (key, expected)
            else:
                assert record[key] == value, (key, expected)


def test_the_mlp_learner_runs_beside_the_grnn():
    from asmm.experiments import QUICK

    settings = ReproduceSettings(**{**QUICK, "w_sweep": (2.0,), "fig9_tries": 0, "runs": 1, "n_targets": 20,
                                    "sizes": (500, 1000)}, learner="mlp")
    records = run_protocol(settings).records
    mlp = [r for r in records if r["controller"] == "mlp"]
    assert [r["n_samples"] for r in mlp] == [500, 1000]
    assert all(r["train_seconds"] > 0 and 0 <= r["error_rate"] <= 1 for r in mlp)
    assert all(r["insert_seconds"] >= 0 for r in records if r["controller"] == "asmm")
