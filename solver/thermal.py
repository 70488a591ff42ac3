"""Temperature (physics.md §3): heat sources and conduction.

Adiabatic source: ρ c_p dT/dt = β_TQ σ_y ε̇_p with the Taylor–Quinney fraction β_TQ = 0.9
(Taylor & Quinney, Proc. R. Soc. A 143 (1934) 307), plus a fraction of the friction power at
the tool contact (contact.py).
Conduction: Brookshaw's SPH Laplacian (Brookshaw, Proc. ASA 6 (1985) 207; Cleary & Monaghan,
JCP 148 (1999) 227, eq. 5), here for a uniform conductivity k:
  (dT/dt)_i = 1/(ρ_i c_p) Σ_j (m_j/ρ_j) 2k (T_i − T_j) (x_ij·∇_i W_ij)/(r_ij² + 0.01h²)
stable for Δt ≤ 0.4 dx²/α_th, α_th = k/(ρ c_p) (timestep.py).
"""

from numba import njit

from solver.fastmath import PAIR_FASTMATH

TAYLOR_QUINNEY = 0.9
FRICTION_HEAT_TO_WORKPIECE = 0.5  # share of the friction power that enters the chip side

THERMAL_OFF = 0
THERMAL_ADIABATIC = 1
THERMAL_CONDUCTION = 2


@njit(cache=True, fastmath=PAIR_FASTMATH)
def brookshaw_pair(t_i, t_j, vol_j, x_dot_gradw, r2, h, conductivity):
    """One neighbour's term of ρ_i c_p (dT/dt)_i, W/m³ (Cleary & Monaghan 1999 eq. 5)."""
    return vol_j * 2.0 * conductivity * (t_i - t_j) * x_dot_gradw / (r2 + 0.01 * h * h)


@njit(cache=True, fastmath=False)
def plastic_heating_rate(flow_stress_pa, eps_p_rate, rho, cp):
    """dT/dt (K/s) from β_TQ σ_y ε̇_p / (ρ c_p)."""
    return TAYLOR_QUINNEY * flow_stress_pa * eps_p_rate / (rho * cp)
