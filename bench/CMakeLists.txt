# Google Benchmark targets; bench/run prints the figures.
