# biological - a typical biological Pacinian corpuscle (docs/model.md section 7; paper Table 1,
# "Pacinian Corpuscle" column). PHYSICS ONLY: it browses, predicts and plots, but it is
# not printable - its 0.1-0.4 um lamellae are ~1000x below the Form 2's 0.4 mm wall floor,
# so `pcprint build biological` stops with design-rule errors (exit 1).
pcprint: 1
name: biological
description: "Typical biological Pacinian corpuscle, 30 layers (physics only, not printable)"
printer: form2

length_mm: 1           # Table 1: length 1 mm
# Assumed: the paper gives no end caps for the biological cell. 1 um closes the gaps in
# the model's geometry and keeps the cavity span (0.998 mm) ~ the length.
end_cap_mm: 0.001
core:
  radius_mm: 0.015     # Table 1: core radius 15 um. The core is ASSUMED to be an elastic
  bore_diameter_mm: 0  # cylinder of lamella material, solid (no bore): the real inner core
                       # (lamellae around a nerve fibre) is not modelled.

# 30 layers (Table 1 gives 20-60). ASSUMED PROFILE: the paper gives ranges only, so the
# spacing grows linearly outward from 1 um by 0.24 um a layer (30 layers: 1 -> 7.96 um)
# and the lamella thickness from 0.1 um by 0.01 um a layer (0.1 -> 0.39 um), across the
# Table 1 ranges. By step, not by end value: `--set layers.count=60` adds layers outward
# (as a corpuscle grows), it does not squeeze 60 layers into the same span.
layers:
  count: 30
  gap_mm: {from: 0.001, step: 0.00024}
  wall_mm: {from: 0.0001, step: 0.00001}

ties: none                   # no printed spacers: a continuous interlamellar matrix instead
matrix: {modulus_pa: 1.0}    # docs/model.md section 7: E_M ~ 1 Pa

lamella_material:
  modulus_pa: 1000           # Table 1: 1 kPa
  density_kg_m3: 1150        # assumed (as the printed presets; the model needs a lamella mass)
  poisson_ratio: 0.45        # assumed
fluid:
  viscosity_pa_s: 0.003      # Table 1: 3 mPa s (docs/model.md section 7 gives a 1.4-7 mPa s range)
  density_kg_m3: 1100        # assumed

print:                       # kept at the printed presets' values so the rule check reports
  orientation: axis-vertical # only what is truly unprintable: the micron-scale sizes
  layer_height_mm: 0.05
  resin: FLFL8001
mesh:
  # 10 nm, a tenth of the thinnest (0.1 um) lamella, so that the geometry stays
  # representable if someone builds it anyway with --force.
  chord_tolerance_mm: 0.00001

meta:
  title: "Biological Pacinian corpuscle"
  description: "30 lamellae 0.1-0.4 um thick with 1-8 um fluid spacing around a 15 um core; physics only."
  source: "Barrett-Snyder et al. 2021, Table 1 (Pacinian Corpuscle column), Fig. 2a and Fig. 4 (typical PC); profile and core assumed"
  tags: [biological, physics-only]

# Filled from computed values (not tuned); tests/test_presets.py builds, checks and
# predicts this design and checks every line.
expect:
  cavities: 30                      # one sealed cavity per layer
  fluid_ml: [7.173e-05, 7.317e-05]  # computed 7.245e-05 mL (analytic: 72 nL), +-1%
  corner_hz: [209.1, 255.6]         # computed 232.4 Hz, +-10%; inside 5 Hz-1 kHz, where the
                                    # paper's biological pass band rises (Fig. 2a)
  rules: fail                       # micron walls and gaps break the Form 2 rules
