"""Post-processing of trajectories: metrics (30)-(34), contact statistics, periodic-state check."""
