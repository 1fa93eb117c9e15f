# Thrust-vector control in JSBSim (tvcaero.control; issue 14): not part of the default run.
# `snakemake tvc` flies the example's three closed-loop flights, `snakemake montecarlo` the
# Monte Carlo. Each builds its files under build/ and publishes them into its own folder of
# fits/ (fits/tvc/, fits/montecarlo/) the way rule publish does fits/: the folder swapped in
# whole by tvcaero.pipeline.publish, so it holds the complete old set or the complete new one; rule
# publish carries these folders over when it swaps fits/ (tvcaero.pipeline.publish.OPTIONAL_FOLDERS).
# They read the coefficients the default run built (build/fits/coefficients.json, published
# first), and the example vehicle.

import json

from tvcaero.control import flight_tmpdir

TVC_VEHICLE = "examples/data/vehicle.yaml"
# The rules of this file: a failure of only these leaves the default run's outputs (onerror).
TVC_RULES = {
    "tvc_flights", "publish_tvc", "montecarlo_chunk", "montecarlo_flights", "publish_montecarlo",
}


rule tvc_flights:
    """The example's three flights: fins only; TVC on; TVC on without aerodynamics."""
    input:
        coefficients="build/fits/coefficients.json",
        published=rules.publish.output[0],
        vehicle=TVC_VEHICLE,
        curve="examples/data/thrust_curve.csv",
    output:
        png="build/tvc/closed_loop.png",
        csv="build/tvc/closed_loop.csv",
    log:
        "build/logs/tvc.log",
    params:
        python=sys.executable,
        folder=lambda wildcards, output: output.csv.rpartition("/")[0],
    shell:
        "{params.python:q} -m tvcaero.control.closed_loop {log:q} {input.coefficients:q}"
        " {input.vehicle:q} {params.folder:q}"


rule publish_tvc:
    """fits/tvc/ swapped in whole (tvcaero.pipeline.publish)."""
    localrule: True
    input:
        rules.tvc_flights.output.png,
        rules.tvc_flights.output.csv,
    output:
        "build/tvc/publish.json",
    log:
        "build/logs/publish_tvc.log",
    params:
        python=sys.executable,
        names=["closed_loop.png", "closed_loop.csv"],
    shell:
        "{params.python:q} -m tvcaero.pipeline.publish {log:q} fits/tvc {output:q} {input:q} {params.names:q}"


rule tvc:
    """Target: the closed-loop flights in fits/tvc/."""
    localrule: True
    input:
        rules.publish_tvc.output[0],


# The Monte Carlo: config.yaml's montecarlo section (flights, chunk, seed, dispersions),
# passed to each job as JSON. One job per chunk of flights (a process of one core), its rows
# written at its end (atomically): a killed run keeps the finished chunks and reruns only the
# others. The gather job writes runs.csv (the chunks in order), summary.md and the figures.
MONTECARLO = config["montecarlo"]
MONTECARLO_SETTINGS = json.dumps(MONTECARLO, sort_keys=True)
MONTECARLO_CHUNKS = range(-(-MONTECARLO["flights"] // MONTECARLO["chunk"]))
# Each flight writes its JSBSim root into a folder of $TMPDIR and removes it: unless $TMPDIR
# is set, the chunk jobs' is tmpfs where there is one (/dev/shm), not a disk
# (tvcaero.control.flight_tmpdir).
MONTECARLO_TMPDIR = flight_tmpdir()


rule montecarlo_chunk:
    """Flights chunk·chunk_size up to the next chunk's first (or N), in one process."""
    input:
        coefficients="build/fits/coefficients.json",
        published=rules.publish.output[0],
        vehicle=TVC_VEHICLE,
        curve="examples/data/thrust_curve.csv",
    output:
        "build/montecarlo/chunks/{chunk}.csv",
    wildcard_constraints:
        chunk=r"\d+",
    log:
        "build/logs/montecarlo/chunk_{chunk}.log",
    threads: 1
    resources:
        mem_mb=600,
        tmpdir=MONTECARLO_TMPDIR,
        # minutes: about 0.2 s of CPU per flight, generously, plus the plan
        runtime=lambda wildcards: 5 + MONTECARLO["chunk"] // 60,
    params:
        python=sys.executable,
        settings=MONTECARLO_SETTINGS,
    shell:
        "{params.python:q} -m tvcaero.control.montecarlo chunk {log:q} {input.coefficients:q}"
        " {input.vehicle:q} {params.settings:q} {wildcards.chunk} {output:q}"


rule montecarlo_flights:
    """runs.csv, summary.md, dispersions.png, sensitivity.png from the chunks."""
    input:
        coefficients="build/fits/coefficients.json",
        vehicle=TVC_VEHICLE,
        chunks=expand("build/montecarlo/chunks/{chunk}.csv", chunk=MONTECARLO_CHUNKS),
    output:
        runs="build/montecarlo/runs.csv",
        summary="build/montecarlo/summary.md",
        png="build/montecarlo/dispersions.png",
        sensitivity="build/montecarlo/sensitivity.png",
    log:
        "build/logs/montecarlo/gather.log",
    params:
        python=sys.executable,
        folder=lambda wildcards, output: output.runs.rpartition("/")[0],
        settings=MONTECARLO_SETTINGS,
    shell:
        "{params.python:q} -m tvcaero.control.montecarlo gather {log:q} {input.coefficients:q}"
        " {input.vehicle:q} {params.settings:q} {params.folder:q} {input.chunks:q}"


rule publish_montecarlo:
    """fits/montecarlo/ swapped in whole (tvcaero.pipeline.publish)."""
    localrule: True
    input:
        rules.montecarlo_flights.output.runs,
        rules.montecarlo_flights.output.summary,
        rules.montecarlo_flights.output.png,
        rules.montecarlo_flights.output.sensitivity,
    output:
        "build/montecarlo/publish.json",
    log:
        "build/logs/publish_montecarlo.log",
    params:
        python=sys.executable,
        names=["runs.csv", "summary.md", "dispersions.png", "sensitivity.png"],
    shell:
        "{params.python:q} -m tvcaero.pipeline.publish {log:q} fits/montecarlo {output:q} {input:q}"
        " {params.names:q}"


rule montecarlo:
    """Target: the Monte Carlo in fits/montecarlo/."""
    localrule: True
    input:
        rules.publish_montecarlo.output[0],
