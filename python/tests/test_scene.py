import pickle

import pytest

import clunk


def test_paper_scene_and_paths(source_dir):
    sc = clunk.paper_scene()
    assert sc.source == "<paper scene>"
    assert sc.name == "paper"
    assert sc.inertias == ["J1", "J2", "J3", "J4", "J5"]
    assert sc.elements == ["k12", "k23", "k34", "k45", "k5"]
    assert (sc.t_begin, sc.t_end) == (0.0, 0.5)
    assert sc.text == (source_dir / "doc/scenes/paper.toml").read_text()
    paths = sc.parameter_paths()
    assert paths[:5] == [f"inertia.J{i}.J" for i in range(1, 6)]
    assert "element.k23.clearance" in paths and "excitation.0.Tm" in paths and "time.t_end" in paths
    assert sc.get("element.k23.clearance") == 0.001
    assert sc.get("excitation.0.dTm") == -80.0


def test_load_scene_is_the_file(source_dir):
    path = str(source_dir / "doc/scenes/paper.toml")
    sc = clunk.load_scene(path)
    assert sc.source == path
    a, b = clunk.simulate(sc).events, clunk.simulate(clunk.paper_scene()).events
    assert (a == b).all() and len(a) == 94


def test_with_parameters_is_new_and_checked():
    base = clunk.paper_scene()
    sc = base.with_parameters({"excitation.0.Tm": 100.0, "time.t_end": 0.3})
    assert sc.get("excitation.0.Tm") == 100.0 and sc.t_end == 0.3
    assert base.get("excitation.0.Tm") == 80.0  # unchanged
    assert sc.assignments == [[("excitation.0.Tm", 100.0), ("time.t_end", 0.3)]]
    # a list of pairs, later ones win
    sc2 = base.with_parameters([("excitation.0.Tm", 1.0), ("excitation.0.Tm", 100.0), ("time.t_end", 0.3)])
    assert sc2.get("excitation.0.Tm") == 100.0


def test_pickle_rebuilds_the_same_scene():
    sc = clunk.paper_scene().with_parameters({"excitation.0.Tm": 120.0}).with_parameters({"excitation.0.dTm": -150.0})
    back = pickle.loads(pickle.dumps(sc))
    assert back.assignments == sc.assignments and back.text == sc.text and back.source == sc.source
    assert back.get("excitation.0.dTm") == -150.0
    assert (clunk.simulate(back).events == clunk.simulate(sc).events).all()


def test_parse_assignment():
    assert clunk.parse_assignment("element.k23.clearance=0.002") == ("element.k23.clearance", 0.002)
    with pytest.raises(clunk.InputError):
        clunk.parse_assignment("element.k23.clearance=0.002x")


def test_error_classes():
    assert issubclass(clunk.InputError, ValueError)
    assert issubclass(clunk.NumericalError, RuntimeError)


def test_unknown_path_message():
    with pytest.raises(clunk.InputError) as e:
        clunk.paper_scene().with_parameters({"element.k99.k": 1.0})
    msg = str(e.value)
    assert msg.startswith("<paper scene> (--set): element.k99.k: ")
    assert "element.{k12,k23,k34,k45}.{k,c,clearance,friction,ratio}, element.k5.{k,c,clearance,friction}" in msg
    with pytest.raises(clunk.InputError) as e2:
        clunk.paper_scene().get("nope")
    assert str(e2.value).startswith("<paper scene> (--set): nope: ")


def test_negative_clearance_same_message_as_cli(tmp_path, source_dir, cli):
    text = (source_dir / "doc/scenes/paper.toml").read_text().replace("clearance = 0.001", "clearance = -0.001")
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    _, err = cli("simulate", "--scene", bad, expect=2)
    with pytest.raises(clunk.InputError) as e:
        clunk.load_scene(str(bad))
    assert err == f"clunk: {e.value}\n"
    assert "element.k23.clearance" in str(e.value)
    # the same check through a parameter path
    with pytest.raises(ValueError) as e2:
        clunk.paper_scene().with_parameters({"element.k23.clearance": -0.001})
    assert str(e2.value).startswith("<paper scene> (--set): element.k23.clearance: ")
    assert str(e2.value).endswith(str(e.value).split("element.k23.clearance: ", 1)[1])


def test_missing_file_same_message_as_cli(tmp_path):
    with pytest.raises(clunk.InputError) as e:
        clunk.load_scene(str(tmp_path / "none.toml"))
    assert str(e.value) == f"{tmp_path / 'none.toml'}: file: cannot be opened"


def test_numerical_error_same_message_as_cli(cli):
    # a tiny damper across k23's open gap: a near-defective eigenstructure, refused as numerical trouble
    _, err = cli("simulate", "--set", "element.k23.c=1e-14", expect=3)
    with pytest.raises(clunk.NumericalError) as e:
        clunk.simulate(clunk.paper_scene().with_parameters({"element.k23.c": 1e-14}))
    assert err == f"clunk: {e.value}\n"


def test_public_api_has_docstrings():
    for name in clunk.__all__:
        obj = getattr(clunk, name)
        if name != "OUTPUT_COLUMNS":
            assert obj.__doc__ and len(obj.__doc__.strip()) > 20, name
    for cls in (clunk.Scene, clunk.Solution):
        for attr, value in vars(cls).items():
            if not attr.startswith("_"):
                assert value.__doc__, f"{cls.__name__}.{attr}"


def test_metrics_names_are_parameters(source_dir):
    # metrics.element / metrics.body take names: the impacts are those of the element named in the call
    base = clunk.load_scene(str(source_dir / "doc/scenes/two-clearances.toml"))
    sc = base.with_parameters({"metrics.element": "k45", "metrics.body": "J4", "excitation.0.Tm": 100.0})
    sol = clunk.simulate(sc)
    assert sol.impacts() == sol.impacts(element="k45", body="J4")
    assert sol.impacts() != clunk.simulate(base.with_parameters({"excitation.0.Tm": 100.0})).impacts()
    back = pickle.loads(pickle.dumps(sc))
    assert back.assignments == sc.assignments
    assert clunk.simulate(back).impacts() == sol.impacts()
    assert clunk.parse_assignment("metrics.element=k45") == ("metrics.element", "k45")
    with pytest.raises(clunk.InputError) as e:
        base.with_parameters({"metrics.element": "k12"})
    assert str(e.value).endswith("metrics.element: 'k12' has no clearance")
    with pytest.raises(TypeError) as t:
        base.with_parameters({"metrics.element": 3})
    assert "the value of 'metrics.element' must be a name (str), got int 3" in str(t.value)


def test_simulate_takes_the_cli_options():
    sc = clunk.paper_scene()
    short = clunk.simulate(sc, t_end=0.3)
    same = clunk.simulate(sc.with_parameters({"time.t_end": 0.3}))
    assert short.t_end == 0.3 and (short.events == same.events).all()
    assert repr(short) == f"<clunk.Solution of 'paper': {len(short.events)} events, t = 0 to 0.3 s>"
    with pytest.raises(clunk.NumericalError) as e:
        clunk.simulate(sc, max_scan_intervals=10)
    assert "max_scan_intervals" in str(e.value) or "scan intervals" in str(e.value)
    with pytest.raises(clunk.InputError):
        clunk.simulate(sc, t_end=-1.0)
    with pytest.raises(TypeError):
        clunk.simulate(sc, 0.3)  # keyword only


def test_events_frame_names_the_elements(source_dir):
    sol = clunk.simulate(clunk.load_scene(str(source_dir / "doc/scenes/two-clearances.toml")))
    df = sol.events_frame()
    ev = sol.events
    assert list(df["element"]) == [sol.elements[i] for i in ev["element"]]
    assert list(df["element"].cat.categories) == sol.elements
    assert set(df["element"]) == {"k23", "k45"}
    assert (df["t_s"].to_numpy() == ev["t_s"]).all() and (df["to"].to_numpy() == ev["to"]).all()
