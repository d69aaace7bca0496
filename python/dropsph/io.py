"""ParaView output: particles as VTK unstructured grids of vertex cells.

:func:`write_vtk` writes the current particles of a :class:`Simulation` to
one ``.vtu`` (XML, binary) or legacy ``.vtk`` file through meshio;
:class:`VTKSeries` writes a time series, one ``.vtu`` per frame plus a
ParaView ``.pvd`` collection listing every frame with its time (s). Open the
``.pvd`` in ParaView and use the "Point Gaussian" representation (or the
"Glyph" filter) to see the particles.

Point data of every frame (SI units):

===========  ==================  =========================================
name         shape, type         meaning
===========  ==================  =========================================
velocity     (N, 3) float64      m/s (third component 0 in 2D)
pressure     (N,) float64        Pa
density      (N,) float64        kg/m^3
mass         (N,) float64        kg (kg/m in 2D)
kind         (N,) uint8          0 fluid, 1 wall
id           (N,) uint64         stable particle id
energy       (N,) float64        specific internal energy, J/kg; only with
                                 ``Physics(energy=True)``
===========  ==================  =========================================

Points are the particle positions in m (z = 0 in 2D; VTK points always
have three coordinates). Both files are written atomically: a temporary
file in the same folder is renamed over the target, so a reader (ParaView
polling a running job) never sees a half-written frame or collection.
"""

from __future__ import annotations

import os
import tempfile
import xml.etree.ElementTree as ET
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np

PathLike = Union[str, "os.PathLike[str]"]

#: File suffixes :func:`write_vtk` accepts, and the meshio format of each.
FORMATS = {".vtu": "vtu", ".vtk": "vtk"}


def _pad3(a: np.ndarray) -> np.ndarray:
    """(N, 2) -> (N, 3) with a zero third column; (N, 3) copied as float64."""
    a = np.asarray(a, dtype=np.float64)
    if a.shape[1] == 3:
        return np.array(a)
    out = np.zeros((a.shape[0], 3))
    out[:, : a.shape[1]] = a
    return out


def particle_mesh(sim: Any) -> Any:
    """The particles of ``sim`` as a ``meshio.Mesh`` of vertex cells.

    Parameters
    ----------
    sim : Simulation
        The simulation whose current state is copied (positions in m,
        velocity in m/s, pressure in Pa, density in kg/m^3, mass, kind, id,
        and energy in J/kg when enabled; see the module docstring).

    Returns
    -------
    meshio.Mesh
        Points (N, 3) and one ``vertex`` cell per particle, with the point
        data listed in the module docstring and field data ``time`` (s) and
        ``step``.
    """
    import meshio

    n = int(sim.n_particles)
    point_data: Dict[str, np.ndarray] = dict(
        velocity=_pad3(sim.velocities),
        pressure=np.array(sim.pressures, dtype=np.float64),
        density=np.array(sim.densities, dtype=np.float64),
        mass=np.array(sim.masses, dtype=np.float64),
        kind=np.array(sim.kinds, dtype=np.uint8),
        id=np.array(sim.ids, dtype=np.uint64),
    )
    energies = sim.energies
    if energies is not None:
        point_data["energy"] = np.array(energies, dtype=np.float64)
    cells = [meshio.CellBlock("vertex", np.arange(n, dtype=np.int64).reshape(n, 1))]
    field_data = dict(time=np.array([sim.time], dtype=np.float64), step=np.array([sim.steps], dtype=np.int64))
    return meshio.Mesh(_pad3(sim.positions), cells, point_data=point_data, field_data=field_data)


def _check_target(path: str, suffixes: Tuple[str, ...]) -> str:
    """Validate an output file path; returns its absolute form."""
    if not path:
        raise ValueError("path: must be a non-empty file name")
    ext = os.path.splitext(path)[1].lower()
    if ext not in suffixes:
        raise ValueError(f"{path}: unsupported file suffix {ext or '(none)'!r}; use one of {', '.join(suffixes)}")
    full = os.path.abspath(path)
    if os.path.isdir(full):
        raise IsADirectoryError(f"{path}: is a directory, not a file name")
    folder = os.path.dirname(full)
    if not os.path.isdir(folder):
        raise FileNotFoundError(f"{path}: folder {folder} does not exist")
    if not os.access(folder, os.W_OK):
        raise PermissionError(f"{path}: folder {folder} is not writable")
    return full


def _atomic_write(full: str, write: Any) -> None:
    """``write(tmp_path)`` then rename ``tmp_path`` over ``full``."""
    folder = os.path.dirname(full)
    fd, tmp = tempfile.mkstemp(prefix=".dropsph-", suffix=os.path.splitext(full)[1], dir=folder)
    os.close(fd)
    try:
        write(tmp)
        os.replace(tmp, full)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_vtk(sim: Any, path: PathLike, binary: bool = True) -> str:
    """Write the current particles of ``sim`` to a VTK unstructured grid.

    Parameters
    ----------
    sim : Simulation
        The simulation to write.
    path : str or os.PathLike
        Target file: ``.vtu`` (XML, ParaView's native format) or ``.vtk``
        (legacy). The folder must exist; an existing file is replaced
        atomically.
    binary : bool
        Binary (zlib-compressed for ``.vtu``) or ASCII data. Binary data
        round-trips every value exactly.

    Returns
    -------
    str
        The absolute path written.

    Raises
    ------
    ValueError
        Empty path or a suffix other than ``.vtu``/``.vtk``.
    FileNotFoundError, IsADirectoryError, PermissionError
        The folder does not exist, the path is a folder, or the folder is
        not writable.
    """
    import meshio

    full = _check_target(os.fspath(path), tuple(FORMATS))
    mesh = particle_mesh(sim)
    fmt = FORMATS[os.path.splitext(full)[1].lower()]
    kwargs: Dict[str, Any] = dict(binary=binary)
    if fmt == "vtu" and binary:
        kwargs["compression"] = "zlib"
    _atomic_write(full, lambda tmp: meshio.write(tmp, mesh, file_format=fmt, **kwargs))
    return full


def read_pvd(path: PathLike) -> List[Tuple[float, str]]:
    """The frames of a ``.pvd`` collection as ``[(time in s, absolute file path), ...]``.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.pvd`` file; relative frame names are resolved against its
        folder.

    Returns
    -------
    list of (float, str)
        One entry per ``DataSet``, in file order.

    Raises
    ------
    FileNotFoundError
        No such file.
    ValueError
        The file is not a VTK collection.
    """
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise FileNotFoundError(f"{path}: no such .pvd file")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise ValueError(f"{path}: not a readable .pvd file ({exc})") from None
    coll = root.find("Collection")
    if root.tag != "VTKFile" or root.get("type") != "Collection" or coll is None:
        raise ValueError(f"{path}: not a VTK collection (.pvd) file")
    folder = os.path.dirname(os.path.abspath(path))
    return [(float(d.get("timestep", "nan")), os.path.join(folder, d.get("file", "")))
            for d in coll.findall("DataSet")]


class VTKSeries:
    """A ParaView time series: one ``.vtu`` per frame and a ``.pvd`` index.

    Each :meth:`write` writes ``<folder>/<name>_<k>.vtu`` (k = 00000,
    00001, ...) and then rewrites ``<folder>/<name>.pvd`` atomically, so
    after every frame the collection on disk is complete and lists every
    frame written so far with its simulation time in s. A run can be
    watched in ParaView while it goes (File > Reload Files).

    Parameters
    ----------
    folder : str or os.PathLike
        Output folder; created (with parents) if missing.
    name : str
        Base name of the frame files and the collection.
    append : bool
        Continue an existing collection (e.g. after
        :meth:`Simulation.load`): its frames are kept and numbering goes
        on after them. By default an existing ``<name>.pvd`` is replaced
        (its old frame files are left on disk until overwritten).
    binary : bool
        Binary (exact, compressed) or ASCII frames.

    Examples
    --------
    >>> series = VTKSeries("out/vtk")                       # doctest: +SKIP
    >>> while sim.time < t_end:                             # doctest: +SKIP
    ...     sim.run(sim.time + 1e-4)
    ...     series.write(sim)
    """

    def __init__(self, folder: PathLike, name: str = "particles", append: bool = False, binary: bool = True) -> None:
        folder = os.fspath(folder)
        if not isinstance(name, str) or not name or os.sep in name or (os.altsep and os.altsep in name):
            raise ValueError(f"name: must be a plain, non-empty file base name, got {name!r}")
        if os.path.exists(folder) and not os.path.isdir(folder):
            raise NotADirectoryError(f"{folder}: exists and is not a folder")
        os.makedirs(folder, exist_ok=True)
        self.folder = os.path.abspath(folder)
        self.name = name
        self.binary = binary
        self.frames: List[Tuple[float, str]] = []
        if append and os.path.exists(self.pvd_path):
            self.frames = [(t, os.path.basename(f)) for t, f in read_pvd(self.pvd_path)]

    @property
    def pvd_path(self) -> str:
        """Absolute path of the ``.pvd`` collection file."""
        return os.path.join(self.folder, f"{self.name}.pvd")

    def write(self, sim: Any, time: Optional[float] = None) -> str:
        """Write one frame and update the collection.

        Parameters
        ----------
        sim : Simulation
            The simulation whose current particles are written.
        time : float, optional
            Time stamp of the frame in s (default ``sim.time``).

        Returns
        -------
        str
            Absolute path of the frame file.
        """
        t = float(sim.time if time is None else time)
        fname = f"{self.name}_{len(self.frames):05d}.vtu"
        path = write_vtk(sim, os.path.join(self.folder, fname), binary=self.binary)
        self.frames.append((t, fname))
        self._write_pvd()
        return path

    def _write_pvd(self) -> None:
        root = ET.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
        coll = ET.SubElement(root, "Collection")
        for t, f in self.frames:
            ET.SubElement(coll, "DataSet", timestep=repr(t), group="", part="0", file=f)
        ET.indent(root)
        data = ET.tostring(root, encoding="unicode")

        def write(tmp: str) -> None:
            with open(tmp, "w") as fh:
                fh.write('<?xml version="1.0"?>\n' + data + "\n")
                fh.flush()
                os.fsync(fh.fileno())

        _atomic_write(self.pvd_path, write)

    def __len__(self) -> int:
        """Number of frames in the collection."""
        return len(self.frames)

    def __repr__(self) -> str:
        return f"VTKSeries({self.pvd_path!r}, frames={len(self.frames)})"


def ensure_writable_dir(path: str) -> None:
    """Create the folder ``path`` if needed and check that a file can be
    written in it, so that a study fails before its simulations, not after.

    Parameters
    ----------
    path : str
        The output folder.

    Raises
    ------
    OSError
        If the folder cannot be created or written to.
    """
    os.makedirs(path, exist_ok=True)
    # a real file, not os.access: as root, access() says yes to read-only mounts
    with tempfile.TemporaryFile(dir=path):
        pass
