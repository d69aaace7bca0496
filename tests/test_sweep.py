"""Sweeps run on a local Dask cluster and keep failures as rows."""

import pytest

import dropsph
from dropsph import scenes

pytest.importorskip("dask.distributed")


def tank(depth, dx=None):
    # a case with a non-positive depth fails with SceneError inside the worker
    return scenes.hydrostatic_tank(width=0.05, depth=depth, dx=0.01)


def test_two_case_sweep_on_local_dask_cluster():
    from dask.distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        df = dropsph.sweep(tank, {"depth": [0.04, 0.05]}, t_end=0.002, client=client, progress=False)
    assert list(df["depth"]) == [0.04, 0.05]
    assert (df["error"] == "").all()
    assert (df["steps"] > 0).all()


def test_failed_case_is_recorded_and_others_survive():
    df = dropsph.sweep(tank, {"depth": [-1.0, 0.05]}, t_end=0.002, max_workers=2, progress=False)
    assert len(df) == 2
    bad = df[df["depth"] == -1.0].iloc[0]
    good = df[df["depth"] == 0.05].iloc[0]
    assert "SceneError" in bad["error"] and "depth" in bad["error"]
    assert good["error"] == "" and good["steps"] > 0
