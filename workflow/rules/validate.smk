# Validation metrics: each results/<case>/metrics.json has the sedflow metric shape.

rule settling_metrics:
    input:
        "runs/settling/output/particles.h5",
    output:
        "results/settling/metrics.json",
    shell:
        "sedflow settling-metrics runs/settling {output}"


rule cloud_metrics:
    input:
        "runs/cloud/output/particles.h5",
    output:
        "results/cloud/metrics.json",
    shell:
        "sedflow cloud-metrics runs/cloud {output}"


rule bench_overhead:
    # Case-1a-sized coupled run with each DEM transport; prints the overhead ratios.
    input:
        "runs/bench_overhead/fluid/constant/polyMesh/boundary",
    output:
        "results/bench_overhead/timing.json",
    shell:
        "python benchmarks/bench_overhead.py runs/bench_overhead {output}"
