"""What a run writes from the fit: the output names shared by rules and code (:mod:`.names`), the
regression tables (:mod:`.tables`), the lookup tables (:mod:`.lookup`) and the figures
(:mod:`.figures`, drawn in parallel by :mod:`.drawer`)."""
