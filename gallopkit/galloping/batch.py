r"""The onset search of many systems in lock step (docs/theory.md, the onset search, (H1)-(H6)).

The search of one point (:func:`gallopkit.galloping.critical.critical_steps`: the march, the
Hopf Newton, the buffer modes) is a generator that makes every decision itself and hands out
its linear algebra as requests:

- ``("eig", system, U)``, answered with ``(lam, V)``, the eigenpairs of S(U) (in the real
  form (H6) where the coordinates are closed under conjugation);
- ``("solve", K, rhs)``, a bordered Newton step (H2), answered with the step or None (K
  singular): K real of size 2n + 2 (H2), or complex of size n + 1 with two right-hand-side
  columns in the real coordinates (H6c).

:func:`run_steps` drives any number of them: each round it gathers the pending request of
every live search, solves the eigenproblems of equal size and kind as one stacked
``np.linalg.eig`` and the bordered systems as one stacked ``np.linalg.solve``, and sends each
search its answer. A stacked LAPACK call solves each matrix as a call on it alone would, so a
point's answer does not depend on the batch it is in: the pointwise API
(:func:`~gallopkit.galloping.critical.critical_wind_speed`) is this batch of one point.
:func:`gallopkit.galloping.critical.critical_wind_speeds` is the batch entry.
"""
from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from gallopkit._memo import recall

__all__ = ["run_steps", "real_form", "eig_of"]

#: A stack holds at most this many matrices (bounded memory for a large batch).
STACK = 256
#: (H6): S is taken as closed under conjugation when P S P and conj(S) agree to this
#: fraction of max |S| (both are built from the same numbers; rounding only).
CONJUGATE_RTOL = 1e-13
#: Use the real form (H6) where it applies (False: always the complex assembly and solve, the reference).
REAL_FORM = True
_UNSET = object()


def real_form(system):
    r"""The unitary pairing transform T of docs/theory.md (H6) of `system`, or None where it does not apply.

    It applies where the coordinates are closed under conjugation (case ``full``: each
    mode's conjugate is a coordinate, a real mode is its own) and the matrices respect it:
    with P the permutation that swaps each coordinate with its conjugate,
    :math:`P\Lambda P = \bar\Lambda` and :math:`P X P = \bar X` for A, B and J. Then
    :math:`T^H S(U) T` is real for every U. Computed once a system (kept on it)."""
    R = _real(system)
    return None if R is None else R.T


class RealForm:
    r"""The real form (H6) of one system, built once: T, and the real
    :math:`J_r = T^H J T`, :math:`A_r = T^H A T`, :math:`B_r = T^H B T` (None where the
    system has no such matrix), so that :math:`S_r(U) = (I + U B_r)^{-1}(J_r + U A_r)`
    (docs/theory.md (H6a)) is one real solve and no complex product."""

    __slots__ = ("T", "J", "A", "B")

    def __init__(self, T, J, A=None, B=None):
        self.T, self.J, self.A, self.B = T, J, A, B

    @classmethod
    def of(cls, T, system) -> "RealForm":
        """The real form of `system`'s complex matrices under T (their pairing checked)."""
        Th = T.conj().T
        J0 = system.J if system.J is not None else np.diag(system.Lambda)

        def real(X):
            return None if X is None or not np.abs(X).max() > 0.0 else np.ascontiguousarray((Th @ X @ T).real)

        return cls(T, (Th @ J0 @ T).real, real(system.A), real(system.B))


def _derivative_solve(items):
    """(S_r, X) of each (RealForm, U, J_r + U A_r) of one size: one stacked real solve of
    :math:`(I + U B_r) [S_r, X] = [J_r + U A_r, B_r]` (docs/theory.md (H6a))."""
    n = items[0][2].shape[0]
    M = np.stack([U * R.B for R, U, _ in items])
    M[:, np.arange(n), np.arange(n)] += 1.0
    Y = np.linalg.solve(M, np.stack([np.hstack([S, R.B]) for R, _, S in items]))
    return [(Y[k, :, :n], Y[k, :, n:]) for k in range(len(items))]


def _real(system):
    cached = getattr(system, "_real_form", _UNSET)
    if cached is not _UNSET:
        return cached
    T = _pairing(system)
    system._real_form = R = None if T is None else RealForm.of(T, system)
    return R


#: The pairing of each basis seen lately (its eigenvalues, planes and mode numbers -> p, or
#: None where they are not closed under conjugation): the same for every system of a basis.
_PAIRS: dict = {}
_PAIRS_KEPT = 64


def conjugate_permutation(co, lam):
    """The permutation p that swaps each coordinate with its conjugate (same plane and mode
    number, eigenvalue conjugate to 1e-12 of the largest), or None; basis-only, kept."""
    key = (lam.tobytes(), np.asarray(co.plane).tobytes(), np.asarray(co.n).tobytes())
    return recall(_PAIRS, key, lambda: _permutation(co, lam), _PAIRS_KEPT)


def _permutation(co, lam):
    scale = float(np.abs(lam).max()) or 1.0
    d = np.abs(lam[:, None] - np.conj(lam)[None, :]) / scale
    d[(co.plane[:, None] != co.plane[None, :]) | (co.n[:, None] != co.n[None, :])] = np.inf
    p = np.argmin(d, axis=1)
    n = lam.size
    if not (d[np.arange(n), p] <= 1e-12).all() or not np.array_equal(p[p], np.arange(n)):
        return None
    return p


def _pairing(system):
    if not system.linear or system.size == 0:
        return None
    p = conjugate_permutation(system.coords, system.Lambda)
    if p is None:
        return None
    mats = [X for X in (system.A, system.B, system.J) if X is not None and np.abs(X).max() > 0.0]
    phase = _phases(mats, p)
    for X in mats:
        Xp = phase[:, None] * X * np.conj(phase)[None, :]
        if np.abs(Xp[np.ix_(p, p)] - np.conj(Xp)).max() > CONJUGATE_RTOL * float(np.abs(X).max()):
            return None
    return pairing_transform(p, phase)


def pairing_columns(p: np.ndarray) -> tuple:
    """T's columns by kind: the pairs k < j = p(k) with their first column c (the second is
    c + 1), and the coordinates that are their own conjugates with their column."""
    k = np.arange(p.size)
    own, first = p == k, k < p
    width = np.where(own, 1, np.where(first, 2, 0))
    col = np.cumsum(width) - width
    return k[first], p[first], col[first], k[own], col[own]


def pairing_transform(p: np.ndarray, phase: np.ndarray) -> np.ndarray:
    """T of (H6) from the pairing permutation `p` and the unit factors `phase` of the coordinates
    that are their own conjugates (1 elsewhere): columns in coordinate order, e_k conj(d_k)
    for such a coordinate, (e_k + e_j)/sqrt2 and i(e_k - e_j)/sqrt2 for a pair k < j = p(k)."""
    n = p.size
    ks, js, cs, ko, co = pairing_columns(p)
    T = np.zeros((n, n), complex)
    r = np.sqrt(0.5)
    T[ko, co] = np.conj(phase[ko])
    T[ks, cs], T[js, cs] = r, r
    T[ks, cs + 1], T[js, cs + 1] = 1j * r, -1j * r
    return T


def _transform(system):
    return _real(system) if REAL_FORM else None


def _phases(mats, p) -> np.ndarray:
    """Unit factors d: a coordinate that is its own conjugate (a real eigenvalue) may carry its
    real shape times a phase; d undoes it (D X D^H respects the pairing), from the entry of
    largest magnitude that couples it to a conjugate pair (1 where none does)."""
    n = p.size
    d = np.ones(n, complex)
    paired = np.flatnonzero(p != np.arange(n))
    if paired.size == 0:
        return d
    for k in np.flatnonzero(p == np.arange(n)):
        best, val = 0.0, 1.0
        for X in mats:
            # row: conj(d_k X_kl) = d_k X_k,p(l);  column: conj(X_lk) d_k = X_p(l),k conj(d_k)
            for a, b in ((np.conj(X[k, paired]), X[k, p[paired]]), (X[p[paired], k], np.conj(X[paired, k]))):
                i = int(np.argmax(np.abs(b)))
                if abs(b[i]) > best:
                    best, val = abs(b[i]), a[i] / b[i]
        d[k] = np.sqrt(val / abs(val)) if best > 0.0 and val != 0 else 1.0
    return d


def eig_of(system, U: float):
    """(lam, V) of S(U): the eigenvalue solve the searches make, in the real form (H6) where it
    applies (V then read-only: the slopes at U are kept with it)."""
    return _eigs([(system, U)])[0]


def _eigs(items):
    """Eigenpairs of S(U) for each (system, U), stacked by size and kind (real form or complex).

    In the real form, S_r(U) is built by one stacked real solve of the group and the
    diagonals of the slopes (H6a) by one more; they are kept on the system with the
    eigenvectors, for :meth:`~gallopkit.galloping.system.GallopingSystem.slopes` at the same speed."""
    out = [None] * len(items)
    groups: dict = {}
    for i, (system, U) in enumerate(items):
        R = _transform(system)
        groups.setdefault((system.size, R is not None), []).append((i, system, float(U), R))
    for (_, real), members in groups.items():
        for s in range(0, len(members), STACK):
            part = members[s:s + STACK]
            if not real:
                lam, W = np.linalg.eig(np.stack([system.matrix(U) for _, system, U, _ in part]))
                for k, (i, *_) in enumerate(part):
                    out[i] = (lam[k], W[k])
                continue
            mats = _real_matrices([(R, U) for _, _, U, R in part])
            lam, W = np.linalg.eig(np.stack([S for S, _ in mats]))
            diag = _slope_diagonals(lam, W, [X for _, X in mats])
            for k, (i, system, U, R) in enumerate(part):
                V = R.T @ W[k]
                V.flags.writeable = False  # the slopes kept with it are of these vectors
                system._real_at = (U, V, diag[k])
                out[i] = (lam[k], V)
    return out


def _slope_diagonals(lam, W, Xs) -> list:
    r"""The diagonals of :math:`W^{-1} X W` of each eigenvector matrix W of a real S_r and its
    slope matrix X (docs/theory.md (H6a)), by one stacked REAL solve; None where X is None or
    a W is singular (:meth:`~gallopkit.galloping.system.GallopingSystem.slopes` then solves it alone).

    The eigenvectors of a real matrix come as real ones and conjugate pairs (w, w̄), adjacent,
    the one of positive frequency first: W = W_r K with W_r's columns Re w, Im w (or the real
    vector) and K block-diagonal, [[1, 1], [i, -i]] a pair. So
    :math:`W^{-1} X W = K^{-1} (W_r^{-1} X W_r) K`, whose diagonal needs only the 2x2 diagonal
    blocks m of the real :math:`W_r^{-1} X W_r`: (m11 + m22)/2 + i (m12 - m21)/2 and its conjugate."""
    out = [None] * len(Xs)
    idx = [k for k, X in enumerate(Xs) if X is not None]
    if not idx:
        return out
    Ws, mu = W[idx], lam[idx]
    pos = mu.imag > 0.0
    first = pos[:, :-1]  # a pair starts here: the next eigenvalue is its conjugate
    if pos[:, -1].any() or not np.array_equal(mu[:, 1:][first], np.conj(mu[:, :-1][first])):
        return out  # (not LAPACK's order: the complex solve, alone)
    second = np.zeros_like(pos)
    second[:, 1:] = first
    Wr = Ws.real.copy()
    Wr[:, :, 1:] = np.where(second[:, None, 1:], Ws.imag[:, :, :-1], Wr[:, :, 1:])
    try:
        M = np.linalg.solve(Wr, np.stack([Xs[k] for k in idx]) @ Wr)
    except np.linalg.LinAlgError:
        return out
    d = np.diagonal(M, axis1=1, axis2=2).astype(complex)
    i, j = np.nonzero(pos)
    half = 0.5 * (M[i, j, j] + M[i, j + 1, j + 1]) + 0.5j * (M[i, j, j + 1] - M[i, j + 1, j])
    d[i, j], d[i, j + 1] = half, np.conj(half)
    for q, k in enumerate(idx):
        out[k] = d[q]
    return out


def _real_matrices(items):
    """S_r(U) and the slope's matrix X of each (RealForm, U): X is :math:`(I + U B_r)^{-1} B_r`
    in the derivative form, :math:`A_r` in the velocity form; the derivative forms' in one stacked solve."""
    out = [None] * len(items)
    solve = []
    for i, (R, U) in enumerate(items):
        S = R.J if R.A is None else R.J + U * R.A
        if R.B is None or U == 0.0:
            out[i] = (S, R.A if R.B is None else R.B)
        else:
            solve.append((i, (R, U, S)))
    for s in range(0, len(solve), STACK):
        part = solve[s:s + STACK]
        for (i, _), res in zip(part, _derivative_solve([q for _, q in part])):
            out[i] = res
    return out


def _solves(items):
    """The bordered Newton steps of each (K, rhs), stacked by size, kind (real or complex) and
    right-hand side (a vector, or columns); None where K is singular."""
    out = [None] * len(items)
    groups: dict = {}
    for i, (K, rhs) in enumerate(items):
        groups.setdefault((K.shape[0], K.dtype.kind, rhs.shape[1:]), []).append(i)
    for (_, _, cols), members in groups.items():
        for s in range(0, len(members), STACK):
            part = members[s:s + STACK]
            Ks = np.stack([items[i][0] for i in part])
            bs = np.stack([items[i][1] for i in part])
            if not cols:
                bs = bs[..., None]
            try:
                d = np.linalg.solve(Ks, bs)
                d = d if cols else d[..., 0]
            except np.linalg.LinAlgError:  # one of them is singular: each alone
                d = []
                for k in range(len(part)):
                    try:
                        x = np.linalg.solve(Ks[k:k + 1], bs[k:k + 1])[0]
                        d.append(x if cols else x[:, 0])
                    except np.linalg.LinAlgError:
                        d.append(None)
            for k, i in enumerate(part):
                out[i] = d[k]
    return out


def run_steps(steps: Iterable, errors: bool = False) -> list:
    """Drive the searches `steps` (generators, module docstring) in lock step; their return
    values in order. An exception raised by one is raised (`errors` False) or returned in
    its place (`errors` True), the others going on."""
    steps = list(steps)
    out: list = [None] * len(steps)
    answer: list = [None] * len(steps)
    live = list(range(len(steps)))
    while live:
        asks = []
        for i in live:
            try:
                asks.append((i, steps[i].send(answer[i])))
            except StopIteration as done:
                out[i] = done.value
            except Exception as exc:  # noqa: BLE001 - handed back or raised, as asked
                if not errors:
                    raise
                out[i] = exc
        live = [i for i, _ in asks]
        eig = [(i, q) for i, q in asks if q[0] == "eig"]
        solve = [(i, q) for i, q in asks if q[0] == "solve"]
        if len(eig) + len(solve) != len(asks):
            raise ValueError(f"a search asked for {[q[0] for _, q in asks]!r}: allowed are 'eig' and 'solve'")
        for (i, _), a in zip(eig, _eigs([(q[1], q[2]) for _, q in eig])):
            answer[i] = a
        for (i, _), a in zip(solve, _solves([(q[1], q[2]) for _, q in solve])):
            answer[i] = a
    return out
