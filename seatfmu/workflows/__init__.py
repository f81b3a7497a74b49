"""Workflows built on the laboratory tests: parametric studies (Dask)."""
