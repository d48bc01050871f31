r"""The modal-basis seam: what a structural model hands the galloping system.

Whatever produces the complex modes (the asymptotic Eq. (13), the exact roots of a string
with devices, later a beam or an FE model) is wrapped in **frames**: a set of modes sharing
one structural model, with

- ``eigenvalue`` (k,), ``n`` (k,) structural index (0 for a non-oscillatory mode),
  ``oscillatory`` (k,), ``method``;
- ``vector_shape(z)``: shapes over z in both planes, shape (nz, 2, k);
- ``gram(w, psi)``: the modal constants of Eq. (A.8), generalised (Eq. D5), as a (k, k)
  matrix (diagonal but for the blocks of near-defective pairs), from quadrature weights
  and shapes; ``state_matrix()``: diag(eigenvalue) but for those blocks;
- ``kinks`` (z/L where the shapes kink: the devices) and ``kmax`` (the largest
  :math:`|\beta L|`, for the quadrature).

:class:`ModalBasis` stacks the retained columns of its frames (a frame's modes, or their
conjugates) into one basis with labels (dominant plane, structural index, conjugate). The
galloping system (:func:`gallopkit.galloping.system.assemble`) reads only this object; it never sees a
damper's position, plane or law.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from gallopkit.cable.shapes import quadrature

__all__ = ["Frame", "MeshFrame", "ModalBasis", "PlaneFrame", "VectorFrame"]


class Frame(Protocol):
    """The frame interface (module docstring): what every structural model provides for a set
    of modes sharing one model. :class:`PlaneFrame`, :class:`VectorFrame`, the '.r' frame of
    :mod:`gallopkit.structure.bases` and the FE frame of :mod:`gallopkit.structure.femodes`
    implement it."""

    method: str
    eigenvalue: np.ndarray
    n: np.ndarray
    oscillatory: np.ndarray
    pairs: tuple
    kinks: list
    kmax: float
    length: float

    @property
    def planes(self) -> np.ndarray:
        """Dominant plane of each mode, 'x' or 'y'."""

    def vector_shape(self, z) -> np.ndarray:
        """Shapes over z [m] in both planes, shape (nz, 2, k)."""

    def gram(self, w, psi) -> np.ndarray:
        """The modal constants (Eq. A.8, D5) as a (k, k) matrix from weights and shapes."""

    def state_matrix(self) -> np.ndarray:
        """diag(eigenvalue) but for the blocks of near-defective pairs."""


@runtime_checkable
class MeshFrame(Protocol):
    """A frame whose shapes live on a finite-element mesh (FE modes): products of its shapes
    are integrated on its elements' Gauss points rather than by the kink-split quadrature."""

    elements: int

    def element_quadrature(self, extra_breaks=()) -> tuple[np.ndarray, np.ndarray]:
        """Nodes z [m] and weights [m] on the mesh's elements, split at `extra_breaks` too."""


def _on_mesh(frame) -> bool:
    """isinstance(frame, MeshFrame), without the runtime protocol check's cost."""
    return hasattr(frame, "elements") and hasattr(frame, "element_quadrature")


_UNIT = {"x": np.array([1.0, 0.0]), "y": np.array([0.0, 1.0])}


class PlaneFrame:
    """A one-plane modal set (:class:`gallopkit.cable.planemodes.Modes` or its '.r' variant) acting
    along a unit vector of the cross-section (a principal plane, or an inclined device's
    direction and its normal)."""

    def __init__(self, modes, unit=None):
        self.modes = modes
        self.unit = _UNIT[modes.plane] if unit is None else np.asarray(unit, float)
        self.method = modes.method
        self.eigenvalue = modes.eigenvalue
        self.n = modes.n
        self.oscillatory = modes.oscillatory
        self.pairs = tuple(modes.pairs)
        self.kinks = list(modes.kinks)
        self.kmax = modes.kmax
        self.length = modes.length
        # along x or y the scalar shapes of psi are the modes' own, exactly (a product with 1)
        self._principal = bool(np.count_nonzero(self.unit) == 1 and np.abs(self.unit).max() == 1.0)
        self._last = None  # (psi, phi) of the last vector_shape, psi read-only

    def vector_shape(self, z):
        phi = self.modes.shape(z)
        psi = self.unit[None, :, None] * phi[:, None, :]
        if self._principal:
            psi.flags.writeable = False
            self._last = (psi, phi)
        return psi

    def _scalar(self, psi):
        last = getattr(self, "_last", None)  # (a subclass may build its shapes otherwise)
        if last is not None and last[0] is psi:  # this frame's own shapes, unchanged (read-only)
            return last[1]
        return np.einsum("zak,a->zk", psi, self.unit)

    def gram(self, w, psi):
        phi = self._scalar(psi)
        if self.pairs:
            return self.modes.gram_matrix(w, phi)
        return np.diag(self.modes.modal_constant(w @ (phi * phi)))

    def state_matrix(self):
        return self.modes.state_matrix() if self.pairs else np.diag(self.eigenvalue)

    @property
    def planes(self) -> np.ndarray:
        return np.full(self.n.size, "x" if abs(self.unit[0]) > abs(self.unit[1]) else "y")


class VectorFrame:
    """A modal set whose shapes may move in both planes (:class:`gallopkit.cable.devicemodes.DeviceModes`)."""

    def __init__(self, modes):
        self.modes = modes
        self.method = modes.method
        self.eigenvalue = modes.eigenvalue
        self.oscillatory = modes.oscillatory
        self.pairs = ()
        self.kinks = list(modes.kinks)
        self.kmax = modes.kmax
        self.length = modes.length
        z, w = modes.quadrature()
        psi = modes.vector_shape(z)
        e = np.einsum("z,zak->ak", w, np.abs(psi) ** 2)
        self.participation = e / e.sum(axis=0, keepdims=True)  # (2, k)
        planes = np.where(self.participation[0] > self.participation[1], "x", "y")
        # structural index: frequency rank among the oscillatory modes of each dominant plane
        n = np.zeros(self.eigenvalue.size, int)
        for p in ("x", "y"):
            idx = np.flatnonzero((planes == p) & self.oscillatory)
            idx = idx[np.argsort(self.eigenvalue[idx].imag, kind="stable")]
            n[idx] = np.arange(1, idx.size + 1)
        self.n = n
        self._planes = planes
        fr = modes.problem.frame
        if fr.shape[0] == 1:
            self.unit = fr[0]

    def vector_shape(self, z):
        return self.modes.vector_shape(z)

    def gram(self, w, psi):
        return np.diag(np.diag(self.modes.gram_matrix(w, psi)))

    def state_matrix(self):
        return np.diag(self.eigenvalue)

    @property
    def planes(self) -> np.ndarray:
        return self._planes


@dataclass
class ModalBasis:
    """The retained modal coordinates of a galloping case (module docstring).

    Attributes
    ----------
    blocks : list of (frame, mask, conjugate)
        The frames, the modes each contributes and whether as conjugates.
    complete : bool
        Every coordinate of exact frames is kept (case ``full`` with exact modes): the
        galloping system may take the derivative form (docs/theory.md, truncation of the
        modal velocity).
    pair : int ndarray, optional
        The label by which case 2.ii pairs an x and a y mode when it neglects modal
        coupling; default the structural index n.
    pairing : str
        'index' (by n, the paper's) or 'shape' (FE modes, :func:`gallopkit.structure.bases.pair_by_shape`).
    g : complex ndarray or None
        The modal constants (diagonal of G) on the quadrature of a galloping system: set on
        the system's own copy of the basis by :func:`gallopkit.galloping.system.assemble`,
        None on a basis as built (the basis given to ``assemble`` is not written to).
    """

    blocks: list
    complete: bool = False
    pair: np.ndarray | None = None
    pairing: str = "index"
    plane: np.ndarray = field(init=False)
    n: np.ndarray = field(init=False)
    conjugate: np.ndarray = field(init=False)
    eigenvalue: np.ndarray = field(init=False)
    slices: list = field(init=False)
    g: np.ndarray | None = field(init=False, default=None)
    _last: tuple | None = field(init=False, default=None, repr=False)  # (key, (psi, M)) of evaluate

    def __post_init__(self):
        plane, n, conj, lam, sl = [], [], [], [], []
        start = 0
        for f, mask, c in self.blocks:
            k = int(np.count_nonzero(mask))
            plane.append(f.planes[mask])
            n.append(f.n[mask])
            conj += [c] * k
            lam.append(np.conj(f.eigenvalue[mask]) if c else f.eigenvalue[mask])
            sl.append(slice(start, start + k))
            start += k
        self.plane = np.concatenate(plane) if plane else np.array([], str)
        self.n = np.concatenate(n) if n else np.array([], int)
        self.conjugate = np.array(conj, bool)
        self.eigenvalue = np.concatenate(lam) if lam else np.array([], complex)
        self.slices = sl
        if self.pair is None:  # x and y modes of one structural index pair (the paper's case 2.ii)
            self.pair = self.n

    @property
    def size(self) -> int:
        return int(self.n.size)

    @property
    def frames(self) -> list:
        return list({id(f): f for f, _, _ in self.blocks}.values())

    @property
    def kinks(self) -> list:
        return sorted({k for f in self.frames for k in f.kinks})

    @property
    def kmax(self) -> float:
        return max(f.kmax for f in self.frames)

    @property
    def methods(self) -> set:
        return {f.method for f in self.frames}

    @property
    def has_pairs(self) -> bool:
        return any(f.pairs for f in self.frames)

    def quadrature(self, extra_breaks=()):
        """Nodes z [m] and weights [m] for products of these shapes, split at every kink."""
        own = [f for f in self.frames if _on_mesh(f)]
        if own:  # FE shapes: their elements' Gauss points (one mesh for every frame of a basis)
            return own[0].element_quadrature(extra_breaks)
        L = self.frames[0].length
        zeta, w = quadrature([*self.kinks, *extra_breaks], self.kmax)
        return zeta * L, w * L

    def shapes(self, z) -> np.ndarray:
        """Retained shapes at z [m], shape (nz, 2, size); conjugate columns conjugated."""
        return self.evaluate(z)[0]

    def evaluate(self, z, w=None):
        r"""Retained shapes at z [m], shape (nz, 2, size), and with quadrature weights `w`
        [m] the Gram matrix of Eq. (D5) of the retained coordinates: block diagonal over the
        blocks (frames are bi-orthogonal to each other and to their conjugates). Each frame's
        shapes are evaluated once, and a basis evaluated again on the same points (the same
        structure under another wind direction) returns the same arrays, read-only."""
        z = np.atleast_1d(np.asarray(z, float))
        key = (z.tobytes(), None if w is None else np.asarray(w, float).tobytes())
        if self._last is not None and self._last[0] == key:
            return self._last[1]
        psi = np.empty((z.size, 2, self.size), complex)
        M = None if w is None else np.zeros((self.size, self.size), complex)
        own, grams = {}, {}
        for (f, mask, c), sl in zip(self.blocks, self.slices):
            if id(f) not in own:
                own[id(f)] = f.vector_shape(z)
                if w is not None:
                    grams[id(f)] = f.gram(w, own[id(f)])
            every = bool(mask.all())
            v = own[id(f)] if every else own[id(f)][:, :, mask]
            psi[:, :, sl] = np.conj(v) if c else v
            if w is not None:
                Mb = grams[id(f)] if every else grams[id(f)][np.ix_(mask, mask)]
                M[sl, sl] = np.conj(Mb) if c else Mb
        for a in (psi, M):
            if a is not None:
                a.flags.writeable = False
        self._last = (key, (psi, M))
        return psi, M

    def state(self) -> np.ndarray | None:
        """The modal state matrix J (diag(eigenvalue) but for pair blocks), or None if diagonal."""
        if not self.has_pairs:
            return None
        J = np.diag(self.eigenvalue).astype(complex)
        for (f, mask, c), sl in zip(self.blocks, self.slices):
            Jb = f.state_matrix()[np.ix_(mask, mask)]
            J[sl, sl] = np.conj(Jb) if c else Jb
        return J
