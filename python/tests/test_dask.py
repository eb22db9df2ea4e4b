"""The Dask path: a LocalCluster of 2 worker processes gives the threaded sweep's DataFrame bit for bit."""

import pandas as pd
import pytest

import clunk

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, host="127.0.0.1", dashboard_address=":0") as cluster:
        with distributed.Client(cluster) as c:
            yield c


def test_local_cluster_equals_threaded_sweep(client):
    design = clunk.grid({"excitation.0.Tm": [40.0, 70.0, 100.0, 120.0], "excitation.0.dTm": [-40.0, -90.0, -160.0]})
    scene = clunk.paper_scene().with_parameters({"metrics.tw1": 0.003})
    local = clunk.sweep(design, scene, threads=2)
    for chunk in (None, 1, 5):
        remote = clunk.sweep(design, scene, client=client, chunk_size=chunk)
        pd.testing.assert_frame_equal(remote, local, check_exact=True)


def test_scheduler_address_and_errors(client):
    design = clunk.cases([{"element.k23.clearance": v} for v in (0.001, 0.002, -1.0)])
    with pytest.raises(clunk.InputError) as e:  # refused before anything is sent
        clunk.sweep(design, client=client.scheduler.address, chunk_size=1)
    assert str(e.value).startswith("design: element.k23.clearance: -1: ")
    design = clunk.cases([{"excitation.0.ta": 0.06, "excitation.0.tb": 0.05}])
    df = clunk.sweep(design, client=client.scheduler.address, chunk_size=1)
    assert df.loc[0, "error"] and pd.isna(df.loc[0, "Q1"])


def test_default_local_cluster():
    design = clunk.grid({"excitation.0.Tm": [50.0, 90.0]})
    pd.testing.assert_frame_equal(clunk.sweep(design, backend="dask"), clunk.sweep(design), check_exact=True)
