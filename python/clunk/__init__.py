"""clunk: exact event-driven simulation of torsional systems with clearances.

    import clunk
    scene = clunk.paper_scene().with_parameters({"excitation.0.Tm": 100.0})
    sol = clunk.simulate(scene)
    sol.events            # numpy structured array: t_s, element, from, to
    sol.states([0.1])     # dict of arrays: theta_rad, omega_rad_s, alpha_rad_s2
    sol.summary           # dict, as `clunk simulate --json`
    clunk.modes(scene)    # dict, as `clunk modes --json`
    clunk.sweep(clunk.grid({"excitation.0.Tm": [40.0, 80.0]}), scene)   # pandas DataFrame

Errors raise clunk.InputError (a ValueError) for bad input and clunk.NumericalError (a RuntimeError) for
numerical trouble, with the messages the command line prints. The GIL is released during native work.
The tutorial is doc/python.md.
"""

import ast
import functools
import inspect
import re
import sys

try:  # the native module needs both; without them its import fails with a bare "initialization failed"
    import numpy  # noqa: F401
    import pandas  # noqa: F401
except ImportError as e:
    raise ImportError(f"clunk needs numpy and pandas for this interpreter ({sys.executable}): {e}") from e

from ._clunk import (
    InputError,
    NumericalError,
    Scene,
    Solution,
    load_scene,
    modes,
    paper_scene,
    parse_assignment,
    parse_scene,
    simulate,
)
InputError.__module__ = NumericalError.__module__ = "clunk"  # clunk.InputError, also when unpickled
InputError.__doc__ = "Bad input (a scene field, a parameter path or value, an option): 'source: field: reason'."
NumericalError.__doc__ = "Valid input met numerical trouble (an event storm, a work cap, a non-finite state)."

from . import _clunk


class _NativeDefault:
    """A default that pybind11 prints without a Python literal (an enum: '<Solver.exact: 0>'), shown as printed."""

    def __init__(self, text):
        self.text = text

    def __repr__(self):
        return self.text


def _doc_signature(native):
    """The inspect.Signature of a pybind11 function or method, read from the first line of its docstring,
    'name(arg: type = default, ...) -> type' (pybind11 gives its callables no signature that inspect reads).
    Defaults are the values pybind11 prints; unnamed arguments (argN) are positional-only."""
    printed = []  # defaults printed as '<...>', replaced by a name so that the line parses

    def hold(m):
        printed.append(m.group())
        return f"_printed_{len(printed) - 1}"

    line = re.sub(r"(?<== )<[^<>]*>", hold, native.__doc__.split("\n", 1)[0])
    tree = ast.parse(f"def {line}: pass").body[0]
    a, params, P = tree.args, [], inspect.Parameter

    def value(node):
        if node is None:
            return P.empty
        if isinstance(node, ast.Name) and node.id.startswith("_printed_"):
            return _NativeDefault(printed[int(node.id[len("_printed_"):])])
        return ast.literal_eval(node)

    def add(arg, kind, default=None):
        kind = P.POSITIONAL_ONLY if kind == P.POSITIONAL_OR_KEYWORD and re.fullmatch(r"arg\d+", arg.arg) else kind
        note = ast.unparse(arg.annotation) if arg.annotation else P.empty
        params.append(P(arg.arg, kind, default=value(default), annotation=note))

    positional = a.posonlyargs + a.args
    defaults = [None] * (len(positional) - len(a.defaults)) + a.defaults
    for i, (arg, default) in enumerate(zip(positional, defaults)):
        add(arg, P.POSITIONAL_ONLY if i < len(a.posonlyargs) else P.POSITIONAL_OR_KEYWORD, default)
    if a.vararg:
        add(a.vararg, P.VAR_POSITIONAL)
    for arg, default in zip(a.kwonlyargs, a.kw_defaults):
        add(arg, P.KEYWORD_ONLY, default)
    if a.kwarg:
        add(a.kwarg, P.VAR_KEYWORD)
    return inspect.Signature(params, return_annotation=ast.unparse(tree.returns) if tree.returns else P.empty)


def _signed(native, module="clunk", qualname=None):
    """native (a pybind11 callable) behind a Python function with its signature (_doc_signature), so that
    inspect.signature, help() and IDEs show its argument names and defaults; the call is native's."""

    @functools.wraps(native)
    def call(*args, **kwargs):
        return native(*args, **kwargs)

    call.__signature__ = _doc_signature(native)
    call.__module__ = module
    call.__qualname__ = qualname or native.__name__
    return call


simulate, modes, load_scene, parse_scene, paper_scene, parse_assignment = (
    _signed(f) for f in (simulate, modes, load_scene, parse_scene, paper_scene, parse_assignment)
)
for _cls in (Scene, Solution):  # their public methods, in place (clunk._clunk.Scene is clunk.Scene)
    for _name, _method in list(vars(_cls).items()):
        if not _name.startswith("_") and type(_method).__name__ == "instancemethod":
            setattr(_cls, _name, _signed(_method, _clunk.__name__, f"{_cls.__name__}.{_name}"))
del _cls, _name, _method


def _events_frame(self):
    """The events as a pandas DataFrame: t_s (s), element (a Categorical of the element names), from, to,
    friction (as Solution.events, whose element column indexes Solution.elements)."""
    ev = self.events
    return pandas.DataFrame({
        "t_s": ev["t_s"],
        "element": pandas.Categorical.from_codes(ev["element"], categories=self.elements),
        "from": ev["from"], "to": ev["to"], "friction": ev["friction"],
    })


Solution.events_frame = _events_frame


def _scene_from_state(text, source, assignments):
    """The Scene that Scene.__reduce__ describes (a Python function, so that pickle finds it by name)."""
    return _clunk._scene_from_state(text, source, assignments)


from ._sweep import OUTPUT_COLUMNS, MapResult, cases, excitation_map, grid, read_table, sweep

__all__ = [
    "InputError",
    "NumericalError",
    "Scene",
    "Solution",
    "load_scene",
    "parse_scene",
    "paper_scene",
    "parse_assignment",
    "simulate",
    "modes",
    "excitation_map",
    "MapResult",
    "grid",
    "cases",
    "sweep",
    "read_table",
    "OUTPUT_COLUMNS",
]
