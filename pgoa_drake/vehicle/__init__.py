"""Vehicle models: Eq 1-3 kinematics."""
