import threading
import time

import numpy as np
import pandas as pd
import pytest

import clunk

GRID = {"excitation.0.Tm": [40.0, 80.0, 120.0], "excitation.0.dTm": [-40.0, -112.0]}


def test_grid_order_and_columns():
    d = clunk.grid(GRID)
    assert d.index.name == "case" and list(d.columns) == list(GRID)
    assert d.to_numpy().tolist() == [[40, -40], [40, -112], [80, -40], [80, -112], [120, -40], [120, -112]]
    # the C++ grid_design (clunk sweep --grid): the same order, and --grid specs taken as strings
    assert clunk.grid({"excitation.0.Tm": "40:120:3", "excitation.0.dTm": "-40,-112"}).equals(d)
    df = clunk.sweep(d, threads=2)
    assert list(df.columns) == list(GRID) + ["error"] + list(clunk.OUTPUT_COLUMNS)
    assert [n for n, _ in clunk._clunk._sweep_columns(list(GRID))] == ["case"] + list(df.columns)
    assert df.index.name == "case" and len(df) == 6 and df.index.dtype == "int64"
    assert df["events"].dtype == "Int64" and df["Q1"].dtype == "string" and df["t_d_s"].dtype == "float64"
    assert df["error"].isna().all()


def test_sweep_case_equals_single_simulation():
    df = clunk.sweep(GRID, threads=2)
    for row in df.itertuples():
        sc = clunk.paper_scene().with_parameters({"excitation.0.Tm": row[1], "excitation.0.dTm": row[2]})
        sol = clunk.simulate(sc)
        im = sol.impacts()
        assert row.events == len(sol.events) == sol.summary["events"]
        assert row.Q1 == im["Q1"] and row.primaries == im["primaries"]
        d = [i for i in im["impacts"] if i["label"] == "d"]
        if d:
            assert row.t_d_s == d[0]["t_s"]
            assert (row.Q2_d_J, row.Q3_d_rad_s2, row.Q4_d_rad_s, row.Q5_d_N_m, row.Q6_d_rad_s2, row.Q7_d_rad2_s4,
                    row.Q7star_d_rad_s2) == tuple(d[0][q] for q in (
                "Q2_J", "Q3_rad_s2", "Q4_rad_s", "Q5_N_m", "Q6_rad_s2", "Q7_rad2_s4", "Q7star_rad_s2"))
        else:
            assert np.isnan(row.t_d_s) and np.isnan(row.Q7star_d_rad_s2)
        for p in ("e", "g", "h"):
            pt = [i for i in im["impacts"] if i["label"] == p]
            t = getattr(row, f"t_{p}_s")
            assert (t == pt[0]["t_s"]) if pt else np.isnan(t)
        assert row.dissipated_J == sol.energy_balance()["dissipated_J"]
        for k in ("segments", "configurations", "evaluations", "root_iterations", "scan_intervals", "max_condition",
                  "termination"):
            assert getattr(row, k) == sol.summary[k], k


def test_sweep_matches_the_map():
    m = clunk.excitation_map(Tm=[80.0, 120.0], ratios=[1.0, 1.4])
    design = clunk.cases([{"excitation.0.Tm": c.Tm_N_m, "excitation.0.dTm": c.dTm_N_m} for c in m.cases.itertuples()])
    df = clunk.sweep(design)
    assert df["Q1"].tolist() == m.cases["Q1"].tolist()
    assert df["events"].tolist() == m.cases["events"].tolist()
    d = m.points[m.points.point == "d"]
    assert df["t_d_s"].tolist() == d["t_s"].tolist()
    assert df["Q7star_d_rad_s2"].tolist() == d["Q7star_rad_s2"].tolist()


def test_thread_count_does_not_change_the_result():
    d = clunk.grid({"excitation.0.Tm": [60.0, 100.0], "element.k23.clearance": [0.0005, 0.001, 0.002]})
    pd.testing.assert_frame_equal(clunk.sweep(d, threads=1), clunk.sweep(d, threads=3), check_exact=True)


def test_refused_design_raises_and_failing_case_has_its_error():
    d = clunk.cases([{"element.k23.clearance": v} for v in (0.001, -1.0, 0.002, -2.0)])
    for threads in (1, 4):
        with pytest.raises(clunk.InputError) as e:
            clunk.sweep(d, threads=threads)
        assert str(e.value).startswith("design: element.k23.clearance: -2: ")  # as clunk sweep checks it
    with pytest.raises(clunk.InputError):
        clunk.sweep({"no.such.path": [1.0]})
    # valid alone, refused together: the case's error column, its outputs missing, the others computed
    d = clunk.cases([{"excitation.0.ta": ta, "excitation.0.tb": tb} for ta, tb in ((0.025, 0.075), (0.06, 0.05))])
    df = clunk.sweep(d, threads=2)
    assert pd.isna(df.loc[0, "error"]) and df.loc[0, "events"] > 0
    assert "excitation" in df.loc[1, "error"] and pd.isna(df.loc[1, "events"]) and pd.isna(df.loc[1, "Q1"])
    assert np.isnan(df.loc[1, "dissipated_J"])


def test_gil_is_released_during_native_work():
    d = clunk.grid({"excitation.0.Tm": np.linspace(40.0, 120.0, 60)})
    done = threading.Event()
    ticks = []

    def run():
        clunk.sweep(d, threads=1)
        done.set()

    t = threading.Thread(target=run)
    start = time.perf_counter()
    t.start()
    while not done.is_set():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    t.join()
    # 60 cases of 1-3 ms on one native thread: the main thread kept running Python code meanwhile (holding
    # the GIL, the sweep would let it tick once or twice)
    assert time.perf_counter() - start > 0.05
    assert len(ticks) >= 20
