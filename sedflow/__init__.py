"""sedflow: CFD-DEM of current-driven sediment transport (LIGGGHTS + OpenFOAM, file-coupled)."""
__version__ = "0.1.0"
