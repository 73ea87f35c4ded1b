"""What the vehicle remembers of the world: the returns it has seen and its own track."""
