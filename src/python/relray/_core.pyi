# Type hints of relray's extension module (src/python/module.cpp; docs/python.md).
import os
from typing import Any, Mapping, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

class SceneError(ValueError):
    """An error in a scene, its overrides or an argument, with the CLI's one-line message."""

class RelrayWarning(UserWarning):
    """What the CLI prints as 'relray: warning: ...'."""

class Scene:
    """A loaded scene (relray.load_scene)."""

    @property
    def path(self) -> str: ...
    @property
    def sets(self) -> list[str]:
        """The overrides applied, as the CLI's --set arguments (path=JSON)."""
    @property
    def warnings(self) -> list[str]: ...
    @property
    def resolution(self) -> tuple[int, int]: ...
    def info(self) -> dict[str, Any]:
        """What `relray info` prints, as a dict of sections; the printed text is under 'text'."""

class Image:
    """A rendered image (relray.render)."""

    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def rgb(self) -> Optional[npt.NDArray[np.float32]]:
        """H x W x 3 float32, scene-linear: the EXR's R, G, B."""
    @property
    def channels(self) -> dict[str, npt.NDArray[np.float32]]:
        """Every channel of the EXR by name, H x W float32 each."""
    @property
    def metadata(self) -> dict[str, Any]:
        """The EXR's relray attributes by name."""
    @property
    def stats(self) -> dict[str, Any]:
        """Timing, ray counts and the noise estimate (relative_noise, None where n/a)."""
    @property
    def spectral(self) -> Optional["Image"]:
        """The spectral image when the scene asks for one (output.spectral_exr), else None."""
    @property
    def partial(self) -> bool: ...

def load_scene(path: Union[str, os.PathLike[str]], set: Optional[Mapping[str, Any]] = None) -> Scene:
    """Load a relray-scene/1 file; `set` maps the CLI's --set paths to values (a str as the CLI's text, others as JSON)."""

def render(
    scene: Scene,
    spp: Optional[int] = None,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    reproducible: bool = False,
) -> Image:
    """Render the scene's camera view; equal bit for bit to `relray render` with the same settings."""

def trace(
    scene: Scene,
    rays: npt.ArrayLike,
    wavelengths: Optional[Sequence[float]] = None,
    threads: Optional[int] = None,
) -> dict[str, npt.NDArray[Any]]:
    """Answer an N x 7 array of observer-frame rays (t, x, y, z, dx, dy, dz) exactly, as `relray trace`.

    The keys are the columns of `relray trace`'s CSV (docs/trace.md) but `line`."""

def worldline(
    profile: Union[str, os.PathLike[str], Mapping[str, Any]], tolerance: Optional[float] = None
) -> npt.NDArray[np.float64]:
    """Generate a worldline's rows (N x 8, or N x 12 with orientation), as `relray worldline` writes them."""
