"""Published measurements the gallery compares with (``docs/references.md`` section 4).

One place for each data set, as printed in the source, with its scaling.
"""

from __future__ import annotations

import numpy as np

MARTIN_MOYCE_1952 = {
    "T": np.array([0.832, 1.219, 1.997, 2.547, 3.345, 4.034, 4.418, 5.091, 5.685, 6.306,
                   6.822, 7.439, 8.031, 8.633, 9.237]),
    "Z": np.array([1.217, 1.474, 2.292, 2.995, 4.134, 4.944, 5.881, 6.980, 7.945, 8.966,
                   9.986, 10.963, 11.977, 13.005, 13.970]),
}
"""Dam-break surge front, square column (n^2 = 1) of width a = 2.25 in: Z = z/a against
T = t sqrt(2 g/a) (Martin, J. C. and Moyce, W. J., 1952, Phil. Trans. R. Soc. A 244)."""

KOSHIZUKA_OKA_1996 = {
    "T": np.array([0.0, 0.381, 0.769, 1.153, 1.537, 1.935, 2.323, 2.719, 3.096]),
    "Z": np.array([1.000, 1.111, 1.252, 1.505, 1.892, 2.241, 2.615, 3.003, 3.624]),
}
"""The same experiment family, Z = z/L against T = t sqrt(2 g/L), L the column width
(Koshizuka, S. and Oka, Y., 1996, Nucl. Sci. Eng. 123)."""
