# experiments/: runner (see README.md)
