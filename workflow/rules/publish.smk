from tvcaero.pipeline.failures import failed_rules, print_failure
from tvcaero.pipeline.publish import forget as forget_publish, publish as publish_products, publish_targets

#: The rules whose outputs are products (workflow/rules/products.smk), published into fits/;
#: the case records (build/cases.json), their histories and the leave-one-out errors are the
#: steps' inputs, not products.
PRODUCT_RULES = (rules.fit, rules.tables, rules.lookup_tables, rules.figures)
INTERMEDIATE = {rules.fit.output.loo}


#: The products published whatever the data (the convergence figure: convergence_products).
ALWAYS_PUBLISHED = sorted(
    (str(path) for rule in PRODUCT_RULES for path in rule.output if path not in INTERMEDIATE),
    key=fits_name,
)


rule publish:
    """Put every product into fits/ at once, once every step has succeeded (a failed run never
    gets here): tvcaero.pipeline.publish builds the new set beside fits/ and swaps the two folders, so
    fits/ holds the complete old set or the complete new one at every instant. Its declared
    output is the manifest in build/, never a file of fits/, which Snakemake would delete
    before the job and after a failure."""
    localrule: True
    input:
        products=ALWAYS_PUBLISHED,
        # a separate item: only this one waits for the reduce checkpoint (snakemake -n lists
        # the steps before it)
        convergence=convergence_products,
    output:
        "build/publish.json",
    log:
        "build/logs/publish.log",
    params:
        folder="fits",
        tvcaero_version=TVCAERO_VERSION,  # a new release reruns the steps
    run:
        run_step(log[0], publish_products, products_of(input), Path(params.folder), Path(output[0]))


rule republish:
    """Publish again what rule publish published, when fits/ no longer holds it (a file edited
    or deleted by hand, fits/ removed): requested by rule all only then, under a name made of
    what changed (tvcaero.pipeline.publish.fits_change), so each such change runs it once."""
    localrule: True
    input:
        stamp=rules.publish.output[0],
        products=ALWAYS_PUBLISHED,
        convergence=convergence_products,
    output:
        "build/republish/{change}.json",
    log:
        "build/logs/republish/{change}.log",
    params:
        folder="fits",
    run:
        run_step(log[0], publish_products, products_of(input), Path(params.folder), Path(output[0]))
