"""Independent references for the modal engine, sharing no code with gallopkit.modes.

- `polynomial_roots`: for a rational damper position a = p/q the frequency equation is a
  polynomial of degree q in z = exp(2 i theta / q) (E1 = z^p, E2 = z^(q-p), E = z^q), so
  every root follows from numpy.roots and the period q*pi in Re(theta).
- `count_roots`: the argument principle on a rectangle of the theta plane.
- `string_eigenvalues`: a discretised string (linear elements, the average of consistent
  and lumped mass, which is fourth-order accurate in frequency) with the dashpot on the
  node at the damper, solved densely.
"""
import numpy as np
import scipy.linalg


def F(theta, a, eta):
    e1 = np.exp(2j * a * theta)
    e2 = np.exp(2j * (1 - a) * theta)
    return 2 * (1 - e1 * e2) - eta * (1 - e1) * (1 - e2)


def polynomial_roots(p, q, eta, n):
    """The first n oscillatory roots theta (Re > 0), frequency order, for a = p/q."""
    c = np.zeros(q + 1, complex)
    c[0] += 2 - eta
    c[p] += eta
    c[q - p] += eta
    c[q] += -2 - eta
    z = np.roots(c[::-1])
    th = (q / 2) * np.angle(z) - 1j * (q / 2) * np.log(np.abs(z))
    th = np.where(th.real < -1e-9, th + q * np.pi, th)
    out, k = [], 0
    while len(out) < 2 * n + q:
        for t in th + k * q * np.pi:
            if abs(t) < 1e-6 or (abs(t.real) < 1e-6 and t.imag > 0):
                continue  # the trivial root and the non-oscillatory one
            out.append(t)
        k += 1
    out = np.array(out)
    out = out[np.lexsort((out.imag, np.round(out.real / np.pi, 10)))]
    return out[:n]


def count_roots(a, eta, x0, x1, y1, y0=-0.05, per_unit=400):
    """Number of zeros of F inside x0 < Re theta < x1, y0 < Im theta < y1."""
    def edge(p, q):
        n = max(64, int(abs(q - p) * per_unit))
        return p + (q - p) * np.linspace(0, 1, n, endpoint=False)

    corners = [complex(x0, y0), complex(x1, y0), complex(x1, y1), complex(x0, y1)]
    pts = np.concatenate([edge(corners[i], corners[(i + 1) % 4]) for i in range(4)] + [[corners[0]]])
    ph = np.unwrap(np.angle(F(pts, a, eta)))
    return int(round((ph[-1] - ph[0]) / (2 * np.pi)))


def string_eigenvalues(L, T, m, a, c, n_elements):
    """Eigenvalues [1/s] of the discretised string with a dashpot c at z = a L."""
    n1 = max(4, int(round(n_elements * a)))
    n2 = max(4, n_elements - n1)
    z = np.concatenate([np.linspace(0, a * L, n1 + 1), np.linspace(a * L, L, n2 + 1)[1:]])
    h = np.diff(z)
    n = z.size
    K = np.zeros((n, n))
    M = np.zeros((n, n))
    for e, he in enumerate(h):
        i = [e, e + 1]
        K[np.ix_(i, i)] += T / he * np.array([[1, -1], [-1, 1]])
        mc = m * he / 6 * np.array([[2, 1], [1, 2]])
        ml = m * he / 2 * np.eye(2)
        M[np.ix_(i, i)] += 0.5 * (mc + ml)
    C = np.zeros((n, n))
    C[n1, n1] = c
    free = np.arange(1, n - 1)
    K, M, C = (X[np.ix_(free, free)] for X in (K, M, C))
    k = free.size
    A = np.block([[np.zeros((k, k)), np.eye(k)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    return scipy.linalg.eigvals(A)
