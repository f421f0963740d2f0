"""Figures of encounters (matplotlib without pyplot: the Agg renderer, no screen needed).

* :func:`plot_encounter` - the encounter plane: paths, safety circles at the
  closest approach, start, goal, an optional minimum-time reference;
* :func:`plot_separation`, :func:`plot_turn_rate` and
  :func:`plot_intruder_acceleration` - time histories (the last one is the
  paper's Fig. 10, drawn with the aviation sign: positive = right turn);
* :func:`plot_overview` - the encounter plane beside its time histories;
* :func:`animate_encounter` - an animated GIF;
* :func:`plot_conflicts` - a recorded encounter's DO-365 horizontal quantities
  (``uavoid conflicts --plot``);
* :func:`plot_direction_bands` - DAIDALUS's direction bands over time
  (``uavoid bands --plot``).

Every function takes :class:`Trace` objects (plain arrays) and returns a
:class:`matplotlib.figure.Figure`; :func:`save_figure` writes one.
"""

from uavoid.plot._common import figure_path, save_figure
from uavoid.plot.animate import animate_encounter
from uavoid.plot.bands import plot_direction_bands
from uavoid.plot.conflicts import plot_conflicts
from uavoid.plot.encounter import plot_encounter
from uavoid.plot.overview import plot_overview
from uavoid.plot.timeseries import plot_intruder_acceleration, plot_separation, plot_turn_rate
from uavoid.plot.trace import Trace

__all__ = [
    "Trace",
    "animate_encounter",
    "figure_path",
    "plot_conflicts",
    "plot_direction_bands",
    "plot_encounter",
    "plot_intruder_acceleration",
    "plot_overview",
    "plot_separation",
    "plot_turn_rate",
    "save_figure",
]
