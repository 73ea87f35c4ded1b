"""Drawing episodes: the figure of one episode and the paper's figures."""
