"""pih_gym: peg-in-hole with a non-diagonal (triangular) admittance stiffness."""
