"""Sensors: the forward-looking sonar (Eq 4-6 and its faults) and the navigation estimate."""
