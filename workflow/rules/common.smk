import json
import re
import shlex

from sedflow.analysis.analyses import ANALYSES
from sedflow.config import parse_case, read_catalogue
from sedflow.dotted import lookup

_RESOLVED, SWEEPS = read_catalogue(config["catalogue"])   # every case; sweep entry -> its cases


def case_entry(case):
    """The case's validated settings (after `extends`, its scheme and the defaults) as a
    canonical string: a run is redone when what it computes with changes, not when the
    catalogue is only written another way."""
    return parse_case(_RESOLVED[case], case).model_dump_json()


def overrides(case):
    """`--set key=value` arguments for a case at the configured scale."""
    sets = config.get("overrides", {}).get(config["scale"], {}).get(case, {})
    return " ".join(f"--set {shlex.quote(f'{k}={json.dumps(v)}')}" for k, v in sets.items())


def _placement(case):
    return _setting(case, "particles.placement.kind")


def bed_input(wc):
    """The mesh step needs the settled bed for bed cases (its top sets the initial flow),
    and a precursor's flow where the initial flow is another run's (fluid.initial: precursor)."""
    files = [f"runs/{wc.case}/case.yaml"]
    if _placement(wc.case) == "bed":
        files.append(f"runs/{wc.case}/dem/bed.data")
    if _setting(wc.case, "fluid.initial") == "precursor":
        files.append(f"{_setting(wc.case, 'fluid.precursor')}/fluid/0/U")
    return files


def _setting(case, dotted):
    """A case's setting at the configured scale: the scale's override, else the catalogue's."""
    sets = config.get("overrides", {}).get(config["scale"], {}).get(case, {})
    if dotted in sets:
        return sets[dotted]
    return lookup(_RESOLVED[case], dotted)


def analysed_by(name):
    """The cases analysis `name` takes (the regime each states, analysis/analyses.py), as
    a wildcard constraint."""
    cases = [c for c in _RESOLVED if not c.startswith("_")
             and getattr(ANALYSES.get(_setting(c, "regime")), "name", None) == name]
    return "|".join(re.escape(c) for c in sorted(cases)) or "(?!)"     # (?!): no case


def analysis_outputs(name):
    """The files analysis `name` writes in results/{case}/."""
    kind = next(a for a in ANALYSES.values() if a.name == name)
    return [f"results/{{case}}/{f}" for f in kind.outputs]


def kept_run(case):
    """Where a case's kept run folder lives in the repository (config `kept_runs`)."""
    return config["kept_runs"].format(case=case)


def kept_option(wc):
    """`--from-kept DIR` where the case has a kept run folder (`sedflow keep`), else nothing."""
    return f"--from-kept {kept_run(wc.case)}" if os.path.isdir(kept_run(wc.case)) else ""


def couple_input(wc):
    """The coupled run starts from the mesh's initial flow, or from the spin-up's; at a
    scale with `bed_check` on, a bed case first passes `sedflow bed-check`."""
    files = [f"runs/{wc.case}/fluid/constant/polyMesh/boundary"]
    if (_setting(wc.case, "fluid.spinup") or 0) > 0:
        files.append(f"runs/{wc.case}/output/spinup.json")
    if config.get("bed_check", {}).get(config["scale"]) and _placement(wc.case) == "bed":
        files.append(f"results/{wc.case}_bed_check/metrics.json")
    return files


def bed_cases():
    """Every catalogue case that settles a bed (the targets of `bed_checks`)."""
    return [c for c in _RESOLVED if not c.startswith("_") and _placement(c) == "bed"]


def ranks(wc):
    """Cores a coupled job needs: its solvers take turns, so the larger rank count."""
    return max(_setting(wc.case, "dem.ranks") or 1, _setting(wc.case, "fluid.ranks") or 1)
