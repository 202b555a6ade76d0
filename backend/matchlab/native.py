"""The arguments of matchlab's C kernels, checked by name before they cross into C.

Each kernel (``_scan.c``, ``_voronoi.c``, ``_selection.c``, ...) has one typed Python facade
beside it; the facade passes every array through :meth:`KernelArgs.array`, which names the
argument whose rank, size or dtype is wrong (a C kernel reading a raw buffer would read past
it or misread it) and hands C a contiguous array of the dtype it reads.
"""

from __future__ import annotations

import numpy as np


class KernelArgumentError(ValueError):
    """An argument a kernel cannot read: its name, what was expected and what came."""


class KernelArgs:
    """The checks of one call: sizes named by letters (``"S"``, ``"R"``) must agree across the
    arguments that share them."""

    def __init__(self, kernel: str):
        self.kernel = kernel
        self.sizes: dict[str, tuple[int, str]] = {}

    def array(self, name: str, value, dtype, *shape: int | str) -> np.ndarray:
        """``value`` as a C-contiguous array of ``dtype`` with ``shape`` (ints, or letters bound by
        the first argument that has them); a float for an int, or a mismatch, is refused."""
        a = np.asarray(value)
        want = np.dtype(dtype)
        if a.dtype != want and not (np.can_cast(a.dtype, want, "same_kind") or (a.size == 0 and a.dtype.kind == "f")):
            raise KernelArgumentError(f"{self.kernel}: {name} must be {want} (or cast safely to it), not {a.dtype}")
        if a.ndim != len(shape):
            raise KernelArgumentError(f"{self.kernel}: {name} must have shape ({', '.join(map(str, shape))}), "
                                      f"not {a.shape}")
        for axis, (size, n) in enumerate(zip(shape, a.shape)):
            if isinstance(size, int):
                if n != size:
                    raise KernelArgumentError(f"{self.kernel}: {name} must have {size} along axis {axis}, not {n}")
                continue
            bound, by = self.sizes.setdefault(size, (n, name))
            if n != bound:
                raise KernelArgumentError(f"{self.kernel}: {name} has {size} = {n} along axis {axis}, but {by} "
                                          f"has {size} = {bound}")
        return np.ascontiguousarray(a, dtype=want)

    def inout(self, name: str, value, dtype, *shape: int | str) -> np.ndarray:
        """An array the kernel writes into: it must already be C-contiguous, writable and of
        ``dtype`` (a converted copy would take the kernel's writes away)."""
        if not isinstance(value, np.ndarray) or value.dtype != np.dtype(dtype) or not value.flags.c_contiguous \
                or not value.flags.writeable:
            what = type(value).__name__ if not isinstance(value, np.ndarray) else f"{value.dtype} array"
            raise KernelArgumentError(f"{self.kernel}: {name} is written in place: it must be a C-contiguous, "
                                      f"writable {np.dtype(dtype)} array, not a {what}")
        return self.array(name, value, dtype, *shape)

    def size(self, letter: str) -> int:
        return self.sizes[letter][0]
