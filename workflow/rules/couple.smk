# Run folder -> settled bed -> mesh and initial flow -> coupled run.
# Logs: runs/<case>/{settle,couple}.log beside the solvers' own logs.

rule prepare:
    # The case's own resolved entry is a parameter, not the catalogue file: editing one
    # case (or the catalogue's layout) reruns only the cases whose settings changed.
    message:
        "[{wildcards.case}] prepare: the run folder runs/{wildcards.case}/ from its catalogue entry"
    output:
        "runs/{case}/case.yaml",
    params:
        sets=lambda wc: overrides(wc.case),
        entry=lambda wc: case_entry(wc.case),
    shell:
        "sedflow prepare {wildcards.case} runs/{wildcards.case} "
        "--catalogue {config[catalogue]} {params.sets}"


rule settle:
    # the initial bed: LIGGGHTS alone, random positions, gravity, collisions, no fluid
    message:
        "[{wildcards.case}] settle: the initial bed, LIGGGHTS alone until every grain is still (follow it: tail -f {log})"
    input:
        "runs/{case}/case.yaml",
    output:
        "runs/{case}/dem/bed.data",
    log:
        "runs/{case}/settle.log",
    params:
        kept=kept_option,       # a kept run's bed is taken, not settled again
    shell:
        "sedflow settle runs/{wildcards.case} {params.kept} > {log} 2>&1"


rule mesh:
    message:
        "[{wildcards.case}] mesh: blockMesh and the initial flow over the settled bed"
    input:
        bed_input,
    output:
        "runs/{case}/fluid/constant/polyMesh/boundary",
    shell:
        "sedflow mesh runs/{wildcards.case}"


rule spinup:
    # flow over the frozen settled bed (fluid.spinup s); its last fields become fluid/0
    message:
        "[{wildcards.case}] spin-up: the flow alone over the frozen bed for fluid.spinup s (follow it: tail -f {log})"
    input:
        "runs/{case}/fluid/constant/polyMesh/boundary",
    output:
        "runs/{case}/output/spinup.json",
    # the cores its solvers start on: local runs reserve them (threads), a SLURM job asks
    # for one task per rank (mpirun inside the job starts on the allocation)
    threads: ranks
    resources:
        tasks=ranks,
        cpus_per_task=1,
        mpi=lambda wc: "mpirun" if ranks(wc) > 1 else "",   # the executor's MPI jobs need 2+ tasks
    log:
        "runs/{case}/spinup.log",
    params:
        kept=kept_option,       # a kept spin-up goes on (or its spun-up flow is taken)
    shell:
        "sedflow spinup runs/{wildcards.case} {params.kept} > {log} 2>&1"


rule bed_check:
    # a column of the case's bed in still water must stay at rest under its coupling
    # (exit 3 otherwise: lower coupling.dem_steps_per_exchange); sedflow/bed_check.py
    # (results/<case>_bed_check/metrics.json: the report lists it with the other checks)
    message:
        "[{wildcards.case}] bed check: a column of its bed in still water must stay at rest (log {log})"
    output:
        "results/{case}_bed_check/metrics.json",
    params:
        sets=lambda wc: overrides(wc.case),
        entry=lambda wc: case_entry(wc.case),
    log:
        "runs/{case}_bed_check/bed_check.log",
    shell:
        "sedflow bed-check {wildcards.case} runs/{wildcards.case}_bed_check "
        "--catalogue {config[catalogue]} {params.sets} > {log} 2>&1 "
        "&& cp runs/{wildcards.case}_bed_check/bed_check.json {output}"


rule couple:
    # timing.json marks a finished run. The records (output/particles.h5, fluid.h5) are
    # not declared outputs: Snakemake would delete them before rerunning a killed run,
    # which instead resumes from its last checkpoint and appends to them.
    message:
        "[{wildcards.case}] coupled run to coupling.end_time: a progress line every output.progress_interval s (simulated time, exchange, speed, wall, ETA; also in {log})"
    input:
        couple_input,
    output:
        "runs/{case}/output/timing.json",
    # the cores its solvers start on: local runs reserve them (threads), a SLURM job asks
    # for one task per rank (mpirun inside the job starts on the allocation)
    threads: ranks
    resources:
        tasks=ranks,
        cpus_per_task=1,
        mpi=lambda wc: "mpirun" if ranks(wc) > 1 else "",   # the executor's MPI jobs need 2+ tasks
    log:
        "runs/{case}/couple.log",
    params:
        # a run kept in the repository (`sedflow keep`: a formation run spanning sessions)
        # continues from there where it has got further than this machine's run folder
        kept=kept_option,
    shell:
        "sedflow run runs/{wildcards.case} {params.kept} 2>&1 | tee {log}; exit ${{PIPESTATUS[0]}}"
