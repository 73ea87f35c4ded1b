"""Running and judging episodes: scenarios and their families, the simulation, metrics, the oracle and the bench."""
