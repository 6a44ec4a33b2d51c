# Google Benchmark programs; each module's benchmarks are one executable.
