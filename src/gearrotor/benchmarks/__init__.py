"""Benchmarks: reference implementations the compiled code is timed against."""
