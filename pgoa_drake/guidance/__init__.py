"""Following a plan: line-of-sight guidance (Eq 43-46), the guidance vector, the mission."""
