"""Published values every check is measured against: one table, with citations and tolerances.

Each entry: value, error (as published; None where the source gives none), system, citation,
tolerance (equal to the error where one is published; otherwise the stated allowance for a
theoretical value, with why), and kind (``analysis.checks``: published, consistency, sanity,
identity, diagnostic, report).  The tolerance is the band; a measured systematic widens the
measured interval, never the band.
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
        tolerance: the published error, or where none is published the allowance of a
            theoretical value (before the measured systematic is combined with it).
        why: the reason for that tolerance.
        status: how the number was verified (V, V-q, M, M?; module docstring).
        kind: "published", "consistency", "sanity", "identity", "diagnostic" or "report"
            (``analysis.checks``).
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
    kind: str = "published"

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"kind must be one of {KINDS}, got {self.kind!r}")
        if self.error is not None and self.tolerance != self.error:
            raise ValueError(f"{self.key}: with a published error the tolerance is that error "
                             f"({self.error}), got {self.tolerance}")


#: kinds of check (``analysis.checks``)
KINDS = ("published", "consistency", "sanity", "identity", "diagnostic", "report")

TABLE = {p.key: p for p in [
    Published("phic_width_omega", "Omega in W(N) ~ N^-Omega, width of P(phi_c)", 0.5, None,
              "2D bidisperse and 3D monodisperse, harmonic", "review Sec. 3.2 ('W ~ N^-1/2'), after " + OHERN_2003,
              0.03, "the review states 1/2 without an error; +-0.03 is the error of O'Hern's own fit (0.55 +- 0.03, "
              "from memory, M?), which lies at the band's edge", "V"),
    Published("phi_star_3d", "phi* (N -> infinity peak of P(phi_c)), 3D monodisperse", 0.639, 0.001,
              "3D monodisperse, harmonic, O'Hern's protocol", OHERN_2003, 0.001,
              "published error; the protocol is O'Hern's, so no protocol allowance (Chaudhuri et al. "
              "PRL 104, 165701 (2010): phi_J varies over ~0.01 between protocols)", "M"),
    Published("phi_star_2d", "phi* (N -> infinity peak of P(phi_c)), 2D bidisperse 1:1.4", 0.842, 0.001,
              "2D bidisperse 1:1.4, harmonic, O'Hern's protocol",
              OHERN_2003 + "; phi_J = 0.8432 (2D, verified): Nat. Commun. 15 (2024), doi 10.1038/s41467-024-51319-4, "
              "Fig. 6 caption", 0.001, "published error, as in 3D", "M"),
    Published("finite_size_nu", "nu in phi* - phi_0 = A N^(-1/(nu d)) (review Sec. 3.2)", 0.71, 0.08,
              "2D and 3D, harmonic", OHERN_2003 + "; nu ~ 1 with corrections to scaling: Vagberg et al. PRE 83, "
              "030303 (2011)", 0.08, "reported beside the published value: a model comparison "
              "(0.71 without a correction to scaling against 1 with one), not a pass/fail test", "M?", "report"),
    Published("finite_size_A", "A in phi* - phi_0 = A N^(-1/(nu d)) (A > 0: finite packings jam below phi*)",
              0.12, 0.03, "2D and 3D, harmonic", REVIEW + " Sec. 3.2, after " + OHERN_2003, 0.03,
              "reported with nu (its value depends on the fitted nu). Sign: the review prints phi_0 - phi* = "
              "(0.12 +- 0.03) N^(-1/(nu d)), which read literally puts the peak above phi*; O'Hern's packings and "
              "ours jam below phi* at finite N, so the magnitude is compared", "V", "report"),
    Published("dz_exponent", "beta in Delta z = z_0 Delta phi^beta", 0.50, 0.03,
              "2D bidisperse, 3D monodisperse; alpha = 2 and 5/2", OHERN_2003, 0.03, "published error", "V-q"),
    Published("dz_prefactor_2d", "z_0 in z = z_c + z_0 Delta phi^(1/2) (z_c free), 2D", 3.5, 0.3,
              "2D bidisperse 1:1.4, N = 1024 (review Fig. 7a)", OHERN_2003 + "; review Sec. 3.4", 0.3,
              "the error the review states ('similar to 3.5 +- 0.3 in two dimensions')", "V"),
    Published("dz_prefactor_3d", "z_0 in z = z_c + z_0 Delta phi^(1/2) (z_c free), 3D", 7.9, 0.5,
              "3D monodisperse, N = 512 (review Fig. 7a)", OHERN_2003 + "; review Sec. 3.4", 0.5,
              "the error the review states ('7.9 +- 0.5 in three dimensions')", "V"),
    Published("dz_prefactor_window_2d", "z_0 = <Delta Z / Delta phi^(1/2)> over the dz_exponent window, 2D", 3.5,
              0.3, "2D bidisperse 1:1.4", OHERN_2003 + "; review Sec. 3.4", 0.3,
              "reported beside O'Hern's estimator (dz_prefactor_2d): another estimator on another window", "V",
              "report"),
    Published("dz_prefactor_window_3d", "z_0 = <Delta Z / Delta phi^(1/2)> over the dz_exponent window, 3D", 7.9,
              0.5, "3D monodisperse", OHERN_2003 + "; review Sec. 3.4", 0.5,
              "reported beside O'Hern's estimator (dz_prefactor_3d)", "V", "report"),
    Published("z_c_2d", "z_c at jamming (rattlers excluded), 2D, measured at O'Hern's N", 3.99, 0.01, "2D",
              OHERN_2003 + "; finite-N isostatic value 2d - 2(d-1)/N' (" + GOODRICH_2012 + ")", 0.01,
              "O'Hern's measured value and error; at Delta phi = 1e-6 z sits at the isostatic count "
              "2d - 2(d-1)/N' by construction of a minimized packing, so this confirms the contact "
              "counting (rattler removal, backbone) rather than testing the physics", "M?", "identity"),
    Published("z_c_3d", "z_c at jamming (rattlers excluded), 3D, measured at O'Hern's N", 5.97, 0.03, "3D",
              OHERN_2003 + "; finite-N isostatic value 2d - 2(d-1)/N' (" + GOODRICH_2012 + ")", 0.03,
              "as in 2D: by construction near the isostatic count", "M?", "identity"),
    Published("isostatic_deficit_count", "jammed packings with fewer contacts than d(N'-1)+1 (hypostatic), "
              "at any Delta phi, counted exactly", 0.0, None, "2D and 3D, periodic boxes", GOODRICH_2012, 0.5,
              "a rigid packing under periodic boundaries needs N_c >= d(N'-1)+1; a minimized state with positive "
              "energy and fewer contacts means a contact or rattler miscount, so one such packing fails it (the "
              "count is exact: 0.5 separates zero from one)", "V", "sanity"),
]}

TABLE["dz_collapse_exponent"] = Published(
    "dz_collapse_exponent", "beta that collapses N' Delta Z against Delta phi N^(1/beta) over sizes", 0.50, 0.03,
    "2D bidisperse harmonic, N = 64 ... 1024", GOODRICH_2012 + " (collapse in Delta phi N^2, i.e. beta = 1/2); "
    "beta = 0.50 +- 0.03: " + OHERN_2003, 0.03, "the published error of beta", "V-q")
TABLE["dz_collapse_pressure_exponent_a2"] = Published(
    "dz_collapse_pressure_exponent_a2", "beta_p that collapses N' Delta Z against p N^(1/beta_p) over sizes, alpha = 2",
    0.50, 0.03, "2D bidisperse harmonic, N = 64 ... 1024", GOODRICH_2012 + "; beta / (alpha - 1), beta = 0.50 +- "
    "0.03: " + OHERN_2003, 0.03, "the published error of beta (alpha - 1 = 1)", "V-q")
TABLE["dz_collapse_fit_exponent"] = Published(
    "dz_collapse_fit_exponent", "beta of N' Delta Z = A N' Delta phi^beta + B fitted over sizes (B: the leading "
    "finite-size correction)", 0.50, 0.03, "2D bidisperse harmonic, N = 64 ... 1024",
    GOODRICH_2012 + "; beta = 0.50 +- 0.03: " + OHERN_2003, 0.03, "the published error of beta", "V-q")
for _a in (2.0, 2.5):
    TABLE[f"dz_pressure_exponent_a{_a:g}"] = Published(
        f"dz_pressure_exponent_a{_a:g}", f"exponent of Delta Z against pressure, alpha = {_a:g} (beta / (alpha - 1))",
        0.5 / (_a - 1.0), 0.03 / (_a - 1.0), "2D bidisperse, 3D monodisperse",
        OHERN_2003 + " (beta = 0.50 +- 0.03 with P ~ Delta phi^(alpha-1))", 0.03 / (_a - 1.0),
        "the published error of beta divided by alpha - 1", "V-q")

HISTORY = ("review Sec. 3.1: 'for frictionless systems, we are not aware of significant differences between "
           "packings obtained by MD and by this method' (footnote: an open question whether history never "
           "plays a role, e.g. under repeated decompression and recompression); Chaudhuri, Berthier, Sastry, "
           "PRL 104, 165701 (2010): phi_J depends on the protocol")
TABLE["phic_history_shift"] = Published(
    "phic_history_shift", "paired same-seed shift of phi_c at one N, other protocol minus O'Hern's", 0.0, None,
    "2D bidisperse 1:1.4 harmonic, same random seeds", HISTORY, 0.001,
    "reported (issue 27): no paper publishes 'no shift' for these protocols; 0.001 is O'Hern's error on phi*, the "
    "scale below which a history effect would not show in the published phi_c", "V", "report")
TABLE["phic_history_shift_limit"] = Published(
    "phic_history_shift_limit", "N -> infinity limit of the paired phi_c shift, shift(N) = shift_inf + b "
    "N^(-1/(d nu)) (O'Hern 2003's finite-size form of phi_c)", 0.0, None,
    "2D bidisperse 1:1.4 harmonic, same random seeds", HISTORY, 0.001,
    "reported: Chaudhuri, Berthier and Sastry find a protocol dependence of phi_J that survives the "
    "thermodynamic limit (3D, ~0.01 over quench rates), with no value for these 2D protocols; the note says "
    "whether the combined interval excludes zero", "V", "report")
TABLE["phic_cycle_shift"] = Published(
    "phic_cycle_shift", "paired same-seed shift of phi_c after one decompress-recompress cycle of O'Hern's walk",
    0.0, None, "2D bidisperse 1:1.4 harmonic, same random seeds", HISTORY, 1e-9,
    "zero by construction under energy minimization: the affine decompression removes every overlap, so no "
    "particle moves until the walk is back at phi_band; a sanity check of the walk (1e-9: the band's width in "
    "phi is ~1e-8)", "V", "identity")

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
TABLE["gr_exponent_silbert"] = Published(
    "gr_exponent_silbert", "gamma in g(h) ~ h^-gamma near contact (maximum likelihood of the gap density)", 0.5,
    None, "3D monodisperse harmonic, Delta phi -> 0, gaps of every pair (rattlers included, as g(r) of all "
    "particles in Silbert 2006)", SILBERT_2006 + "; review Sec. 3.3 and Fig. 6", 0.04,
    "one hypothesis of two (the review's 1/2); +-0.04, under half the gap 0.087 to the mean-field value, so "
    "the two bands do not overlap", "V-q")
TABLE["gr_exponent_mean_field"] = Published(
    "gr_exponent_mean_field", "gamma in g(h) ~ h^-gamma near contact (maximum likelihood of the gap density)",
    GAMMA_MEAN_FIELD, None, "3D monodisperse harmonic, Delta phi -> 0, non-rattler gaps (rattlers removed, as in "
    "Charbonneau 2014)", CHARBONNEAU_2014, 0.04,
    "the other hypothesis (exact in infinite dimension, found in d = 2 and 3 by later work); +-0.04, the "
    "same band width as the other", "V-q")

ELLENBROEK_2006 = "W. G. Ellenbroek, E. Somfai, M. van Hecke, W. van Saarloos, PRL 97, 258001 (2006)"
ELLENBROEK_2009 = "W. G. Ellenbroek, M. van Hecke, W. van Saarloos, PRE 80, 061307 (2009)"
SILBERT_2005 = "L. E. Silbert, A. J. Liu, S. R. Nagel, PRL 95, 098301 (2005)"
_MODULI_TOL = ("+-0.05 on a scaling exponent with no published error: G ~ k Delta z is a scaling result")
_FIXED_CELL_REPORT = ("reported beside the relaxed-cell checks, not judged: at a fixed cell the bootstrap half-width of G "
                      "does not fall with packings (heavy tails from packings with G < 0; the accuracy_cost slope "
                      "of its half-width against CPU was +0.02), so no number of packings decides it")
_IDENTITY_TOL = ("an identity of the contact law (P = sum f r, K and affine G from k ~ delta^(alpha-2)) on a "
                 "fixed window: +-0.01, so only a bug or the window's own curvature can fail it")
for _a in (1.5, 2.0, 2.5):
    for _q, _v, _what in (("P", _a - 1.0, "P ~ Delta phi^(alpha-1)"), ("K", _a - 2.0, "K ~ Delta phi^(alpha-2)"),
                          ("G", _a - 1.5, "G ~ Delta phi^(alpha-3/2)"),
                          ("G_affine", _a - 2.0, "affine G ~ Delta phi^(alpha-2)")):
        _identity = _q != "G"
        TABLE[f"moduli_{_q}_exponent_a{_a:g}"] = Published(
            f"moduli_{_q}_exponent_a{_a:g}", f"exponent of {_what}, alpha = {_a:g}", _v, None,
            "2D bidisperse 1:1.4", OHERN_2003 + "; review Sec. 3.5.3, Fig. 10", 0.01 if _identity else 0.05,
            _IDENTITY_TOL if _identity else _FIXED_CELL_REPORT, "M", "consistency" if _identity else "report")
    TABLE[f"moduli_GK_dz_slope_a{_a:g}"] = Published(
        f"moduli_GK_dz_slope_a{_a:g}", f"slope of G/K against Delta z, alpha = {_a:g}", 1.0, None,
        "2D bidisperse 1:1.4", ELLENBROEK_2006 + "; review Eq. (13)", 0.05, _FIXED_CELL_REPORT, "V-q", "report")
DAGOIS_BOHY_2012 = "S. Dagois-Bohy, B. P. Tighe, J. Simon, S. Henkes, M. van Hecke, PRL 109, 095703 (2012)"
GOODRICH_2014 = "C. P. Goodrich, S. Dagois-Bohy, B. P. Tighe, M. van Hecke, A. J. Liu, S. R. Nagel, PRE 90, 022138 (2014)"
for _a in (1.5, 2.0, 2.5):
    _g, _k = (_a - 1.5) / (_a - 1.0), (_a - 2.0) / (_a - 1.0)
    TABLE[f"moduli_relaxed_G_pressure_exponent_a{_a:g}"] = Published(
        f"moduli_relaxed_G_pressure_exponent_a{_a:g}",
        f"exponent of G ~ p^((alpha-3/2)/(alpha-1)) on shear-stabilized packings, alpha = {_a:g}", _g, None,
        "2D bidisperse 1:1.4, relaxed cell at fixed pressure",
        DAGOIS_BOHY_2012 + "; " + GOODRICH_2014 + "; review Sec. 3.5.3 (G ~ Delta phi^(alpha-3/2), p ~ Delta phi^(alpha-1))",
        0.05, _MODULI_TOL, "M")
    TABLE[f"moduli_relaxed_K_pressure_exponent_a{_a:g}"] = Published(
        f"moduli_relaxed_K_pressure_exponent_a{_a:g}",
        f"exponent of K ~ p^((alpha-2)/(alpha-1)) on shear-stabilized packings, alpha = {_a:g}", _k, None,
        "2D bidisperse 1:1.4, relaxed cell at fixed pressure", OHERN_2003 + "; review Sec. 3.5.3",
        0.01, "+-0.01 as for an identity of the contact law at fixed z; not an identity here (z changes along the "
        "window: K ~ z k(delta), p ~ z f(delta)), so a published-kind comparison" if _a != 2.0 else _IDENTITY_TOL,
        "M", "published" if _a != 2.0 else "consistency")
    TABLE[f"moduli_relaxed_GK_dz_slope_a{_a:g}"] = Published(
        f"moduli_relaxed_GK_dz_slope_a{_a:g}", f"slope of G/K against Delta Z on shear-stabilized packings, alpha = {_a:g}",
        1.0, None, "2D bidisperse 1:1.4, relaxed cell", ELLENBROEK_2006 + "; review Eq. (13)", 0.05, _MODULI_TOL, "V-q")
    TABLE[f"moduli_relaxed_G_negative_count_a{_a:g}"] = Published(
        f"moduli_relaxed_G_negative_count_a{_a:g}",
        f"packings with a negative shear modulus in some direction (lowest eigenvalue of the shear block of B "
        f"below -1e-9 K), alpha = {_a:g}", 0.0, None, "shear-stabilized packings (relaxed cell)",
        DAGOIS_BOHY_2012 + " (an enthalpy minimum over the cell shape is stable to every shear)", 0.5,
        "an exact count: a minimum of H = U + P V over the cell has B >= 0 on every shear (the minimizer refuses "
        "any other state: a bug detector)", "V-q", "identity")
    TABLE[f"moduli_relaxed_isostatic_deficit_count_a{_a:g}"] = Published(
        f"moduli_relaxed_isostatic_deficit_count_a{_a:g}",
        f"shear-stabilized packings with fewer than d(N'-1) + d(d+1)/2 contacts, alpha = {_a:g}", 0.0, None,
        "shear-stabilized packings (relaxed cell)", DAGOIS_BOHY_2012 + "; " + GOODRICH_2014 +
        " (rigidity to every cell deformation needs d(d+1)/2 - 1 contacts beyond the fixed-cell d(N'-1)+1)", 0.5,
        "an exact count: a packing stable to every shear of its cell at fixed pressure has them", "V-q", "sanity")
TABLE["moduli_relaxed_G_collapse_exponent_a2"] = Published(
    "moduli_relaxed_G_collapse_exponent_a2",
    "beta in G = A p^beta + B / N over every size (finite-size collapse G N against p N^2), harmonic", 0.5, None,
    "2D bidisperse 1:1.4 harmonic discs, shear-stabilized", GOODRICH_2014 + " (G N a function of p N^2; G ~ p^(1/2) for p N^2 >> 1)",
    0.05, _MODULI_TOL, "M")
TABLE["moduli_relaxed_GK_collapse_slope_a2"] = Published(
    "moduli_relaxed_GK_collapse_slope_a2",
    "s in G/K = a Delta Z^s + c / N over every size (the finite-size form of G/K ~ Delta Z), harmonic", 1.0, None,
    "2D bidisperse 1:1.4 harmonic discs, shear-stabilized", ELLENBROEK_2006 + "; review Eq. (13); " + GOODRICH_2014
    + " (the finite-size floor G ~ 1/N)", 0.05, _MODULI_TOL, "V-q")
TABLE["p_alpha_relaxed_width_slope"] = Published(
    "p_alpha_relaxed_width_slope", "slope of the width w of the shear P(alpha) against Delta Z, shear-stabilized packings",
    1.0, None, "2D Hertzian discs, relaxed cell", ELLENBROEK_2009 + "; review Eq. (15)", 0.15,
    "the issue's +-0.15: w ~ u_par/u_perp ~ Delta z is a scaling argument, not a measured number", "M")
for _q, _v in (("u_par", 0.5), ("u_perp", -0.5)):
    TABLE[f"{_q}_shear_relaxed_dz_exponent"] = Published(
        f"{_q}_shear_relaxed_dz_exponent", f"exponent of the typical {_q} under shear against Delta Z, "
        "shear-stabilized packings", _v, None, "2D Hertzian discs, relaxed cell",
        ELLENBROEK_2006 + "; " + ELLENBROEK_2009 + "; review Sec. 3.5.4 (u_par ~ Delta z^(1/2), u_perp ~ Delta z^(-1/2))",
        0.10, "+-0.10: the +-0.05 of the Delta phi exponents (1/4) carried to Delta Z ~ Delta phi^(1/2)", "M")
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
    0.05, "floppy-like sliding puts the peak at pi/2; 0.05 rad is 1.5 histogram bins of width pi/91", "V-q",
    "identity")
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
    "reported: the review gives no error, only 'close to Delta phi^-0.3' and 'no simple scaling'; whether "
    "compression differs from shear is tested by u_perp_compression_shear_difference", "V-q", "report")
TABLE["u_perp_compression_shear_difference"] = Published(
    "u_perp_compression_shear_difference", "u_perp exponent under compression minus under shear",
    -0.05, None, "2D Hertzian discs, the same packings", ELLENBROEK_2009 + "; review Sec. 3.5.4 (-0.3 against -1/4)",
    0.025, "half the review's difference: the band [-0.075, -0.025] excludes 0, so a pass says compression "
    "differs from shear as the review states and a fail that it does not (or differs more)", "V-q")
TABLE["ci_cost_slope"] = Published(
    "ci_cost_slope", "slope of log(95 % half-width) against log(CPU s) as packings are added", -0.5, None,
    "any ensemble average with independent packings", "central limit theorem (standard error ~ n^(-1/2))",
    0.15, "four points from 4 to 32 packings, each half-width itself a bootstrap estimate; small "
    "ensembles (4 packings) understate it", "D", "diagnostic")

# --- soft ellipses (issue 15; review Sec. 5, Figs. 20, 22, 23). "aspect excess" eps = a/b - 1.
MAILMAN_2009 = "M. Mailman, C. F. Schreck, C. S. O'Hern, B. Chakraborty, PRL 102, 255501 (2009)"
SCHRECK_2010 = "C. F. Schreck, N. Xu, C. S. O'Hern, Soft Matter 6, 2960 (2010)"
DONEV_2004 = "A. Donev et al., Science 303, 990 (2004)"
ZERAVCIC_2009 = "Z. Zeravcic, N. Xu, A. J. Liu, S. R. Nagel, W. van Saarloos, EPL 87, 26001 (2009)"
HOY_SUMMARY = ("the phi_J maxima summarized by Rocks & Hoy (arXiv 2305.19990): a/b = 1.43 (Delaney 2005), 1.40 "
               "(Donev 2007), 1.30 (VanderWerf 2018), 1.45 (Rocks & Hoy 2023) at phi_J = 0.895, 0.8974, 0.891, 0.8917")
TABLE["ellipse_zj_onset_exponent"] = Published(
    "ellipse_zj_onset_exponent", "beta in z_J - z_iso^disc(N') ~ eps^beta at small eps (2D ellipses, P -> 0)", 0.5, None,
    "2D bidisperse 1:1.4 soft ellipses", MAILMAN_2009 + "; " + SCHRECK_2010 + "; " + DONEV_2004 + " (3D)", 0.1,
    "the issue's +-0.1: every study finds the square-root onset (V, summarized by Rocks & Hoy), none quotes an error",
    "V-q")
TABLE["ellipse_hypostatic_count"] = Published(
    "ellipse_hypostatic_count", "ellipse packings at or above the isostatic count 3N' - 2 + 1 contacts "
    "(z_J >= 6 - 2/N', the finite-N isostatic value)", 0.0,
    None, "2D soft ellipses, every eps > 0", "Donev, Connelly, Stillinger, Torquato PRE 75, 051304 (2007); "
    + MAILMAN_2009 + " (jammed ellipses are hypostatic)", 0.5,
    "an exact per-packing count: a stable frictionless ellipse packing near the sphere point has z < 6", "V", "sanity")
TABLE["ellipse_phi_j_peak_aspect"] = Published(
    "ellipse_phi_j_peak_aspect", "aspect excess eps = a/b - 1 at the maximum of phi_J(eps)", 0.375, None,
    "2D bidisperse 1:1.4 ellipses", HOY_SUMMARY, 0.075,
    "the spread of the published maxima, eps = 0.30-0.45: they depend on the protocol", "V")
TABLE["ellipse_phi_j_peak_height"] = Published(
    "ellipse_phi_j_peak_height", "phi_J at its maximum over eps", 0.8942, None, "2D bidisperse 1:1.4 ellipses",
    HOY_SUMMARY, 0.0032, "reported: the spread 0.891-0.8974 of the published maxima; at finite N phi_J lies lower "
    "(the discs' phi_J(N) - phi_J(inf) ~ N^(-1/2)), so the rise from the same code's disc value is reported with it",
    "V", "report")
TABLE["ellipse_band_edge_mismatch"] = Published(
    "ellipse_band_edge_mismatch", "packings whose spectrum has a band edge (consecutive frequencies a factor gap_ratio "
    "apart, lower half) at a mode count other than N'(6 - z)/2 - 1 (the quartic band's top: the rigidity matrix's "
    "floppy modes) or that plus N_c - 2N' + 1 (the rotational band's top; the translational band is the other 2N' - 2)",
    0.0, None, "2D soft ellipses", MAILMAN_2009 + " (quartic modes = missing contacts); " + ZERAVCIC_2009 +
    " (three bands); review Sec. 5 (which misprints the quartic count as (z - 6)/2)", 0.5,
    "an exact count per packing: 3N' - 2 - (N_c - 1) floppy modes of a backbone with one self-stress, N_c - 2N' + 1 "
    "rotational modes above them", "V-q", "sanity")
TABLE["ellipse_omega_s_exponent"] = Published(
    "ellipse_omega_s_exponent", "s in omega_s ~ eps^s, the rotational band's upper edge", 1.0, None,
    "soft ellipses / spheroids near the sphere point", ZERAVCIC_2009 + "; " + MAILMAN_2009, 0.1,
    "the issue's +-0.1: omega_s ~ eps is the lever-arm argument (k_rot ~ k eps^2), quoted without an error", "M?")
TABLE["ellipse_omega_s_pressure_slope"] = Published(
    "ellipse_omega_s_pressure_slope", "d log omega_s / d log p at fixed eps (insensitive to pressure)", 0.0, None,
    "soft ellipses", ZERAVCIC_2009, 0.05,
    "'insensitive' is not a number: +-0.05 is a tenth of the quartic band's p^(1/2) (the band the rotational "
    "one would follow if it moved with pressure). Judged since 2026-12-20; the allowance dates from when the "
    "check was only reported (a slope of 0.007 had been seen then)", "M?")
TABLE["ellipse_omega_star_dz_slope"] = Published(
    "ellipse_omega_star_dz_slope", "slope of log omega* of the translational band against log(z - z_iso^disc(N'))",
    1.0, None, "soft ellipses / spheroids", ZERAVCIC_2009 + " (omega* depends on z alone); "
    + SILBERT_2005 + " (omega* ~ Delta z for spheres)", 0.15,
    "a scaling statement without a published error; omega* by the half-plateau rule of review Fig. 8 on a coarse "
    "finite-N translational DOS", "V-q")
TABLE["ellipse_omega_star_equal_z"] = Published(
    "ellipse_omega_star_equal_z", "the largest |ln omega*(larger eps) - ln omega*(smaller eps)| of the translational band "
    "at equal z over the eps pairs whose z ranges over pressure overlap", 0.0, None, "soft ellipses / spheroids",
    ZERAVCIC_2009 + " (omega* depends on z alone)", 0.15,
    "no published error: +-0.15 in ln omega* (15 %), the allowance of the omega* slope checks; a dependence on eps "
    "at fixed z beyond it, in any pair, would contradict 'z alone'", "V-q")
TABLE["ellipse_omega_star_z_sign"] = Published(
    "ellipse_omega_star_z_sign", "eps whose d ln omega*/dz along pressure is <= 0 (interval: from those resolved below 0 "
    "to those not resolved above 0)", 0.0, None, "soft ellipses / spheroids",
    ZERAVCIC_2009 + " (the review, Sec. 5.3: omega* scales with z - z_iso(sphere), not with z - z_iso(ellipse))", 0.5,
    "a count: omega* ~ z - 4 rises with z at every eps, omega* ~ 6 - z would fall; 0 expected: it passes when every eps "
    "is resolved above 0 and fails when one is resolved below", "V-q")

# --- frictional discs (issue 16, review Sec. 4, Figs. 16-19 and the Appendix) ---
SILBERT_2002 = "L. E. Silbert, D. Ertas, G. S. Grest, T. C. Halsey, D. Levine, PRE 65, 031304 (2002)"
SOMFAI_2007 = "E. Somfai, M. van Hecke, W. G. Ellenbroek, K. Shundyak, W. van Saarloos, PRE 75, 020301 (2007)"
SHUNDYAK_2007 = "K. Shundyak, M. van Hecke, W. van Saarloos, PRE 75, 010301 (2007)"
HENKES_2010 = "S. Henkes, M. van Hecke, W. van Saarloos, EPL 90, 14003 (2010)"
MCNAMARA_2004 = "S. McNamara, H. Herrmann, PRE 70, 061303 (2004)"
TABLE["friction_zj_small_mu"] = Published(
    "friction_zj_small_mu", "z_J(mu = 1e-3) - z_c(mu = 0), both from P -> 0 with the same code, N and protocol", 0.0,
    None, "2D frictional discs", SILBERT_2002 + "; " + SOMFAI_2007 + " (z_J(mu) is smooth at mu -> 0)", 0.05,
    "the issue's allowance: a smooth limit means z_J(1e-3) lies within 0.05 of the frictionless z_c", "M")
TABLE["friction_zj_large_mu"] = Published(
    "friction_zj_large_mu", "z_J at mu = 1e3 (P -> 0)", 3.0, None, "2D frictional discs",
    SOMFAI_2007 + "; " + SHUNDYAK_2007 + " (z_J -> d + 1 for mu -> infinity)", 0.1,
    "the issue's allowance +-0.1 around the counting limit d + 1 = 3", "M")
TABLE["friction_zj_increases"] = Published(
    "friction_zj_increases", "adjacent mu pairs (increasing mu) where z_J rises beyond both 95 % intervals", 0.0, None,
    "2D frictional discs", SILBERT_2002 + "; " + SOMFAI_2007 + " (z_J decreases monotonically with mu)", 0.5,
    "a count: zero rises allowed", "M", "sanity")
TABLE["friction_phij_increases"] = Published(
    "friction_phij_increases", "adjacent mu pairs (increasing mu) where phi_J rises beyond both 95 % intervals", 0.0,
    None, "2D frictional discs", SILBERT_2002 + "; " + SOMFAI_2007 + " (phi_J decreases with mu)", 0.5,
    "a count: zero rises allowed", "M", "sanity")
TABLE["friction_gi_violations"] = Published(
    "friction_gi_violations", "static packings with 2 N_c - N_m < 3 N' - 1 (more sliding contacts than a stable "
    "backbone under pressure can carry: n_m > z - 3 up to the finite-N terms)", 0.0, None, "2D frictional discs",
    MCNAMARA_2004 + "; " + SHUNDYAK_2007, 0.5,
    "an exact inequality per packing: force and torque balance of N' discs (3N' - 2 independent equations) and one "
    "self-stress need at least 3N' - 1 free contact-force components", "V", "sanity")
TABLE["friction_gi_distance"] = Published(
    "friction_gi_distance", "P -> 0 limit of (z - 3) - n_m (d_0 of d_0 + c P^beta), mu = the figure's reference", 0.0,
    None, "2D frictional discs", SHUNDYAK_2007 + " (slowly compressed packings approach n_m = z - 3 as P -> 0)", 0.1,
    "the line itself as the target (+-0.1, about six contacts per 128 discs): how close a protocol's packings come "
    "depends on how they are made (review Sec. 4), so a miss is a statement about the protocol", "M")
TABLE["friction_gi_distance_slow"] = Published(
    "friction_gi_distance_slow", "P -> 0 limit of (z - 3) - n_m of the slow preparation (compression steps ten "
    "times smaller, the same seeds), mu = the figure's reference", 0.0, None, "2D frictional discs",
    SHUNDYAK_2007 + " (slowly compressed packings approach n_m = z - 3 as P -> 0)", 0.1,
    "the line itself as the target (+-0.1, about six contacts per 128 discs), compared like with like: the claim is "
    "about slowly compressed packings", "M")
TABLE["friction_gi_distance_fast"] = Published(
    "friction_gi_distance_fast", "P -> 0 limit of (z - 3) - n_m of the workflow's compression (d_0 of d_0 + c P^beta)",
    0.0, None, "2D frictional discs", SHUNDYAK_2007, 0.1,
    "reported beside the slow preparation's (friction_gi_distance_slow): the published approach to the line is a "
    "property of slowly compressed packings, which this protocol's steps of 2e-3 are not", "M", "report")
TABLE["friction_gi_slow_shift"] = Published(
    "friction_gi_slow_shift", "d_0 of the workflow's compression minus d_0 of the slow preparation, paired seeds", 0.0,
    None, "2D frictional discs", SHUNDYAK_2007, 0.1, "reported: how much of the distance the preparation makes", "M",
    "report")
TABLE["friction_self_stress_missing"] = Published(
    "friction_self_stress_missing", "static packings whose measured contact forces (f_n, f_t) are not a self-stress of "
    "the frictional equilibrium matrix (3N' force and torque rows by 2 N_c columns): |A f| / |f| > 1e-6", 0.0, None,
    "2D frictional discs", "review Appendix, Table 1 (the counting of force unknowns and balance equations)", 0.5,
    "an exact property: the contact forces of a static packing balance on every disc at zero external load "
    "(implied by the static criterion: a bug detector)", "V", "identity")
TABLE["friction_zj_isostatic_bound"] = Published(
    "friction_zj_isostatic_bound", "mu whose z_J interval lies wholly below the finite-N' isostatic count (2(2N' - 1)/N' "
    "frictionless, (3N' - 1)/N' frictional)", 0.0, None, "2D frictional discs",
    GOODRICH_2012 + " (the isostatic count at finite N')", 0.5,
    "a count: no static packing lies below its isostatic count, so an extrapolated z_J that does is an artefact of the "
    "fit form", "V", "sanity")
TABLE["friction_snapshot_z"] = Published(
    "friction_snapshot_z", "z of the snapshot packing (mu = 10, lowest pressure)", 3.0, None, "2D frictional discs",
    SOMFAI_2007 + " (z_J -> d + 1 at large mu)", 0.1, "reported beside d + 1: one packing, no interval", "M", "report")
TABLE["friction_dz_exponent_hertz"] = Published(
    "friction_dz_exponent_hertz", "beta in z - z_J ~ P^beta, Hertz-Mindlin contacts", 1.0 / 3.0, None,
    "2D frictional discs, Hertzian normal force", SOMFAI_2007 + "; review Fig. 17b", 0.05,
    "the issue's +-0.05 (Hertz: z - z_J ~ Delta phi^(1/2), P ~ Delta phi^(3/2))", "M")
TABLE["friction_dz_exponent_linear"] = Published(
    "friction_dz_exponent_linear", "beta in z - z_J ~ P^beta, linear normal contacts", 0.5, None,
    "2D frictional discs, linear normal force", SOMFAI_2007 + " (Hooke contacts: P ~ Delta phi)", 0.05,
    "the same allowance as for Hertz; with P ~ Delta phi the exponent is 1/2 (methods note A1)", "M")
TABLE["friction_omega_star_elastic"] = Published(
    "friction_omega_star_elastic", "slope of log omega* against log(z - 3), mobilized contacts elastic", 1.0, None,
    "2D frictional discs", SOMFAI_2007 + "; " + HENKES_2010, 0.15,
    "the issue's +-0.15 for a linear scaling without a published error", "M")
TABLE["friction_omega_star_slipping"] = Published(
    "friction_omega_star_slipping", "slope of log omega* against log((z - 3) - n_m), mobilized contacts slipping",
    1.0, None, "2D frictional discs", HENKES_2010, 0.15,
    "the issue's +-0.15: omega* linear in the distance to the generalized isostaticity line", "V-q")
TABLE["friction_g_over_k_exponent"] = Published(
    "friction_g_over_k_exponent", "slope of log(G/K) against log(z - 3), mobilized contacts elastic", 1.0, None,
    "2D frictional discs", SOMFAI_2007 + "; review Fig. 19", 0.15,
    "the issue's +-0.15 for a linear relation without a published error", "M")
TABLE["friction_snapshot_static"] = Published(
    "friction_snapshot_static", "criteria the snapshot packing fails (target pressure reached; static: forces, "
    "torques, kinetic energy, Coulomb cones)", 0.0, None, "2D frictional discs, mu = 10",
    "review Fig. 16 (a static frictional packing)", 0.5, "a count: the packing drawn must be static (the protocol "
    "accepts no other: a bug detector)", "V", "identity")
TABLE["friction_mobilization_gap"] = Published(
    "friction_mobilization_gap", "fraction of contacts with 1e-9 < 1 - |f_t|/(mu f_n) < 1e-3 (between the fully "
    "mobilized peak and the elastic contacts)", 0.0, None, "2D frictional discs",
    SHUNDYAK_2007 + " (the distribution of xi has a delta peak at 1, apart from the rest)", 0.05,
    "reported: whether the mobilized contacts stand apart depends on how the last relaxation unloads them", "M",
    "report")
