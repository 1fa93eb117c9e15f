"""From case records to the fitted models: the least-squares fits and their comparison
(:mod:`.fitting`), the linearisation (:mod:`.projection`), intervals, bands and ensembles
(:mod:`.uncertainty`), the quality gates (:mod:`.quality`), the coefficients file
(:mod:`.document`) and the typed view the products read (:mod:`.view`)."""
