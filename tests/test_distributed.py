"""Sweeps on Dask (issue 6): a LocalCluster on loopback gives the local files bit for bit."""

import json

import numpy as np
import pytest

from tenstack.cli import main
from tenstack.design.backends import map_ordered
from tenstack.design.distributed import (
    check_scheduler_address,
    dask_backend,
    dask_client,
)
from tenstack.design.space import paper_space
from tenstack.design.sweep import SweepSpec, read_sweep, run_sweep

SPEC = SweepSpec(paper_space(7), chunk_size=300, quantities=("alpha_sing", "total_energy"))


@pytest.fixture(scope="module", autouse=True)
def dask_scratch_in_the_tests_folder(tmp_path_factory):
    """Dask's workers write ``dask-scratch-space``: in this module's temporary folder,
    not in the system's (or the working directory)."""
    import dask

    with dask.config.set({"temporary-directory": str(tmp_path_factory.mktemp("dask"))}):
        yield


@pytest.fixture(scope="module")
def local_table(tmp_path_factory):
    out = tmp_path_factory.mktemp("local") / "sweep"
    run_sweep(SPEC, out)
    return read_sweep(out)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory, dask_scratch_in_the_tests_folder):
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False, host="127.0.0.1",
                      protocol="tcp://", dashboard_address="127.0.0.1:0", silence_logs=50,
                      local_directory=str(tmp_path_factory.mktemp("workers"))) as c:
        yield c


def same(a, b):
    assert a.column_names == b.column_names
    for name in a.column_names:
        x, y = a.column(name).to_numpy(), b.column(name).to_numpy()
        assert np.array_equal(x.view(np.int64), y.view(np.int64)), name


def test_existing_cluster_gives_the_local_result_bit_for_bit(tmp_path, cluster, local_table):
    assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
    with dask_client(scheduler=cluster.scheduler_address) as client:
        res = run_sweep(SPEC, tmp_path / "dask", backend=dask_backend(client, in_flight=3))
    assert res.computed == SPEC.chunk_count
    same(read_sweep(tmp_path / "dask"), local_table)


def test_dask_run_resumes_a_local_one(tmp_path, cluster, local_table):
    out = tmp_path / "mixed"
    run_sweep(SPEC, out, max_chunks=3)
    with dask_client(scheduler=cluster.scheduler_address) as client:
        res = run_sweep(SPEC, out, resume=True, backend=dask_backend(client))
    assert (res.resumed, res.computed) == (3, SPEC.chunk_count - 3)
    same(read_sweep(out), local_table)


def test_cli_sweep_on_the_cluster(tmp_path, cluster, local_table, capsys):
    out = tmp_path / "cli"
    code = main(["sweep", "--out", str(out), "--points", "7", "--chunk-size", "300",
                 "--energy", "--scheduler", cluster.scheduler_address, "--quiet", "--json"])
    assert code == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["runner"].startswith("dask tcp://127.0.0.1:")
    same(read_sweep(out), local_table)


def test_local_cluster_started_by_the_library(tmp_path, local_table):
    with dask_client(workers=2, processes=False) as client:
        assert len(client.nthreads()) == 2
        run_sweep(SPEC, tmp_path / "lc", backend=dask_backend(client))
    same(read_sweep(tmp_path / "lc"), local_table)


def test_map_ordered_keeps_the_order(cluster):
    with dask_client(scheduler=cluster.scheduler_address) as client:
        got = list(map_ordered(dask_backend(client, in_flight=4), pow,
                               [(i, 2) for i in range(25)]))
    assert got == [i * i for i in range(25)]
    assert list(map_ordered(None, pow, [(3, 2), (2, 3)])) == [9, 8]


def test_bad_scheduler_addresses():
    for bad in ("localhost:8786", "tcp://", "http://x:1/path", ""):
        with pytest.raises(ValueError, match="tcp://HOST:PORT"):
            check_scheduler_address(bad)
    assert check_scheduler_address("tcp://127.0.0.1:8786") == "tcp://127.0.0.1:8786"


def test_unreachable_scheduler_is_one_line_exit_2(tmp_path, capsys):
    import socket

    # bound but not listening: connections are refused, and no other process can take
    # the port while the test runs (closing it first would be a race)
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
        code = main(["sweep", "--out", str(tmp_path / "x"), "--points", "3", "--quiet",
                     "--scheduler", f"tcp://127.0.0.1:{port}", "--timeout", "2"])
    assert code == 2
    err = capsys.readouterr().err
    assert err.startswith("tenstack: error:") and err.count("\n") == 1
    assert not (tmp_path / "x").exists()


def test_grid_search_on_the_cluster_is_the_local_one(cluster):
    from tenstack.design.optimize import grid_search

    space = paper_space(6)
    with dask_client(scheduler=cluster.scheduler_address) as client:
        for objective, kw in (("alpha_sing", {}), ("energy", {"target": 0.6,
                                                               "workspace_tol": 0.05}),
                              ("pareto", {})):
            here = grid_search(space, objective, chunk_size=200, **kw)
            there = grid_search(space, objective, chunk_size=200,
                                backend=dask_backend(client), **kw)
            assert here.success and there.success
            assert json.dumps(here.to_dict(), sort_keys=True, default=str) == \
                json.dumps(there.to_dict(), sort_keys=True, default=str)


def test_cli_optimize_on_the_cluster(cluster, capsys):
    args = ["optimize", "--points", "6", "--chunk-size", "300", "--json", "--quiet"]
    assert main(args) == 0
    local = capsys.readouterr().out
    assert main([*args, "--scheduler", cluster.scheduler_address]) == 0
    assert capsys.readouterr().out == local
    assert main([*args, "--workers", "1", "--scheduler", cluster.scheduler_address]) == 2
    assert "not both" in capsys.readouterr().err


def test_cli_sweep_with_a_local_worker_process(tmp_path, local_table, capsys):
    out = tmp_path / "workers"
    code = main(["sweep", "--out", str(out), "--points", "7", "--chunk-size", "300",
                 "--energy", "--workers", "1", "--quiet", "--json"])
    assert code == 0
    assert json.loads(capsys.readouterr().out)["runner"] == "dask LocalCluster x1"
    same(read_sweep(out), local_table)


def test_chunk_files_are_byte_identical_local_and_on_the_cluster(tmp_path, cluster):
    small = SweepSpec(paper_space(5), chunk_size=200, quantities=("alpha_sing", "total_energy"))
    run_sweep(small, tmp_path / "here")
    with dask_client(scheduler=cluster.scheduler_address) as client:
        run_sweep(small, tmp_path / "there", backend=dask_backend(client))
    names = sorted(p.name for p in (tmp_path / "here").glob("chunk-*.parquet"))
    assert len(names) == small.chunk_count
    for name in names:
        assert (tmp_path / "here" / name).read_bytes() == (tmp_path / "there" / name).read_bytes()
    # every file of the sweep, the journal too (its lines end in chunk order)
    files = sorted(p.name for p in (tmp_path / "here").iterdir())
    assert files == sorted(p.name for p in (tmp_path / "there").iterdir())
    for name in files:
        assert (tmp_path / "here" / name).read_bytes() == \
            (tmp_path / "there" / name).read_bytes(), name


def test_backends_order_results_whatever_order_they_finish_in():
    from tenstack.design.backends import LocalBackend

    class Reversed:
        threads_per_task = None
        remote = False

        def map_unordered(self, fn, args, keys):
            yield from reversed(list(LocalBackend().map_unordered(fn, args, keys)))

    args = [(i, 2) for i in range(6)]
    assert list(map_ordered(Reversed(), pow, args)) == [i * i for i in range(6)]
    assert next(LocalBackend().map_unordered(pow, args, [5, 4, 3, 2, 1, 0])) == (5, 0)


def test_data_flows_one_way_inside_design():
    """optimize and sweep know only the backend protocol; distributed implements it."""
    import ast
    from pathlib import Path

    import tenstack.design as design

    def imports(name):
        tree = ast.parse((Path(design.__file__).parent / f"{name}.py").read_text())
        return {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}

    for user in ("optimize", "sweep"):
        assert "tenstack.design.distributed" not in imports(user)
        assert "tenstack.design.backends" in imports(user)
    assert {"tenstack.design.sweep", "tenstack.design.optimize"}.isdisjoint(
        imports("distributed"))
