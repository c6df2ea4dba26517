import json
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

from asmm.cli import main
from asmm.fileio import MANIFEST

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.fixture(scope="module")
def model_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("model") / "arm.npz"
    assert main(["learn", "--samples", "2000", "--out", str(path), "--seed", "1"]) == 0
    return path


def test_learn_and_reach(model_file, tmp_path, capsys):
    out = tmp_path / "traj.csv"
    status = main(["reach", "--target", "0.3", "0.35", "1.2", "--model", str(model_file), "--seed", "2", "--out", str(out)])
    text = capsys.readouterr().out
    assert "ASMM (N=2000)" in text and "residual distance" in text
    assert status in (0, 1)
    rows = out.read_text().splitlines()
    assert rows[0].startswith("step,time_s,shoulder_flexion_rad")
    assert len(rows) >= 2


def test_reach_refuses_a_target_in_millimetres_and_a_start_outside_the_limits(capsys):
    assert main(["reach", "--target", "400", "200", "500", "--gsmm"]) == 2
    err = capsys.readouterr().err
    assert "target (--target) is 669.6 m from the chain's base" in err and "in millimetres it would be 0.67 m" in err
    assert main(["reach", "--target", "0.3", "0.35", "1.2", "--gsmm", "--start", "10", "-60", "0", "30", "0", "0", "0"]) == 2
    assert "q0 (--start) must be within the joint limits: shoulder_abduction at -60 deg is outside -30 to 180 deg" in (
        capsys.readouterr().err)
    assert main(["reach", "--target", "1.5", "0.35", "1.2", "--gsmm"]) == 1  # beyond reach, but not by a unit: tried
    assert "not reached" in capsys.readouterr().out


def test_reach_with_gsmm(capsys):
    assert main(["reach", "--target", "0.3", "0.35", "1.2", "--gsmm", "--start", "10", "10", "0", "30", "0", "0", "0"]) == 0
    assert "GSMM: reached" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv, message",
    [
        (["reach", "--target", "nan", "0", "1", "--gsmm"], "target (--target) must contain only finite numbers"),
        (["reach", "--target", "inf", "0", "1", "--gsmm"], "target (--target) must contain only finite numbers"),
        (["reach", "--target", "0", "1", "--gsmm"], "expected 3 arguments"),
        (["reach", "--target", "0", "0", "1", "--gsmm", "--tolerance", "-0.1"], "tolerance (--tolerance) must be >= 0, got -0.1"),
        (["reach", "--target", "0", "0", "1", "--gsmm", "--max-steps", "0"], "max_steps (--max-steps) must be >= 1, got 0"),
        (["reach", "--target", "0", "0", "1", "--gsmm", "--start", "1", "2"], "q0 (--start) must have shape (7,)"),
        (["reach", "--target", "0", "0", "1", "--gsmm", "--seed", "-1"], "rng (--seed) must be a non-negative seed, got -1"),
        (["learn", "--samples", "10", "--out", "x.npz"], "n_samples (--samples) must be >= n_neighbors=40, got 10"),
        (["learn", "--samples", "0", "--out", "x.npz"], "n_samples (--samples) must be >= 1, got 0"),
        (["learn", "--samples", "many", "--out", "x.npz"], "argument --samples: invalid int value: 'many'"),
        (["learn", "--samples", "100", "--neighbors", "0", "--out", "x.npz"], "n_neighbors (--neighbors) must be >= 1, got 0"),
        (["learn", "--samples", "100", "--height", "-1", "--out", "x.npz"], "height (--height) must be between 0.5 and 2.75 m (a human body height"),
        (["reproduce", "--out", "d", "--workers", "0"], "workers (--workers) must be >= 1, got 0"),
        (["reproduce", "--out", "d", "--sizes", "5000,1000"], "sizes (--sizes) must be distinct and ascending"),
        (["reproduce", "--out", "d", "--sizes", "50,x"], "expected comma-separated integers"),
        (["reproduce", "--out", "d", "--sizes", "10,100"], "sizes (--sizes) must be >= n_neighbors=40"),
        (["reproduce", "--out", "d", "--seed", "-3"], "seed (--seed) must be >= 0, got -3"),
        (["reproduce", "--out", "d", "--runs", "0"], "runs (--runs) must be >= 1, got 0"),
        (["reproduce", "--out", "d", "--targets", "0"], "n_targets (--targets) must be >= 1, got 0"),
        (["reproduce", "--out", "d", "--direction-weight", "-1"], "direction_weight (--direction-weight) must be >= 0"),
        (["reproduce", "--out", "d", "--learner", "svm"], "argument --learner: invalid choice"),
        (["demo", "--fps", "0"], "fps (--fps) must be > 0, got 0"),
        (["demo", "--size", "big"], "argument --size: expected WIDTHxHEIGHT in pixels like 720x960, got 'big'"),
        (["demo", "--size", "640x481"], "argument --size: expected WIDTHxHEIGHT as two even numbers of pixels from 32 "
                                        "to 4096 like 720x960, got '640x481'"),
        (["animate", "g.yaml", "--size", "16x16"], "from 32 to 4096 like 720x960, got '16x16'"),
        (["demo", "--view", "back"], "argument --view: invalid choice: 'back' (choose from 'front', 'three-quarter', "
                                     "'side', 'top')"),
        (["frobnicate"], "invalid choice"),
    ],
)
def test_bad_input_exits_2_with_a_message(argv, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    try:
        status = main(argv)
    except SystemExit as exc:  # argparse's own errors
        status = exc.code
    err = capsys.readouterr().err
    assert status == 2
    assert message in err
    assert "Traceback" not in err


def test_the_size_option_is_capped_at_the_renderers_largest_size(monkeypatch):
    import argparse

    from asmm.cli import parser
    from asmm.render import checks

    assert parser.image_size(f"32x{checks.MAX_SIZE}") == (32, checks.MAX_SIZE)
    with pytest.raises(argparse.ArgumentTypeError, match=f"from 32 to {checks.MAX_SIZE} like"):
        parser.image_size(f"32x{checks.MAX_SIZE + 2}")
    monkeypatch.setattr(checks, "MAX_SIZE", 1024)  # one limit: the renderer's
    with pytest.raises(argparse.ArgumentTypeError, match="from 32 to 1024 like 720x960, got '32x2048'"):
        parser.image_size("32x2048")


def test_missing_and_corrupt_model(tmp_path, capsys):
    assert main(["reach", "--target", "0", "0.3", "1.2", "--model", str(tmp_path / "none.npz")]) == 2
    assert "does not exist" in capsys.readouterr().err
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"PK\x03\x04 not really a zip")
    assert main(["reach", "--target", "0", "0.3", "1.2", "--model", str(bad)]) == 2
    assert "truncated or not an asmm map" in capsys.readouterr().err


REPRODUCE_OUTPUTS = {"results.json", "fig6_error_rate.png", "fig7_time_to_target.png", "fig8_residual_distance.png",
                     "fig9_successive_targets.png", "report.md"}


def test_reproduce_quick_writes_every_file(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["reproduce", "--quick", "--workers", "1", "--out", str(out)]) == 0
    assert {p.name for p in out.iterdir()} == REPRODUCE_OUTPUTS | {MANIFEST}
    result = json.loads((out / "results.json").read_text())
    keys = {"controller", "n_samples", "run", "n_targets", "error_rate", "mean_time_to_target", "mean_residual_distance"}
    assert all(set(r) == keys for r in result["records"])
    assert {r["controller"] for r in result["records"]} == {"asmm", "gsmm"}
    assert all(0.0 <= r["error_rate"] <= 1.0 for r in result["records"])
    assert all(r["n_samples"] == 0 for r in result["records"] if r["controller"] == "gsmm")
    gsmm = np.mean([r["error_rate"] for r in result["records"] if r["controller"] == "gsmm"])
    assert f"| GSMM (true gradient) error rate | 12.5 % | {100 * gsmm:.1f} % |" in (out / "report.md").read_text()
    assert (out / "fig6_error_rate.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_reproduce_quick_with_the_mlp_learner(tmp_path, capsys):
    out = tmp_path / "mlp"
    assert main(["reproduce", "--quick", "--learner", "mlp", "--workers", "1", "--runs", "1", "--targets", "20",
                 "--sizes", "500,1000", "--out", str(out)]) == 0
    result = json.loads((out / "results.json").read_text())
    assert {r["controller"] for r in result["records"]} == {"asmm", "gsmm", "mlp"}
    assert result["settings"]["learner"] == "mlp"
    assert "## Non-parametric against parametric learning (section 5.1)" in (out / "report.md").read_text()


def test_animate_writes_the_video_bvh_figures_and_summary(tmp_path, capsys):
    import bvhio

    out = tmp_path / "fig11"
    status = main(["animate", str(EXAMPLES / "figure11.yaml"), "--out", str(out), "--cache-dir", str(tmp_path / "cache"),
                   "--no-gif", "--fps", "10"])
    assert status == 0
    printed = capsys.readouterr().out
    assert "learned the right arm map" in printed and str(out) in printed
    for name in ("motion.mp4", "motion.bvh", "speed_profiles.png", "errors.png", "summary.md", "summary.json", "still_01.png"):
        assert (out / name).stat().st_size > 0, name
    summary = json.loads((out / "summary.json").read_text())
    assert summary["controllers"] == {"right": "ASMM", "left": "ASMM"}
    assert all(t["wrist_error_m"] < 0.03 for t in summary["targets"])
    root = bvhio.readAsHierarchy(str(out / "motion.bvh"))
    assert root.Name == "hips"
    assert iio.imread(out / "still_01.png").shape == (720, 540, 3)  # the default size
    # a second run reuses the cached maps; --view and --size reach the video and the stills
    assert main(["animate", str(EXAMPLES / "figure11.yaml"), "--out", str(out), "--cache-dir", str(tmp_path / "cache"),
                 "--no-gif", "--fps", "10", "--view", "side", "--size", "160x120"]) == 0
    assert "learned" not in capsys.readouterr().out
    assert iio.imread(out / "still_01.png").shape == (120, 160, 3)
    assert iio.imread(out / "motion.mp4", index=0).shape == (120, 160, 3)


def test_animate_reports_a_bad_gesture_file(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("gestures:\n  - targets:\n      - hand: right\n        shape: claw\n")
    assert main(["animate", str(bad), "--out", str(tmp_path / "o"), "--gsmm"]) == 2
    err = capsys.readouterr().err
    assert "bad.yaml, line 4" in err and "claw" in err and "Traceback" not in err


def test_learn_a_urdf_robot(tmp_path, capsys):
    # an optional extra (asmm[urdf]/asmm[live]/bvhio), in the test extra that .ci/run installs: skipped only where it was not installed
    pybullet_data = pytest.importorskip("pybullet_data")
    pytest.importorskip("yourdfpy")
    from asmm.control import ASMMMap

    urdf = Path(pybullet_data.getDataPath()) / "kuka_iiwa" / "model.urdf"
    out = tmp_path / "iiwa.npz"
    assert main(["learn", "--urdf", str(urdf), "--tip", "lbr_iiwa_link_7", "--samples", "300", "--out", str(out)]) == 0
    learned = ASMMMap.load(out)
    assert learned.n_dof == 7 and learned.chain_name == "lbr_iiwa"
    assert isinstance(learned.settings.joint_scale, tuple)  # measured, the default with --urdf
    assert (learned.settings.novelty, learned.settings.epsilon, learned.settings.n_neighbors) == ("sensory", 0.2, 80)
    assert learned.n_candidates > learned.n_samples  # the sensory test rejects some
    assert main(["learn", "--urdf", str(urdf), "--tip", "lbr_iiwa_link_7", "--samples", "300", "--out", str(out),
                 "--novelty", "joint", "--neighbors", "20"]) == 0
    assert (ASMMMap.load(out).settings.novelty, ASMMMap.load(out).settings.n_neighbors) == ("joint", 20)
    assert main(["learn", "--urdf", str(urdf), "--tip", "no_link", "--samples", "300", "--out", str(out)]) == 2
    assert "tip (--tip) must be a link" in capsys.readouterr().err
    assert main(["learn", "--tip", "lbr_iiwa_link_7", "--samples", "300", "--out", str(out)]) == 2
    assert "tip (--tip) must be given with urdf" in capsys.readouterr().err


def test_reach_with_a_relative_tolerance(capsys):
    assert main(["reach", "--target", "0.3", "0.35", "1.2", "--gsmm", "--start", "10", "10", "0", "30", "0", "0", "0",
                 "--tolerance", "5%"]) == 0
    assert "reached" in capsys.readouterr().out
    with pytest.raises(SystemExit) as exit_info:
        main(["reach", "--target", "0", "0", "1", "--gsmm", "--tolerance", "5x"])
    assert exit_info.value.code == 2
    assert "argument --tolerance: expected a distance in metres or a share of the chain's workspace radius like 5%" \
        in capsys.readouterr().err


def test_reach_a_urdf_robot_with_its_map(tmp_path, capsys):
    # an optional extra (asmm[urdf]/asmm[live]/bvhio), in the test extra that .ci/run installs: skipped only where it was not installed
    pybullet_data = pytest.importorskip("pybullet_data")
    pytest.importorskip("yourdfpy")
    urdf = str(Path(pybullet_data.getDataPath()) / "kuka_iiwa" / "model.urdf")
    robot = ["--urdf", urdf, "--tip", "lbr_iiwa_link_7"]
    model = str(tmp_path / "iiwa.npz")
    assert main(["learn", *robot, "--samples", "300", "--out", model]) == 0
    code = main(["reach", "--model", model, *robot, "--target", "0.3", "0.3", "0.8", "--start", *["10"] * 7])
    assert code in (0, 1) and "ASMM (N=300)" in capsys.readouterr().out  # reached or not: it ran on the robot
    assert main(["reach", "--model", model, "--height", "1.75", "--target", "0.3", "0.3", "0.8"]) == 2  # the arm is not the robot
    assert "learned within other limits" in capsys.readouterr().err
    assert main(["reach", "--gsmm", *robot, "--target", "0.3", "0.3", "0.8", "--start", "0", "0", "0"]) == 2
    assert "q0 (--start) must have shape (7,)" in capsys.readouterr().err


def test_a_robot_map_finds_its_urdf_where_it_was_or_beside_it(tmp_path, capsys):
    # an optional extra (asmm[urdf]/asmm[live]/bvhio), in the test extra that .ci/run installs: skipped only where it was not installed
    pybullet_data = pytest.importorskip("pybullet_data")
    pytest.importorskip("yourdfpy")
    import shutil

    first = tmp_path / "first"
    first.mkdir()
    shutil.copy(Path(pybullet_data.getDataPath()) / "kuka_iiwa" / "model.urdf", first / "iiwa.urdf")
    assert main(["learn", "--urdf", str(first / "iiwa.urdf"), "--tip", "lbr_iiwa_link_7", "--samples", "300",
                 "--out", str(first / "iiwa.npz")]) == 0
    reach = ["reach", "--target", "0.3", "0.3", "0.8", "--start", *["10"] * 7]
    assert main([*reach, "--model", str(first / "iiwa.npz")]) in (0, 1)  # the robot of the map, no --urdf
    assert "ASMM (N=300)" in capsys.readouterr().out
    moved = tmp_path / "moved"
    first.rename(moved)  # the map and its robot moved together
    assert main([*reach, "--model", str(moved / "iiwa.npz")]) in (0, 1)
    assert "ASMM (N=300)" in capsys.readouterr().out
    (moved / "iiwa.urdf").unlink()
    assert main([*reach, "--model", str(moved / "iiwa.npz")]) == 2
    err = capsys.readouterr().err
    assert "learned on the URDF robot" in err and "give its file with --urdf" in err


def test_reproduce_on_a_urdf_robot(tmp_path, capsys, monkeypatch):
    # an optional extra (asmm[urdf]/asmm[live]/bvhio), in the test extra that .ci/run installs: skipped only where it was not installed
    pybullet_data = pytest.importorskip("pybullet_data")
    pytest.importorskip("yourdfpy")
    urdf = str(Path(pybullet_data.getDataPath()) / "kuka_iiwa" / "model.urdf")
    robot = ["--urdf", urdf, "--tip", "lbr_iiwa_link_7"]
    out = tmp_path / "iiwa"
    tiny = ["--quick", "--runs", "1", "--targets", "6", "--sizes", "100,150", "--workers", "1"]
    assert main(["reproduce", *tiny, *robot, "--out", str(out)]) == 0
    assert {p.name for p in out.iterdir()} == REPRODUCE_OUTPUTS | {MANIFEST}
    result = json.loads((out / "results.json").read_text())
    assert result["settings"]["urdf"] == urdf and result["settings"]["learning"]["joint_scale"] == "sensitivity"
    assert result["settings"]["learning"]["novelty"] == "sensory" and result["settings"]["loop"]["limit_avoidance"] == 0.5
    reach = result["chain"]["reach"]
    report = (out / "report.md").read_text()
    assert "on the robot `lbr_iiwa`" in report and "`lbr_iiwa`, 7 DOF" in report
    assert f"reach {reach:.3f} m" in report and f"{0.05 * reach:.3g} m (5% of the reach)" in report
    # the options change the robot's defaults
    import asmm.experiments

    given = []
    monkeypatch.setattr(asmm.experiments, "reproduce", lambda settings, *a, **k: given.append(settings) or [])
    assert main(["reproduce", *tiny, *robot, "--tolerance", "0.1", "--joint-scale", "uniform", "--out", str(out)]) == 0
    assert given[0].loop.tolerance == 0.1 and given[0].learning.joint_scale == "uniform"
    assert main(["reproduce", "--height", "1.6", "--out", str(out)]) == 0  # the arm's height
    assert given[1].height == 1.6 and given[1].urdf is None and given[1].learning.joint_scale == "uniform"
    capsys.readouterr()
    # refused before any work, with the option named
    for argv, message in (
        ([*robot, "--height", "1.8"], "height (--height) is the arm preset's body height and does not apply to a URDF robot"),
        (["--urdf", urdf, "--tip", "no_link"], "tip (--tip) must be a link"),
        (["--urdf", str(tmp_path / "none.urdf"), "--tip", "x"], "path (--urdf) must be an existing URDF file"),
        (["--tip", "lbr_iiwa_link_7"], "tip (--tip) must be given with urdf"),
        (["--urdf", urdf], "tip (--tip) must name a link of the URDF robot, got None"),
    ):
        assert main(["reproduce", *tiny, *argv, "--out", str(tmp_path / "refused")]) == 2
        assert message in capsys.readouterr().err
    assert not (tmp_path / "refused").exists()


def test_reproduce_loads_the_urdf_robot_once(tmp_path, monkeypatch):
    # an optional extra (asmm[urdf]), in the test extra that .ci/run installs: skipped only where it was not installed
    pybullet_data = pytest.importorskip("pybullet_data")
    pytest.importorskip("yourdfpy")
    import asmm.experiments
    import asmm.kinematics.urdf
    from asmm.experiments import protocol

    urdf = str(Path(pybullet_data.getDataPath()) / "kuka_iiwa" / "model.urdf")
    loads = []

    def counted(*args, **kwargs):
        loads.append(args[0])
        return load_urdf(*args, **kwargs)

    load_urdf = asmm.kinematics.urdf.load_urdf
    monkeypatch.setattr(asmm.kinematics.urdf, "load_urdf", counted)  # what ChainSource.load reads
    monkeypatch.setattr(asmm.experiments, "reproduce", lambda settings, *a, **k: [])
    protocol._load_chain.cache_clear()  # loaded by the tests before
    assert main(["reproduce", "--quick", "--urdf", urdf, "--tip", "lbr_iiwa_link_7", "--tolerance", "0.1",
                 "--out", str(tmp_path / "iiwa")]) == 0
    assert loads == [urdf]


class _FakeViewer:
    """Stands in for the live viewer: records how it was made, stops at once (no server is started)."""

    made = []

    def __init__(self, character, *, host, port, gesture_dirs, out_dir, allowed_origins=()):
        self.made.append({"host": host, "port": port, "folders": list(gesture_dirs), "origins": list(allowed_origins)})
        self.url, self.gestures = f"http://{host}:{port}/", {}

    def start_controllers(self, maps):
        raise KeyboardInterrupt  # Ctrl-C

    def close(self):
        self.made[-1]["closed"] = True


def test_live_binds_the_loopback_address_unless_host_says_otherwise(monkeypatch, capsys, tmp_path):
    import asmm.live.server

    monkeypatch.setattr(asmm.live.server, "LiveViewer", _FakeViewer)
    assert main(["live", "--gsmm", "--gestures", str(tmp_path)]) == 0
    out, err = capsys.readouterr()
    made = _FakeViewer.made[-1]
    assert made["host"] == "127.0.0.1" and made["port"] == 8080 and made["closed"]
    assert tmp_path in made["folders"] or str(tmp_path) in map(str, made["folders"])
    assert "open http://127.0.0.1:8080/" in out and "warning" not in err and "stopped" in err
    assert main(["live", "--gsmm", "--host", "0.0.0.0", "--port", "9000", "--allow-origin", "http://studio:9000"]) == 0
    err = capsys.readouterr().err
    assert _FakeViewer.made[-1]["host"] == "0.0.0.0" and _FakeViewer.made[-1]["origins"] == ["http://studio:9000"]
    assert "warning: binding 0.0.0.0" in err
    assert main(["live", "--gsmm", "--host", "192.0.2.7"]) == 2  # no address of this machine: refused before the viewer
    assert "cannot be bound" in capsys.readouterr().err


def test_live_without_viser_says_what_to_install(monkeypatch, capsys):
    import sys

    monkeypatch.setitem(sys.modules, "viser", None)
    assert main(["live", "--gsmm", "--port", "0"]) == 2
    assert "pip install 'asmm[live]'" in capsys.readouterr().err


def test_reach_does_not_write_over_the_urdf_its_map_needs(tmp_path, capsys):
    # yourdfpy is the optional asmm[urdf] extra, in the test extra that .ci/run installs: skipped only where it was not installed
    pytest.importorskip("yourdfpy")
    from asmm.control import LearningSettings, learn_asmm_map
    from asmm.character.arm import human_arm
    from asmm.kinematics.urdf import load_urdf, write_urdf

    urdf = write_urdf(human_arm(), tmp_path / "robot.urdf")
    before = urdf.read_bytes()
    model = learn_asmm_map(load_urdf(urdf, tip="tip"), LearningSettings(n_samples=200), rng=0).save(tmp_path / "r.npz")
    status = main(["reach", "--model", str(model), "--target", "0.3", "0.35", "1.2", "--out", str(urdf)])
    assert status == 2 and "which is the map's URDF robot" in capsys.readouterr().err
    assert urdf.read_bytes() == before


@pytest.mark.parametrize("args, message", [
    (["--samples", "1000000"], "--samples asks for a map of 1,000,000 samples"),
    (["--reaches", "10000,10000,10000", "--runs", "1000"], "simulates 480,000,000 reaches"),
])
def test_a_costly_adaptation_experiment_needs_yes(tmp_path, capsys, args, message):
    assert main(["adapt", *args, "--out", str(tmp_path / "a")]) == 2
    err = capsys.readouterr().err
    assert message in err and "pass --yes" in err and not (tmp_path / "a").exists()


def test_the_dask_address_has_its_own_name_and_the_old_one_is_a_hidden_alias():
    from asmm.cli import build_parser

    parser = build_parser()
    for option in ("--dask-address", "--scheduler"):
        args = parser.parse_args(["sweep", option, "tcp://h:8786", "--out", "o"])
        assert args.dask_address == "tcp://h:8786"
    assert parser.parse_args(["reproduce", "--scheduler", "local", "--out", "o"]).deprecated == [("--scheduler",
                                                                                                  "--dask-address")]
    sub = next(a for a in parser._actions if a.dest == "command").choices["sweep"]
    assert "--dask-address" in sub.format_help() and "--scheduler" not in sub.format_help()


def test_workers_with_a_schedulers_address_are_warned_about(tmp_path, capsys, monkeypatch):
    import asmm.experiments as experiments

    monkeypatch.setattr(experiments, "reproduce", lambda settings, out, workers, **kw: [])
    monkeypatch.setitem(__import__("sys").modules, "distributed", None)  # no Dask: refused after the warning
    assert main(["reproduce", "--quick", "--workers", "2", "--dask-address", "tcp://h:8786", "--out",
                 str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert "warning: --workers is not used with --dask-address tcp://h:8786" in err
    assert "dask_address (--dask-address) needs dask.distributed" in err
