"""Misuse of the module raises a Python exception, never crashes the interpreter: each case runs in a child
interpreter (a crash there is a signal exit, which fails the test, instead of ending the suite)."""

import os
import pickle
import subprocess
import sys
import textwrap

import pytest

import clunk


def run_child(code, timeout=120):
    """Runs `code` in a fresh interpreter with this one's path; returns (exit code, stdout, stderr). The
    timeout only ends a child that would otherwise hang: no result depends on it."""
    p = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, timeout=timeout,
                       env=dict(os.environ))
    return p.returncode, p.stdout, p.stderr


def raised(code):
    """The name of the exception `code` raises in a child interpreter (which must not crash)."""
    rc, out, err = run_child(f"""
        import clunk
        try:
            {code}
        except BaseException as e:
            print(type(e).__name__, e)
        else:
            print("no exception")
        """)
    assert rc == 0, f"the interpreter died (exit {rc}): {err}"
    return out.strip()


@pytest.mark.parametrize("code", [
    "clunk.Scene.__new__(clunk.Scene).parameter_paths()",
    "clunk.Scene.__new__(clunk.Scene).name",
    "clunk.Solution.__new__(clunk.Solution).events",
    "clunk.Solution.__new__(clunk.Solution).states([0.0])",
    "clunk.Scene()",
])
def test_an_unconstructed_object_is_refused(code):
    got = raised(code)
    assert got.startswith("TypeError clunk.") and "cannot be created directly" in got, got


def test_a_scene_rebuilt_from_its_reduce_is_the_same_scene():
    rc, out, err = run_child("""
        import clunk
        s = clunk.paper_scene().with_parameters({"excitation.0.Tm": 100.0})
        f, args = s.__reduce__()
        r = f(*args)
        print(r.text == s.text, r.get("excitation.0.Tm"), r.assignments == s.assignments)
        """)
    assert rc == 0, f"the interpreter died (exit {rc}): {err}"
    assert out.split() == ["True", "100.0", "True"]


def test_pickle_and_copy_of_a_scene():
    import copy
    s = clunk.paper_scene().with_parameters([("element.k23.clearance", 0.002)])
    for r in (pickle.loads(pickle.dumps(s)), copy.copy(s), copy.deepcopy(s)):
        assert r.text == s.text and r.source == s.source and r.assignments == s.assignments
        assert r.get("element.k23.clearance") == 0.002
        assert (clunk.simulate(r).events == clunk.simulate(s).events).all()
    # protocol 0 goes through object.__reduce__ (which aborted the interpreter): in a child
    rc, out, err = run_child("""
        import pickle, clunk
        s = clunk.paper_scene().with_parameters([("element.k23.clearance", 0.002)])
        r = pickle.loads(pickle.dumps(s, protocol=0))
        print(r.text == s.text, r.get("element.k23.clearance"))
        """)
    assert rc == 0, f"the interpreter died (exit {rc}): {err}"
    assert out.split() == ["True", "0.002"]


@pytest.mark.parametrize("code", [
    "pickle.dumps(clunk.simulate(clunk.paper_scene().with_parameters({'time.t_end': 0.05})))",
    "clunk.simulate(clunk.paper_scene().with_parameters({'time.t_end': 0.05})).__reduce__()",
])
def test_a_solution_does_not_pickle(code):
    got = raised("import pickle; " + code)
    assert got.startswith("TypeError a clunk.Solution does not pickle"), got


@pytest.mark.parametrize("values, message", [
    ({"excitation.0.Tm": "abc"}, "the value of 'excitation.0.Tm' must be a real number, got str 'abc'"),
    ({"excitation.0.Tm": None}, "the value of 'excitation.0.Tm' must be a real number, got NoneType None"),
    ({"excitation.0.Tm": 1j}, "the value of 'excitation.0.Tm' must be a real number, got complex 1j"),
    ([("excitation.0.Tm", "80")], "the value of 'excitation.0.Tm' must be a real number, got str '80'"),
    ({1: 2.0}, "a parameter path is a str, got int"),
    ([5], "an assignment is a (path, value) pair"),
])
def test_with_parameters_refuses_a_value_of_the_wrong_type(values, message):
    with pytest.raises(TypeError) as e:
        clunk.paper_scene().with_parameters(values)
    assert message in str(e.value)


def test_with_parameters_takes_any_real_number():
    import numpy as np
    base = clunk.paper_scene()
    for v in (100, 100.0, np.float64(100.0), np.int32(100)):
        assert base.with_parameters({"excitation.0.Tm": v}).get("excitation.0.Tm") == 100.0


def test_ctrl_c_stops_a_long_sweep_between_cases():
    # A grid of 10^6 cases (hours): the child sends itself SIGINT once its main thread is inside the native
    # sweep, and must get KeyboardInterrupt from clunk.sweep after the cases in progress, not at the end.
    rc, out, err = run_child("""
        import inspect, os, signal, sys, threading, time
        import clunk, clunk._sweep
        lines, first = inspect.getsourcelines(clunk._sweep.sweep)
        call = first + next(i for i, l in enumerate(lines) if "_clunk._run_sweep(" in l)
        main = threading.main_thread().ident
        def interrupt():
            while True:
                f = sys._current_frames().get(main)
                if f is not None and f.f_code is clunk._sweep.sweep.__code__ and f.f_lineno == call:
                    break
                time.sleep(0.01)
            time.sleep(0.5)  # well inside the native call
            os.kill(os.getpid(), signal.SIGINT)
        threading.Thread(target=interrupt, daemon=True).start()
        try:
            clunk.sweep({"excitation.0.Tm": [40.0 + 0.08 * i for i in range(1000)],
                         "excitation.0.dTm": [-100.0 + 0.05 * i for i in range(1000)]}, threads=2)
            print("ended")
        except KeyboardInterrupt:
            print("KeyboardInterrupt")
        """, timeout=300)
    assert rc == 0, f"the interpreter died (exit {rc}): {err}"
    assert out.strip() == "KeyboardInterrupt"
