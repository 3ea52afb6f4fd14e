"""Eye-to-hand camera calibration (paper B, Sec. III: the matrix T_m of Eq. 5)."""
