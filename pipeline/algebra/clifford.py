"""Clifford (geometric) algebras Cl(p, q, r) for small signatures, numpy only.

Conventions (Part IV of the tutorial; pinned here once)
------------------------------------------------------
* Basis vectors ``e1 .. eN``, ``N = p + q + r`` (1-based names), with

      e_i e_j + e_j e_i = 2 η_ij,     η = diag(+1 × p, −1 × q, 0 × r),

  so ``e1..ep`` square to +1, the next ``q`` to −1 and the last ``r`` to 0
  (PGA is ``Algebra(3, 0, 1)``: ``e4² = 0``).
* A basis blade ``e_A = e_a1 e_a2 … e_ak`` (a1 < … < ak) is the bitmask ``A`` (bit ``i−1`` ↔ ``e_i``).
  Blades are ordered by grade, then lexicographically by index tuple:
  ``1, e1, …, eN, e12, e13, …, e1N, e23, …, e12…N`` (the order of the ``clifford`` package's
  ``bladeTupList``). Coefficient arrays have this order on their last axis (length ``2**N``).
* Blade product: ``e_A e_B = (−1)^s · Π_{i ∈ A∩B} η_i · e_{A △ B}``, ``s`` = number of transpositions
  needed to sort the concatenated index list of A then B.
* Operators on :class:`Multivector`: ``*`` geometric product, ``^`` outer product, ``|`` *left
  contraction* ``x ⌋ y`` (``<x_r y_s>_{s−r}`` if ``s ≥ r`` else 0, the ``clifford`` package's ``<<``
  and ``kingdon``'s ``lc``), ``~x`` reversion, ``+ - /`` and multiplication by scalars (Python numbers
  or numpy arrays broadcast against the multivector's batch shape). ``x / y`` is ``x * y.inverse()``.
  ``@`` is not defined. :meth:`Multivector.scalar_product` gives ``<x y>_0``.
* Multivectors may be stacked: coefficients of shape ``(..., 2**N)``; every operation broadcasts over
  the leading axes like numpy.
* Versor action: :func:`sandwich` is ``x ↦ V x V⁻¹``; :func:`versor_to_matrix` uses the *twisted adjoint*
  ``ρ(V) x = α(V) x V⁻¹`` (α = grade involution), so a unit vector ``n`` gives the reflection in the
  hyperplane ⟂ n, ``x ↦ −n x n⁻¹`` (det −1), and an even versor (rotor) gives ``x ↦ R x R⁻¹`` (det +1).
  ``ρ(V) = ρ(−V)``: Pin(N) → O(N) and Spin(N) → SO(N) are 2:1 with kernel ±1.
* Complex numbers map to the even subalgebra of Cl(2,0) by ``i = e2 e1 = −e12``
  (:func:`complex_to_even_cl2`), so the rotor of +θ, ``exp(−e12 θ/2)``, is ``e^{iθ/2}`` (Part I's half-angle
  pair) and ``i`` is the ``k`` of Cl(3) below.
* Quaternions (scalar first, shape ``(..., 4)``, product ``q*p = (q0 p0 − q·p, q0 p + p0 q + q × p)``) map
  to the even subalgebra of Cl(3,0) by ``i = e3 e2 = −e23, j = e1 e3 = e13, k = e2 e1 = −e12``; with this
  map ``ψ(q) ψ(p) = ψ(q p)`` and ``ψ(q) v ψ(q)~ = q v q̄`` for vectors ``v = v1 e1 + v2 e2 + v3 e3``.
  (The look-alike ``i = e23, j = e13, k = e12`` is also a homomorphism, but rotates the wrong way about
  x and z; see the tests.)

Errors are ``ValueError`` with a message naming the problem: products of multivectors from different
algebras, vectors of the wrong length, unknown blade names, inverses of non-invertible elements.
"""

from __future__ import annotations

import itertools
import numbers
from collections.abc import Iterable, Mapping

import numpy as np

__all__ = [
    "Algebra",
    "Multivector",
    "scalar_product",
    "reflect",
    "rotor_from_reflections",
    "rotor",
    "sandwich",
    "twisted_adjoint",
    "versor_to_matrix",
    "versor_from_matrix",
    "is_versor",
    "unit_vector",
    "pin_element",
    "random_pin",
    "random_spin",
    "complex_to_even_cl2",
    "even_cl2_to_complex",
    "quaternion_to_even_cl3",
    "even_cl3_to_quaternion",
    "QUATERNION_UNITS_IN_CL3",
]

MAX_DIMENSION = 9  # blade names use one digit per index
_TINY = 1e-300


def _popcount(x: int) -> int:
    return bin(x).count("1")


def _reorder_sign(a: int, b: int) -> int:
    """(−1)^(transpositions to sort the index list of blade a followed by blade b)."""
    a >>= 1
    swaps = 0
    while a:
        swaps += _popcount(a & b)
        a >>= 1
    return -1 if swaps & 1 else 1


class Algebra:
    """The Clifford algebra Cl(p, q, r); see the module docstring for the conventions.

    Attributes: ``p, q, r``; ``n`` (= N, number of basis vectors); ``dim`` (= 2**N); ``metric`` (η as an
    array of length N); ``blade_masks`` (bitmask of each basis blade, in storage order); ``grades`` (grade
    of each blade); ``blade_names`` (``"1"``, ``"e1"``, ``"e12"``, ...); ``product_index`` and
    ``product_sign`` ((dim, dim) tables: ``e_A e_B = product_sign[A, B] · e_{product_index[A, B]}``,
    indices being storage positions; the sign already contains the metric factors and is 0 when a null
    vector is repeated).

    Two ``Algebra`` objects with the same signature compare equal and their multivectors mix freely.
    """

    def __init__(self, p: int, q: int = 0, r: int = 0):
        for name, val in (("p", p), ("q", q), ("r", r)):
            if isinstance(val, bool) or not isinstance(val, numbers.Integral) or val < 0:
                raise ValueError(f"Algebra: {name} must be a non-negative integer, got {val!r}")
        p, q, r = int(p), int(q), int(r)
        n = p + q + r
        if not 1 <= n <= MAX_DIMENSION:
            raise ValueError(f"Algebra: need 1 <= p+q+r <= {MAX_DIMENSION}, got Cl({p},{q},{r}) with N={n}")
        self.p, self.q, self.r, self.n = p, q, r, n
        self.dim = dim = 1 << n
        self.metric = np.array([1.0] * p + [-1.0] * q + [0.0] * r)
        self.metric.setflags(write=False)

        tuples = [c for k in range(n + 1) for c in itertools.combinations(range(1, n + 1), k)]
        masks = np.array([sum(1 << (i - 1) for i in t) for t in tuples], dtype=np.int64)
        self.blade_tuples = tuple(tuples)
        self.blade_masks = masks
        self.grades = np.array([len(t) for t in tuples])
        self.blade_names = tuple("e" + "".join(map(str, t)) if t else "1" for t in tuples)
        self._position = np.empty(dim, dtype=np.int64)  # mask -> storage position
        self._position[masks] = np.arange(dim)
        self._name_to_position = {name: i for i, name in enumerate(self.blade_names)}
        for arr in (self.blade_masks, self.grades, self._position):
            arr.setflags(write=False)

        # sign[a, b] for bitmasks a, b: reordering sign times metric factors
        A = np.arange(dim)[:, None]
        B = np.arange(dim)[None, :]
        swaps = np.zeros((dim, dim), dtype=np.int64)
        popc = np.array([_popcount(m) for m in range(dim)])
        for j in range(n):
            swaps += ((B >> j) & 1) * popc[A >> (j + 1)]
        sign = np.where(swaps & 1, -1.0, 1.0)
        common = A & B
        for j in range(n):
            sign = sign * np.where((common >> j) & 1, self.metric[j], 1.0)
        mi = masks[:, None]
        mj = masks[None, :]
        self.product_index = self._position[mi ^ mj]
        self.product_sign = sign[mi, mj]
        for arr in (self.product_index, self.product_sign):
            arr.setflags(write=False)

        # Gather form used by the products: (x y)_k = Σ_i x_i S[i, k] y_{J[i, k]}, J[i, k] = pos(m_i ^ m_k).
        mk = masks[None, :]
        self._J = self._position[mi ^ mk]
        mjj = masks[self._J]
        s_gp = sign[mi, mjj]
        self._S = {
            "gp": s_gp,
            "op": np.where((mi & mjj) == 0, s_gp, 0.0),
            "lc": np.where((mi & mjj) == mi, s_gp, 0.0),
            "rc": np.where((mi & mjj) == mjj, s_gp, 0.0),
        }
        g = self.grades
        self._rev = np.where((g * (g - 1) // 2) % 2, -1.0, 1.0)
        self._inv = np.where(g % 2, -1.0, 1.0)
        self._conj = self._rev * self._inv
        self._pair_k = np.broadcast_to(np.arange(dim)[None, :], (dim, dim))

    # ----------------------------------------------------------------- identity
    @property
    def signature(self) -> tuple[int, int, int]:
        return (self.p, self.q, self.r)

    def __eq__(self, other):
        return isinstance(other, Algebra) and self.signature == other.signature

    def __hash__(self):
        return hash(("Algebra", self.signature))

    def __repr__(self):
        return f"Cl({self.p},{self.q})" if self.r == 0 else f"Cl({self.p},{self.q},{self.r})"

    # ---------------------------------------------------------- raw products
    def _product(self, a: np.ndarray, b: np.ndarray, kind: str) -> np.ndarray:
        return np.einsum("...i,ik,...ik->...k", a, self._S[kind], b[..., self._J])

    def _left_matrix(self, a: np.ndarray) -> np.ndarray:
        """L with (a*b) = L @ b, shape (..., dim, dim)."""
        out = np.zeros(a.shape[:-1] + (self.dim, self.dim))
        out[..., self._pair_k, self._J] = a[..., :, None] * self._S["gp"]
        return out

    def _right_matrix(self, b: np.ndarray) -> np.ndarray:
        """R with (a*b) = R @ a, shape (..., dim, dim)."""
        return np.swapaxes(self._S["gp"] * b[..., self._J], -1, -2)

    # ---------------------------------------------------------- constructors
    def multivector(self, coeffs) -> Multivector:
        """Multivector from coefficients in storage order, shape (..., dim)."""
        return Multivector(self, coeffs)

    def zero(self, shape: tuple[int, ...] = ()) -> Multivector:
        return Multivector(self, np.zeros(tuple(shape) + (self.dim,)))

    def scalar(self, s) -> Multivector:
        """The scalar s (a number or an array of numbers, which gives a stack)."""
        s = np.asarray(s, dtype=float)
        c = np.zeros(s.shape + (self.dim,))
        c[..., 0] = s
        return Multivector(self, c)

    def vector(self, coords) -> Multivector:
        """Σ coords[i] e_{i+1}; coords has shape (..., N)."""
        v = np.asarray(coords, dtype=float)
        if v.ndim == 0 or v.shape[-1] != self.n:
            raise ValueError(f"{self}.vector: expected {self.n} coordinates on the last axis, got shape {v.shape}")
        c = np.zeros(v.shape[:-1] + (self.dim,))
        c[..., 1 : self.n + 1] = v
        return Multivector(self, c)

    def basis_vectors(self) -> tuple[Multivector, ...]:
        return tuple(self.e(i) for i in range(1, self.n + 1))

    def pseudoscalar(self) -> Multivector:
        return self.e(*range(1, self.n + 1))

    def e(self, *indices: int) -> Multivector:
        """Geometric product e_{i1} e_{i2} … of basis vectors (1-based); e() is the scalar 1.

        ``alg.e(1, 2)`` is the blade e12, ``alg.e(2, 1)`` is −e12, ``alg.e(1, 1)`` is η_1.
        """
        mask, sign = 0, 1.0
        for i in indices:
            if isinstance(i, bool) or not isinstance(i, numbers.Integral) or not 1 <= i <= self.n:
                raise ValueError(f"{self}: unknown basis vector index {i!r} (valid: 1..{self.n})")
            bit = 1 << (int(i) - 1)
            sign *= _reorder_sign(mask, bit)
            if mask & bit:
                sign *= self.metric[int(i) - 1]
            mask ^= bit
        c = np.zeros(self.dim)
        c[self._position[mask]] = sign
        return Multivector(self, c)

    def _parse_blade(self, name: str) -> tuple[int, float]:
        """Storage position and sign of a blade name such as 'e12', 'e21' (= −e12), '1' or 'e' (scalar)."""
        if not isinstance(name, str):
            raise ValueError(f"{self}: blade name must be a string, got {name!r}")
        if name in ("1", "e", ""):
            return 0, 1.0
        digits = name[1:] if name.startswith("e") else None
        if not digits or not digits.isdigit() or not all(1 <= int(d) <= self.n for d in digits):
            raise ValueError(
                f"{self}: unknown blade name {name!r} (expected 'e' followed by distinct digits 1..{self.n}, "
                f"e.g. {self.blade_names[-1]!r}, or '1' for the scalar)"
            )
        idx = [int(d) for d in digits]
        if len(set(idx)) != len(idx):
            raise ValueError(f"{self}: unknown blade name {name!r}: repeated index (use alg.e(...) for products)")
        blade = self.e(*idx)
        pos = int(np.flatnonzero(blade.coeffs)[0])
        return pos, float(blade.coeffs[pos])

    def blade(self, name: str) -> Multivector:
        """Basis blade by name: ``"e12"``, ``"e21"`` (= −e12), ``"1"``/``"e"`` (scalar)."""
        pos, sign = self._parse_blade(name)
        c = np.zeros(self.dim)
        c[pos] = sign
        return Multivector(self, c)

    def from_dict(self, terms: Mapping[str, float]) -> Multivector:
        """Multivector from ``{blade name: coefficient}``, e.g. ``{"1": 2, "e12": -1}``."""
        c = np.zeros(self.dim)
        for name, val in terms.items():
            pos, sign = self._parse_blade(name)
            c[pos] += sign * float(val)
        return Multivector(self, c)

    def grade_positions(self, k: int) -> np.ndarray:
        """Storage positions of the grade-k blades."""
        return np.flatnonzero(self.grades == self._check_grade(k))

    def _check_grade(self, k) -> int:
        if isinstance(k, bool) or not isinstance(k, numbers.Integral) or not 0 <= k <= self.n:
            raise ValueError(f"{self}: grade must be an integer in 0..{self.n}, got {k!r}")
        return int(k)

    def random_multivector(self, rng: np.random.Generator, shape: tuple[int, ...] = (), grades=None) -> Multivector:
        """Standard-normal coefficients (restricted to the given grades, if any)."""
        c = rng.standard_normal(tuple(shape) + (self.dim,))
        if grades is not None:
            keep = np.isin(self.grades, [self._check_grade(k) for k in np.atleast_1d(grades)])
            c[..., ~keep] = 0.0
        return Multivector(self, c)


def _scale(c: np.ndarray) -> np.ndarray:
    """Magnitude used for relative tolerances: max |coefficient| per stacked element (at least _TINY)."""
    return np.maximum(np.abs(c).max(axis=-1), _TINY)


class Multivector:
    """An element (or a stack of elements) of a Clifford algebra; coefficients are read-only.

    ``x.coeffs`` has shape ``x.shape + (dim,)``. ``x[i]`` indexes the stack. See the module docstring for
    the operators.
    """

    __slots__ = ("_alg", "_c")
    __array_ufunc__ = None  # make numpy scalars/arrays defer to our reflected operators

    def __init__(self, algebra: Algebra, coeffs):
        if not isinstance(algebra, Algebra):
            raise ValueError(f"Multivector: algebra must be an Algebra, got {type(algebra).__name__}")
        c = np.array(coeffs, dtype=float)
        if c.ndim == 0 or c.shape[-1] != algebra.dim:
            raise ValueError(
                f"Multivector: {algebra} needs {algebra.dim} coefficients on the last axis, got shape {c.shape}"
            )
        c.setflags(write=False)
        self._alg = algebra
        self._c = c

    # ------------------------------------------------------------ basics
    @property
    def algebra(self) -> Algebra:
        return self._alg

    @property
    def coeffs(self) -> np.ndarray:
        return self._c

    @property
    def shape(self) -> tuple[int, ...]:
        return self._c.shape[:-1]

    def __len__(self):
        if not self.shape:
            raise TypeError("len() of an unstacked multivector")
        return self.shape[0]

    def __getitem__(self, idx):
        if not self.shape:
            raise TypeError("an unstacked multivector cannot be indexed (use .coefficient(name))")
        if not isinstance(idx, tuple):
            idx = (idx,)
        if Ellipsis not in idx:
            idx = idx + (Ellipsis,)
        return Multivector(self._alg, self._c[idx + (slice(None),)])

    def __iter__(self):
        for i in range(len(self)):
            yield self[i]

    def coefficient(self, name: str) -> np.ndarray | float:
        """Coefficient of a named blade (``"e21"`` gives minus the e12 coefficient)."""
        pos, sign = self._alg._parse_blade(name)
        val = sign * self._c[..., pos]
        return float(val) if np.ndim(val) == 0 else val

    @property
    def scalar(self) -> np.ndarray | float:
        """Scalar part <x>_0 (a float, or an array for stacks)."""
        val = self._c[..., 0]
        return float(val) if np.ndim(val) == 0 else val.copy()

    def vector_coefficients(self) -> np.ndarray:
        """Coefficients of e1..eN, shape (..., N)."""
        return self._c[..., 1 : self._alg.n + 1].copy()

    def __float__(self):
        if self.shape or np.any(np.abs(self._c[1:]) > 1e-12 * _scale(self._c)):
            raise ValueError(f"float(): multivector is not a single scalar: {self!r}")
        return float(self._c[0])

    def __repr__(self):
        if self.shape:
            return f"Multivector({self._alg}, shape={self.shape})"
        terms = []
        for name, v in zip(self._alg.blade_names, self._c, strict=True):
            if v != 0:
                terms.append(f"{v:.6g}" if name == "1" else f"{v:.6g}*{name}")
        body = " + ".join(terms).replace("+ -", "- ") if terms else "0"
        return f"Multivector({self._alg}: {body})"

    def allclose(self, other, atol: float = 1e-12, rtol: float = 0.0) -> bool:
        o = self._coerce(other)
        if o is None:
            raise ValueError(f"allclose: cannot compare a multivector with {type(other).__name__}")
        return bool(np.allclose(self._c, o._c, atol=atol, rtol=rtol))

    # ------------------------------------------------------------ coercion
    def _coerce(self, other) -> Multivector | None:
        if isinstance(other, Multivector):
            if other._alg != self._alg:
                raise ValueError(f"cannot combine multivectors of different algebras {self._alg} and {other._alg}")
            return other
        if isinstance(other, numbers.Real) or (isinstance(other, np.ndarray) and other.dtype.kind in "biuf"):
            return self._alg.scalar(other)
        return None

    def _binary(self, other, kind: str, reflected: bool = False):
        o = self._coerce(other)
        if o is None:
            return NotImplemented
        a, b = (o, self) if reflected else (self, o)
        return Multivector(self._alg, self._alg._product(a._c, b._c, kind))

    # ------------------------------------------------------------ arithmetic
    def __add__(self, other):
        o = self._coerce(other)
        if o is None:
            return NotImplemented
        return Multivector(self._alg, self._c + o._c)

    __radd__ = __add__

    def __sub__(self, other):
        o = self._coerce(other)
        if o is None:
            return NotImplemented
        return Multivector(self._alg, self._c - o._c)

    def __rsub__(self, other):
        o = self._coerce(other)
        if o is None:
            return NotImplemented
        return Multivector(self._alg, o._c - self._c)

    def __neg__(self):
        return Multivector(self._alg, -self._c)

    def __pos__(self):
        return self

    def __mul__(self, other):
        if isinstance(other, Multivector):
            return self._binary(other, "gp")
        o = self._coerce(other)
        if o is None:
            return NotImplemented
        return Multivector(self._alg, self._c * np.asarray(other, dtype=float)[..., None])

    def __rmul__(self, other):
        return self.__mul__(other)  # only reached for scalars, which commute

    def __truediv__(self, other):
        if isinstance(other, Multivector):
            return self * other.inverse()
        o = self._coerce(other)
        if o is None:
            return NotImplemented
        return Multivector(self._alg, self._c / np.asarray(other, dtype=float)[..., None])

    def __rtruediv__(self, other):
        o = self._coerce(other)
        if o is None:
            return NotImplemented
        return o * self.inverse()

    def __pow__(self, k):
        if isinstance(k, bool) or not isinstance(k, numbers.Integral):
            raise ValueError(f"multivector power needs an integer exponent, got {k!r}")
        base = self if k >= 0 else self.inverse()
        out = self._alg.scalar(np.ones(self.shape))
        for _ in range(abs(int(k))):
            out = out * base
        return out

    def __xor__(self, other):
        return self._binary(other, "op")

    def __rxor__(self, other):
        return self._binary(other, "op", reflected=True)

    def __or__(self, other):
        return self._binary(other, "lc")

    def __ror__(self, other):
        return self._binary(other, "lc", reflected=True)

    def gp(self, other) -> Multivector:
        return self._binary(other, "gp")

    def op(self, other) -> Multivector:
        return self._binary(other, "op")

    def lc(self, other) -> Multivector:
        """Left contraction self ⌋ other (same as ``|``)."""
        return self._binary(other, "lc")

    def rc(self, other) -> Multivector:
        """Right contraction self ⌊ other: <x_r y_s>_{r−s} if r ≥ s else 0."""
        return self._binary(other, "rc")

    def scalar_product(self, other) -> np.ndarray | float:
        """<self other>_0."""
        return scalar_product(self, other)

    def left_matrix(self) -> np.ndarray:
        """Matrix L(x) with (x*y).coeffs = L(x) @ y.coeffs, shape (..., dim, dim)."""
        return self._alg._left_matrix(self._c)

    def right_matrix(self) -> np.ndarray:
        """Matrix R(x) with (y*x).coeffs = R(x) @ y.coeffs, shape (..., dim, dim)."""
        return self._alg._right_matrix(self._c)

    # ------------------------------------------------------------ involutions and grades
    def __invert__(self):
        return self.reverse()

    def reverse(self) -> Multivector:
        """Reversion x̃: e_{a1}…e_{ak} ↦ e_{ak}…e_{a1}, sign (−1)^(k(k−1)/2); an anti-automorphism."""
        return Multivector(self._alg, self._c * self._alg._rev)

    def involute(self) -> Multivector:
        """Grade involution α(x) = x̂: grade k gets (−1)^k; an automorphism."""
        return Multivector(self._alg, self._c * self._alg._inv)

    def conjugate(self) -> Multivector:
        """Clifford conjugate x̄ = α(x̃): grade k gets (−1)^(k(k+1)/2)."""
        return Multivector(self._alg, self._c * self._alg._conj)

    def grade(self, k: int | Iterable[int]) -> Multivector:
        """Grade projection <x>_k (k an integer or several integers)."""
        ks = [k] if isinstance(k, numbers.Integral) else list(k)
        keep = np.isin(self._alg.grades, [self._alg._check_grade(g) for g in ks])
        return Multivector(self._alg, np.where(keep, self._c, 0.0))

    def even(self) -> Multivector:
        return Multivector(self._alg, np.where(self._alg.grades % 2 == 0, self._c, 0.0))

    def odd(self) -> Multivector:
        return Multivector(self._alg, np.where(self._alg.grades % 2 == 1, self._c, 0.0))

    def grades_present(self, tol: float = 1e-12) -> tuple[int, ...]:
        """Grades with a coefficient above tol × (largest coefficient), over the whole stack."""
        c = np.abs(self._c).reshape(-1, self._alg.dim)
        big = (c > tol * _scale(c)[:, None]).any(axis=0)
        return tuple(sorted(set(self._alg.grades[big].tolist())))

    # ------------------------------------------------------------ norms and inverses
    def norm2(self) -> np.ndarray | float:
        """<x x̃>_0 (can be negative or zero in indefinite or degenerate signatures)."""
        return scalar_product(self, self.reverse())

    def norm(self) -> np.ndarray | float:
        """sqrt(|<x x̃>_0|)."""
        return np.sqrt(np.abs(self.norm2()))

    def normalized(self) -> Multivector:
        """x / sqrt(|<x x̃>_0|); ValueError for null elements."""
        n = np.asarray(self.norm())
        if np.any(n <= 1e-12 * _scale(self._c)):
            raise ValueError(f"normalized(): <x x~>_0 is zero (null element), cannot normalize {self!r}")
        return self / n

    def inverse(self, tol: float = 1e-12) -> Multivector:
        """Versor inverse x̃ / (x x̃), valid when x x̃ is a nonzero scalar (then it is the two-sided inverse).

        ValueError when x x̃ has a non-scalar part (x is not a versor: use :meth:`general_inverse`) or
        when x x̃ = 0 (x is not invertible, e.g. a null vector).
        """
        xr = self.reverse()
        n = self._alg._product(self._c, xr._c, "gp")
        ref = _scale(self._c) ** 2
        rest = np.abs(n[..., 1:]).max(axis=-1) if self._alg.dim > 1 else np.zeros(self.shape)
        if np.any(rest > tol * ref):
            raise ValueError(
                "inverse(): x x~ is not a scalar, so x is not a versor "
                f"(non-scalar part up to {float(np.max(rest / ref)):.3g} relative); use general_inverse()"
            )
        s = n[..., 0]
        if np.any(np.abs(s) <= tol * ref):
            raise ValueError("inverse(): x x~ = 0, x is not invertible (null versor)")
        return Multivector(self._alg, xr._c / s[..., None])

    def general_inverse(self, tol: float = 1e-10) -> Multivector:
        """Inverse of any invertible element, by solving L(x) y = 1; ValueError if x is not invertible."""
        L = self.left_matrix()
        e0 = np.zeros(self._alg.dim)
        e0[0] = 1.0
        if np.any(np.linalg.cond(L) > 1.0 / tol):
            raise ValueError(f"general_inverse(): x is not invertible (left multiplication is singular): {self!r}")
        y = np.linalg.solve(L, np.broadcast_to(e0, L.shape[:-1])[..., None])[..., 0]
        return Multivector(self._alg, y)

    # ------------------------------------------------------------ exponential
    def exp(self) -> Multivector:
        """exp(x).

        For a *simple* bivector B (B² a scalar, i.e. <B²>_4 = 0) the closed form is used:
        ``cos|B| + B sin|B|/|B|`` if B² = −|B|² < 0, ``cosh + B sinh/|B|`` if B² > 0, ``1 + B`` if B² = 0.
        For anything else (non-simple bivectors, mixed grades) a Taylor series with scaling and squaring:
        exp(x) = (Σ_{n≤19} (x/2^s)^n / n!)^(2^s) with ‖x/2^s‖ ≤ 1/2 in the multiplication-operator norm.
        """
        alg = self._alg
        c = self._c
        flat = c.reshape(-1, alg.dim)
        out = np.empty_like(flat)
        ref = _scale(flat)
        not2 = alg.grades != 2
        is_biv = np.abs(flat[:, not2]).max(axis=1) <= 1e-12 * ref
        B2 = alg._product(flat, flat, "gp")
        simple = is_biv & (np.abs(B2[:, 1:]).max(axis=1) <= 1e-12 * ref**2)
        if simple.any():
            b = np.where(not2, 0.0, flat[simple])
            s = B2[simple, 0]
            a = np.sqrt(np.abs(s))
            neg = s < 0
            with np.errstate(over="ignore", invalid="ignore"):
                cpart = np.where(neg, np.cos(a), np.cosh(a))
                sinhc = np.where(a < 1e-8, 1.0 + a * a / 6.0, np.sinh(a) / np.where(a == 0, 1.0, a))
            f = np.where(neg, np.sinc(a / np.pi), sinhc)
            res = b * f[:, None]
            res[:, 0] += cpart
            out[simple] = res
        if (~simple).any():
            out[~simple] = _exp_series(alg, flat[~simple])
        return Multivector(alg, out.reshape(c.shape))


def _exp_series(alg: Algebra, c: np.ndarray) -> np.ndarray:
    norm = float(np.abs(c).sum(axis=-1).max()) if c.size else 0.0
    s = max(0, int(np.ceil(np.log2(norm))) + 1) if norm > 0.5 else 0
    y = c / 2.0**s
    term = np.zeros_like(c)
    term[..., 0] = 1.0
    total = term.copy()
    for k in range(1, 20):
        term = alg._product(term, y, "gp") / k
        total = total + term
    for _ in range(s):
        total = alg._product(total, total, "gp")
    return total


# ====================================================================== products
def scalar_product(x: Multivector, y: Multivector) -> np.ndarray | float:
    """<x y>_0 = Σ_A x_A y_A (e_A e_A)."""
    yc = x._coerce(y)
    if yc is None:
        raise ValueError(f"scalar_product: expected a multivector, got {type(y).__name__}")
    alg = x.algebra
    val = np.einsum("...i,i,...i->...", x.coeffs, alg.product_sign[np.arange(alg.dim), np.arange(alg.dim)], yc.coeffs)
    return float(val) if np.ndim(val) == 0 else val


# ====================================================================== geometry
def _check_mv(x, what: str) -> Multivector:
    if not isinstance(x, Multivector):
        raise ValueError(f"{what}: expected a Multivector, got {type(x).__name__}")
    return x


def reflect(x: Multivector, n: Multivector) -> Multivector:
    """Reflection of x in the hyperplane ⟂ n: ``n α(x) n⁻¹`` (for a vector x: ``−n x n⁻¹``).

    For blades this is the outermorphism of the vector reflection, so bivectors etc. reflect correctly.
    """
    _check_mv(x, "reflect")
    _check_mv(n, "reflect")
    if n.grades_present() not in ((1,), ()):
        raise ValueError(f"reflect: the mirror normal must be a vector, got grades {n.grades_present()}")
    return n * x.involute() * n.inverse()


def rotor_from_reflections(m: Multivector, n: Multivector) -> Multivector:
    """R = n m: reflect in m first, then in n. Rotates by twice the angle from m to n, in the m∧n plane."""
    _check_mv(m, "rotor_from_reflections")
    _check_mv(n, "rotor_from_reflections")
    return n * m


def rotor(bivector: Multivector, angle, normalize: bool = True) -> Multivector:
    """exp(−B θ/2) for a simple bivector B.

    With ``normalize`` (default) B is first scaled to B² = ±1 (so in a Euclidean plane u∧w the result
    rotates u towards w by θ, and for B² = +1 it is a boost of rapidity θ); a null B (B² = 0, e.g. a PGA
    translation bivector) is used as given. ValueError if B is not a (simple) bivector.
    """
    B = _check_mv(bivector, "rotor")
    if not set(B.grades_present()) <= {2}:
        raise ValueError(f"rotor: expected a bivector, got grades {B.grades_present()}")
    B = B.grade(2)
    sq = B * B
    ref = _scale(B.coeffs) ** 2
    if np.any(np.abs(sq.coeffs[..., 1:]).max(axis=-1) > 1e-12 * ref):
        raise ValueError("rotor: bivector is not simple (B² has a grade-4 part); use (-B * angle / 2).exp()")
    if normalize:
        s = np.abs(sq.coeffs[..., 0])
        s = np.where(s > 1e-12 * ref, np.sqrt(s), 1.0)
        B = B / s
    return (B * (-0.5 * np.asarray(angle, dtype=float))).exp()


def sandwich(V: Multivector, x: Multivector) -> Multivector:
    """V x V⁻¹ (V a versor; for a unit rotor this is R x R̃)."""
    _check_mv(V, "sandwich")
    _check_mv(x, "sandwich")
    return V * x * V.inverse()


def twisted_adjoint(V: Multivector, x: Multivector) -> Multivector:
    """ρ(V) x = α(V) x V⁻¹: for a vector n the reflection −n x n⁻¹, for a rotor R x R⁻¹."""
    _check_mv(V, "twisted_adjoint")
    return V.involute() * x * V.inverse()


def versor_to_matrix(V: Multivector, tol: float = 1e-9) -> np.ndarray:
    """Matrix (..., N, N) of the twisted adjoint x ↦ α(V) x V⁻¹ on vectors (column i = image of e_{i+1}).

    It is η-orthogonal (``Mᵀ η M = η``; orthogonal in Euclidean signature) with det +1 for even versors and
    −1 for odd ones (nondegenerate metrics). ValueError if V is not invertible as a versor or does not map
    vectors to vectors.
    """
    _check_mv(V, "versor_to_matrix")
    alg = V.algebra
    Vi = V.inverse()
    E = np.zeros((alg.n, alg.dim))
    E[np.arange(alg.n), np.arange(1, alg.n + 1)] = 1.0
    Y = alg._product(alg._product(V.involute().coeffs[..., None, :], E, "gp"), Vi.coeffs[..., None, :], "gp")
    rest = np.delete(Y, np.arange(1, alg.n + 1), axis=-1)
    if np.any(np.abs(rest).max(axis=(-1, -2)) > tol * np.maximum(np.abs(Y).max(axis=(-1, -2)), _TINY)):
        raise ValueError("versor_to_matrix: V does not map vectors to vectors (not a versor)")
    return np.swapaxes(Y[..., 1 : alg.n + 1], -1, -2)


def is_versor(V: Multivector, tol: float = 1e-9) -> bool | np.ndarray:
    """True where V is (numerically) a versor: pure parity, V Ṽ a nonzero scalar, and α(V) e_i V⁻¹ a vector
    for every basis vector (the Lipschitz-group test; exact for nondegenerate metrics)."""
    _check_mv(V, "is_versor")
    alg = V.algebra
    c = V.coeffs
    ref = _scale(c)
    odd = alg.grades % 2 == 1
    pure = (np.abs(c[..., odd]).max(axis=-1) <= tol * ref) | (np.abs(c[..., ~odd]).max(axis=-1) <= tol * ref)
    n = alg._product(c, c * alg._rev, "gp")
    s = n[..., 0]
    ok = pure & (np.abs(n[..., 1:]).max(axis=-1) <= tol * ref**2) & (np.abs(s) > tol * ref**2)
    safe = np.where(ok, s, 1.0)
    inv = c * alg._rev / safe[..., None]
    E = np.zeros((alg.n, alg.dim))
    E[np.arange(alg.n), np.arange(1, alg.n + 1)] = 1.0
    Y = alg._product(alg._product((c * alg._inv)[..., None, :], E, "gp"), inv[..., None, :], "gp")
    rest = np.delete(Y, np.arange(1, alg.n + 1), axis=-1)
    ok = ok & (np.abs(rest).max(axis=(-1, -2)) <= tol * np.maximum(np.abs(Y).max(axis=(-1, -2)), _TINY))
    return bool(ok) if np.ndim(ok) == 0 else ok


def versor_from_matrix(alg: Algebra, M, tol: float = 1e-8) -> Multivector:
    """A versor V with ``versor_to_matrix(V) = M`` for an η-orthogonal M (nondegenerate metrics only).

    V is even if det M = +1 and odd if det M = −1; it is unique up to a real factor (the kernel of
    Pin → O is ±1), and is returned with |V Ṽ| = 1 and its first nonzero coefficient (in blade order)
    positive. ValueError if M is not η-orthogonal or the solution is not unique.
    """
    if alg.r:
        raise ValueError(f"versor_from_matrix: {alg} has a degenerate metric; ρ does not determine V")
    M = np.asarray(M, dtype=float)
    N = alg.n
    if M.shape != (N, N):
        raise ValueError(f"versor_from_matrix: expected a {N}x{N} matrix for {alg}, got shape {M.shape}")
    eta = np.diag(alg.metric)
    if not np.allclose(M.T @ eta @ M, eta, atol=1e-8 * max(1.0, np.abs(M).max() ** 2)):
        raise ValueError("versor_from_matrix: matrix is not orthogonal for the metric (M^T eta M != eta)")
    det = np.linalg.det(M)
    parity = 0 if det > 0 else 1
    cols = np.flatnonzero(alg.grades % 2 == parity)
    s = 1.0 if parity == 0 else -1.0  # even: f V - V e = 0; odd: f V + V e = 0
    blocks = []
    for a in range(N):
        f = np.zeros(alg.dim)
        f[1 : N + 1] = M[:, a]
        e = np.zeros(alg.dim)
        e[1 + a] = 1.0
        blocks.append(alg._left_matrix(f) - s * alg._right_matrix(e))
    A = np.concatenate(blocks, axis=0)[:, cols]
    _, sv, vt = np.linalg.svd(A)
    if sv[-1] > tol * sv[0] or (len(sv) > 1 and sv[-2] <= tol * sv[0]):
        raise ValueError("versor_from_matrix: no unique versor for this matrix")
    c = np.zeros(alg.dim)
    c[cols] = vt[-1]
    V = Multivector(alg, c)
    V = V / np.sqrt(abs(V.norm2()))
    first = np.flatnonzero(np.abs(V.coeffs) > 1e-9 * np.abs(V.coeffs).max())[0]
    return V if V.coeffs[first] > 0 else -V


# ====================================================================== Pin and Spin
def unit_vector(alg: Algebra, coords) -> Multivector:
    """The vector with these coordinates scaled to v² = ±1; ValueError for (near-)null vectors."""
    v = alg.vector(coords)
    sq = np.asarray(v.norm2())
    if np.any(np.abs(sq) <= 1e-12 * _scale(v.coeffs) ** 2):
        raise ValueError("unit_vector: null vector (v² = 0) cannot be normalized")
    return v / np.sqrt(np.abs(sq))


def pin_element(alg: Algebra, vectors) -> Multivector:
    """v1 v2 … vk of the given vectors (rows, shape (..., k, N)) normalized to v² = ±1: an element of Pin.

    Even k gives Spin. ``versor_to_matrix`` of it is the product of the k reflections, the last vector's
    reflection applied first.
    """
    vs = np.asarray(vectors, dtype=float)
    if vs.ndim < 2 or vs.shape[-1] != alg.n:
        raise ValueError(f"pin_element: expected vectors of shape (..., k, {alg.n}), got {vs.shape}")
    out = alg.scalar(np.ones(vs.shape[:-2]))
    for i in range(vs.shape[-2]):
        out = out * unit_vector(alg, vs[..., i, :])
    return out


def random_pin(alg: Algebra, n_factors: int, rng: np.random.Generator, shape: tuple[int, ...] = ()) -> Multivector:
    """Product of n_factors random unit vectors (normal coordinates; near-null draws are redrawn)."""
    vs = rng.standard_normal(tuple(shape) + (n_factors, alg.n))
    for _ in range(100):
        sq = np.einsum("...i,i,...i->...", vs, alg.metric, vs)
        bad = np.abs(sq) < 0.05 * np.einsum("...i,...i->...", vs, vs)
        if not bad.any():
            break
        vs[bad] = rng.standard_normal((int(bad.sum()), alg.n))
    else:  # pragma: no cover - only for fully degenerate metrics
        raise ValueError(f"random_pin: could not draw non-null vectors in {alg}")
    return pin_element(alg, vs)


def random_spin(alg: Algebra, rng: np.random.Generator, shape: tuple[int, ...] = (), n_factors=None) -> Multivector:
    """Random element of Spin: product of an even number of unit vectors (default N or N−1, enough to reach
    every rotation by Cartan–Dieudonné)."""
    k = n_factors if n_factors is not None else alg.n - alg.n % 2
    if k % 2:
        raise ValueError(f"random_spin: n_factors must be even, got {k}")
    return random_pin(alg, k, rng, shape)


# ====================================================================== isomorphisms
_CACHE: dict[tuple[int, int, int], Algebra] = {}


def algebra(p: int, q: int = 0, r: int = 0) -> Algebra:
    """The algebra Cl(p, q, r), built once per signature and shared."""
    key = (p, q, r)
    if key not in _CACHE:
        _CACHE[key] = Algebra(p, q, r)
    return _CACHE[key]


def complex_to_even_cl2(z) -> Multivector:
    """φ(a + b i) = a + b e2e1 = a − b e12 in Cl(2,0): i ↦ e2e1 (e2e1² = −1).

    This is the choice that makes Part I, Cl(2) and Cl(3) agree: the rotor of +θ,
    exp(−e12 θ/2) = cos θ/2 + e2e1 sin θ/2, is φ(e^{iθ/2}), Part I's half-angle pair a + ib of the frame
    R2(θ) (``pipeline.algebra.complex2d``); and e2e1 is the quaternion k of Cl(3)
    (:data:`QUATERNION_UNITS_IN_CL3`), the unit whose rotation turns e1 towards e2. φ is an algebra
    isomorphism ℂ → Cl⁺(2,0), and left multiplication by φ(w) on a vector x e1 + y e2 is multiplication of
    x + iy by w.

    Parameters
    ----------
    z : complex or array_like of complex, shape (...)

    Returns
    -------
    Multivector
        Shape (...), in the even part of Cl(2,0).

    Examples
    --------
    >>> complex_to_even_cl2(1j)
    Multivector(Cl(2,0): -1*e12)
    """
    z = np.asarray(z, dtype=complex)
    alg = algebra(2)
    c = np.zeros(z.shape + (4,))
    c[..., 0] = z.real
    c[..., 3] = -z.imag
    return Multivector(alg, c)


def even_cl2_to_complex(x: Multivector, tol: float = 1e-12) -> complex | np.ndarray:
    """a + b e2e1 (= a − b e12) ↦ a + b i, the inverse of :func:`complex_to_even_cl2`.

    Parameters
    ----------
    x : Multivector of Cl(2,0), even (ValueError if it has a vector part or is from another algebra)
    tol : float
        Relative size of a vector part still treated as zero.

    Returns
    -------
    complex or ndarray of complex, shape x.shape

    Examples
    --------
    >>> even_cl2_to_complex(algebra(2).e(2, 1))  # e2e1 is i
    1j
    """
    _check_mv(x, "even_cl2_to_complex")
    if x.algebra != algebra(2):
        raise ValueError(f"even_cl2_to_complex: expected a multivector of Cl(2,0), got {x.algebra}")
    c = x.coeffs
    if np.any(np.abs(c[..., 1:3]).max(axis=-1) > tol * _scale(c)):
        raise ValueError("even_cl2_to_complex: x has an odd (vector) part")
    z = c[..., 0] - 1j * c[..., 3]
    return complex(z) if np.ndim(z) == 0 else z


#: The quaternion units as Cl(3,0) elements (sorted blades): i = e3e2, j = e1e3, k = e2e1.
QUATERNION_UNITS_IN_CL3 = {"i": "-e23", "j": "e13", "k": "-e12"}
_Q_POS = np.array([0, 6, 5, 4])  # storage positions of 1, e23, e13, e12 in Cl(3,0)
_Q_SIGN = np.array([1.0, -1.0, 1.0, -1.0])


def quaternion_to_even_cl3(q) -> Multivector:
    """ψ(q) = q0 + q1 (e3e2) + q2 (e1e3) + q3 (e2e1) in Cl(3,0); q has shape (..., 4), scalar first.

    ψ is an algebra isomorphism H → Cl⁺(3,0), and ``sandwich(ψ(q), v)`` equals the quaternion rotation
    ``q v q̄`` of the vector v. For a unit axis n, ψ(cos θ/2, n sin θ/2) = exp(−I n θ/2), I = e123.
    """
    q = np.asarray(q, dtype=float)
    if q.ndim == 0 or q.shape[-1] != 4:
        raise ValueError(f"quaternion_to_even_cl3: expected quaternions of shape (..., 4), got {q.shape}")
    c = np.zeros(q.shape[:-1] + (8,))
    c[..., _Q_POS] = q * _Q_SIGN
    return Multivector(algebra(3), c)


def even_cl3_to_quaternion(x: Multivector, tol: float = 1e-12) -> np.ndarray:
    """Inverse of :func:`quaternion_to_even_cl3`; ValueError if x is not in the even part of Cl(3,0)."""
    _check_mv(x, "even_cl3_to_quaternion")
    if x.algebra != algebra(3):
        raise ValueError(f"even_cl3_to_quaternion: expected a multivector of Cl(3,0), got {x.algebra}")
    c = x.coeffs
    if np.any(np.abs(x.odd().coeffs).max(axis=-1) > tol * _scale(c)):
        raise ValueError("even_cl3_to_quaternion: x has an odd part")
    return c[..., _Q_POS] * _Q_SIGN
