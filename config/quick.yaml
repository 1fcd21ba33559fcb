# Quick scale: every figure in minutes on 2 cores (CI runs this).
scale: quick
tol: 1.0e-12
n_boot: 1000
# packings per ensemble job; chunks are canonical (seeds [k*C, (k+1)*C)) so every figure that
# asks for a (system, alpha, N) ensemble shares the same files; requests round up to whole chunks
chunk_work: 4096          # C(N) = clip(chunk_work // N, 4, 100)
ellipse_chunk_work: 256   # ellipse chunks: clip(ellipse_chunk_work // N, 4, 100) (the walk with rotations costs ~10x)
prelax_chunk_divisor: {64: 2, 128: 2}   # N -> k: relaxed-cell chunks of C(N) / k packings, cut from the phi_c chunk holding their seeds (the collapse's small sizes)
# phi_c protocols (jamrepro.protocols.jamming.PhiCProtocol): every figure's ensembles use
# phi_c_protocol; phic_protocols compares the named ones on the same seeds.  Names appear in paths.
phi_c_protocol: ohern
rejam_unjammed: true      # a Delta phi rung that unjams is re-jammed with its own phi_c (O'Hern's walk from it, then the same Delta phi): the third selection rule of the ladder fits (issue 27); O'Hern-walk ensembles only
phi_c_protocols:
  ohern:             {name: ohern}                                  # O'Hern 2003: from phi = 0.80 (2D) / 0.60 (3D) in 1e-3 steps halved at reversals
  quench_decompress: {name: quench_decompress}                      # the protocol before issue 13: quench at 0.86 / 0.66, then decompress
  quench0.84:        {name: quench_decompress, phi_start: 0.84}     # quenches from other phi (2D; 0.84 is near jamming at these N)
  quench0.90:        {name: quench_decompress, phi_start: 0.90}
  ohern_cycle:       {name: ohern, cycle_depth: 0.04}               # one decompress-recompress cycle: band -> phi_band - 0.04 -> O'Hern walk
systems:
  2d-bi:   {dim: 2, size_distribution: bidisperse}
  3d-mono: {dim: 3, size_distribution: monodisperse}
phic_protocols:           # review Sec. 3.1 footnote: does history matter for frictionless spheres?
  system: 2d-bi
  alpha: 2.0
  packings: {64: 64, 256: 16}    # N -> seeds, the same seeds for every protocol (halved at N = 128, 256 on 2026-12-18: the CI machine had become 1.5x slower; N = 128 at paper scale only since 2026-12-20)
  protocols: [ohern, quench_decompress, quench0.84]   # ohern_cycle (a sanity check, exactly reversible) at paper scale only since 2026-12-20 (CI budget); quench0.90 too, the same day (37 CPU s: the friction figures)
  reference: ohern        # each other protocol is compared with it seed by seed
  shift_extrapolation:     # the shift's N -> infinity limit (a report): shift(N) = shift_inf + b N^(-1/(d nu))
    nu: 0.71
    nu_alternatives: [0.63, 0.79]   # O'Hern's nu -+ its error: the finite-size exponent's systematic
    reason: "each protocol's phi_c(N) approaches its limit as N^(-1/(d nu)) (O'Hern 2003, nu = 0.71 +- 0.08), so their difference does too at leading order; two sizes determine the two parameters exactly (quick), three over-determine them (paper)"
  delta_phi: [1.0e-2, 1.0e-1]
phic_width:
  n_min: {2d-bi: 32, 3d-mono: 64}   # fits use N >= n_min (reason below)
  q6_max: 0.2             # 3D packings with global Q6 above it are crystallites, screened out and counted
  window_reason: "2D: bidisperse 1:1.4 discs do not crystallize at N >= 32, and an N = 16 box is under five large diameters wide; 3D: N < 64 monodisperse boxes crystallize often. Q6 > 0.2: between random packings and fcc (0.575) / hcp (0.485). Measured after it was set: random packings give a median Q6 of 0.13 at N = 64 and 0.10 at N = 128, so at N = 64 the cut also takes the tail of the random distribution (kept, not tuned)"
  alternative_windows:    # the measured systematic of Omega and phi*: the largest shift over these
    - {n_min: {2d-bi: 64, 3d-mono: 128}, reason: "the smallest fitted size left out (corrections to scaling fall with N)"}
    - {n_max: {2d-bi: 128, 3d-mono: 256}, reason: "the largest size left out (the fewest packings)"}
  alpha: 2.0
  packings:               # N -> packings per size
    2d-bi:   {16: 100, 32: 200, 64: 128, 128: 64, 256: 32}   # N = 16 is below n_min (plotted, not fitted): 400 -> 100 on 2026-12-20 (CI budget); N = 32 ... 256 from 300, 200, 128, 64 the same day (CI budget, the friction figures: 118 CPU s)
    3d-mono: {64: 64, 128: 32, 256: 16, 512: 8}   # N < 64 crystallizes often (monodisperse); halved on 2026-12-20 (CI budget)
dz_sqrt:
  alphas: [2.0, 2.5]
  systems:
    2d-bi:   {n: 256, packings: 16}
    3d-mono: {n: 256, packings: 16, alphas: [2.0]}   # 3D Hertzian at paper scale only (CI budget: 450 CPU s here)
  # 1.5e-3 ... 7e-3: five points (2e-3 ... 1e-2) in the window Delta phi N^2 >= 100 ... 1e-2 at N = 256
  delta_phi: [1.0e-6, 3.0e-6, 1.0e-5, 3.0e-5, 1.0e-4, 3.0e-4, 1.0e-3, 1.5e-3, 2.0e-3, 3.0e-3, 5.0e-3, 7.0e-3, 1.0e-2, 3.0e-2, 1.0e-1]
  min_dphi_n2: 100.0      # pre-registered window (issue 13), reason below
  max_dphi: 1.0e-2
  ohern_max_dphi: 0.1     # O'Hern's z_0 estimator z = z_c + z_0 Delta phi^(1/2): from Delta phi N^2 >= min_dphi_n2 up to here (reason below)
  window_reason: "Delta phi N^2 >= 100: bulk scaling needs Delta phi N^2 >> 1 (Goodrich 2012); Delta phi <= 1e-2: above it the pressure-Delta phi relation itself curves; O'Hern's z_0 up to Delta phi = 0.1, O'Hern 2003's own range (z_c free absorbs the finite-size offset; registered in the config on 2026-12-21, a module constant since issue 27)"
  alternative_windows:    # the measured systematic: the largest shift of an exponent over these
    - {min_dphi_n2: 30.0, max_dphi: 1.0e-2, reason: "a factor ~3 lower, into the finite-size crossover"}
    - {min_dphi_n2: 300.0, max_dphi: 1.0e-2, reason: "a factor ~3 deeper into the bulk"}
    - {min_dphi_n2: 100.0, max_dphi: 3.0e-3, reason: "half a decade less at the upper end"}
    - {min_dphi_n2: 100.0, max_dphi: 3.0e-2, reason: "half a decade more, into the curvature of P(Delta phi)"}
  collapse:               # Goodrich-Liu-Nagel finite-size collapse over sizes (the dz_collapse_exponent check)
    system: 2d-bi
    alpha: 2.0
    packings: {64: 32, 128: 32, 256: 32, 1024: 16}   # N = 1024 (16 seeds down to Delta phi = 1e-6): where the paper record's hypostatic saddles sat (issue 27), so CI can see that class of defect
    max_dphi: 1.0e-2
    fit_min_dphi_n2: 10.0   # lower end of the fit with the finite-size correction (dz_collapse_fit_exponent)
    window_reason: "all Delta phi N^2 (the crossover is what the collapse tests) up to Delta phi = 1e-2, where P(Delta phi) curves; the fit N' Delta Z = A N' Delta phi^beta + B is the bulk law with its first finite-size correction, an expansion about large Delta phi N^2, so it starts at Delta phi N^2 = 10, a decade above the crossover at ~1 (set after a fit over every Delta phi N^2 gave beta = 0.77 with B pinned at 0: the expansion does not hold through the crossover)"
    alternative_windows:
      - {max_dphi: 3.0e-3, reason: "half a decade less at the upper end"}
      - {max_dphi: 3.0e-2, reason: "half a decade more"}
      - {max_dphi: 1.0e-2, fit_min_dphi_n2: 3.0, reason: "the fit's lower end a factor ~3 lower, into the crossover"}
      - {max_dphi: 1.0e-2, fit_min_dphi_n2: 30.0, reason: "the fit's lower end a factor ~3 higher"}
gr_divergence:
  h_star_factor: 10.0     # the window's lower end in units of h* (reason below)
  window_reason: "h from 10 h* (h*: the gap below which a packing holds one gap on average, measured per ensemble and gap set; below a few h* the count is finite-N discreteness) to h_max = 1e-2 (above, the tail merges into the first-shell background); h_min is the anchor of the alternatives, which move the lower end by their ratio to it (the factor 10 registered in the config on 2026-12-21, a module constant since issue 27)"
  alternative_windows:    # the measured systematic of gamma: the largest shift over these (every system)
    - {h_min: 3.0e-7, h_max: 1.0e-2, reason: "lower end half a decade lower (3 h*, into the discreteness)"}
    - {h_min: 3.0e-6, h_max: 1.0e-2, reason: "lower end half a decade higher (30 h*)"}
    - {h_min: 1.0e-6, h_max: 3.0e-3, reason: "upper end half a decade lower, further from the first shell"}
    - {h_min: 1.0e-6, h_max: 3.0e-2, reason: "upper end half a decade higher, into the first shell"}
  systems:
    3d-mono: {n: 256, packings: 16, h_min: 1.0e-6, h_max: 1.0e-2}
    2d-bi:   {n: 256, packings: 16, h_min: 1.0e-6, h_max: 1.0e-2}
  delta_phi: [1.0e-4, 1.0e-6, 1.0e-8]
dos:
  window_reason: "Delta phi N^2 >= 100: bulk scaling of omega* needs Delta phi N^2 >> 1 (Goodrich 2012); Delta phi <= 0.1: the ladder's end"
  alternative_windows:    # the measured systematic of the published-kind slopes: the largest shift over these
    - {min_dphi_n2: 30.0, max_dphi: 0.1, reason: "a factor ~3 lower, into the finite-size crossover"}
    - {min_dphi_n2: 300.0, max_dphi: 0.1, reason: "a factor ~3 deeper into the bulk"}
    - {min_dphi_n2: 100.0, max_dphi: 3.0e-2, reason: "half a decade less at the upper end"}
  systems:
    3d-mono: {n: 256, packings: 16}
  delta_phi: [1.0e-8, 1.0e-6, 3.0e-6, 1.0e-5, 3.0e-5, 1.0e-4, 3.0e-4, 1.0e-3, 3.0e-3, 1.0e-2, 3.0e-2, 1.0e-1]
  omega_range: [1.0e-3, 10.0]
  bins_per_decade: 8
  min_dphi_n2: 100.0
  max_dphi: 0.1
moduli:
  window_reason: "G, G/K: Delta phi N^2 >= 100 (bulk, Goodrich 2012) to 0.1; P, K, G_affine: smallest Delta phi to 1e-3. They are identities of the contact law tested at +-0.01: a correction K = K_0 (1 + c Delta phi) tilts the log-log slope by about c Delta phi_max, so the window must end where c Delta phi_max << 0.01 (up to 1e-2 the harmonic K picked up 0.017, issue 13)"
  alternative_windows:    # the measured systematic of the published-kind slopes: the largest shift over these
    - {min_dphi_n2: 30.0, max_dphi: 0.1, reason: "a factor ~3 lower, into the finite-size crossover"}
    - {min_dphi_n2: 300.0, max_dphi: 0.1, reason: "a factor ~3 deeper into the bulk"}
    - {min_dphi_n2: 100.0, max_dphi: 3.0e-2, reason: "half a decade less at the upper end"}
  # alpha = 3/2 at paper scale only: a 2D N = 256 Hernian ladder costs ~74 CPU s per packing here
  # (2026-12-20), and 5 of 8 quick packings unjammed at some Delta phi in 1e-3 ... 7e-3 (README)
  alphas: [2.0, 2.5]
  systems:
    2d-bi: {n: 256, packings: 32, packings_alpha: {2.5: 16}}   # Hertzian 32 -> 16 on 2026-12-21 (CI budget, issue 27: the fixed-cell G and G/K are reports now, and the Hertzian ladder's second chunk cost 240 CPU s)
  # extra points between 1e-3 and 1e-2, where the two fit windows meet at N = 256
  delta_phi: [1.0e-6, 1.0e-5, 1.0e-4, 1.0e-3, 1.5e-3, 2.0e-3, 3.0e-3, 5.0e-3, 7.0e-3, 1.0e-2, 3.0e-2, 1.0e-1]
  min_dphi_n2: 100.0
  max_dphi: 0.1           # G, G/K: bulk window Delta phi N^2 >= min_dphi_n2 up to here
  affine_max_dphi: 0.001  # P, K, G_affine: smallest Delta phi up to here (reason below)
  relaxed:                # shear-stabilized packings: relaxed cell at fixed pressure (issue 14)
    system: 2d-bi
    n: 256                  # the main fits; the collapse uses every size below
    packings: 16
    alphas: [2.0, 2.5]
    pressure: [1.0e-6, 3.0e-6, 1.0e-5, 3.0e-5, 1.0e-4, 3.0e-4, 1.0e-3, 3.0e-3, 1.0e-2]   # two per decade
    min_dz_n: 20.0
    max_pressure: 1.0e-3
    affine_max_pressure: [3.0e-4, 3.0e-5]   # per alpha (reason below)
    window_reason: "N' Delta Z >= 20: a decade above the crossover of Goodrich 2012's collapse (N' Delta Z ~ 2 at Delta phi N^2 ~ 1), the counterpart of Delta phi N^2 >= 100 of the fixed-cell fits (N' Delta Z ~ (Delta phi N^2)^(1/2)); p <= 1e-3 (Delta Z <~ 0.2), inside the asymptotic regime: at the ladder's top p = 1e-2 the pre-stress is no longer small (P/G = 0.17 harmonic, 0.40 Hertzian), so O(p) terms tilt the slopes (moved from 1e-2 on 2026-12-21 by issue 27, whose reanalysis of the quick data had seen the 1e-2 fits). K: p <= 3e-4 (alpha = 2) and 3e-5 (alpha = 5/2), about the fixed-cell identity window Delta phi <= 1e-3 (p ~ 0.3 Delta phi for harmonic discs, p ~ Delta phi^(3/2) for Hertzian ones), where corrections of relative order Delta phi stay below the +-0.01 band. Disclosed: the Hertzian end was first 3e-4 too, which reaches Delta phi ~ 1.5e-2 (z 4.04 -> 4.35) and gave 0.349 against 1/3; it was lowered after that run to where its own reason puts it"
    alternative_windows:  # the measured systematic of G, G/K: the largest shift over these
      - {min_dz_n: 10.0, max_pressure: 1.0e-3, reason: "a factor 2 lower in N' Delta Z, toward the crossover (p <= 1e-3)"}
      - {min_dz_n: 40.0, max_pressure: 1.0e-3, reason: "a factor 2 deeper into the bulk (p <= 1e-3)"}
      - {min_dz_n: 20.0, max_pressure: 3.0e-3, reason: "half a decade more at the upper end, where P/G reaches ~0.1"}
    collapse:
      alpha: 2.0
      packings: {64: 32, 128: 16, 256: 16}   # whole relaxed-cell chunks (prelax_chunk_divisor); 64 and 32 at N = 64, 128 until 2026-12-20 (CI budget)
      min_pn2: 3.0
      window_reason: "p N^2 >= 3: about Delta phi N^2 >= 10 (p ~ 0.3 Delta phi for harmonic discs), where the fit of Delta Z with its first finite-size correction starts (dz_sqrt.collapse); the form N G = A N p^beta + B is the bulk law plus the leading correction, an expansion about large p N^2"
      alternative_windows:
        - {min_pn2: 1.0, reason: "a factor 3 lower, into the crossover"}
        - {min_pn2: 10.0, reason: "a factor 3 higher"}
p_alpha:
  window_reason: "u_par, u_perp and the width: Delta phi N^2 >= 100 (bulk, Goodrich 2012) to 0.1"
  alternative_windows:    # the measured systematic of the published-kind slopes: the largest shift over these
    - {min_dphi_n2: 30.0, max_dphi: 0.1, reason: "a factor ~3 lower, into the finite-size crossover"}
    - {min_dphi_n2: 300.0, max_dphi: 0.1, reason: "a factor ~3 deeper into the bulk"}
    - {min_dphi_n2: 100.0, max_dphi: 3.0e-2, reason: "half a decade less at the upper end"}
  alpha: 2.5
  systems:
    2d-bi: {n: 256, packings: 16}
  delta_phi: [1.0e-5, 1.0e-4, 1.0e-3, 3.0e-3, 1.0e-2, 3.0e-2, 1.0e-1, 0.5]   # 0.5 gives z ~ 6
  z_show: [6.0, 4.5, 4.1]
  min_dphi_n2: 100.0
  max_dphi: 0.1
  relaxed:                # the same observables on shear-stabilized packings (the moduli figure's Hertzian ones)
    system: 2d-bi
    n: 256
    packings: 16
    pressure: [1.0e-6, 3.0e-6, 1.0e-5, 3.0e-5, 1.0e-4, 3.0e-4, 1.0e-3, 3.0e-3, 1.0e-2]
    min_dz_n: 20.0
    max_pressure: 1.0e-3
    window_reason: "N' Delta Z >= 20 (the counterpart of Delta phi N^2 >= 100, see moduli.relaxed) to p = 1e-3 (Delta Z <~ 0.2), inside the asymptotic regime: at p = 1e-2 P/G is 0.40 for Hertzian discs (moved from the ladder's top 1e-2 on 2026-12-21 by issue 27, whose reanalysis of the quick data had seen the 1e-2 fits)"
    alternative_windows:  # the measured systematic of the slopes: the largest shift over these
      - {min_dz_n: 10.0, max_pressure: 1.0e-3, reason: "a factor 2 lower in N' Delta Z, toward the crossover (p <= 1e-3)"}
      - {min_dz_n: 40.0, max_pressure: 1.0e-3, reason: "a factor 2 deeper into the bulk (p <= 1e-3)"}
      - {min_dz_n: 20.0, max_pressure: 3.0e-3, reason: "half a decade more at the upper end, where P/G reaches ~0.2"}
accuracy_cost:            # knobs turned one at a time on the workflow's own ensembles
  n_boot: 400             # 1000 -> 400 on 2026-12-20 (CI budget: the job is the workflow's last, 69 s): a 95 % half-width to ~5 %
  dz:
    system: 2d-bi
    alpha: 2.0
    n: 256
    packings: [4, 8, 16, 32]
    sizes: [64, 128, 256]
    size_packings: 32
    min_delta_phi: [5.0e-3, 3.0e-3, 2.0e-3, 1.0e-3]   # the dz window ends at 1e-2: each keeps >= 3 points
    tols: [1.0e-4, 1.0e-6, 1.0e-9]
    tol_packings: 16
  phic:
    system: 2d-bi
    fractions: [0.125, 0.25, 0.5, 1.0]
    n_max: [64, 128, 256]
  moduli:
    system: 2d-bi
    alpha: 2.5
    packings: [4, 8, 16]   # up to the Hertzian moduli ensemble's 16 (32 until 2026-12-21)
ellipse_z_phi:            # soft ellipses (issue 15, review Sec. 5, Fig. 20): phi_J and z_J near P -> 0 against a/b - 1
  system: 2d-bi           # size classes: minor semi-axes = the 2d-bi disc radii (0.5, 0.7), 50:50
  n: 64                   # quick: the O'Hern walk with rotations costs 2-15 s per packing at N = 64 (soft rotations at small eps)
  packings: 4
  aspect_excess: [0.0, 0.01, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.35, 0.45, 0.7, 1.0, 1.5]   # 0.15, 0.35 added 2026-12-21 for the peak fit (issue 27; the paper's 0.25, 0.55 too, beyond the CI budget)
  peak_fit:               # the phi_J maximum: a smooth fit over the peak's neighbourhood, not a 3-point parabola
    eps_min: 0.1
    eps_max: 1.0
    degree: 3
    degree_alternatives: [2, 4]
    reason: "phi_J(eps) rises from the discs, peaks near eps = 0.3-0.45 in the published packings (the spread the check's band holds) and falls toward eps = 1: a cubic in eps over [0.1, 1] (eight eps at quick scale, ten at paper scale) has room for the asymmetric peak without following the noise of single eps; quadratic and quartic as the estimator's systematic. Disclosed: the 3-point parabola it replaces had given 0.51 [0.36, 0.61] before this was written"
  onset_min: 0.0          # z_J - z_iso^disc(N') ~ eps^beta over onset_min < eps <= onset_max
  onset_max: 0.1
  window_reason: "eps <= 0.1: the square-root onset is the leading term of an expansion about the disc point (Mailman 2009; Schreck, Xu, O'Hern 2010 find it for a/b - 1 << 1; z_J reaches its plateau 5.5-5.8 by eps ~ 0.5); Delta Z over the disc count 2(2N'-1)/N' of the same N' so that eps -> 0 gives 0 at finite N. The phi_J maximum: a parabola through the largest mean phi_J and its two neighbours in eps. Disclosed: three single packings (eps = 0.02, 0.1, 0.5, N = 64 and 128) had been looked at to time the walk before this was written"
  alternative_windows:    # the measured systematic of beta: the largest shift over these
    - {onset_min: 0.0, onset_max: 0.05, reason: "the upper end halved, deeper in the expansion"}
    - {onset_min: 0.0, onset_max: 0.2, reason: "the upper end doubled, toward the plateau"}
    - {onset_min: 0.015, onset_max: 0.1, reason: "the smallest eps left out (the softest rotations, the slowest walk)"}
ellipse_bands:            # soft ellipses (review Figs. 22-23): the three bands of the DOS, coloured by rotational weight
  system: 2d-bi
  n: 64
  packings: 4             # the first seeds of ellipse_z_phi's phi_c chunks, brought to each pressure
  aspect_excess: [0.02, 0.05, 0.1, 0.2, 0.45]
  pressure: [1.0e-5, 1.0e-4, 1.0e-3]
  equal_z_pressure: [3.0e-3, 1.0e-2]   # higher pressures for the equal-z comparison of omega* only (z at small eps reaches the z of larger eps; issue 27)
  gap_ratio: 2.0          # a band edge: consecutive frequencies differ by at least this factor (scale free)
  omega_range: [1.0e-3, 10.0]
  bins_per_decade: 8
  omega_s_pressure: 1.0e-4   # the pressure of the omega_s ~ eps fit (the others: its pressure dependence)
  omega_s_min: 0.0        # omega_s ~ eps^s over omega_s_min < eps <= omega_s_max
  omega_s_max: 0.2
  window_reason: "omega_s ~ eps is the lever-arm argument to first order in eps (the normal misses the centre by ~ eps b; Zeravcic 2009): eps <= 0.2, below the plateau of z_J; omega_s is the frequency of the last rotational-band mode, counted from the quartic band's top by the exact count N_c - 2N' + 1. omega* (the translational band's half-plateau, review Fig. 8 rule) is fitted against Delta Z = z - z_iso^disc(N') over every (eps, pressure); band counts are judged where a gap of gap_ratio separates the band"
  alternative_windows:
    - {omega_s_min: 0.0, omega_s_max: 0.1, reason: "the upper end halved"}
    - {omega_s_min: 0.0, omega_s_max: 0.45, reason: "up to the largest eps, where the bands merge"}
    - {omega_s_min: 0.03, omega_s_max: 0.2, reason: "the smallest eps left out"}
friction:                 # frictional discs (issue 16, review Sec. 4): one ensemble per (alpha, mu), made once and shared by the four friction figures
  system: 2d-bi
  n: 128                  # quick: a compression through the ladder costs 2-20 s per seed at N = 128 (Hertz); N = 512 at paper scale
  packings: 6             # seeds per (alpha, mu), the same seeds for every mu (paired bootstraps); 4 -> 3 on 2026-12-20 (CI budget); 3 -> 6 on 2026-12-21 (issue 27.6: z_J(mu -> 0), the GI distance and the slipping omega* looked cheap to decide: 4.5, 9.5 and 10.5 seeds by their 3-seed half-widths, ~40 CPU s per seed for the eight ensembles; 12 did not fit the CI budget, 9 left the workflow 5 s inside its 30-minute test timeout)
  pressure: [1.0e-5, 3.16e-5, 1.0e-4, 1.0e-3]   # visited in this order by one compression per seed (3.16e-4 left out: CI budget)
  alpha: 2.5              # Hertz-Mindlin (F_n ~ delta^(3/2), k_t / k_n = 2(1 - nu)/(2 - nu), nu = 1/4)
  mu: [0.0, 0.001, 0.1, 1.0, 10.0, 1000.0]
  linear_alpha: 2.0       # linear normal law: z - z_J ~ P^(1/2) (methods note A1)
  linear_mu: [0.0, 1.0]
  compression: {phi_start: 0.7, max_step: 0.002, p_rtol: 0.05, max_target_steps: 500000}   # protocols.frictional.CompressionProtocol; max_target_steps: FIRE steps per target before it is recorded unreached (quick: 5e5, ~6 s at N = 128 (CI budget); the reached quick targets took at most 4.0e5 on 2026-12-20, a creeping target at mu >= 10 ran 3e6 steps and was not reached either)
  slow:                   # the slow preparation of the same seeds (issue 27): generalized_isostaticity compares its P -> 0 distance to n_m = z - 3 like with like (Shundyak 2007: slowly compressed packings)
    mu: [0.1]
    packings: 3
    compression: {phi_start: 0.7, max_step: 0.0002, p_rtol: 0.05, max_target_steps: 5000000}   # ten times smaller compression steps; ten times the FIRE budget per target
friction_chunk_work: 384  # frictional chunks: clip(friction_chunk_work // N, 1, 100) seeds (quick: 3 seeds per chunk, four chunks per ensemble)
friction_zc:              # review Fig. 17a: z_J(mu), phi_J(mu) from P -> 0
  fit_max_pressure: 1.0e-3
  small_mu: 0.001
  large_mu: 1000.0
  window_reason: "Delta Z_mu = z - z_iso(N') = A P^beta + B/N' (one beta for every mu; the law's 1/3 Hertz, 1/2 linear as the estimator alternative) is the leading term near P = 0 with its finite-size offset (Somfai 2007 fit P = 1e-6 ... 1e-2; the form after Goodrich 2012's collapse, adopted 2026-12-21 because z = z_J + c P^(1/3) put z_J below the isostatic count at three mu); the quick ladder stops at 1e-3 (a Hertzian compression to 1e-2 needs 25 more steps of 2e-3), so the whole ladder is the window; phi_J from phi = phi_J + c P^(2/3). Disclosed: single walks at N = 128 (mu = 1e-3, 0.1, 1, 1e3, both laws) were run to time the protocol before this was written; their z_J (3.97, 3.6, 3.03, 3.01) were seen"
  alternative_windows:
    - {max_pressure: 3.16e-4, reason: "the highest pressure left out (half a decade nearer P = 0)"}
    - {max_pressure: 1.0e-3, min_pressure: 3.0e-5, reason: "the lowest pressure left out (the hardest to reach)"}
generalized_isostaticity:  # review Fig. 18 and Appendix Table 1
  reference_mu: 0.1       # the mu whose distance to n_m = z - 3 is extrapolated to P -> 0 (mobilized and non-mobilized contacts both common)
  fit_max_pressure: 1.0e-3
  beta: 0.3333            # (z - 3) - n_m = d_0 + c P^beta, the P -> 0 limit d_0 against the line (0)
  beta_alternatives: [0.5, 0.6667]   # the estimator's systematic: the exponent of n_m(P) is not known
  window_reason: "the generalized isostaticity line n_m = z - 3 is a P -> 0 property (Shundyak 2007): the distance is extrapolated over the same pressures as z_J (friction_zc); beta = 1/3 is z's own law for Hertzian contacts (z - z_J ~ P^(1/3)); n_m(P) has no published law, so 1/2 and 2/3 enter the systematic (issue 27: the lowest-pressure value alone was compared before 2026-12-21)"
  alternative_windows:
    - {max_pressure: 3.16e-4, reason: "the highest pressure left out (half a decade nearer P = 0)"}
    - {max_pressure: 1.0e-3, min_pressure: 3.0e-5, reason: "the lowest pressure left out (the hardest to reach)"}
friction_scaling:         # review Figs. 17b, 19
  alpha: 2.5
  linear_alpha: 2.0
  fit_max_pressure: 1.0e-3
  min_excess: 0.02        # omega* and G/K are fitted against z - 3 (or the distance to the GI line) above this (a contact in 2/N' = 0.016 at N = 128)
  omega_range: [1.0e-3, 10.0]
  bins_per_decade: 6
  window_reason: "beta from z = z_J(mu) + c(mu) P^beta with one beta for every mu over the whole quick ladder (P <= 1e-3, the leading term near P = 0); omega* and G/K against z - 3 over every (mu > 0, P) point with z - 3 above one contact per N'. Disclosed: the timing walks of friction_zc were seen"
  alternative_windows:
    - {max_pressure: 3.16e-4, reason: "the highest pressure left out"}
    - {max_pressure: 1.0e-3, min_pressure: 3.0e-5, reason: "the lowest pressure left out"}
friction_snapshot:        # review Fig. 16: part of a low-pressure packing at mu = 10
  mu: 10.0
  pressure: 1.0e-5
  seed: 0
