"""Benchmarks, run by ``make bench``: each module prints its numbers, nothing is asserted."""
