"""The DEM side: LIGGGHTS through one of two transports with identical physics."""
from sedflow.coupling.dem.base import DEMError, DEMTransport, ParticleState

__all__ = ["DEMError", "DEMTransport", "ParticleState", "make_transport"]


def make_transport(name: str, *args, **kwargs) -> DEMTransport:
    """`library` (libliggghts in-process) or `files` (LIGGGHTS as its own process)."""
    if name == "library":
        from sedflow.coupling.dem.library import LibraryTransport as cls
    elif name == "files":
        from sedflow.coupling.dem.files import FilesTransport as cls
    else:
        raise ValueError(f"unknown DEM transport '{name}': use 'library' or 'files'")
    return cls(*args, **kwargs)
