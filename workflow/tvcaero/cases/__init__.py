"""From CFD exports to case records: the manifest (:mod:`.manifest`), the solvers' readers
(:mod:`.readers`: Fluent, OpenFOAM, SU2), the convergence verdict (:mod:`.convergence`), the
reduction to loads and coefficients (:mod:`.reduce`), the typed record and its file
(:mod:`.caserecord`) and the cache of reductions (:mod:`.cache`)."""
