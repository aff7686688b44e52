"""From trajectories to science: measures (front, grid, interface), CF products, figures."""
