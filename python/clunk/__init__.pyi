# Stubs of the package clunk (python/clunk/__init__.py): what `import clunk` gives, typed. doc/python.md, "Types".
from ._clunk import InputError as InputError
from ._clunk import NumericalError as NumericalError
from ._clunk import Scene as Scene
from ._clunk import Solution as Solution
from ._clunk import load_scene as load_scene
from ._clunk import modes as modes
from ._clunk import paper_scene as paper_scene
from ._clunk import parse_assignment as parse_assignment
from ._clunk import parse_scene as parse_scene
from ._clunk import simulate as simulate
from ._sweep import OUTPUT_COLUMNS as OUTPUT_COLUMNS
from ._sweep import MapResult as MapResult
from ._sweep import cases as cases
from ._sweep import excitation_map as excitation_map
from ._sweep import grid as grid
from ._sweep import read_table as read_table
from ._sweep import sweep as sweep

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
