# Where to run the next CFD cases (tvcaero.design; issue 24; docs/design.md): not part of the
# default run. `snakemake envelope` flies the closed-loop TVC flight or the Monte Carlo's first
# flights (config design.envelope) and writes build/design/envelope.csv and .png; `snakemake
# suggest` the next cases, build/design/suggested.csv and suggested.md, from the default run's
# cases. The config's design and fit sections reach the jobs as JSON (their params: a change
# reruns them).
# DESIGN_SUGGEST: how many cases `suggest` proposes (tvcaero suggest's default; the command
# line's --n for another number).

import json

DESIGN_ENVELOPE = config.get("design", {}).get("envelope", {})
# the Monte Carlo's envelope (design.envelope.source: montecarlo) re-flies rows of its runs.csv
# in its wind: its montecarlo section is the job's, and a new runs.csv reruns the job (an
# input only once it exists: without it the job says to run `snakemake montecarlo` first)
DESIGN_RUNS = (
    [DESIGN_ENVELOPE.get("runs", "fits/montecarlo/runs.csv")]
    if DESIGN_ENVELOPE.get("source") == "montecarlo"
    else []
)
DESIGN_SETTINGS = json.dumps(
    {
        "design": config.get("design", {}),
        "fit": {"max_alpha_deg": config["fit"]["max_alpha_deg"]},
        **({"montecarlo": config.get("montecarlo", {})} if DESIGN_RUNS else {}),
    },
    sort_keys=True,
)
DESIGN_SUGGEST = 3
# a failure of only these leaves the default run's outputs (onerror, as the tvc rules)
TVC_RULES |= {"design_envelope", "design_suggest"}


rule design_envelope:
    """The envelope where the model is used, drawn over the fitted range and the cases."""
    input:
        coefficients="build/fits/coefficients.json",
        cases="build/fits/cases.csv",
        vehicle=TVC_VEHICLE,
        curve="examples/data/thrust_curve.csv",
        runs=lambda wildcards: [p for p in DESIGN_RUNS if os.path.exists(p)],
    output:
        csv="build/design/envelope.csv",
        png="build/design/envelope.png",
    log:
        "build/logs/design/envelope.log",
    params:
        python=sys.executable,
        settings=DESIGN_SETTINGS,
        folder=lambda wildcards, output: output.csv.rpartition("/")[0],
    shell:
        "{params.python:q} -m tvcaero.design.command envelope {log:q} {params.settings:q}"
        " {input.coefficients:q} {input.vehicle:q} {input.cases:q} {params.folder:q}"


rule design_suggest:
    """The next cases, why each, and whether to stop buying CFD."""
    input:
        envelope=rules.design_envelope.output.csv,
        cases="build/fits/cases.csv",
    output:
        csv="build/design/suggested.csv",
        md="build/design/suggested.md",
    log:
        "build/logs/design/suggest.log",
    params:
        python=sys.executable,
        settings=DESIGN_SETTINGS,
        n=DESIGN_SUGGEST,
        folder=lambda wildcards, output: output.csv.rpartition("/")[0],
    shell:
        "{params.python:q} -m tvcaero.design.command suggest {log:q} {params.settings:q}"
        " {params.n} {input.envelope:q} {input.cases:q} {params.folder:q}"


rule envelope:
    """Target: build/design/envelope.csv and .png."""
    localrule: True
    input:
        rules.design_envelope.output.csv,
        rules.design_envelope.output.png,


rule suggest:
    """Target: build/design/suggested.csv and suggested.md."""
    localrule: True
    input:
        rules.design_suggest.output.csv,
        rules.design_suggest.output.md,
