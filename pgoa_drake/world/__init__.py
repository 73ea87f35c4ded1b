"""The true world: obstacle geometry (ray casting, clearance) and obstacle generation."""
