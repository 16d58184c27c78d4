"""
typed.py
--------

Type aliases used in signatures (numpy integer and float scalars are not
``int`` / ``float``, so ``Number`` admits both).
"""

from typing import Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

Integer = Union[int, np.integer]
Floating = Union[float, np.floating]
Number = Union[Integer, Floating]

__all__ = ["ArrayLike", "NDArray", "Integer", "Floating", "Number"]
