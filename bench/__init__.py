"""Benchmarks of tvcaero (run by hand: ``python -m bench``); they print ratios measured side by
side in one run, and are never timed tests."""
