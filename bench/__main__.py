"""Run every benchmark: ``python -m bench`` from the repository root."""

from bench import bench_loads

bench_loads.main()
