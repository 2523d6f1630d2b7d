# Validation: each results/<case>/metrics.json has the sedflow metric shape
# {"<metric>": {"value", "reference", "tolerance", "unit", "pass"}}.


rule settling_metrics:
    message:
        "[settling] metrics: terminal velocity against Schiller-Naumann"
    input:
        "runs/settling/output/timing.json",
    output:
        "results/settling/metrics.json",
    shell:
        "sedflow settling-metrics runs/settling {output}"


rule cloud_metrics:
    message:
        "[cloud] metrics: momentum books, grains at rest"
    input:
        "runs/cloud/output/timing.json",
    output:
        "results/cloud/metrics.json",
    shell:
        "sedflow cloud-metrics runs/cloud {output}"


rule packed_bed_metrics:
    message:
        "[packed_bed] metrics: the pressure gradient against Ergun"
    input:
        "runs/packed_bed/output/timing.json",
    output:
        "results/packed_bed/metrics.json",
    shell:
        "sedflow packed-bed-metrics runs/packed_bed {output}"


# The analysis of a case is the one of the regime its entry states (analysis/analyses.py):
# each of these rules takes the cases of its analysis and declares the files it writes.
rule case1_metrics:
    # a flat bed in motion (Case 1 and the user's own): metrics.json and series.h5
    message:
        "[{wildcards.case}] metrics of a flat bed in motion (flux, mobile layer, hf, eps_bed)"
    input:
        "runs/{case}/output/timing.json",
    output:
        analysis_outputs("case1"),
    wildcard_constraints:
        case=analysed_by("case1"),
    shell:
        "sedflow metrics runs/{wildcards.case} results/{wildcards.case}"


rule dune_metrics:
    # bed forms: h(x, t), height, wavelength, migration speed, q* and Phi (Table 3, Fig. 7, 10)
    message:
        "[{wildcards.case}] dune metrics (height, wavelength, migration, Exner ratio)"
    input:
        "runs/{case}/output/timing.json",
    output:
        analysis_outputs("dune"),
    wildcard_constraints:
        case=analysed_by("dune"),
    shell:
        "sedflow metrics runs/{wildcards.case} results/{wildcards.case}"


rule suspended_metrics:
    # Case 3: law of the wall, Cf, Reynolds stresses, q* against Nielsen, suspended share
    message:
        "[{wildcards.case}] suspended-load metrics (law of the wall, q*, suspended share)"
    input:
        "runs/{case}/output/timing.json",
    output:
        analysis_outputs("suspended"),
    wildcard_constraints:
        case=analysed_by("suspended"),
    shell:
        "sedflow metrics runs/{wildcards.case} results/{wildcards.case}"


rule les_check:
    # the clear-water LES check: the spin-up alone against the law of the wall
    message:
        "[les_check] the clear-water LES against the law of the wall"
    input:
        "runs/les_check/output/spinup.json",
    output:
        "results/les_check/metrics.json",
    shell:
        "sedflow flow-metrics runs/les_check results/les_check --kind les_check"


rule case2b_seeded_les_bed:
    # Fig. 9's flow check runs over the very bed of case2b_seeded_laptop (the same grains,
    # box and shape, held frozen): copied, not settled a second time
    input:
        "runs/case2b_seeded_les/case.yaml",
        "runs/case2b_seeded_laptop/dem/bed.data",
    output:
        "runs/case2b_seeded_les/dem/bed.data",
    shell:
        "cp runs/case2b_seeded_laptop/dem/bed.data runs/case2b_seeded_laptop/dem/bed.json runs/case2b_seeded_les/dem/"


rule case2b_seeded_les:
    # Fig. 9 on a mesh that sheds: the spin-up of case2b_seeded_les (the flow alone over the
    # frozen seeded 2b dune) drawn as Q iso-surfaces, with its mesh, time, Courant number
    # and the mean flow's reattachment length in flow_check.json (analysis/dune_les.py)
    message:
        "[case2b_seeded_les] Fig. 9: Q-criterion over the frozen seeded dune"
    input:
        "runs/case2b_seeded_les/output/spinup.json",
    output:
        "results/case2b_seeded_les/fig9_q_criterion.png",
        "results/case2b_seeded_les/flow_check.json",
    shell:
        "python -m sedflow.analysis.dune_les runs/case2b_seeded_les results/case2b_seeded_les"


ruleorder: case2b_seeded_les_bed > settle


rule sweep_figures:
    # a catalogue sweep (e.g. case3_sweep: Fig. 16) as one target: every member's metrics,
    # then the transport figures of the members
    message:
        "[{wildcards.sweep}] the sweep's transport figures"
    input:
        lambda wc: [f"results/{c}/metrics.json" for c in SWEEPS[wc.sweep]],
    output:
        "results/{sweep}/fig16_bagnold.png",
    wildcard_constraints:
        sweep="|".join(SWEEPS) or "no_sweep",
    params:
        members=lambda wc: " ".join(SWEEPS[wc.sweep]),
    shell:
        "python -m sedflow.analysis.figures_transport results results/{wildcards.sweep} {params.members}"


rule metrics:
    # any other case: `sedflow metrics` says which regimes have an analysis
    message:
        "[{wildcards.case}] metrics"
    input:
        "runs/{case}/output/timing.json",
    output:
        "results/{case}/metrics.json",
    shell:
        "sedflow metrics runs/{wildcards.case} results/{wildcards.case}"


ruleorder: bed_check > settling_metrics > cloud_metrics > packed_bed_metrics > les_check > case1_metrics > dune_metrics > suspended_metrics > metrics


def dune_series():
    return config["dune_series"][config["scale"]]


def extra_cases():
    return config["validate_all_extra"][config["scale"]]


def committed_cases():
    """Long runs the scale's validate_all reports from their committed results
    (docs/validation/<case>/) instead of running them (config `committed_runs`)."""
    return config.get("committed_runs", {}).get(config["scale"], [])


rule committed_results:
    # a long run's committed analysis (the formation run: ~10 h over several sessions, its
    # own target `formation`) copied into results/<case>/ for the report and Table 3; the
    # marker committed.json is the declared output, so `formation` still runs the case
    message:
        "[{wildcards.case}] its committed results (docs/validation/{wildcards.case}/), not rerun here"
    input:
        "docs/validation/{case}/metrics.json",
    output:
        "results/{case}/committed.json",
    shell:
        "cp docs/validation/{wildcards.case}/*.json docs/validation/{wildcards.case}/*.h5 "
        "docs/validation/{wildcards.case}/*.png results/{wildcards.case}/ && cp {input} {output}"


def convergence_inputs(wc):
    """The study's metrics, less the runs that failed (the table shows their error): a
    treatment that is unstable at an interval is a row of the study, not its end."""
    return [f"results/{c}/metrics.json" for c in config["convergence_study"]
            if not os.path.exists(f"runs/{c}/output/failure.json")]


rule convergence:
    # Case 1's convergence study as one table (analysis/convergence.py); run it with
    # --keep-going, so that a member that fails leaves its error in the table
    message:
        "[convergence] Case 1's convergence table"
    input:
        convergence_inputs,
    output:
        "results/convergence/table.md",
        "results/convergence/convergence.json",
    params:
        cases=" ".join(config["convergence_study"]),
    shell:
        "python -m sedflow.analysis.convergence {config[catalogue]} results runs results/convergence {params.cases}"


rule reduction:
    # Case 2a's flat-bed reduction table (analysis/reduction.py): each run's flux against
    # the laminar bedload law, what it changed against the first (the baseline)
    input:
        expand("runs/{case}/output/timing.json", case=config["reduction_study"]),
    output:
        "results/reduction/table.md",
        "results/reduction/reduction.json",
    params:
        runs=" ".join(f"runs/{c}" for c in config["reduction_study"]),
    shell:
        "python -m sedflow.analysis.reduction results/reduction {params.runs}"


rule regime_map:
    # Fig. 2: every bed case of the catalogue in (Re, Ga); the run cases marked with the
    # regime their own measured metrics show (results/, else the committed docs/validation/)
    message:
        "[regime map] Fig. 2: every bed case in (Re, Ga)"
    input:
        expand("results/{case}/metrics.json", case=config["case1_series"] + extra_cases()),
    output:
        "results/regime_map/regime.json",
        "results/regime_map/fig2_regime_map.png",
    params:
        more=" ".join(s for s in config["regime_sources"] if s != "results"),
    shell:
        "python -m sedflow.analysis.regime {config[catalogue]} results results/regime_map {params.more}"


rule table3:
    # Table 3 side by side: the paper's CFD-DEM, DNS and experiments beside the seeded runs
    message:
        "[table3] Table 3 side by side"
    input:
        expand("results/{case}/metrics.json", case=dune_series()),
        expand("results/{case}/committed.json", case=committed_cases()),
    output:
        "results/table3.md",
    shell:
        "sedflow table3 results {output}"


def report_inputs(wc):
    cases = config["reports"][wc.name] + (extra_cases() if wc.name == "report" else [])
    extra = ["results/regime_map/regime.json"] if wc.name == "report" else []
    # the run's record: the coupled run's timing, or the spin-up's for the LES check (no coupled run)
    runs = [f"runs/{c}/output/{'spinup' if c == 'les_check' else 'timing'}.json" for c in cases]
    committed = [f"results/{c}/committed.json" for c in committed_cases()] if wc.name == "report" else []
    return [f"results/{c}/metrics.json" for c in cases] + runs + extra + committed


rule report:
    # figures (PNG + SVG) and the self-contained HTML report of every result present
    message:
        "[report] figures and results/{wildcards.name}.html"
    input:
        report_inputs,
    output:
        html=report("results/{name}.html", category="Report"),
        figures=directory("results/{name}_figures"),
    wildcard_constraints:
        name=r"[a-z0-9_]*report",
    shell:
        "sedflow report results {output.html} --figures {output.figures}"


rule bench_overhead:
    # Case 1a's settled bed, default scheme, each DEM transport: shares, overhead ratio,
    # wall over LIGGGHTS alone
    message:
        "[bench_overhead] coupling overhead benchmark"
    input:
        "runs/bench_overhead/fluid/constant/polyMesh/boundary",
    output:
        "results/bench_overhead/timing.json",
    shell:
        "python benchmarks/bench_overhead.py {config[catalogue]} runs/bench_overhead {output}"


rule bench_dunes:
    # the reduced Case 2a bed: the same figures for the dune settings
    message:
        "[bench_dunes] the reduced 2a bed benchmark"
    input:
        "runs/bench_dunes/fluid/constant/polyMesh/boundary",
    output:
        "results/bench_dunes/timing.json",
    shell:
        "python benchmarks/bench_dunes.py {config[catalogue]} runs/bench_dunes {output}"


rule bench_scaling:
    # 10,000 to 330,000 grains, a few exchanges each: cost per grain-step, parts, memory
    message:
        "[bench_scaling] 10,000 to 330,000 grains"
    output:
        "results/bench_scaling/metrics.json",
    shell:
        "python benchmarks/bench_scaling.py {config[catalogue]} runs/bench_scaling results/bench_scaling"


rule bench_parallel:
    # (DEM ranks, fluid ranks) arrangements on the Case-1a-sized run; metrics.json + table.md
    message:
        "[bench_parallel] rank arrangements"
    output:
        "results/bench_parallel/metrics.json",
    shell:
        "python benchmarks/bench_parallel.py {config[catalogue]} runs/bench_parallel results/bench_parallel"
