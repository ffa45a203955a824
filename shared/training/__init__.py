"""Training jobs: datasets as uploaded, the fit a worker runs, executors and the job runner."""
