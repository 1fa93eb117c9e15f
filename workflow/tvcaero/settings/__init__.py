"""The configuration as typed SI settings: the plain-data config loader (:mod:`.configfile`), the
schema-checked settings (:mod:`.config`, the ``cfd`` block in :mod:`.cfd`), units with pint and
its cache (:mod:`.units`), the English units of JSBSim (:mod:`.english_units`) and the settings
as plain data for Snakemake params (:mod:`.params`)."""
