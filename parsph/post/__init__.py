"""Post-processing: reads a run directory back and writes figures and results."""
