"""The `sedflow` command line (`sedflow --help` lists its commands); the workflow's rules
call these."""
from __future__ import annotations

import argparse
import json
import os
import re
import sys
from pathlib import Path

from sedflow.config import ConfigError, check_machine, load_case
from sedflow.config.layers import _merge
from sedflow.dotted import nested


def _overrides(items) -> dict:
    """--set key.sub=value (a YAML value) items as a nested dict over the catalogue entry."""
    import yaml
    over: dict = {}
    for item in items or []:
        key, eq, val = item.partition("=")
        parts = key.split(".")
        if not eq or "" in parts:
            raise ConfigError(f"--set {item!r}: give KEY=VALUE with a dotted key, e.g. --set domain.cells=[4,15,4]")
        try:
            value = yaml.safe_load(val)
        except yaml.YAMLError:
            raise ConfigError(f"--set {item!r}: {val!r} is not a YAML value; e.g. --set domain.cells=[4,15,4]") from None
        node = over
        for part in parts[:-1]:
            node = node.get(part, {})
            if not isinstance(node, dict):
                break
        if not isinstance(node, dict) or parts[-1] in node:
            raise ConfigError(f"--set {item!r}: {key} or a section of it is set by another --set; set each key once")
        over = _merge(over, nested(key, value))
    return over


def _check_run_dir(a) -> None:
    """A run folder argument that names a file is one line (not NotADirectoryError)."""
    run_dir = getattr(a, "run_dir", None)
    if run_dir is not None:
        for p in (Path(run_dir), *Path(run_dir).parents):
            if p.exists() and not p.is_dir():
                raise ConfigError(f"{run_dir}: {p} is a file, not a folder; give a run folder's path")


def _fits_this_machine(run_dir) -> None:
    """Before a run folder's solvers start: does the case fit this machine's memory?"""
    check_machine(load_case(Path(run_dir) / "case.yaml"))


def _prepare(a):
    from sedflow.case import foreign_output, render
    cfg = load_case(Path(a.catalogue), a.case, _overrides(a.set))
    run_dir = Path(a.run_dir)
    other = foreign_output(run_dir, cfg.name)
    if other and not a.force:
        raise ConfigError(f"{run_dir} holds the output of case {other} ({run_dir / 'output'}): prepare {cfg.name} "
                          f"in another folder, or give --force to render it over them")
    if cfg.fluid.initial == "precursor":           # before a settle that may take an hour
        from sedflow.foam import check_precursor
        check_precursor(cfg, Path(cfg.fluid.precursor))
    render(cfg, run_dir)
    if other:
        print(f"prepared {a.run_dir} for {cfg.name} over case {other}'s folder: its output ({run_dir / 'output'}) "
              f"and OpenFOAM time folders are left as they are; `sedflow run` moves them to output/superseded/ "
              f"where they have a checkpoint, and otherwise writes its records over them")
    else:
        print(f"prepared {a.run_dir}")


def _mesh(a):
    from sedflow.foam import mesh
    mesh(Path(a.run_dir))
    print(f"meshed {a.run_dir}/fluid")


def _bed_check(a):
    from sedflow.bed_check import bed_check
    m = bed_check(Path(a.catalogue), a.case, Path(a.run_dir), _overrides(a.set), a.exchanges)
    print(json.dumps(m, indent=2))
    if not m["pass"]:
        print(f"sedflow: bed-check: the settled bed of {a.case} does not stay at rest in still water: "
              f"its mean vertical velocity oscillates by {m['value']:.2g} m/s "
              f"(limit {m['tolerance']:.2g}); lower coupling.dem_steps_per_exchange (now "
              f"{m['dem_steps_per_exchange']})", file=sys.stderr)
        return 3


def _settle(a):
    _fits_this_machine(a.run_dir)
    if a.from_kept:
        from sedflow.coupling.keep import adopt_bed
        bed = adopt_bed(Path(a.from_kept), Path(a.run_dir))
        if bed is not None:
            print(f"{a.run_dir}: the kept run's settled bed ({a.from_kept}), not settled again", flush=True)
            print(json.dumps(bed, indent=2))
            return
    from sedflow.settle import settle
    print(json.dumps(settle(Path(a.run_dir)), indent=2))


def _spinup(a):
    _fits_this_machine(a.run_dir)
    if a.from_kept and a.fresh:
        raise ConfigError("--fresh and --from-kept: give one (start over, or continue the kept spin-up)")
    if a.from_kept:
        from sedflow.coupling.keep import adopt_spinup
        stage = adopt_spinup(Path(a.from_kept), Path(a.run_dir))
        print(f"{a.run_dir}: " + {None: f"its own spin-up is as far as {a.from_kept}'s",
                                  "spin-up": f"continuing the kept spin-up ({a.from_kept})",
                                  "spun up": f"the kept run's spun-up flow ({a.from_kept}): nothing to spin up"}[stage],
              flush=True)
        if stage == "spun up":
            print((Path(a.run_dir) / "output" / "spinup.json").read_text())
            return
    from sedflow.coupling.spinup import spin_up
    print(json.dumps(spin_up(Path(a.run_dir), a.fresh), indent=2))


def _flow(a):
    from sedflow.analysis.suspended import write_flow_metrics
    print(json.dumps(write_flow_metrics(Path(a.run_dir), Path(a.out_dir), a.kind), indent=2))


def _analyse(a):
    """The analysis the case's stated regime calls for (analysis/analyses.py)."""
    from sedflow.analysis.analyses import UnknownRegime, analyse
    try:
        m = analyse(Path(a.run_dir), Path(a.out_dir))
    except UnknownRegime as e:
        raise SystemExit(f"{Path(a.run_dir)}: {e}") from None
    print(json.dumps(m, indent=2))


def _run(a):
    _fits_this_machine(a.run_dir)
    from sedflow.coupling.supervisor import run_case
    if a.from_kept and a.fresh:
        raise ConfigError("--fresh and --from-kept: give one (start over, or continue the kept run)")
    if a.from_kept:
        from sedflow.coupling.keep import adopt
        k = adopt(Path(a.from_kept), Path(a.run_dir))
        print(f"{a.run_dir}: " + (f"continuing from the kept checkpoint at exchange {k} ({a.from_kept})"
                                  if k is not None else f"its own checkpoints are as far as {a.from_kept}'s"),
              flush=True)
    timing = run_case(Path(a.run_dir), a.transport, a.fresh)
    print(json.dumps(timing, indent=2))


def _keep(a):
    from sedflow.coupling.keep import keep
    kept = keep(Path(a.run_dir), Path(a.dest))
    go_on = {"coupled": "`sedflow run`", "spin-up": "`sedflow spinup`, then `sedflow run`,",
             "spun up": "`sedflow run`"}[kept["stage"]]
    print(f"kept {a.run_dir} ({kept['stage']}) at exchange {kept['exchange']} (fluid t = {kept['fluid_time']} s) in "
          f"{a.dest}: {kept['bytes'] / 1e6:.1f} MB; {go_on} on it (or on a copy) goes on from there")


def _case1(a):
    from sedflow.analysis.case1 import write_case1
    write_case1(Path(a.run_dir), Path(a.out_dir), Path(a.run_dir).name, a.t_start, a.t_end)
    print((Path(a.out_dir) / "metrics.json").read_text())


def _dunes(a):
    from sedflow.analysis.dune_run import write_dunes
    m = write_dunes(Path(a.run_dir), Path(a.out_dir), a.kind, a.reduced, a.t_start)
    print(json.dumps(m, indent=2))


def _table3(a):
    from sedflow.analysis.table3 import write_table3
    print(write_table3(Path(a.results), Path(a.out)))


def _report(a):
    from sedflow.analysis.figures import make_figures
    from sedflow.analysis.report import make_report
    figures = Path(a.figures) if a.figures else None
    if figures:
        figures.mkdir(parents=True, exist_ok=True)
        make_figures(Path(a.results), figures)
    make_report(Path(a.results), Path(a.out), Path(a.runs), figures)
    print(f"wrote {a.out}")


def _metrics(a):
    from sedflow.analysis import cloud, packed_bed, settling
    m = {"settling": settling.settling_metrics, "cloud": cloud.cloud_metrics,
         "packed-bed": packed_bed.packed_bed_metrics}[a.kind](Path(a.run_dir))
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps(m, indent=2))
    print(json.dumps(m, indent=2))


def leave_slurm_step(env=os.environ) -> list[str]:
    """Inside a SLURM job step (Snakemake's slurm executor runs each rule under srun) an
    OpenMPI program started alone (LIGGGHTS, also in-process, and sedflowFoam on one
    rank) takes the step for its own MPI job and aborts in MPI_Init ("Local abort before
    MPI_INIT"). Without the step's variables it starts as a singleton; the job's own
    (SLURM_JOB_*, the allocation) stay, so mpirun still uses the allocation."""
    step = re.compile(r"^(SLURM_STEP\w*|SLURM_STEPID|SLURM_PROCID|SLURM_LOCALID|SLURM_NODEID|SLURM_TASK_PID|"
                      r"SLURM_SRUN_COMM\w*|SLURM_LAUNCH_NODE_IPADDR|PMI\w*|PMIX\w*)$")
    gone = [k for k in env if step.match(k)]
    for k in gone:
        del env[k]
    return gone


def _catalogue_command(sub, name: str, what: str, func, set_help: str):
    """A `sedflow <name> CASE RUN_DIR [--catalogue ...] [--set KEY=VALUE ...]` command."""
    p = sub.add_parser(name, help=what)
    p.add_argument("case")
    p.add_argument("run_dir")
    p.add_argument("--catalogue", default="config/cases.yaml")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help=set_help)
    p.set_defaults(func=func)
    return p


def main(argv=None) -> int:
    leave_slurm_step()
    ap = argparse.ArgumentParser(prog="sedflow", description=__doc__)
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = _catalogue_command(sub, "prepare", "render a run folder from a catalogue entry", _prepare,
                           "override a config entry, e.g. --set domain.cells=[4,15,4]")
    p.add_argument("--force", action="store_true",
                   help="render over a folder that holds another case's output (which is left alone)")
    p = _catalogue_command(sub, "bed-check", "does the case's coupling leave a settled bed in still water at "
                           "rest? (a small column of its bed; exit 3 if not)", _bed_check, "override a config entry")
    p.add_argument("--exchanges", type=int, default=400)
    p = sub.add_parser("settle", help="settle the initial bed in LIGGGHTS (no fluid)")
    p.add_argument("run_dir")
    p.add_argument("--from-kept", metavar="DIR", help="take the settled bed of the run `sedflow keep` left in DIR")
    p.set_defaults(func=_settle)
    p = sub.add_parser("mesh", help="build the OpenFOAM mesh (blockMesh) and the initial flow")
    p.add_argument("run_dir")
    p.set_defaults(func=_mesh)
    p = sub.add_parser("spinup", help="flow over the frozen settled bed for fluid.spinup s (the run's fluid/0); "
                       "resumes from its checkpoint")
    p.add_argument("run_dir")
    p.add_argument("--fresh", action="store_true", help="start from fluid/0, dropping the spin-up's checkpoint")
    p.add_argument("--from-kept", metavar="DIR", help="continue the spin-up `sedflow keep` left in DIR (or take its "
                                                      "spun-up flow) where it is further than the run folder's own")
    p.set_defaults(func=_spinup)
    p = sub.add_parser("run", help="run the coupled simulation")
    p.add_argument("run_dir")
    p.add_argument("--transport", choices=["library", "files"])
    p.add_argument("--fresh", action="store_true",
                   help="start over even if a checkpoint exists (default: resume from it)")
    p.add_argument("--from-kept", metavar="DIR",
                   help="continue from the checkpoint `sedflow keep` left in DIR where it is further "
                        "than the run folder's own (e.g. docs/validation/<case>/run)")
    p.set_defaults(func=_run)
    p = sub.add_parser("keep", help="copy what continues a stopped run (its latest checkpoint, the bed and fluid "
                                    "records, not particles.h5) into DEST, for another session or machine")
    p.add_argument("run_dir")
    p.add_argument("dest")
    p.set_defaults(func=_keep)
    for kind, what in (("settling", "terminal velocity vs Schiller-Naumann"),
                       ("cloud", "momentum balance, collisions, rest on the bottom"),
                       ("packed-bed", "pressure gradient through a fixed bed vs the drag law")):
        p = sub.add_parser(f"{kind}-metrics", help=what)
        p.add_argument("run_dir")
        p.add_argument("out")
        p.set_defaults(func=_metrics, kind=kind)
    def analysis(name: str, what: str, func, kinds=None):
        """A `sedflow <name> RUN_DIR OUT_DIR [--kind ...]` analysis command."""
        p = sub.add_parser(name, help=what)
        p.add_argument("run_dir")
        p.add_argument("out_dir")
        if kinds:
            p.add_argument("--kind", choices=kinds, default=kinds[0])
        p.set_defaults(func=func)
        return p
    c1 = analysis("case1-metrics", "Case 1 analyses: metrics.json and series.h5", _case1)
    c1.add_argument("--t-start", type=float, help="start of the statistics window, s (default: half the record)")
    c1.add_argument("--t-end", type=float, help="end of the statistics window, s (default: the record's end)")
    dm = analysis("dune-metrics", "bed forms: h(x, t), height, wavelength, migration, growth, lee, Exner, "
                  "reattachment; Fig. 7-9", _dunes, ["small_dune", "vortex_dune"])
    dm.add_argument("--reduced", action="store_true", help="a reduced (laptop) run: metrics reported, not held against Table 3")
    dm.add_argument("--t-start", type=float, help="start of the analysed window, s (default: half the record; "
                    "a seeded run: 10 %% of it)")
    p = sub.add_parser("table3", help="Table 3 side by side (paper, DNS, experiment, sedflow's seeded runs) as markdown")
    p.add_argument("results")
    p.add_argument("out")
    p.set_defaults(func=_table3)
    analysis("metrics", "the analysis of the case's regime (flat bed, dune, suspended)", _analyse)
    analysis("flow-metrics", "turbulent flow over the bed: Case 3 (suspended) or the LES check", _flow,
             ["suspended", "les_check"])
    p = sub.add_parser("report", help="figures and the self-contained HTML report")
    p.add_argument("results")
    p.add_argument("out")
    p.add_argument("--runs", default="runs")
    p.add_argument("--figures", help="folder for the figures (PNG + SVG)")
    p.set_defaults(func=_report)
    a = ap.parse_args(argv)
    try:
        _check_run_dir(a)
        rc = a.func(a)
    except ConfigError as e:
        print(f"sedflow: config error: {e}", file=sys.stderr)
        return 2
    except Exception as e:  # noqa: BLE001 - solver failures end the run with their log path
        from sedflow.coupling.exchange import SolverError
        from sedflow.coupling.dem import DEMError
        from sedflow.coupling.storage import explain
        if isinstance(e, (SolverError, DEMError, RuntimeError, FileNotFoundError)):
            print(f"sedflow: {type(e).__name__}: {e}", file=sys.stderr)
            return getattr(e, "exit_status", 1)        # RunStopped: 75, run again to go on
        line = isinstance(e, OSError) and explain(e, Path(getattr(a, "run_dir", ".")).resolve())
        if line:                    # a full disk, an unwritable folder
            print(f"sedflow: StorageError: {line}", file=sys.stderr)
            return 1
        raise
    return rc or 0


if __name__ == "__main__":
    sys.exit(main())
