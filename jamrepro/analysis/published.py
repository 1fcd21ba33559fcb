"""Published values every check is measured against: one table, with citations and tolerances.

Each entry: value, error (as published; None where the source gives none), system, citation,
tolerance (the largest |measured - published| a check accepts) and why that tolerance.
Status marks how the number was verified (``../shared/references/published_values.md``):
V verified in a retrieved source, V-q trend verified/number from memory, M memory, M? uncertain.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

OHERN_2003 = "C. S. O'Hern, L. E. Silbert, A. J. Liu, S. R. Nagel, PRE 68, 011306 (2003)"
GOODRICH_2012 = "C. P. Goodrich, A. J. Liu, S. R. Nagel, PRL 109, 095704 (2012)"
REVIEW = ("M. van Hecke, Jamming of soft particles: geometry, mechanics, scaling and isostaticity, "
          "J. Phys.: Condens. Matter 22, 033101 (2010)")


@dataclass(frozen=True)
class Published:
    """One published value (an entry of :data:`TABLE`).

    Args:
        key: the name checks use (e.g. "dz_exponent").
        quantity: what the number is, in words.
        value: the published value, in the units of the quantity (most are dimensionless).
        error: the published error (None where the source gives none).
        system: the systems it applies to.
        citation: the source(s).
        tolerance: the largest |measured - published| a check accepts.
        why: the reason for that tolerance.
        status: how the number was verified (V, V-q, M, M?; module docstring).
    """

    key: str
    quantity: str
    value: float
    error: float | None
    system: str
    citation: str
    tolerance: float
    why: str
    status: str


TABLE = {p.key: p for p in [
    Published("phic_width_omega", "Omega in W(N) ~ N^-Omega, width of P(phi_c)", 0.55, 0.03,
              "2D bidisperse and 3D monodisperse, harmonic", OHERN_2003 + "; review Sec. 3.2 quotes N^-1/2",
              0.10, "O'Hern's 0.55 +- 0.03 and the review's 1/2 differ by 0.05; 0.10 spans both plus "
              "the small-N corrections of a quick-scale fit over one decade in N", "M?"),
    Published("phi_star_3d", "phi* (N -> infinity peak of P(phi_c)), 3D monodisperse", 0.639, 0.001,
              "3D monodisperse, harmonic", OHERN_2003, 0.005,
              "protocol dependence of phi_J in 3D is ~0.01 (Chaudhuri et al. PRL 104, 165701 (2010)); "
              "0.005 is half of it", "M"),
    Published("phi_star_2d", "phi* (N -> infinity peak of P(phi_c)), 2D bidisperse 1:1.4", 0.842, 0.001,
              "2D bidisperse 1:1.4, harmonic", OHERN_2003 + "; 0.8432: Vagberg et al. PRE 83, 030303 (2011)",
              0.005, "same protocol allowance as in 3D", "M"),
    Published("finite_size_nu", "nu in phi* - phi_0 = A N^(-1/(nu d))", 0.71, 0.08,
              "2D and 3D, harmonic", OHERN_2003, 0.30,
              "Vagberg et al. (2011) find nu ~ 1 once corrections to scaling are included; the "
              "tolerance spans 0.71 and 1.0", "M?"),
    Published("finite_size_A", "A in phi* - phi_0 = A N^(-1/(nu d))", 0.12, 0.03,
              "2D and 3D, harmonic", OHERN_2003, 0.08,
              "unverified prefactor (M?); +-0.08 is the published error plus the spread of nu", "M?"),
    Published("dz_exponent", "beta in Delta z = z_0 Delta phi^beta", 0.50, 0.03,
              "2D bidisperse, 3D monodisperse; alpha = 2 and 5/2", OHERN_2003, 0.05,
              "the published error 0.03 plus 0.02 for the finite fit range at N <= 1024", "V-q"),
    Published("dz_prefactor_2d", "z_0 in Delta z = z_0 Delta phi^(1/2), 2D", 3.5, 0.3,
              "2D bidisperse 1:1.4", OHERN_2003, 0.5,
              "unverified prefactor (M?): +-15 % as the reference table recommends", "M?"),
    Published("dz_prefactor_3d", "z_0 in Delta z = z_0 Delta phi^(1/2), 3D", 7.9, 0.5,
              "3D monodisperse", OHERN_2003, 1.2,
              "unverified prefactor (M?): +-15 % as the reference table recommends", "M?"),
    Published("z_c_2d", "z_c at jamming (rattlers excluded), 2D", 4.0, 0.01, "2D", OHERN_2003 +
              "; finite-N isostatic value 2d - 2(d-1)/N' (" + GOODRICH_2012 + ")", 0.02,
              "published error 0.01 plus finite-N isostaticity: z_iso(N') = 2d - 2(d-1)/N' is 0.008 "
              "below 4 at N' = 250", "M?"),
    Published("z_c_3d", "z_c at jamming (rattlers excluded), 3D", 6.0, 0.03, "3D", OHERN_2003 +
              "; finite-N isostatic value 2d - 2(d-1)/N' (" + GOODRICH_2012 + ")", 0.05,
              "published error 0.03 plus finite-N isostaticity: z_iso(N') is 0.016 below 6 at N' = 250",
              "M?"),
]}


def published(key: str) -> Published:
    """The published value named ``key``.

    Args:
        key: a key of :data:`TABLE`.
    Returns: its :class:`Published` entry; ValueError (listing the known keys) for another key.
    """
    try:
        return TABLE[key]
    except KeyError:
        raise ValueError(f"no published value {key!r}; known: {sorted(TABLE)}") from None

SILBERT_2006 = "L. E. Silbert, A. J. Liu, S. R. Nagel, PRE 73, 041304 (2006)"
#: the exact mean-field (infinite-dimensional) exponent of g(h) near contact
GAMMA_MEAN_FIELD = 0.41269
CHARBONNEAU_2014 = ("P. Charbonneau, J. Kurchan, G. Parisi, P. Urbani, F. Zamponi, Nat. Commun. 5, 3725 (2014): "
                    "gamma = 0.41269")
TABLE["gr_exponent"] = Published(
    "gr_exponent", "gamma in g(h) ~ h^-gamma near contact (from Z(h) - Z(0) ~ h^(1 - gamma))", 0.5, None,
    "3D monodisperse harmonic, Delta phi -> 0", SILBERT_2006 + "; review Sec. 3.3", 0.10,
    "the review quotes 1/2; the exact mean-field value 0.41269 (" + CHARBONNEAU_2014 + ") lies 0.087 "
    "below, and finite-N, finite-Delta phi fits fall between the two (reference notes)", "V-q")

ELLENBROEK_2006 = "W. G. Ellenbroek, E. Somfai, M. van Hecke, W. van Saarloos, PRL 97, 258001 (2006)"
ELLENBROEK_2009 = "W. G. Ellenbroek, M. van Hecke, W. van Saarloos, PRE 80, 061307 (2009)"
SILBERT_2005 = "L. E. Silbert, A. J. Liu, S. R. Nagel, PRL 95, 098301 (2005)"
_MODULI_TOL = ("the issue's +-0.05 on a scaling exponent: the published exponents are exact scaling "
               "results (P, K from the contact law; G from G ~ k Delta z)")
for _a in (1.5, 2.0, 2.5):
    for _q, _v, _what in (("P", _a - 1.0, "P ~ Delta phi^(alpha-1)"), ("K", _a - 2.0, "K ~ Delta phi^(alpha-2)"),
                          ("G", _a - 1.5, "G ~ Delta phi^(alpha-3/2)"),
                          ("G_affine", _a - 2.0, "affine G ~ Delta phi^(alpha-2)")):
        TABLE[f"moduli_{_q}_exponent_a{_a:g}"] = Published(
            f"moduli_{_q}_exponent_a{_a:g}", f"exponent of {_what}, alpha = {_a:g}", _v, None,
            "2D bidisperse 1:1.4", OHERN_2003 + "; review Sec. 3.5.3, Fig. 10", 0.05, _MODULI_TOL, "M")
    TABLE[f"moduli_GK_dz_slope_a{_a:g}"] = Published(
        f"moduli_GK_dz_slope_a{_a:g}", f"slope of G/K against Delta z, alpha = {_a:g}", 1.0, None,
        "2D bidisperse 1:1.4", ELLENBROEK_2006 + "; review Eq. (13)", 0.05, _MODULI_TOL, "V-q")
TABLE["dos_omega_star_slope"] = Published(
    "dos_omega_star_slope", "slope of omega* against Delta z (omega* where D(omega) is half its plateau)",
    1.0, None, "3D monodisperse harmonic", SILBERT_2005 + "; review Fig. 8 inset", 0.10,
    "the issue's +-0.1: the published statement is a line of slope 1 through the data", "V-q")
TABLE["dos_plateau_flatness"] = Published(
    "dos_plateau_flatness", "D(omega) over 0.01 < omega < 0.1 divided by D over 0.1 < omega < 1, smallest Delta phi",
    1.0, None, "3D monodisperse harmonic, Delta phi -> 0",
    OHERN_2003 + " (at point J the density of states is constant down to zero frequency)", 0.20,
    "a flat D(omega) gives 1; 0.2 allows the finite-N shortfall of the lowest decade (few plane "
    "waves below omega ~ 2 pi c / L) while a Debye-like D ~ omega^2 gives ~0.05", "V")
TABLE["p_alpha_shear_peak"] = Published(
    "p_alpha_shear_peak", "position of the maximum of P(alpha) under shear near jamming (radians)",
    math.pi / 2, None, "2D Hertzian discs, z ~ 4.1", ELLENBROEK_2006 + "; review Fig. 14c",
    0.05, "floppy-like sliding puts the peak at pi/2; 0.05 rad is 1.5 histogram bins of width pi/91", "V-q")
TABLE["p_alpha_width_slope"] = Published(
    "p_alpha_width_slope", "slope of the width w of the shear P(alpha) against Delta z", 1.0, None,
    "2D Hertzian discs", ELLENBROEK_2009 + "; review Eq. (15)", 0.15,
    "the issue's +-0.15: w ~ u_par/u_perp ~ Delta z is a scaling argument, not a measured number", "M")
TABLE["u_par_shear_exponent"] = Published(
    "u_par_shear_exponent", "exponent of the typical |u_par| under shear, u_par ~ eps Delta phi^(1/4)", 0.25, None,
    "2D Hertzian discs", ELLENBROEK_2006 + "; " + ELLENBROEK_2009 + "; review Sec. 3.5.4", 0.05,
    "the issue's +-0.05; 1/4 follows from G ~ k Delta z and k u_par^2 ~ G eps^2", "M")
TABLE["u_perp_shear_exponent"] = Published(
    "u_perp_shear_exponent", "exponent of the typical u_perp under shear, u_perp ~ eps Delta phi^(-1/4)", -0.25, None,
    "2D Hertzian discs", ELLENBROEK_2006 + "; " + ELLENBROEK_2009 + "; review Sec. 3.5.4", 0.05,
    "the issue's +-0.05", "M")
TABLE["u_par_compression_exponent"] = Published(
    "u_par_compression_exponent", "exponent of the typical |u_par| under compression (review: u_par ~ eps)", 0.0,
    None, "2D Hertzian discs", ELLENBROEK_2009 + "; review Sec. 3.5.4", 0.05,
    "review: 'essentially independent of the distance to jamming'; +-0.05 as for the shear exponents", "M")
TABLE["u_perp_compression_exponent"] = Published(
    "u_perp_compression_exponent", "exponent of the typical u_perp under compression (review: close to -0.3)",
    -0.3, None, "2D Hertzian discs", ELLENBROEK_2009 + "; review Sec. 3.5.4", 0.10,
    "the review gives no error, only 'close to Delta phi^-0.3' and 'no simple scaling'; 0.1 is the gap "
    "between -0.3 and the shear value -0.25 doubled", "V-q")
TABLE["ci_cost_slope"] = Published(
    "ci_cost_slope", "slope of log(95 % half-width) against log(CPU s) as packings are added", -0.5, None,
    "any ensemble average with independent packings", "central limit theorem (standard error ~ n^(-1/2))",
    0.15, "four points from 4 to 32 packings, each half-width itself a bootstrap estimate; small "
    "ensembles (4 packings) understate it", "D")
