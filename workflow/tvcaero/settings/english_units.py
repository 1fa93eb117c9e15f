"""The exact SI values of the English units JSBSim works in (its ``src/FGJSBBase.h``).

Definitions (NIST SP 811, Appendix B): 1 ft = 0.3048 m, 1 in = 0.0254 m, 1 lb = 0.45359237 kg,
standard gravity g₀ = 9.80665 m/s², so 1 lbf = 0.45359237·9.80665 N and 1 slug = 1 lbf·s²/ft.
The JSBSim export (:mod:`tvcaero.export.jsbsim`) states in its docstring where each is used.
"""

from __future__ import annotations

M_PER_FT = 0.3048
M_PER_IN = 0.0254
KG_PER_LB = 0.45359237
STANDARD_GRAVITY = 9.80665  # m/s²
N_PER_LBF = KG_PER_LB * STANDARD_GRAVITY  # 4.4482216152605 N
KG_PER_SLUG = N_PER_LBF / M_PER_FT  # 14.593902937206364 kg
KG_M2_PER_SLUG_FT2 = KG_PER_SLUG * M_PER_FT**2  # 1.3558179483314004 kg·m²
PA_PER_PSF = N_PER_LBF / M_PER_FT**2  # 47.88025898033584 Pa
KG_M3_PER_SLUG_FT3 = KG_PER_SLUG / M_PER_FT**3  # 515.3788183931961 kg/m³
