"""relray: a physically based special-relativistic ray tracer, from Python.

Load a scene, render it, trace observer-frame rays and generate camera worldlines, with
numpy arrays in and out (docs/python.md)::

    import relray
    scene = relray.load_scene("scenes/default.json", set={"camera.resolution": [64, 36]})
    image = relray.render(scene, spp=4)
    image.rgb            # H x W x 3 float32, equal bit for bit to `relray render`'s EXR
    image.channels["doppler.D"]

Errors raise relray.SceneError (a ValueError) with the CLI's one-line message. Rendering
and tracing release the GIL; Ctrl-C stops a render and raises KeyboardInterrupt.
"""

from ._core import (  # noqa: F401  (the public API)
    Image,
    RelrayWarning,
    Scene,
    SceneError,
    __version__,
    load_scene,
    render,
    trace,
    worldline,
)

# The columns of relray.worldline()'s rows, as `relray worldline` writes them
# (relray-worldline/1): 8 without the orientation quaternion, 12 with it.
WORLDLINE_COLUMNS = ("tau", "t", "x", "y", "z", "ux", "uy", "uz", "qw", "qx", "qy", "qz")

__all__ = [
    "Image",
    "RelrayWarning",
    "Scene",
    "SceneError",
    "WORLDLINE_COLUMNS",
    "__version__",
    "load_scene",
    "render",
    "trace",
    "worldline",
]
