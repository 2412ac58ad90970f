"""Command line: ``mjsmc run``, ``reproduce``, ``compare``, ``sweep``, ``list``, ``new``.

Bad input prints one line naming the bad value and exits 2; a diverged simulation prints one
line naming the time and state and exits 1 (a requested recording is still closed).
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from mjsmc.errors import ConfigError, ControllerError, DivergenceError


SWEEP_TOOLS = ("export", "report", "replay")


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2 (argparse would add the usage)
        raise ConfigError(message)


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="mjsmc", description="MuJoCo test bench for adaptive sliding mode controllers")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    r = sub.add_parser("run", help="run one scenario and print its metrics")
    r.add_argument("scenario", help="a scenario, or an experiment file FILE.toml")
    r.add_argument("--controller", default=None, help="default: the thesis's proposed controller")
    r.add_argument("--duration", type=float, default=None, help="simulated seconds")
    r.add_argument("--control-rate", type=float, default=None, help="controller rate [Hz]")
    r.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario field, e.g. plant.m2=2.0 (repeatable)")
    r.add_argument("--rrd", default=None, help="write a Rerun recording here")
    r.add_argument("--json", action="store_true", help="print one JSON object")
    rp = sub.add_parser("reproduce", help="reproduce a thesis table beside the thesis's numbers")
    rp.add_argument("table", help="a table (mjsmc list), or all: every table, each distinct run once, in parallel")
    rp.add_argument("--rrd-dir", default=None, help="write one recording per controller into this folder")
    rp.add_argument("--plots", default=None, metavar="DIR",
                    help="also write the table's thesis figures here, fig-<number>.png (needs mjsmc[plots])")
    rp.add_argument("--json", action="store_true")
    rp.add_argument("--jobs", default=None, metavar="N",
                    help="reproduce all: processes (default: every core; 1: in this process)")
    cp = sub.add_parser("compare", help="the same case run with each controller, side by side")
    cp.add_argument("scenario", help="a scenario, or an experiment file FILE.toml")
    cp.add_argument("--controller", default=None, help="NAME,NAME[,...] (default: every controller of the scenario)")
    cp.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                    help="an override for every run (repeatable; controller.* only with one controller)")
    cp.add_argument("--duration", type=float, default=None, help="simulated seconds")
    cp.add_argument("--plots", default=None, metavar="DIR",
                    help="write overlaid figures here, compare-SCENARIO-{output,input}.png (needs mjsmc[plots])")
    cp.add_argument("--rrd-dir", default=None, help="write one recording per controller into this folder")
    cp.add_argument("--json", action="store_true", help="print one JSON object")
    sw = sub.add_parser("sweep", help="a parameter sweep into a resumable results file "
                        "(also: sweep export|report|replay FILE ...)")
    sw.add_argument("scenario", nargs="?", default=None, help="a scenario or an experiment file FILE.toml (or use --preset)")
    sw.add_argument("--preset", default=None, help="a ready-made thesis sweep (see mjsmc list)")
    sw.add_argument("--controller", default=None, help="NAME[,NAME...] (default: the scenario's proposed one)")
    sw.add_argument("--duration", type=float, default=None, help="simulated seconds per run")
    sw.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                    help="a fixed override for every run (repeatable)")
    sw.add_argument("--grid", action="append", default=[], metavar="KEY=START:STOP:N",
                    help="a grid axis (repeatable; Cartesian product); also KEY=a,b,c")
    sw.add_argument("--random", action="append", default=[], metavar="KEY=DIST",
                    help="a random axis: uniform(lo,hi), normal(mean,std), loguniform(lo,hi) (repeatable)")
    sw.add_argument("--samples", type=int, default=None, help="random draws (with --random)")
    sw.add_argument("--seed", type=int, default=None, help="seed of the random draws (default 0)")
    sw.add_argument("--out", default="sweep.sqlite", help="results file (SQLite); re-running resumes it")
    sw.add_argument("--backend", default="local", help="local (process pool) or ray")
    sw.add_argument("--address", default=None, help="an existing Ray cluster (--backend ray)")
    sw.add_argument("--workers", type=int, default=None, help="processes (default: every core)")
    sw.add_argument("--batch", type=int, default=64, help="plants stepped together per work unit")
    sw.add_argument("--quiet", action="store_true", help="no progress bar")
    ls = sub.add_parser("list", help="scenarios, controllers and reproducible tables")
    nw = sub.add_parser("new", help="write a plug-in package skeleton: mjsmc new controller NAME")
    nw.add_argument("kind", choices=["controller"], help="what to write")
    nw.add_argument("name", help="the controller's name, e.g. my-smc (the package is mjsmc-NAME)")
    nw.add_argument("--family", default="two-link", help="the plant family it controls (default two-link)")
    nw.add_argument("--out", default=".", help="the folder to write mjsmc-NAME/ into (default: here)")
    for cmd in (r, cp, sw, ls):
        _plugin_option(cmd)
    return p


def _plugin_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--plugin", dest="plugins", action="append", default=[], metavar="FILE.py",
                   help="run this Python file first, to register its controllers or scenarios (repeatable; "
                   "it runs that file's code, like any import)")


def _sweep_tools_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="mjsmc sweep")
    sub = p.add_subparsers(dest="tool", required=True, parser_class=_Parser)
    e = sub.add_parser("export", help="the results as one flat table")
    e.add_argument("file")
    e.add_argument("--format", default="csv", help="csv or parquet")
    e.add_argument("--out", default=None, help="default: FILE with the format's suffix")
    r = sub.add_parser("report", help="success fractions with 95 % intervals, worst runs, robustness maps")
    r.add_argument("file")
    r.add_argument("--bound", type=float, default=None, help="tracking bound of a success (default: the scenario's)")
    r.add_argument("--metric", default="max_error_after_transient", help="metric the bound applies to")
    r.add_argument("--map-metric", default="iae", help="metric drawn in the maps")
    r.add_argument("--plots", default=None, metavar="DIR", help="write PNG robustness maps here")
    r.add_argument("--worst", type=int, default=5, help="worst runs listed per controller")
    rp = sub.add_parser("replay", help="re-run one stored run into a recording")
    rp.add_argument("file")
    rp.add_argument("row", type=int, help="the run's id in the file")
    rp.add_argument("--rrd", default=None, help="write a Rerun recording here (default: run-ID.rrd)")
    return p


def _load_plugins(args) -> None:
    """Installed plug-ins, then the ``--plugin`` files: before anything else is checked or run."""
    from mjsmc.plugins import discover, load_files

    discover()
    load_files(getattr(args, "plugins", ()))


def _overrides(args) -> dict:
    from mjsmc.overrides import parse_assignment

    out = dict(parse_assignment(s) for s in args.sets)
    if args.duration is not None:
        out["loop.duration"] = args.duration
    if getattr(args, "control_rate", None) is not None:     # run only
        out["loop.control_rate"] = args.control_rate
    return out


def _fmt_metrics(res) -> str:
    from mjsmc.scenarios import get_scenario

    chans = get_scenario(res.scenario).channels
    keys = ("iae", "tv", "energy", "error_index", "control_index", "final_error", "max_error_after_transient")
    lines = [f"{res.scenario} / {res.controller}: {res.trace.t[-1]:.3f} s simulated in {res.wall_s:.2f} s wall",
             f"{'metric':<28}" + "".join(f"{c:>14}" for c in chans)]
    for k in keys:
        v = np.atleast_1d(res.metrics[k][0])
        if v.size != len(chans):   # an input metric on a plant with fewer inputs than outputs
            lines.append(f"{k:<28}" + "".join(f"{x:>14.6g}" for x in v) + f"  (per input u1..u{v.size})")
        else:
            lines.append(f"{k:<28}" + "".join(f"{x:>14.6g}" for x in v))
    return "\n".join(lines)


def _experiment(arg: str, command: str):
    """The experiment file named by ``arg`` (None if ``arg`` is a scenario name)."""
    from mjsmc.experiment import is_experiment, load_experiment

    if not is_experiment(arg):
        return None
    from mjsmc.plugins import load_files

    exp = load_experiment(arg)
    if exp.has_sweep and command != "sweep":
        raise ConfigError(f"experiment {arg!r} has a [sweep] table: run it with mjsmc sweep {arg}")
    load_files(exp.plugins)
    return exp


def _cmd_run(args) -> int:
    from mjsmc.api import run

    scenario, controller, overrides = args.scenario, args.controller, _overrides(args)
    exp = _experiment(args.scenario, "run")
    if exp is not None:
        if controller is None and len(exp.controllers) > 1:
            raise ConfigError(f"experiment {args.scenario!r} names {len(exp.controllers)} controllers: "
                              f"run takes one (use mjsmc compare {args.scenario})")
        scenario = exp.scenario
        controller = controller or (exp.controllers[0] if exp.controllers else None)
        overrides = {**exp.overrides, **overrides}
    res = run(scenario, controller, overrides, rrd=args.rrd)
    print(json.dumps(res.to_json()) if args.json else _fmt_metrics(res))
    return 0


def _cmd_reproduce(args) -> int:
    from mjsmc.reproduce import TABLES, format_table, reproduce

    if args.table == "all":
        return _cmd_reproduce_all(args)
    if args.jobs is not None and args.table in TABLES:      # an unknown table: reproduce says so
        raise ConfigError("--jobs applies to reproduce all only")
    rows = reproduce(args.table, rrd_dir=args.rrd_dir, plots_dir=args.plots)
    paths = []
    if args.plots is not None:
        from mjsmc.figures import figure_paths

        paths = [str(p) for p in figure_paths(args.table, args.plots)]
    if args.json:
        print(json.dumps({"table": args.table, "rows": rows, **({"figures": paths} if args.plots is not None else {})}))
    else:
        print(format_table(args.table, rows))
        for path in paths:
            print(f"wrote {path}")
    return 0


def _cmd_reproduce_all(args) -> int:
    """``reproduce all``: a progress line per table on stderr as it is done, then every table on
    stdout in chapter order as ``reproduce TABLE`` prints it (``--json``: one object {table: rows})."""
    from mjsmc.reproduce import format_table, reproduce_all

    jobs = args.jobs
    if jobs is not None:
        try:
            jobs = int(jobs, 10)
        except ValueError:
            raise ConfigError(f"--jobs must be a positive integer, got {args.jobs!r}") from None
    try:
        tables = reproduce_all(jobs=jobs, rrd_dir=args.rrd_dir, plots_dir=args.plots,
                               progress=lambda line: print(line, file=sys.stderr, flush=True))
    except KeyboardInterrupt:
        print("mjsmc: reproduce all interrupted", file=sys.stderr)
        return 130
    if args.json:
        print(json.dumps(tables))
        return 0
    from mjsmc.figures import figure_paths

    blocks = []
    for key, rows in tables.items():
        paths = figure_paths(key, args.plots) if args.plots is not None else []
        blocks.append("\n".join([format_table(key, rows), *(f"wrote {p}" for p in paths)]))
    print("\n\n".join(blocks))
    return 0


def _controller_list(text: str | None) -> list[str]:
    """``--controller A,B,...`` as names (empty: not given); an empty name is a ConfigError."""
    ctrls = [c.strip() for c in text.split(",")] if text else []
    if any(not c for c in ctrls):
        raise ConfigError(f"malformed --controller {text!r}")
    return ctrls


def _cmd_compare(args) -> int:
    from mjsmc.compare import compare, format_comparison

    overrides = _overrides(args)
    scenario, ctrls = args.scenario, _controller_list(args.controller)
    exp = _experiment(args.scenario, "compare")
    if exp is not None:
        scenario, ctrls, overrides = exp.scenario, ctrls or list(exp.controllers), {**exp.overrides, **overrides}
    res = compare(scenario, ctrls or None, overrides, rrd_dir=args.rrd_dir, plots_dir=args.plots)
    paths = [str(p) for p in res.figures]
    if args.json:
        print(json.dumps({**res.to_json(), **({"figures": paths} if args.plots is not None else {})}))
    else:
        print(format_comparison(res))
        for path in paths:
            print(f"wrote {path}")
    return 0


def _cmd_sweep(args) -> int:
    from mjsmc.sweep import make_spec, run_sweep
    from mjsmc.sweep.presets import preset_spec

    exp = _experiment(args.scenario, "sweep")
    experiment = None
    if args.preset is not None:
        if args.scenario or args.grid or args.random:
            raise ConfigError("--preset takes no scenario, --grid or --random")
        spec = preset_spec(args.preset, args.sets, args.duration)
    elif exp is not None:
        if args.grid or args.random or args.samples is not None or args.seed is not None:
            raise ConfigError(f"experiment {args.scenario!r} gives the sweep: no --grid, --random, --samples or --seed")
        if not exp.has_sweep:
            raise ConfigError(f"experiment {args.scenario!r} has no [sweep] table")
        from pathlib import Path

        if Path(args.out).resolve() == Path(args.scenario).resolve():
            raise ConfigError(f"--out {args.out!r} is the experiment file itself")
        base = {**exp.overrides, **_overrides(args)}
        spec = make_spec(exp.scenario, _controller_list(args.controller) or list(exp.controllers), base=base,
                         grid=list(exp.grid), random=list(exp.random), samples=exp.samples, seed=exp.seed)
        experiment = exp.to_json()
    else:
        if args.scenario is None:
            raise ConfigError("sweep needs a SCENARIO or --preset NAME")
        base = _overrides(args)
        spec = make_spec(args.scenario, _controller_list(args.controller), base=base, grid=args.grid,
                         random=args.random, samples=args.samples, seed=0 if args.seed is None else args.seed)
    s = run_sweep(spec, args.out, backend=args.backend, workers=args.workers, batch_size=args.batch,
                  address=args.address, progress=False if args.quiet else None, experiment=experiment)
    state = "interrupted" if s.interrupted else "done"
    print(f"sweep {state}: {s.ran} runs run, {s.skipped} already in {s.out}, {s.diverged} diverged, "
          f"{s.total} in the sweep" + ("; re-run the same command to resume" if s.interrupted else ""))
    return 130 if s.interrupted else 0


def _cmd_sweep_tool(argv: list[str]) -> int:
    args = _sweep_tools_parser().parse_args(argv)
    if args.tool == "export":
        from pathlib import Path

        from mjsmc.sweep.export import export

        out = args.out or str(Path(args.file).with_suffix("." + args.format))
        n = export(args.file, out, args.format)
        print(f"{n} rows written to {out}")
    elif args.tool == "report":
        from mjsmc.sweep.maps import robustness_maps
        from mjsmc.sweep.report import format_report, summarize

        if args.worst < 0:
            raise ConfigError(f"--worst must be >= 0, got {args.worst}")
        if args.plots is not None:
            from mjsmc.outputs import output_folder

            output_folder(args.plots, "--plots")          # before the report is printed
        print(format_report(summarize(args.file, args.bound, args.metric, args.worst)))
        if args.plots is not None:
            for path in robustness_maps(args.file, args.plots, args.map_metric):
                print(f"wrote {path}")
    else:
        from mjsmc.sweep.replay import replay

        res, rrd = replay(args.file, args.row, args.rrd)
        print(_fmt_metrics(res))
        print(f"recording: {rrd}")
    return 0


def _cmd_new(args) -> int:
    from mjsmc.skeleton import write_controller_skeleton

    paths = write_controller_skeleton(args.name, args.out, args.family)
    root = paths[0].parent
    root = root.as_posix() if root.is_absolute() else f"./{root.as_posix()}"
    for p in paths:
        print(f"wrote {p}")
    print(f"next: pip install -e {root} && mjsmc run {args.family} --controller {args.name}"
          if args.family == "two-link" else f"next: pip install -e {root}")
    return 0


def _cmd_list(args) -> int:
    from mjsmc.reproduce import TABLES, table_keys
    from mjsmc.scenarios import BUILT_IN, scenarios
    from mjsmc.sweep.presets import PRESETS

    print("scenarios:")
    for s in scenarios().values():
        ctrls = ", ".join(c + (" (default)" if c == s.default_controller else "") for c in s.controllers)
        where = f"section {s.section}" if s.name in BUILT_IN else f"plug-in, family {s.family}"
        print(f"  {s.name:<20} {where}: {s.description}\n  {'':<20} controllers: {ctrls}")
    print("reproducible tables:")
    for key in table_keys():
        print(f"  {key:<20} {TABLES[key].title}")
    print(f"  {'all':<20} every table above, each distinct run once, on every core")
    print("ready-made sweeps (mjsmc sweep --preset NAME):")
    for name, pr in PRESETS.items():
        print(f"  {name:<20} {pr.description}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``mjsmc`` console script."""
    try:
        argv = sys.argv[1:] if argv is None else list(argv)
        if len(argv) >= 2 and argv[0] == "sweep" and argv[1] in SWEEP_TOOLS:
            return _cmd_sweep_tool(argv[1:])
        args = _parser().parse_args(argv)
        _load_plugins(args)
        commands = {"run": _cmd_run, "reproduce": _cmd_reproduce, "compare": _cmd_compare, "sweep": _cmd_sweep,
                    "list": _cmd_list, "new": _cmd_new}
        return commands[args.command](args)
    except ConfigError as exc:
        print(f"mjsmc: error: {exc}", file=sys.stderr)
        return 2
    except (DivergenceError, ControllerError) as exc:
        print(f"mjsmc: {exc}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # output piped into e.g. `head`
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
