"""Design studies of the FMUs over passenger populations and operating conditions, on dask
(bash scripts/study.sh SPEC; tests/study/README.md)."""
