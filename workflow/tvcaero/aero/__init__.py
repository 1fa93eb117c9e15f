"""The physics and the model forms, below everything else but the foundation: the Prandtl–Glauert
family of coefficient models and their formula language (:mod:`.models`, :mod:`.expression`),
the damping terms from the fin geometry (:mod:`.damping`, :mod:`.barrowman`, :mod:`.shape`) and
the standard atmosphere (:mod:`.atmosphere`)."""
