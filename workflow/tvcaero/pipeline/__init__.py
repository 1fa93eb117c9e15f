"""The workflow's steps as plain functions (:mod:`.steps`), the message of a failed run
(:mod:`.failures`) and the atomic publication of ``fits/`` (:mod:`.publish`). Only Snakemake's rules
and the command line import from here."""
