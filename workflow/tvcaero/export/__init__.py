"""Adapters from the coefficients file to other tools: lookup tables for table-driven
simulators (:mod:`~tvcaero.products.lookup`) and a RocketPy aerodynamic surface
(:mod:`~tvcaero.export.rocketpy`). The coefficients file itself is :mod:`tvcaero.fit.document`."""
