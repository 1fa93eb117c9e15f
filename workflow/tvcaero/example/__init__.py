"""The bundled examples and their writers: the paper's 18 cases of known optimum as Fluent
exports (:mod:`.table2`, written by :mod:`.fluent_format`), and the same cases as OpenFOAM
(:mod:`.openfoam`) and SU2 (:mod:`.su2`, :mod:`.su2_format`) outputs."""
