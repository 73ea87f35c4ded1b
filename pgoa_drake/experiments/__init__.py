"""Running and judging episodes: scenarios and their families, the simulation, metrics, the oracle, the bench and the figures."""
