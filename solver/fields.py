"""Row layout of the two 2-D float64 arrays the time loop works on (structure of arrays).

`state[FIELD, i]` holds what a particle *is* (advanced every step); `work[FIELD, i]` holds
what a step derives from it (rates, gradients, forces) and is overwritten every step. Each
row is one contiguous field, so a kernel reading `state[VX]` streams memory like a 1-D array.
Temperature and damage live in separate 1-D arrays, allocated only when that physics is on.
"""

# state rows (SI: m, m/s, kg/m³, Pa, J/kg, kg per metre of width)
X = 0
Y = 1
VX = 2
VY = 3
RHO = 4
P = 5  # pressure, recomputed from the EOS at the start of each step
SXX = 6  # deviatoric stress (plane strain: S_zz kept)
SYY = 7
SXY = 8
SZZ = 9
EPS_P = 10  # equivalent plastic strain
E_INT = 11  # specific internal energy
X0 = 12  # initial position
Y0 = 13
MASS = 14  # m = ρ0 dx² per unit width
FIXED = 15  # 1.0: velocity prescribed (held), e.g. clamped rows, a piston
EPS_P_RATE = 16  # plastic strain rate of the last step, 1/s
FREE = 17  # 1.0 on the free surface (from the kernel-correction matrix)
# σ_y(ε_p, 0, T) of the elastic check, kept while ε_p and T are unchanged (0 = to compute):
# constitutive.py clears it after a plastic step, step.py after friction heating
Y_STATIC = 18
N_STATE = 19

# work rows
GXX = 0  # velocity gradient ∂v_x/∂x
GXY = 1  # ∂v_x/∂y
GYX = 2  # ∂v_y/∂x
GYY = 3  # ∂v_y/∂y
AX = 4  # acceleration, m/s²
AY = 5
DE = 6  # de/dt, W/kg
XSPH_X = 7  # XSPH velocity correction, m/s
XSPH_Y = 8
DT_COND = 9  # conduction dT/dt, K/s
RXX = 10  # Gray 2001 artificial stress tensor R (Pa·m³/kg² units of σ/ρ²)
RYY = 11
RXY = 12
VISC_DE = 13  # viscous part of de/dt, W/kg (for the energy ledger)
# scratch: the MLS re-initialisation's new ρ; the smoothed artificial stress's Σ_j V_j W_ij
RHO_NEW = 14
SIG_XX = 15  # σ/ρ² of the current state (σ = −pI + S), set by the constitutive pass
SIG_YY = 16
SIG_XY = 17
# kernel-gradient correction matrix L_i = [Σ_j V_j (x_j − x_i) ⊗ ∇_i W_ij]⁻¹ (symmetric,
# dimensionless), kept by the gradient pass for the corrected momentum equation (step.py)
LXX = 18
LXY = 19
LYY = 20
N_WORK = 21
# rows allocated only with the surface correction (work_rows; step.surface_gradient): the
# quadratic-MLS gradient operator C_i (the first two rows of A_i⁻¹, 2 × 5, row-major) of a
# free-surface particle, and the flag that it replaces L_i this step
SC0 = 21  # SC0 … SC0 + 9
SC_ON = 31
N_WORK_SURFACE = 32


def work_rows(surface_correction: bool) -> int:
    """Rows of the work array: the surface-correction rows only where that option is on."""
    return N_WORK_SURFACE if surface_correction else N_WORK
