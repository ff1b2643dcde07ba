"""The runner: jobs, cache, executors, progress."""
