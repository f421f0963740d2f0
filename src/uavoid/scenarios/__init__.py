"""The built-in scenarios, shipped as TOML files beside this module.

Read them with :func:`uavoid.io.scenario_file.load_scenario` by id
(``uavoid scenarios`` lists them). The paper (see ``NOTES.md``) gives the
ownship, the goal, the speeds and the safety radius but not the intruders'
placements, the turn-rate limit or the time step: the values in these files
are the project's own choice, stated in each file's description.
"""

PAPER_SCENARIOS = (
    "paper-static-single",
    "paper-static-multi",
    "paper-head-on",
    "paper-crossing",
    "paper-turning",
    "paper-cosine",
)
"""Ids of the paper's simulation cases, in the paper's order."""

__all__ = ["PAPER_SCENARIOS"]
