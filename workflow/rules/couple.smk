# Run folder -> mesh -> coupled run. Each rule's log is beside its outputs.

rule prepare:
    input:
        config["catalogue"],
    output:
        "runs/{case}/case.yaml",
    params:
        sets=lambda wc: overrides(wc.case),
    shell:
        "sedflow prepare {wildcards.case} runs/{wildcards.case} "
        "--catalogue {input} {params.sets}"


rule mesh:
    input:
        "runs/{case}/case.yaml",
    output:
        "runs/{case}/fluid/constant/polyMesh/boundary",
    shell:
        "sedflow mesh runs/{wildcards.case}"


rule couple:
    input:
        "runs/{case}/fluid/constant/polyMesh/boundary",
    output:
        "runs/{case}/output/particles.h5",
        "runs/{case}/output/timing.json",
    log:
        "runs/{case}/couple.log",
    shell:
        "sedflow run runs/{wildcards.case} 2>&1 | tee {log}; exit ${{PIPESTATUS[0]}}"
