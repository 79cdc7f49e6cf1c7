"""Benchmarks behind ``pipeline bench ...`` (speed and memory, as ratios against baselines)."""
