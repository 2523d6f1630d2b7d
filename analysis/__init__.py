"""Analyses of sedflow runs (installed as sedflow.analysis)."""
