"""uavoid: near-time-optimal collision avoidance for unmanned aircraft.

Frame and signs inside the library: x east, y north (metres), heading ``psi``
counter-clockwise from east (radians), turn rate ``u`` positive to the left.
Files and the command line speak course (degrees clockwise from north) and a
positive lateral acceleration there is a right turn; the conversion happens
at the edges only (:mod:`uavoid.angles`, :mod:`uavoid.units`).
"""

from uavoid.errors import (
    DaaFormatError,
    InputError,
    NoSolutionError,
    ScenarioError,
    UavoidError,
    UnitError,
)

__version__ = "0.1.0"

__all__ = [
    "DaaFormatError",
    "InputError",
    "NoSolutionError",
    "ScenarioError",
    "UavoidError",
    "UnitError",
    "__version__",
]
