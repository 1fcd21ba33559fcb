"""Published values every check is measured against: one table, with citations and tolerances.

Each entry: value, error (as published; None where the source gives none), system, citation,
tolerance (the largest |measured - published| a check accepts) and why that tolerance.
Status marks how the number was verified (``../shared/references/published_values.md``):
V verified in a retrieved source, V-q trend verified/number from memory, M memory, M? uncertain.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

OHERN_2003 = "C. S. O'Hern, L. E. Silbert, A. J. Liu, S. R. Nagel, PRE 68, 011306 (2003)"
GOODRICH_2012 = "C. P. Goodrich, A. J. Liu, S. R. Nagel, PRL 109, 095704 (2012)"
REVIEW = "M. van Hecke, J. Phys.: Condens. Matter 22, 033101 (2010)"


@dataclass(frozen=True)
class Published:
    key: str
    quantity: str
    value: float
    error: float | None
    system: str
    citation: str
    tolerance: float
    why: str
    status: str

    def asdict(self) -> dict:
        return asdict(self)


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
    try:
        return TABLE[key]
    except KeyError:
        raise ValueError(f"no published value {key!r}; known: {sorted(TABLE)}") from None

SILBERT_2006 = "L. E. Silbert, A. J. Liu, S. R. Nagel, PRE 73, 041304 (2006)"
CHARBONNEAU_2014 = ("P. Charbonneau, J. Kurchan, G. Parisi, P. Urbani, F. Zamponi, Nat. Commun. 5, 3725 (2014): "
                    "gamma = 0.41269")
TABLE["gr_exponent"] = Published(
    "gr_exponent", "gamma in g(h) ~ h^-gamma near contact (from Z(h) - Z(0) ~ h^(1 - gamma))", 0.5, None,
    "3D monodisperse harmonic, Delta phi -> 0", SILBERT_2006 + "; review Sec. 3.3", 0.10,
    "the review quotes 1/2; the exact mean-field value 0.41269 (" + CHARBONNEAU_2014 + ") lies 0.087 "
    "below, and finite-N, finite-Delta phi fits fall between the two (reference notes)", "V-q")
