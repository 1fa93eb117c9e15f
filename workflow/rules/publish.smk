from tvcaero.pipeline.failures import failed_rules, print_failure
from tvcaero.pipeline.publish import forget as forget_publish, publish_targets

# Name in fits/ of each product of rule products (build/fits/x -> x, build/tables/x -> tables/x,
# the folder build/figures -> figures, published as the files it holds: tvcaero.pipeline.publish); the
# case records (build/cases.json) and their histories are the fit's and the figures' input,
# not products.
PUBLISHED = {
    str(path).removeprefix("build/fits/").removeprefix("build/"): str(path)
    for path in rules.products.output
    if path not in (rules.products.output.records, rules.products.output.histories)
}


rule publish:
    """Put every product into fits/ at once, once every step has succeeded (a failed run never
    gets here): tvcaero.pipeline.publish builds the new set beside fits/ and swaps the two folders, so
    fits/ holds the complete old set or the complete new one at every instant. Its declared
    output is the manifest in build/, never a file of fits/, which Snakemake would delete
    before the job and after a failure."""
    localrule: True
    input:
        [PUBLISHED[name] for name in sorted(PUBLISHED)],
    output:
        "build/publish.json",
    log:
        "build/logs/publish.log",
    params:
        names=sorted(PUBLISHED),
        folder="fits",
        tvcaero_version=TVCAERO_VERSION,  # a new release reruns the steps
        python=sys.executable,  # the Python that runs Snakemake, where tvcaero is installed
    shell:
        # a shell job: Snakemake runs a run: job in a new Snakemake process (about 2 s)
        "{params.python:q} -m tvcaero.pipeline.publish {log:q} {params.folder:q} {output:q} {input:q}"
        " {params.names:q}"


rule republish:
    """Publish again what rule publish published, when fits/ no longer holds it (a file edited
    or deleted by hand, fits/ removed): requested by rule all only then, under a name made of
    what changed (tvcaero.pipeline.publish.fits_change), so each such change runs it once."""
    localrule: True
    input:
        products=rules.publish.input,
        stamp=rules.publish.output[0],
    output:
        "build/republish/{change}.json",
    log:
        "build/logs/republish/{change}.log",
    params:
        names=sorted(PUBLISHED),
        folder="fits",
        python=sys.executable,
    shell:
        "{params.python:q} -m tvcaero.pipeline.publish {log:q} {params.folder:q} {output:q}"
        " {input.products:q} {params.names:q}"
