"""Physics terms of the equation of motion (1): each a small compiled function, one concern per module."""
