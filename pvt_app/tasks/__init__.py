"""Tasks that fan out, run on dask.distributed (DESIGN §12)."""
