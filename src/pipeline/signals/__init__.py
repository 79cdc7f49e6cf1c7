"""Signal stages: ingest, resample, segment cycles, synchronise runs, experimental energy."""
