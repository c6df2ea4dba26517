"""--dask-address: the protocol and the sweep on a Dask cluster give the results of one process."""

import json
import socket
import sys
import threading
import time

import pytest

from asmm.cli import main
from asmm.errors import InvalidInputError
from asmm.experiments import ReproduceSettings, reproduce, run_protocol
from asmm.experiments.tasks import RESIDENT_TASKS, task_eval_asmm, task_learn
from asmm.parallel import cluster

pytest.importorskip("distributed", reason="--dask-address needs asmm[cluster], in the test extra that .ci/run installs")

SMALL = ReproduceSettings(runs=2, n_targets=5, sizes=(50, 100, 150), w_sweep=(2.0,), w_sweep_samples=60, fig9_tries=3)
TINY = ["--runs", "2", "--targets", "4", "--sizes", "50,100"]


@pytest.fixture(scope="module")
def local():
    """A LocalCluster of two worker processes, as ``--dask-address local --workers 2`` starts."""
    with cluster.open_cluster("local", 2, resident=RESIDENT_TASKS) as executor:
        yield executor


def test_the_protocol_on_a_local_cluster_gives_the_serial_records(local, tmp_path):
    assert local.slots == 2
    serial = run_protocol(SMALL, workers=1).to_json()
    on_dask = run_protocol(SMALL, executor=local).to_json()
    assert json.dumps(on_dask, sort_keys=True) == json.dumps(serial, sort_keys=True)
    # asmm reproduce --dask-address ADDRESS: the same results.json
    reproduce(SMALL, tmp_path / "r", dask_address=local.client.scheduler.address)
    written = json.loads((tmp_path / "r" / "results.json").read_text())
    assert json.dumps(written, sort_keys=True) == json.dumps(json.loads(json.dumps(serial)), sort_keys=True)


def test_a_learned_map_stays_on_the_worker_that_learned_it(local):
    learned = local.submit(task_learn, SMALL, 0, SMALL.learning, 0).result()
    assert isinstance(learned, cluster.OnWorkers)  # a handle: the map itself did not come here
    holders = local.client.who_has([learned.future])[learned.future.key]
    assert len(holders) == 1
    records = local.submit(task_eval_asmm, SMALL, 0, learned, SMALL.sizes).result()
    assert [r["n_samples"] for r in records] == list(SMALL.sizes)


def test_a_task_error_comes_back_as_in_the_process_pool(local):
    future = local.submit(task_learn, SMALL, 0, "not settings", 0)
    with pytest.raises(InvalidInputError, match="settings must be a LearningSettings, got 'not settings'"):
        future.result()  # the command prints it and exits 2, as with the process pool


def test_sweep_on_a_local_cluster_gives_the_table_of_the_pool_and_of_one_process(tmp_path, capsys):
    tables = {}
    for name, extra in (("serial", ["--workers", "1"]), ("pool", ["--workers", "2"]),
                        ("dask", ["--dask-address", "local", "--workers", "2"])):
        out = tmp_path / name
        assert main(["sweep", "--param", "direction_weight=0.5,2", "--param", "n_neighbors=20,40", *TINY, *extra,
                     "--out", str(out)]) == 0
        tables[name] = (out / "sweep.csv").read_text()
    assert tables["dask"] == tables["pool"] == tables["serial"]
    assert json.loads((tmp_path / "dask" / "sweep.json").read_text())["executor"] == "local Dask cluster of 2 workers"


def test_without_dask_the_option_says_what_to_install(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed raises ImportError
    assert main(["reproduce", "--quick", "--dask-address", "local", "--out", str(tmp_path / "r")]) == 2
    assert "pip install 'asmm[cluster]'" in capsys.readouterr().err
    assert main(["sweep", "--param", "epsilon=0.1", *TINY, "--dask-address", "tcp://h:8786", "--out", str(tmp_path)]) == 2
    assert "dask_address (--dask-address) needs dask.distributed, which is not installed" in capsys.readouterr().err


def _silent_peer():
    """A TCP port that accepts connections and never answers: not a Dask scheduler."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(8)
    held = []
    threading.Thread(target=lambda: [held.append(server.accept()) for _ in range(8)], daemon=True).start()
    return server, f"tcp://127.0.0.1:{server.getsockname()[1]}"


def test_an_unreachable_scheduler_is_refused_in_bounded_time(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(cluster, "CONNECT_TIMEOUT_S", 1.0)
    server, silent = _silent_peer()
    with server:
        for address in ("tcp://127.0.0.1:1", silent):
            started = time.monotonic()
            assert main(["reproduce", "--quick", "--dask-address", address, "--out", str(tmp_path / "r")]) == 2
            err = capsys.readouterr().err
            assert time.monotonic() - started < 8
            assert f"dask_address (--dask-address) '{address}' could not be reached" in err and "Traceback" not in err
    assert not (tmp_path / "r").exists()
    assert main(["reproduce", "--quick", "--dask-address", "http://h:1", "--out", str(tmp_path / "r")]) == 2
    assert "unknown address scheme 'http'" in capsys.readouterr().err


def test_workers_of_another_asmm_version_are_refused(local, monkeypatch):
    address = local.client.scheduler.address
    with cluster.open_cluster(address) as executor:  # a scheduler's address: the workers' asmm is checked
        assert executor.slots == 2
    monkeypatch.setattr(cluster, "__version__", "0.0.0")
    refused = pytest.raises(InvalidInputError, match=r"its workers must run asmm 0\.0\.0, as this process, got \{")
    with refused, cluster.open_cluster(address):
        pass


def test_the_old_option_name_still_works_and_says_so(tmp_path, capsys):
    out = tmp_path / "s"
    assert main(["sweep", "--param", "direction_weight=2", *TINY, "--scheduler", "local", "--workers", "1",
                 "--out", str(out)]) == 0
    assert "warning: --scheduler is deprecated: use --dask-address" in capsys.readouterr().err
    assert json.loads((out / "sweep.json").read_text())["executor"] == "local Dask cluster of 1 worker"


def test_the_resident_tasks_must_be_functions():
    with pytest.raises(InvalidInputError, match="resident must be an iterable of task functions, got 3"):
        with cluster.open_cluster("local", 1, resident=3):
            pass
