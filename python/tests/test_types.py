"""Discoverability: the signatures inspect (help(), IDEs) shows for clunk's functions and methods, and the
checked-in stubs' TypedDicts against the dicts the module returns (stubtest, ctest python_stubs, cannot see
dict keys: a TypedDict is a plain dict at run time)."""

import ast
import inspect
import pathlib

import numpy as np

import clunk

P = inspect.Parameter


def names_kinds(f):
    return [(p.name, p.kind) for p in inspect.signature(f).parameters.values()]


def test_simulate_signature_is_the_native_one():
    sig = inspect.signature(clunk.simulate)
    assert names_kinds(clunk.simulate) == [
        ("scene", P.POSITIONAL_OR_KEYWORD),
        ("t_end", P.KEYWORD_ONLY),
        ("max_scan_intervals", P.KEYWORD_ONLY),
        ("max_decomposition_bytes", P.KEYWORD_ONLY),
    ]
    assert all(sig.parameters[n].default is None for n in ("t_end", "max_scan_intervals", "max_decomposition_bytes"))
    assert clunk.simulate.__module__ == "clunk" and clunk.simulate.__doc__ == clunk._clunk.simulate.__doc__


def test_every_public_function_has_a_signature():
    expected = {
        "simulate": ["scene", "t_end", "max_scan_intervals", "max_decomposition_bytes"],
        "modes": ["scene", "open"],
        "load_scene": ["path"],
        "parse_scene": ["text", "source"],
        "paper_scene": [],
        "parse_assignment": ["text", "source"],
        "sweep": ["design", "scene", "threads", "backend", "client", "chunk_size", "n_workers"],
        "grid": ["axes"],
        "cases": ["rows"],
        "excitation_map": ["scene", "Tm", "ratios", "threads"],
        "read_table": ["path"],
    }
    for name, params in expected.items():
        assert list(inspect.signature(getattr(clunk, name)).parameters) == params, name
    assert inspect.signature(clunk.parse_scene).parameters["source"].default == "<string>"
    assert inspect.signature(clunk.parse_assignment).parameters["source"].default == "--set"
    assert list(inspect.signature(clunk.Scene.with_parameters).parameters) == ["self", "values"]
    assert list(inspect.signature(clunk.Solution.impacts).parameters) == ["self", "element", "body"]


def test_nothing_public_lacks_a_signature():
    """A native function added to clunk's namespace, or a method added to Scene/Solution, gets one too."""
    for name in clunk.__all__:
        obj = getattr(clunk, name)
        if inspect.isclass(obj):
            for attr, member in vars(obj).items():
                if not attr.startswith("_") and callable(member):
                    inspect.signature(getattr(obj, attr))
        elif callable(obj):
            inspect.signature(obj)


def test_the_signed_functions_call_the_native_ones():
    scene = clunk.paper_scene()
    a = clunk.simulate(scene=scene, t_end=0.2)
    b = clunk._clunk.simulate(scene, t_end=0.2)
    assert np.array_equal(a.events, b.events) and a.t_end == 0.2
    assert scene.get(path="excitation.0.Tm") == clunk._clunk.paper_scene().get("excitation.0.Tm")
    try:
        clunk.simulate(scene, 0.2)  # t_end is keyword-only, natively
    except TypeError:
        pass
    else:
        raise AssertionError("simulate took t_end by position")


def typed_dicts():
    """{name: [keys]} of the TypedDicts in the installed _clunk.pyi (class syntax and TypedDict("name", {...}))."""
    tree = ast.parse((pathlib.Path(clunk.__file__).parent / "_clunk.pyi").read_text())
    out = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef) and any(getattr(b, "id", "") == "TypedDict" for b in node.bases):
            out[node.name] = [s.target.id for s in node.body if isinstance(s, ast.AnnAssign)]
        elif isinstance(node, ast.Assign) and isinstance(node.value, ast.Call) and getattr(node.value.func, "id", "") == "TypedDict":
            out[node.targets[0].id] = [k.value for k in node.value.args[1].keys]
    return out


def test_stub_typed_dicts_have_the_runtime_keys():
    td = typed_dicts()
    scene = clunk.paper_scene()
    sol = clunk.simulate(scene)
    imp = sol.impacts()
    labelled = next(i for i in imp["impacts"] if i["label"])
    unlabelled = [i for i in imp["impacts"] if not i["label"]]
    modes = clunk.modes(scene)
    assert list(sol.summary) == td["_Summary"]
    assert list(sol.states([0.1])) == td["_States"]
    assert list(sol.element_torques([0.1])) == td["_ElementTorques"]
    assert list(sol.energy_balance()) == td["_EnergyBalance"]
    assert list(imp) == td["_Impacts"]
    assert list(labelled) == td["_Impact"]
    assert unlabelled and all(list(i) == td["_Impact"][: len(i)] for i in unlabelled)
    assert list(modes) == td["_Modes"]
    assert list(modes["damped"][0]) == td["_DampedMode"]


class Native:
    """A stand-in for a pybind11 callable: only its docstring matters to _doc_signature."""

    def __init__(self, doc):
        self.__doc__ = doc


def test_doc_signature_reads_what_pybind11_prints():
    sig = clunk._doc_signature(Native(
        "f(arg0: int, /, a: float, b: str = '<string>', *args, c: Solver = <Solver.exact: 0>, "
        "d: List[str] = [], e: Optional[int] = None, **kwargs) -> dict\n\nThe docstring."))
    assert [(p.name, p.kind) for p in sig.parameters.values()] == [
        ("arg0", P.POSITIONAL_ONLY), ("a", P.POSITIONAL_OR_KEYWORD), ("b", P.POSITIONAL_OR_KEYWORD),
        ("args", P.VAR_POSITIONAL), ("c", P.KEYWORD_ONLY), ("d", P.KEYWORD_ONLY), ("e", P.KEYWORD_ONLY),
        ("kwargs", P.VAR_KEYWORD)]
    p = sig.parameters
    assert p["a"].default is P.empty and p["b"].default == "<string>" and p["d"].default == [] and p["e"].default is None
    assert repr(p["c"].default) == "<Solver.exact: 0>" and p["c"].annotation == "Solver"
    assert sig.return_annotation == "dict"
    # pybind11 names an argument without py::arg argN: positional-only, as pybind11 takes it
    assert clunk._doc_signature(Native("g(arg0: str) -> None")).parameters["arg0"].kind is P.POSITIONAL_ONLY
