"""Published values the reports overlay.

Olejnik & Szewc, SPH modelling of the Rayleigh-Plateau instability (the
paper); DS2005 = Dai & Schmidt 2005, J. Comput. Phys. 208:228-252.
"""
# 2D slice, h/dr = 2: break-up (colour 0.5 on the symmetry line) at L/h = 256
BREAKUP_2D = {256: 1.684}
# 3D box, h/dr = 1.5625: the paper's SPH at L/h = 64, and DS2005's (ligament 0.05 r0)
BREAKUP_3D = {64: 5.5}
BREAKUP_3D_DS2005 = 6.49
# one drop per wavelength holds pi r0^2 L = 10 pi r0^3: equivalent sphere radius
MAIN_PLUS_SATELLITE_RADIUS_3D = 7.5 ** (1.0 / 3.0)
