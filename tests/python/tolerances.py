"""Numerical tolerances of the test suite, in one place."""
MODEL_VS_PINOCCHIO = 1e-9     # same quantities computed by an independent library
FINITE_DIFFERENCE = 1e-6      # central differences with h = 1e-6 on O(1) quantities
MASS_KG = 0.1                 # total mass against the paper's 15.2 kg
