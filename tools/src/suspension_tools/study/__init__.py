"""Design studies of the FMUs over passenger populations and operating conditions, on dask
(suspension-study SPEC or bash scripts/study.sh SPEC; README.md here)."""
