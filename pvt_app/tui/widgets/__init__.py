"""Widgets by region: the lit grid, the sun plot, planner options, the planner job, the
comparison table and the rehearsal picture."""
