# modified_dugoff fitted by tire_force_fit to the reference magic_formula, paper sweep, Fz = 4000, 6000, 8000 N, u = 15 m/s
# free: longitudinal_stiffness, cornering_stiffness, gx_quadratic, gx_linear, gx_constant, gy_linear, gy_constant
# RMS residual 591.1 -> 195.6 (residual = model - measured force, in N, every measured Fx and Fy; loss linear (ordinary least squares: sum of squared residuals))
tire_force_node:
  ros__parameters:
    model: modified_dugoff
    modified_dugoff:
      longitudinal_stiffness: 155352.1634529281
      cornering_stiffness: 42014.0117505668
      mu0: 0.83
      friction_reduction: 0.0115
      gx_quadratic: 1.3221404706649234
      gx_quadratic_mu: 0.75
      gx_linear: 1.72212112945505
      gx_linear_mu: 0.75
      gx_constant: 1.391703440489047
      gy_linear: 1.429611815336764
      gy_constant: 1.4030868882768504
