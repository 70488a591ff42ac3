"""Layout of the float64 material array the Numba kernels read (SI units throughout).

A card dict (physics.md §5) becomes one flat array so that Numba kernels take a single
argument; `solver.materials.card_to_params` fills it. Indices are module constants.
"""

RHO0 = 0  # reference density, kg/m³
YOUNGS = 1  # Young's modulus E, Pa
POISSON = 2  # Poisson ratio ν
SHEAR = 3  # shear modulus G = E / (2(1+ν)), Pa
BULK = 4  # bulk modulus K = E / (3(1−2ν)), Pa
CP = 5  # specific heat, J/(kg K)
CONDUCTIVITY = 6  # thermal conductivity, W/(m K); 0 when the card gives none
FLOW_MODEL = 7  # 0 = Johnson–Cook, 1 = TANH (Calamaz 2008 / Sima & Özel 2010)
A = 8  # Pa
B = 9  # Pa
N = 10  # hardening exponent (JC n, TANH N)
C = 11  # strain-rate sensitivity
M = 12  # thermal softening exponent (JC m, TANH M)
T_MELT = 13  # K
T_ROOM = 14  # K
EPS_DOT_0 = 15  # reference strain rate, 1/s
TANH_a = 16
TANH_b = 17
TANH_c = 18
TANH_d = 19
TANH_r = 20
HAS_DAMAGE_DATA = 21  # 1.0 when the card carries JC failure constants
D1 = 22
D2 = 23
D3 = 24
D4 = 25
D5 = 26
FAILURE_STRAIN_MIN = 27
EOS_MODEL = 28  # 0 = linear p = K(ρ/ρ0 − 1), 1 = Mie–Grüneisen
MG_C0 = 29  # m/s
MG_S1 = 30
MG_GAMMA0 = 31
SIZE = 32

JOHNSON_COOK = 0.0
TANH = 1.0
EOS_LINEAR = 0.0
EOS_MIE_GRUNEISEN = 1.0
