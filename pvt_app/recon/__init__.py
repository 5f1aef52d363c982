"""Reconstruction support that needs no photogrammetry library: reading rover runs,
aligning models to recorded poses, and scoring models against the truth terrain."""
