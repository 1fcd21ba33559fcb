# Quick scale: every figure in minutes on 2 cores (CI runs this).
scale: quick
tol: 1.0e-12
n_boot: 1000
# packings per ensemble job; chunks are canonical (seeds [k*C, (k+1)*C)) so every figure that
# asks for a (system, alpha, N) ensemble shares the same files; requests round up to whole chunks
chunk_work: 4096          # C(N) = clip(chunk_work // N, 4, 100)
# phi_c protocols (jamrepro.protocols.jamming.PhiCProtocol): every figure's ensembles use
# phi_c_protocol; phic_protocols compares the named ones on the same seeds.  Names appear in paths.
phi_c_protocol: ohern
phi_c_protocols:
  ohern:             {name: ohern}                                  # O'Hern 2003: from phi = 0.80 (2D) / 0.60 (3D) in 1e-3 steps halved at reversals
  quench_decompress: {name: quench_decompress}                      # the protocol before issue 13: quench at 0.86 / 0.66, then decompress
  quench0.84:        {name: quench_decompress, phi_start: 0.84}     # quenches from other phi above jamming (2D)
  quench0.90:        {name: quench_decompress, phi_start: 0.90}
  ohern_cycle:       {name: ohern, cycle_depth: 0.04}               # one decompress-recompress cycle: band -> phi_band - 0.04 -> O'Hern walk
systems:
  2d-bi:   {dim: 2, size_distribution: bidisperse}
  3d-mono: {dim: 3, size_distribution: monodisperse}
phic_protocols:           # review Sec. 3.1 footnote: does history matter for frictionless spheres?
  system: 2d-bi
  alpha: 2.0
  packings: {64: 64, 128: 64, 256: 32}    # N -> seeds, the same seeds for every protocol
  protocols: [ohern, quench_decompress, quench0.84, quench0.90, ohern_cycle]
  reference: ohern        # each other protocol is compared with it seed by seed
  delta_phi: [1.0e-2, 1.0e-1]
phic_width:
  alpha: 2.0
  packings:               # N -> packings per size
    2d-bi:   {16: 400, 32: 300, 64: 200, 128: 160, 256: 96}
    3d-mono: {64: 128, 128: 64, 256: 32, 512: 16}   # N < 64 crystallizes often (monodisperse)
dz_sqrt:
  alphas: [2.0, 2.5]
  systems:
    2d-bi:   {n: 256, packings: 16}
    3d-mono: {n: 256, packings: 16}
  delta_phi: [1.0e-6, 3.0e-6, 1.0e-5, 3.0e-5, 1.0e-4, 3.0e-4, 1.0e-3, 3.0e-3, 1.0e-2, 3.0e-2, 1.0e-1]
  min_dphi_n2: 100.0      # fit only where Delta phi N^2 >= this (bulk regime, Goodrich 2012)
  max_dphi: 0.1
gr_divergence:
  systems:
    3d-mono: {n: 256, packings: 16, h_min: 1.0e-6, h_max: 1.0e-2}
    2d-bi:   {n: 256, packings: 16, h_min: 1.0e-6, h_max: 1.0e-2}
  delta_phi: [1.0e-4, 1.0e-6, 1.0e-8]
dos:
  systems:
    3d-mono: {n: 256, packings: 16}
  delta_phi: [1.0e-8, 1.0e-6, 3.0e-6, 1.0e-5, 3.0e-5, 1.0e-4, 3.0e-4, 1.0e-3, 3.0e-3, 1.0e-2, 3.0e-2, 1.0e-1]
  omega_range: [1.0e-3, 10.0]
  bins_per_decade: 8
  min_dphi_n2: 100.0
  max_dphi: 0.1
moduli:
  alphas: [2.0, 2.5]
  systems:
    2d-bi: {n: 256, packings: 32}
  # extra points between 1e-3 and 1e-2, where the two fit windows meet at N = 256
  delta_phi: [1.0e-6, 1.0e-5, 1.0e-4, 1.0e-3, 1.5e-3, 2.0e-3, 3.0e-3, 5.0e-3, 7.0e-3, 1.0e-2, 3.0e-2, 1.0e-1]
  min_dphi_n2: 100.0
  max_dphi: 0.1           # G, G/K: bulk window Delta phi N^2 >= min_dphi_n2 up to here
  affine_max_dphi: 0.01   # P, K, G_affine: smallest Delta phi up to here (corrections ~ Delta phi)
p_alpha:
  alpha: 2.5
  systems:
    2d-bi: {n: 256, packings: 16}
  delta_phi: [1.0e-5, 1.0e-4, 1.0e-3, 3.0e-3, 1.0e-2, 3.0e-2, 1.0e-1, 0.5]   # 0.5 gives z ~ 6
  z_show: [6.0, 4.5, 4.1]
  min_dphi_n2: 100.0
  max_dphi: 0.1
accuracy_cost:            # knobs turned one at a time on the workflow's own ensembles
  n_boot: 1000
  dz:
    system: 2d-bi
    alpha: 2.0
    n: 256
    packings: [4, 8, 16, 32]
    sizes: [64, 128, 256]
    size_packings: 32
    min_delta_phi: [3.0e-2, 1.0e-2, 3.0e-3, 1.0e-3]
    tols: [1.0e-4, 1.0e-6, 1.0e-9]
    tol_packings: 16
  phic:
    system: 2d-bi
    fractions: [0.125, 0.25, 0.5, 1.0]
    n_max: [64, 128, 256]
  moduli:
    system: 2d-bi
    alpha: 2.5
    packings: [4, 8, 16, 32]
