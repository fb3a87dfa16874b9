"""Everything before any job: the config checked, the grid, size, design, layout and plan."""
