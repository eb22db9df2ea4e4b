"""Python results against the command line's JSON and CSV, exactly (JSON doubles round-trip)."""

import csv

import numpy as np

import clunk


def test_events_and_summary_equal_cli_json(cli_json):
    j = cli_json("simulate", "--tm", "100", "--dtm", "-120")
    sol = clunk.simulate(clunk.paper_scene().with_parameters({"excitation.0.Tm": 100.0, "excitation.0.dTm": -120.0}))
    ev = sol.events
    assert ev.dtype.names == ("t_s", "element", "from", "to", "friction")
    assert len(ev) == len(j["events"]) > 10
    assert [(float(e["t_s"]), sol.elements[e["element"]], int(e["from"]), int(e["to"]), bool(e["friction"])) for e in ev] == [
        (e["t_s"], e["element"], e["from"], e["to"], e.get("friction", False)) for e in j["events"]
    ]
    s, c = sol.summary, j["summary"]
    assert set(s) == set(c)
    for k in c:
        if k != "wall_time_s":
            assert s[k] == c[k], k


def test_states_equal_cli_csv(cli, tmp_path):
    path = tmp_path / "s.csv"
    cli("simulate", "--t-end", "0.1", "--csv", path, "--rate", "1000")
    with open(path) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))  # after the provenance lines
    sol = clunk.simulate(clunk.paper_scene().with_parameters({"time.t_end": 0.1}))
    t = np.array([float(r["t_s"]) for r in rows])
    st = sol.states(t)
    assert st["theta_rad"].shape == (101, 5)
    for qty, col in (("theta_rad", "theta_{}_rad"), ("omega_rad_s", "omega_{}_rad_s"), ("alpha_rad_s2", "alpha_{}_rad_s2")):
        for i, name in enumerate(sol.inertias):
            want = np.array([float(r[col.format(name)]) for r in rows])
            np.testing.assert_array_equal(st[qty][:, i], want, err_msg=f"{qty} {name}")


def test_states_outside_the_solution_raise():
    sol = clunk.simulate(clunk.paper_scene().with_parameters({"time.t_end": 0.1}))
    try:
        sol.states([0.2])
    except clunk.InputError as e:
        assert "outside the solution" in str(e)
    else:
        raise AssertionError("no error")


def test_modes_equal_cli_json(cli_json):
    for open_ in ([], ["k23"]):
        j = cli_json("modes", *[a for o in open_ for a in ("--open", o)])
        m = clunk.modes(clunk.paper_scene(), open=open_)
        assert m["configuration"] == j["configuration"]
        assert m["inertias"] == j["inertias"]
        assert m["undamped_f_Hz"].tolist() == j["undamped_f_Hz"]
        assert m["undamped_shapes"].tolist() == j["undamped_shapes"]
        assert len(m["damped"]) == len(j["damped"])
        for a, b in zip(m["damped"], j["damped"]):
            assert (a["f_n_Hz"], a["f_d_Hz"], a["zeta"], a["oscillatory"]) == (b["f_n_Hz"], b["f_d_Hz"], b["zeta"], b["oscillatory"])
            assert (a["lambda"].real, a["lambda"].imag) == (b["lambda_re_1_s"], b["lambda_im_1_s"])
            assert a["shape"].real.tolist() == b["shape_re"] and a["shape"].imag.tolist() == b["shape_im"]


def test_map_equals_cli_json(cli_json):
    j = cli_json("map", "--tm", "60,120", "--ratios", "1,1.4")
    r = clunk.excitation_map(Tm=[60.0, 120.0], ratios=[1.0, 1.4], threads=2)
    assert (r.element, r.body) == (j["element"], j["body"])
    assert len(r.cases) == len(j["cases"]) == 4
    for row, c in zip(r.cases.itertuples(), j["cases"]):
        assert (row.j, row.k, row.Tm_N_m, row.dTm_N_m, row.Q1, row.primaries, row.secondaries, row.single_sided, row.events) == (
            c["j"], c["k"], c["Tm_N_m"], c["dTm_N_m"], c["Q1"], c["primaries"], c["secondaries"], c["single_sided"], c["events"])
    want = [(c["j"], c["k"], im["label"], im["t_s"], im["Q2_J"], im["Q3_rad_s2"], im["Q4_rad_s"], im["Q5_N_m"], im["Q6_rad_s2"],
             im["Q7_rad2_s4"], im["Q7star_rad_s2"])
            for c in j["cases"] for im in c["impacts"] if "label" in im]
    got = [(p.j, p.k, p.point, p.t_s, p.Q2_J, p.Q3_rad_s2, p.Q4_rad_s, p.Q5_N_m, p.Q6_rad_s2, p.Q7_rad2_s4, p.Q7star_rad_s2)
           for p in r.points.itertuples()]
    assert got == want and len(got) >= 4
    for p, t in j["deviations"].items():
        assert r.deviations[p] == t


def test_impacts_of_a_solution_equal_the_map_case(cli_json):
    j = cli_json("map", "--tm", "80", "--ratios", "1")
    im = clunk.simulate(clunk.paper_scene()).impacts()
    c = j["cases"][0]
    assert im["Q1"] == c["Q1"] and im["primaries"] == c["primaries"]
    assert [(i["t_s"], i["kind"], i.get("Q7star_rad_s2")) for i in im["impacts"]] == [
        (i["t_s"], i["kind"], i.get("Q7star_rad_s2")) for i in c["impacts"]]


def test_energy_balance_closes():
    e = clunk.simulate(clunk.paper_scene()).energy_balance()
    assert e["dissipated_J"] > 0
    assert abs(e["residual_J"]) < 1e-9 * max(abs(e["work_in_J"]), e["dissipated_J"])


def test_element_torques_equal_cli_csv_with_friction(cli, source_dir, tmp_path):
    # The driveline's clutch damper has friction: the whole torque, its friction part and the state codes
    # are the CSV's, bit for bit, and the damper's friction part is +-T_f wherever it slips.
    scene_path = source_dir / "doc" / "scenes" / "driveline.toml"
    path = tmp_path / "d.csv"
    cli("simulate", "--scene", scene_path, "--t-end", "0.3", "--csv", path, "--rate", "1000")
    with open(path) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    sol = clunk.simulate(clunk.load_scene(str(scene_path)).with_parameters({"time.t_end": 0.3}))
    t = np.array([float(r["t_s"]) for r in rows])
    et = sol.element_torques(t)
    assert et["torque_N_m"].shape == (len(rows), len(sol.elements))
    for j, name in enumerate(sol.elements):
        want = np.array([float(r[f"torque_{name}_N_m"]) for r in rows])
        np.testing.assert_array_equal(et["torque_N_m"][:, j], want, err_msg=name)
        if f"state_{name}" in rows[0]:
            np.testing.assert_array_equal(et["state"][:, j], [int(r[f"state_{name}"]) for r in rows], err_msg=name)
    d = sol.elements.index("damper")
    np.testing.assert_array_equal(et["friction_N_m"][:, d], [float(r["torque_damper_friction_N_m"]) for r in rows])
    np.testing.assert_array_equal(et["friction_state"][:, d], [int(r["friction_state_damper"]) for r in rows])
    slipping = et["friction_state"][:, d] != 0
    assert slipping.sum() > 10 and (~slipping).sum() > 10
    np.testing.assert_array_equal(et["friction_N_m"][slipping, d], 15.0 * et["friction_state"][slipping, d])
