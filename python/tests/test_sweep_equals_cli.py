"""clunk.sweep is the C++ sweep: its DataFrame equals `clunk sweep`'s table read back with pandas, bit for bit
(column names, order, dtypes, index, every double), threaded and on a Dask LocalCluster."""

import hashlib

import numpy as np
import pandas as pd
import pytest

import clunk

GRID_ARGS = ["--grid", "element.k23.clearance=0.0005:0.002:4", "--grid", "time.t_end=0.2,0.3"]
GRID = {"element.k23.clearance": "0.0005:0.002:4", "time.t_end": "0.2,0.3"}
TA_TB = [(0.025, 0.075), (0.06, 0.05), (0.03, 0.07)]  # case 1: valid alone, ta > tb together


def read_csv(path):
    """The CLI's CSV with pandas alone: integers Int64, text string, reals exact (17 digits, round trip)."""
    header = pd.read_csv(path, nrows=0, comment="#").columns  # after the provenance lines
    text = {"error", "Q1", "peak_alpha_body", "termination"}
    integer = {"events", "primaries", "secondaries", "single_sided", "segments", "configurations", "evaluations",
               "root_iterations", "scan_intervals"}
    dtype = {c: "string" if c in text else "Int64" if c in integer else "float64" for c in header}
    dtype["case"] = "int64"
    df = pd.read_csv(path, comment="#", dtype=dtype, keep_default_na=False, na_values=[""], float_precision="round_trip")
    return df.set_index("case")


@pytest.fixture(scope="module")
def grid_tables(cli, tmp_path_factory):
    d = tmp_path_factory.mktemp("grid")
    cli("sweep", *GRID_ARGS, "--threads", "2", "--quiet", "--out", d / "t.csv")
    cli("sweep", *GRID_ARGS, "--quiet", "--out", d / "t.jsonl")
    cli("sweep", *GRID_ARGS, "--quiet", "--out", d / "t.h5")
    return d / "t.csv", d / "t.jsonl"


@pytest.fixture(scope="module")
def error_tables(cli, tmp_path_factory):
    d = tmp_path_factory.mktemp("error")
    (d / "cases.csv").write_text("excitation.0.ta,excitation.0.tb\n" + "".join(f"{a},{b}\n" for a, b in TA_TB))
    cli("sweep", "--cases", d / "cases.csv", "--quiet", "--out", d / "t.csv")
    return d / "t.csv"


def error_design():
    return clunk.cases([{"excitation.0.ta": a, "excitation.0.tb": b} for a, b in TA_TB])


def test_threaded_sweep_equals_cli_csv(grid_tables):
    csv, jsonl = grid_tables
    expected = read_csv(csv)
    assert len(expected) == 8 and expected["error"].isna().all()
    for threads in (1, 2):
        pd.testing.assert_frame_equal(clunk.sweep(clunk.grid(GRID), threads=threads), expected, check_exact=True)
    # the same grid given as numbers, first path slowest as the CLI's --grid
    numbers = clunk.grid({"element.k23.clearance": [0.0005, 0.001, 0.0015, 0.002], "time.t_end": [0.2, 0.3]})
    pd.testing.assert_frame_equal(clunk.sweep(numbers, threads=2), expected, check_exact=True)
    # clunk.read_table reads both formats to the same frame
    pd.testing.assert_frame_equal(clunk.read_table(csv), expected, check_exact=True)
    pd.testing.assert_frame_equal(clunk.read_table(jsonl), expected, check_exact=True)
    h5 = clunk.read_table(csv.with_suffix(".h5"))
    pd.testing.assert_frame_equal(h5, expected, check_exact=True)
    # the provenance, as the CSV's comment lines give it
    def provenance(df):  # the command lines differ (--out, --threads)
        return {k: v for k, v in df.attrs["provenance"].items() if k != "command_line"}
    prov = provenance(h5)
    assert prov == provenance(clunk.read_table(csv)) == provenance(clunk.read_table(jsonl))
    assert h5.attrs["provenance"]["command_line"][-2:] == ["--out", str(csv.with_suffix(".h5"))]
    assert prov["scene_sha256"] == hashlib.sha256(prov["scene_toml"].encode()).hexdigest()


def test_read_table_refuses_an_edited_row(grid_tables, tmp_path):
    csv, _ = grid_tables
    text = csv.read_text().splitlines(keepends=True)
    row = next(i for i, l in enumerate(text) if l.startswith("3,"))
    text[row] = text[row].replace(",", ",9", 2)  # the same row with its numbers changed
    (tmp_path / "edited.csv").write_text("".join(text))
    with pytest.raises(clunk.InputError) as e:
        clunk.read_table(tmp_path / "edited.csv")
    assert str(e.value).startswith(str(tmp_path / "edited.csv") + ": ")
    with pytest.raises(clunk.InputError):
        clunk.read_table(tmp_path / "table.txt")


def test_case_error_equals_cli(error_tables):
    expected = read_csv(error_tables)
    assert expected["error"].notna().tolist() == [False, True, False]
    assert pd.isna(expected.loc[1, "events"]) and np.isnan(expected.loc[1, "t_d_s"])
    pd.testing.assert_frame_equal(clunk.sweep(error_design(), threads=2), expected, check_exact=True)


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")  # only the Dask test is skipped without it
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, host="127.0.0.1",
                                  dashboard_address=":0") as cluster:
        with distributed.Client(cluster) as c:
            yield c


def test_dask_sweep_equals_cli_csv(client, grid_tables, error_tables):
    expected = read_csv(grid_tables[0])
    for chunk in (None, 1, 3):
        pd.testing.assert_frame_equal(clunk.sweep(clunk.grid(GRID), client=client, chunk_size=chunk), expected,
                                      check_exact=True)
    pd.testing.assert_frame_equal(clunk.sweep(error_design(), client=client, chunk_size=1), read_csv(error_tables),
                                  check_exact=True)
