$schema: "https://json-schema.org/draft/2020-12/schema"
description: jamrepro workflow configuration (quick or paper scale)
type: object
required: [scale, tol, n_boot, chunk_work, ellipse_chunk_work, systems, phi_c_protocol, rejam_unjammed, phi_c_protocols, phic_protocols, phic_width, dz_sqrt, gr_divergence, dos, moduli,
           p_alpha, accuracy_cost, ellipse_z_phi, ellipse_bands, friction, friction_chunk_work, friction_zc,
           generalized_isostaticity, friction_scaling, friction_snapshot]
additionalProperties: false     # a misspelt key is an error, not silently ignored
properties:
  scale: {type: string, pattern: "^[a-z0-9][a-z0-9_-]*$",
          description: "names the folders results/<scale>/ and figures/<scale>/ (quick, paper, or your own)"}
  tol: {type: number, exclusiveMinimum: 0, maximum: 1.0e-3}
  n_boot: {type: integer, minimum: 100}
  chunk_work: {type: integer, minimum: 16}
  ellipse_chunk_work: {type: integer, minimum: 16}
  friction_chunk_work: {type: integer, minimum: 16}
  friction:
    type: object
    required: [system, n, packings, pressure, alpha, mu, linear_alpha, linear_mu, compression, slow]
    additionalProperties: false
    properties:
      system: {type: string}
      n: {type: integer, minimum: 16}
      packings: {type: integer, minimum: 2}
      pressure: {type: array, items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.1}, minItems: 3}
      alpha: {type: number, exclusiveMinimum: 1}
      mu: {type: array, items: {type: number, minimum: 0}, minItems: 3}
      linear_alpha: {type: number, exclusiveMinimum: 1}
      linear_mu: {type: array, items: {type: number, minimum: 0}, minItems: 1}
      compression: {$ref: "#/$defs/compression"}
      slow:
        type: object
        required: [mu, packings, compression]
        additionalProperties: false
        properties:
          mu: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
          packings: {type: integer, minimum: 2}
          compression: {$ref: "#/$defs/compression"}
  friction_zc:
    type: object
    required: [fit_max_pressure, small_mu, large_mu, window_reason, alternative_windows]
    additionalProperties: false
    properties:
      fit_max_pressure: {type: number, exclusiveMinimum: 0}
      small_mu: {type: number, exclusiveMinimum: 0}
      large_mu: {type: number, exclusiveMinimum: 0}
      window_reason: {type: string, minLength: 20}
      alternative_windows: {$ref: "#/$defs/friction_windows"}
  generalized_isostaticity:
    type: object
    required: [reference_mu, fit_max_pressure, beta, beta_alternatives, window_reason, alternative_windows]
    additionalProperties: false
    properties:
      reference_mu: {type: number, exclusiveMinimum: 0}
      fit_max_pressure: {type: number, exclusiveMinimum: 0}
      beta: {type: number, exclusiveMinimum: 0}
      beta_alternatives: {type: array, items: {type: number, exclusiveMinimum: 0}}
      window_reason: {type: string, minLength: 20}
      alternative_windows: {$ref: "#/$defs/friction_windows"}
  friction_scaling:
    type: object
    required: [alpha, linear_alpha, fit_max_pressure, min_excess, omega_range, bins_per_decade, window_reason,
               alternative_windows]
    additionalProperties: false
    properties:
      alpha: {type: number, exclusiveMinimum: 1}
      linear_alpha: {type: number, exclusiveMinimum: 1}
      fit_max_pressure: {type: number, exclusiveMinimum: 0}
      min_excess: {type: number, minimum: 0}
      omega_range: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2}
      bins_per_decade: {type: integer, minimum: 2}
      window_reason: {type: string, minLength: 20}
      alternative_windows: {$ref: "#/$defs/friction_windows"}
  friction_snapshot:
    type: object
    required: [mu, pressure, seed]
    additionalProperties: false
    properties:
      mu: {type: number, exclusiveMinimum: 0}
      pressure: {type: number, exclusiveMinimum: 0}
      seed: {type: integer, minimum: 0}
  dphi_chunk_divisor:     # alpha -> k: Delta phi chunks of C(N) / k packings (plan.chunk_size)
    type: object
    additionalProperties: {type: integer, minimum: 1}
  prelax_chunk_divisor:   # N -> k: relaxed-cell chunks of C(N) / k packings (plan.chunk_size)
    type: object
    additionalProperties: {type: integer, minimum: 1}
  systems:
    type: object
    propertyNames: {pattern: "^[a-z0-9]+-[a-z]+$"}      # the Snakefile's system wildcard
    additionalProperties:
      type: object
      required: [dim, size_distribution]
      additionalProperties: false
      properties:
        dim: {type: integer, enum: [2, 3]}
        size_distribution: {type: string, enum: [bidisperse, monodisperse]}
  phi_c_protocol: {type: string, pattern: "^[a-z0-9_.]+$",
                   description: "the phi_c protocol of every figure's ensembles: a key of phi_c_protocols"}
  rejam_unjammed: {type: boolean, description: "re-jam each unjammed Delta phi rung of O'Hern-walk ensembles with its own phi_c"}
  phi_c_protocols:
    type: object
    propertyNames: {pattern: "^[a-z0-9_.]+$"}           # the Snakefile's protocol wildcard
    additionalProperties:
      type: object
      required: [name]
      additionalProperties: false
      properties:
        name: {type: string, enum: [ohern, quench_decompress]}
        phi_start: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.95}
        step: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.1}
        cycle_depth: {type: number, minimum: 0, exclusiveMaximum: 0.2}
        walk_law: {type: string, enum: [own, harmonic],
                   description: "the law the walk runs with: own (harmonic below alpha = 2), or harmonic for every alpha, switched at the band (issue 28; not adopted: the harness is undecided at alpha = 5/2)"}
  phic_protocols:
    type: object
    required: [system, alpha, packings, protocols, reference, delta_phi, shift_extrapolation]
    additionalProperties: false
    properties:
      system: {type: string}
      alpha: {type: number, exclusiveMinimum: 1}
      packings:
        type: object
        minProperties: 1
        propertyNames: {pattern: "^[0-9]+$"}
        additionalProperties: {type: integer, minimum: 8}
      protocols: {type: array, items: {type: string}, minItems: 2}
      reference: {type: string, description: "the protocol every other one is compared with, seed by seed"}
      delta_phi: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
      shift_extrapolation:
        type: object
        required: [nu, nu_alternatives, reason]
        additionalProperties: false
        properties:
          nu: {type: number, exclusiveMinimum: 0}
          nu_alternatives: {type: array, items: {type: number, exclusiveMinimum: 0}}
          reason: {type: string, minLength: 20}
  gr_divergence:
    type: object
    required: [systems, delta_phi, h_star_factor, window_reason, alternative_windows]
    additionalProperties: false
    properties:
      h_star_factor: {type: number, minimum: 1}
      window_reason: {type: string, minLength: 20}
      systems:
        type: object
        additionalProperties:
          type: object
          required: [n, packings, h_min, h_max]
          additionalProperties: false
          properties:
            n: {type: integer, minimum: 64}
            packings: {type: integer, minimum: 4}
            h_min: {type: number, exclusiveMinimum: 0}
            h_max: {type: number, exclusiveMinimum: 0}
      delta_phi: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
      alternative_windows:
        type: array
        items:
          type: object
          required: [h_min, h_max, reason]
          additionalProperties: false
          properties:
            h_min: {type: number, exclusiveMinimum: 0}
            h_max: {type: number, exclusiveMinimum: 0}
            reason: {type: string, minLength: 10}
  phic_width:
    type: object
    required: [alpha, packings, n_min, q6_max, window_reason, alternative_windows]
    additionalProperties: false
    properties:
      alpha: {type: number, exclusiveMinimum: 1}
      n_min: {type: object, additionalProperties: {type: integer, minimum: 2}}
      q6_max: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
      window_reason: {type: string, minLength: 20}
      alternative_windows:
        type: array
        items:
          type: object
          required: [reason]
          minProperties: 2
          additionalProperties: false
          properties:
            n_min: {type: object, additionalProperties: {type: integer, minimum: 2}}
            n_max: {type: object, additionalProperties: {type: integer, minimum: 2}}
            reason: {type: string, minLength: 10}
      packings:
        type: object
        additionalProperties:
          type: object
          minProperties: 4
          propertyNames: {pattern: "^[0-9]+$"}
          additionalProperties: {type: integer, minimum: 8}
  dz_sqrt:
    type: object
    required: [alphas, systems, delta_phi, min_dphi_n2, max_dphi, ohern_max_dphi, window_reason, alternative_windows, collapse]
    additionalProperties: false
    properties:
      alphas: {type: array, items: {type: number, exclusiveMinimum: 1}, minItems: 1}
      systems:
        type: object
        additionalProperties:
          type: object
          required: [n, packings]
          additionalProperties: false
          properties:
            n: {type: integer, minimum: 2}
            packings: {type: integer, minimum: 4}
            alphas: {type: array, items: {type: number, exclusiveMinimum: 1}, minItems: 1}   # this system's (default: the figure's)
      delta_phi: {type: array, items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.5}, minItems: 4}
      min_dphi_n2: {type: number, minimum: 0}
      max_dphi: {type: number, exclusiveMinimum: 0}
      ohern_max_dphi: {type: number, exclusiveMinimum: 0, maximum: 1}
      window_reason: {type: string, minLength: 20}
      alternative_windows:
        type: array
        items:
          type: object
          required: [min_dphi_n2, max_dphi, reason]
          additionalProperties: false
          properties:
            min_dphi_n2: {type: number, minimum: 0}
            max_dphi: {type: number, exclusiveMinimum: 0}
            reason: {type: string, minLength: 10}
      collapse:
        type: object
        required: [system, alpha, packings, max_dphi, fit_min_dphi_n2, window_reason, alternative_windows]
        additionalProperties: false
        properties:
          system: {type: string}
          alpha: {type: number, exclusiveMinimum: 1}
          packings:
            type: object
            minProperties: 2
            propertyNames: {pattern: "^[0-9]+$"}
            additionalProperties: {type: integer, minimum: 4}
          max_dphi: {type: number, exclusiveMinimum: 0}
          fit_min_dphi_n2: {type: number, exclusiveMinimum: 0}
          window_reason: {type: string, minLength: 20}
          alternative_windows:
            type: array
            items:
              type: object
              required: [max_dphi, reason]
              additionalProperties: false
              properties:
                max_dphi: {type: number, exclusiveMinimum: 0}
                fit_min_dphi_n2: {type: number, exclusiveMinimum: 0}
                reason: {type: string, minLength: 10}
  dos:
    type: object
    required: [systems, delta_phi, omega_range, bins_per_decade, min_dphi_n2, max_dphi, window_reason, alternative_windows]
    additionalProperties: false
    properties:
      window_reason: {type: string, minLength: 20}
      systems: {type: object, additionalProperties: {$ref: "#/$defs/ensemble"}}
      delta_phi: {type: array, items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}, minItems: 4}
      omega_range: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2}
      bins_per_decade: {type: integer, minimum: 2}
      min_dphi_n2: {type: number, minimum: 0}
      max_dphi: {type: number, exclusiveMinimum: 0}
      alternative_windows: {$ref: "#/$defs/bulk_windows"}
  moduli:
    type: object
    required: [alphas, systems, delta_phi, min_dphi_n2, max_dphi, affine_max_dphi, window_reason, alternative_windows]
    additionalProperties: false
    properties:
      window_reason: {type: string, minLength: 20}
      alphas: {type: array, items: {type: number, exclusiveMinimum: 1}, minItems: 1}
      systems: {type: object, additionalProperties: {$ref: "#/$defs/moduli_ensemble"}}
      delta_phi: {type: array, items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}, minItems: 4}
      min_dphi_n2: {type: number, minimum: 0}
      max_dphi: {type: number, exclusiveMinimum: 0}
      alternative_windows: {$ref: "#/$defs/bulk_windows"}
      affine_max_dphi: {type: number, exclusiveMinimum: 0}
      relaxed: {$ref: "#/$defs/relaxed_moduli"}
  ellipse_z_phi:
    type: object
    required: [system, n, packings, aspect_excess, peak_fit, onset_min, onset_max, window_reason, alternative_windows]
    additionalProperties: false
    properties:
      system: {type: string}
      n: {type: integer, minimum: 16}
      packings: {type: integer, minimum: 2}
      aspect_excess: {type: array, items: {type: number, minimum: 0, maximum: 10}, minItems: 3}
      peak_fit:
        type: object
        required: [eps_min, eps_max, degree, degree_alternatives, reason]
        additionalProperties: false
        properties:
          eps_min: {type: number, minimum: 0}
          eps_max: {type: number, exclusiveMinimum: 0}
          degree: {type: integer, minimum: 2, maximum: 6}
          degree_alternatives: {type: array, items: {type: integer, minimum: 2, maximum: 6}}
          reason: {type: string, minLength: 20}
      window_reason: {type: string, minLength: 20}
      onset_min: {type: number, minimum: 0}
      onset_max: {type: number, exclusiveMinimum: 0}
      alternative_windows:
        type: array
        items:
          type: object
          required: [onset_min, onset_max, reason]
          additionalProperties: false
          properties:
            onset_min: {type: number, minimum: 0}
            onset_max: {type: number, exclusiveMinimum: 0}
            reason: {type: string, minLength: 10}
  ellipse_bands:
    type: object
    required: [system, n, packings, aspect_excess, pressure, equal_z_pressure, gap_ratio, omega_range, bins_per_decade,
               omega_s_pressure, omega_s_min, omega_s_max, window_reason, alternative_windows]
    additionalProperties: false
    properties:
      system: {type: string}
      n: {type: integer, minimum: 16}
      packings: {type: integer, minimum: 2}
      aspect_excess: {type: array, items: {type: number, minimum: 0, maximum: 10}, minItems: 3}
      window_reason: {type: string, minLength: 20}
      pressure: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
      equal_z_pressure: {type: array, items: {type: number, exclusiveMinimum: 0}}
      gap_ratio: {type: number, exclusiveMinimum: 1}
      omega_range: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2}
      bins_per_decade: {type: integer, minimum: 2}
      omega_s_pressure: {type: number, exclusiveMinimum: 0}
      omega_s_min: {type: number, minimum: 0}
      omega_s_max: {type: number, exclusiveMinimum: 0}
      alternative_windows:
        type: array
        items:
          type: object
          required: [omega_s_min, omega_s_max, reason]
          additionalProperties: false
          properties:
            omega_s_min: {type: number, minimum: 0}
            omega_s_max: {type: number, exclusiveMinimum: 0}
            reason: {type: string, minLength: 10}
  p_alpha:
    type: object
    required: [alpha, systems, delta_phi, z_show, min_dphi_n2, max_dphi, window_reason, alternative_windows]
    additionalProperties: false
    properties:
      window_reason: {type: string, minLength: 20}
      alpha: {type: number, exclusiveMinimum: 1}
      systems: {type: object, additionalProperties: {$ref: "#/$defs/ensemble"}}
      delta_phi: {type: array, items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}, minItems: 4}
      z_show: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
      min_dphi_n2: {type: number, minimum: 0}
      max_dphi: {type: number, exclusiveMinimum: 0}
      alternative_windows: {$ref: "#/$defs/bulk_windows"}
      relaxed:            # the same observables on shear-stabilized packings (relaxed cell at fixed pressure)
        type: object
        required: [system, n, packings, pressure, min_dz_n, max_pressure, window_reason, alternative_windows]
        additionalProperties: false
        properties:
          system: {type: string}
          n: {type: integer, minimum: 16}
          packings: {type: integer, minimum: 4}
          pressure: {$ref: "#/$defs/pressures"}
          min_dz_n: {type: number, minimum: 0}
          max_pressure: {type: number, exclusiveMinimum: 0}
          window_reason: {type: string, minLength: 20}
          alternative_windows: {$ref: "#/$defs/pressure_windows"}
  accuracy_cost:
    type: object
    required: [n_boot, dz, phic, moduli]
    additionalProperties: false
    properties:
      n_boot: {type: integer, minimum: 50}
      dz:
        type: object
        required: [system, alpha, n, packings, sizes, size_packings, min_delta_phi, tols, tol_packings]
        additionalProperties: false
        properties:
          system: {type: string}
          alpha: {type: number, exclusiveMinimum: 1}
          n: {type: integer, minimum: 16}
          size_packings: {type: integer, minimum: 4}
          tol_packings: {type: integer, minimum: 4}
          packings: {type: array, items: {type: integer, minimum: 2}, minItems: 3}
          sizes: {type: array, items: {type: integer, minimum: 16}, minItems: 2}
          min_delta_phi: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2}
          tols: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
      phic:
        type: object
        required: [system, fractions, n_max]
        additionalProperties: false
        properties:
          system: {type: string}
          fractions: {type: array, items: {type: number, exclusiveMinimum: 0, maximum: 1}, minItems: 2}
          n_max: {type: array, items: {type: integer, minimum: 2}, minItems: 2}
      moduli:
        type: object
        required: [system, alpha, packings]
        additionalProperties: false
        properties:
          system: {type: string}
          alpha: {type: number, exclusiveMinimum: 1}
          packings: {type: array, items: {type: integer, minimum: 2}, minItems: 2}
$defs:
  compression:
    type: object
    required: [phi_start, max_step, p_rtol, max_target_steps]
    additionalProperties: false
    properties:
      phi_start: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.8}
      max_step: {type: number, exclusiveMinimum: 0, maximum: 0.05}
      p_rtol: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.5}
      max_target_steps: {type: integer, minimum: 1000}
  friction_windows:       # alternative pressure windows of the friction fits
    type: array
    items:
      type: object
      required: [max_pressure, reason]
      additionalProperties: false
      properties:
        max_pressure: {type: number, exclusiveMinimum: 0}
        min_pressure: {type: number, minimum: 0}
        reason: {type: string, minLength: 10}
  pressures:              # a pressure ladder P0 (eps d_small^-d), increasing
    type: array
    items: {type: number, exclusiveMinimum: 0}
    minItems: 4
  pressure_windows:       # alternative windows of the relaxed-cell fits: N' Delta Z >= min_dz_n, p <= max_pressure
    type: array
    items:
      type: object
      required: [min_dz_n, max_pressure, reason]
      additionalProperties: false
      properties:
        min_dz_n: {type: number, minimum: 0}
        max_pressure: {type: number, exclusiveMinimum: 0}
        reason: {type: string, minLength: 10}
  relaxed_moduli:         # moduli on shear-stabilized packings (relaxed cell at fixed pressure, issue 14)
    type: object
    required: [system, n, packings, alphas, pressure, min_dz_n, max_pressure, affine_max_pressure, window_reason,
               alternative_windows, collapse]
    additionalProperties: false
    properties:
      system: {type: string}
      n: {type: integer, minimum: 16}
      packings: {type: integer, minimum: 4}
      alphas: {type: array, items: {type: number, exclusiveMinimum: 1}, minItems: 1}
      pressure: {$ref: "#/$defs/pressures"}
      min_dz_n: {type: number, minimum: 0}
      max_pressure: {type: number, exclusiveMinimum: 0}
      affine_max_pressure: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
      window_reason: {type: string, minLength: 20}
      alternative_windows: {$ref: "#/$defs/pressure_windows"}
      collapse:
        type: object
        required: [alpha, packings, min_pn2, window_reason, alternative_windows]
        additionalProperties: false
        properties:
          alpha: {type: number, exclusiveMinimum: 1}
          packings: {type: object, additionalProperties: {type: integer, minimum: 4}, minProperties: 2}
          min_pn2: {type: number, minimum: 0}
          window_reason: {type: string, minLength: 20}
          alternative_windows:
            type: array
            items:
              type: object
              required: [min_pn2, reason]
              additionalProperties: false
              properties:
                min_pn2: {type: number, minimum: 0}
                reason: {type: string, minLength: 10}
  ensemble:
    type: object
    required: [n, packings]
    additionalProperties: false
    properties:
      n: {type: integer, minimum: 16}
      packings: {type: integer, minimum: 4}
  moduli_ensemble:        # an ensemble with fewer packings at some alphas (plan.moduli_packings)
    type: object
    required: [n, packings]
    additionalProperties: false
    properties:
      n: {type: integer, minimum: 16}
      packings: {type: integer, minimum: 4}
      packings_alpha: {type: object, additionalProperties: {type: integer, minimum: 4}}
  bulk_windows:           # alternative Delta phi windows (the measured systematic of a slope)
    type: array
    items:
      type: object
      required: [min_dphi_n2, max_dphi, reason]
      additionalProperties: false
      properties:
        min_dphi_n2: {type: number, minimum: 0}
        max_dphi: {type: number, exclusiveMinimum: 0}
        reason: {type: string, minLength: 10}
