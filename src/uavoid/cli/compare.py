"""``uavoid compare``: guidance laws side by side over a Monte Carlo suite of encounters.

Flies each law over the whole suite (a seeded random suite by default, or the
scenarios given with ``--scenarios``), optionally solves each encounter's
minimum-time optimum (``--optimal``, needs CasADi; cached on disk, so an
interrupted run resumes), prints a table per law and writes into ``--out``:
campaign.csv (one row per encounter and law, a units row under the names),
summary.json, summary.md and figures/ (time over the optimum, or over the
straight line without it; minimum separation over Rp; sign changes of u).
Progress goes to stderr (a tqdm bar when tqdm is installed). ``--jobs N`` flies
each law's suite as N batches in N worker processes and solves N optima at a
time (the same table, to the bit; take decision times from a run with one job).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
from typing import Any

from uavoid.cli import name_list
from uavoid.errors import InputError

__all__ = ["DEFAULT_LAWS", "DEFAULT_OUT", "register", "run"]

DEFAULT_OUT = "results/compare"
DEFAULT_LAWS = "paper,near-optimal"
DEFAULT_SUITE = "random"
DEFAULT_N = 200
DEFAULT_SEED = 1


def register(subparsers: Any) -> None:
    """Add the ``compare`` sub-command."""
    p = subparsers.add_parser(
        "compare",
        help="run guidance laws side by side over a suite of encounters",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--suite", help=f"suite name (default {DEFAULT_SUITE})")
    p.add_argument("--n", type=int, help=f"number of encounters (default {DEFAULT_N})")
    p.add_argument("--seed", type=int, help=f"seed of the suite (default {DEFAULT_SEED})")
    p.add_argument(
        "--laws", default=DEFAULT_LAWS, metavar="LAW,...", help=f"default {DEFAULT_LAWS}"
    )
    p.add_argument(
        "--optimal", action="store_true", help="solve each encounter's minimum-time optimum"
    )
    p.add_argument(
        "--out",
        default=DEFAULT_OUT,
        metavar="DIR",
        help=f"output directory (default {DEFAULT_OUT})",
    )
    p.add_argument(
        "--scenarios",
        metavar="ID,...",
        help="built-in ids or scenario files instead of a suite (not with --suite/--n/--seed)",
    )
    p.add_argument(
        "--jobs",
        type=int,
        default=1,
        metavar="N",
        help="worker processes for the laws' batches and the optima (0: one per CPU; default 1)",
    )
    p.set_defaults(func=run)


class _Progress:
    """Campaign progress on stderr: a tqdm bar per stage, else one line per unit."""

    def __init__(self) -> None:
        try:
            import tqdm

            self._tqdm: Any = tqdm.tqdm
        except ImportError:
            self._tqdm = None
        self._bars: dict[str, Any] = {}

    def __call__(self, event: Any) -> None:
        unit = "law" if event.stage == "simulate" else "encounter"
        if self._tqdm is None:
            if event.message:
                sys.stderr.write(
                    f"uavoid compare: {event.stage} {event.done}/{event.total} "
                    f"{event.label}: {event.message}\n"
                )
            elif event.stage == "simulate":
                sys.stderr.write(f"uavoid compare: simulating {event.label} ...\n")
            sys.stderr.flush()
            return
        bar = self._bars.get(event.stage)
        if bar is None:
            bar = self._tqdm(total=event.total, desc=event.stage, unit=unit, file=sys.stderr)
            self._bars[event.stage] = bar
        bar.n = event.done
        bar.set_postfix_str(f"{event.label} {event.message}".strip(), refresh=False)
        bar.refresh()
        if event.message and event.done == event.total:
            bar.close()

    def close(self) -> None:
        for bar in self._bars.values():
            bar.close()


def _scenarios(args: argparse.Namespace) -> tuple[list[Any], dict[str, Any]]:
    """The encounters to fly and what the summary says about them."""
    from uavoid.io.scenario_file import load_scenario
    from uavoid.suite import make_suite

    if args.scenarios is not None:
        given = [o for o in ("suite", "n", "seed") if getattr(args, o) is not None]
        if given:
            raise InputError(
                "--scenarios replaces the suite: drop --" + ", --".join(given),
                field="--scenarios",
                value=args.scenarios,
            )
        ids = name_list(args.scenarios, "--scenarios")
        return [load_scenario(i) for i in ids], {"scenarios": ids}
    suite = DEFAULT_SUITE if args.suite is None else args.suite
    n = DEFAULT_N if args.n is None else args.n
    seed = DEFAULT_SEED if args.seed is None else args.seed
    if n < 1:
        raise InputError("must be at least 1", field="--n", value=n)
    if seed < 0:
        raise InputError("must be at least 0", field="--seed", value=seed)
    return make_suite(suite, n, seed=seed), {"suite": suite, "n": n, "seed": seed}


def _command(args: argparse.Namespace) -> str:
    words = ["uavoid compare"]
    for option in ("suite", "n", "seed", "laws", "scenarios", "out"):
        value = getattr(args, option)
        if value is not None:
            words += [f"--{option}", str(value)]
    if args.optimal:
        words.append("--optimal")
    if args.jobs != 1:
        words += ["--jobs", str(args.jobs)]
    return " ".join(words)


def run(args: argparse.Namespace) -> int:
    """Run ``uavoid compare``; returns the exit status."""
    from uavoid.campaign import check_laws, format_summary_table, run_campaign, summary_markdown
    from uavoid.plot import save_figure
    from uavoid.plot.campaign import campaign_figures
    from uavoid.study.report import prepare_out_dir

    laws = check_laws(name_list(args.laws, "--laws"))
    if args.jobs < 0:
        raise InputError("must be at least 0 (0: one per CPU)", field="--jobs", value=args.jobs)
    if args.optimal and importlib.util.find_spec("casadi") is None:
        raise InputError(
            "needs CasADi: pip install 'uavoid[optimal]'", field="--optimal", value=True
        )
    scenarios, meta = _scenarios(args)
    out = prepare_out_dir(args.out)  # fail now, not after the work
    progress = _Progress()
    try:
        result = run_campaign(
            scenarios, laws, optimal=args.optimal, progress=progress, meta=meta, jobs=args.jobs
        )
    finally:
        progress.close()
    print(format_summary_table(result))

    command = _command(args)
    result.to_csv(out / "campaign.csv")
    doc = {"command": command, **result.document()}
    (out / "summary.json").write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    (out / "summary.md").write_text(summary_markdown(result, command=command), encoding="utf-8")
    figures = [
        save_figure(fig, out / "figures" / f"{stem}.png")
        for stem, fig in campaign_figures(result).items()
    ]
    sys.stderr.write(
        f"uavoid compare: wrote {out / 'campaign.csv'}, summary.json, summary.md and "
        f"{len(figures)} figures into {out / 'figures'}\n"
    )
    return 0
