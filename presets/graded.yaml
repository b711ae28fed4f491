# graded - a printable corpuscle whose fluid gaps widen outward, as in a biological
# corpuscle (whose interlamellar spacing grows from ~1 um near the core to ~8 um outside;
# paper Table 1, docs/model.md section 7), scaled to what the Form 2 can print.
pcprint: 1
name: graded
description: "Four layers, gaps widening outward 1.5 -> 3 mm"
printer: form2

length_mm: 20          # Table 1: 2 cm, as the paper's printed designs
end_cap_mm: 1          # as the paper presets: seals every gap
core:
  radius_mm: 4         # Table 1
  bore_diameter_mm: 3  # Section 3: cable bore

# Linear profile, innermost first: gaps 1.5, 2.0, 2.5, 3.0 mm. The innermost gap stays
# 1.5 mm so it clears the 1 mm sealed-gap floor (docs/design-rules.md section 5) with margin;
# walls stay at the paper's 1 mm.
layers:
  count: 4
  gap_mm: {from: 1.5, to: 3.0}
  wall_mm: 1

# As the paper presets: 8 per ring (load-direction independent), 3 rings at the quarter
# points, 0.8 mm. The widest gap makes the longest tie a 3 mm bridge (limit 21 mm).
ties: {per_ring: 8, rings: 3, diameter_mm: 0.8, stagger_deg: 0}

lamella_material:
  modulus_pa: 5.5e6      # Table 1
  density_kg_m3: 1150    # assumed
  poisson_ratio: 0.45    # assumed
fluid:
  viscosity_pa_s: 4.5    # Table 1
  density_kg_m3: 1100    # assumed

print:
  orientation: axis-vertical
  layer_height_mm: 0.05
  resin: FLFL8001        # inference (Flexible family matches E = 5.5 MPa)
mesh:
  chord_tolerance_mm: 0.005

meta:
  title: "Graded printed corpuscle"
  description: "Gaps widening outward (1.5 to 3 mm), like the biological spacing profile, at printable size."
  source: "Profile after Barrett-Snyder et al. 2021, Table 1 (PC spacing 1-8 um, growing outward); sizes from its 3D-printed design; not a design from the paper"
  tags: [graded, printable]

# Filled from computed values (not tuned); tests/test_presets.py builds, checks and
# predicts this design and checks every line.
expect:
  cavities: 4                       # one sealed cavity per layer
  fluid_ml: [10.25, 10.46]          # computed 10.35 mL (analytic, ties subtracted), +-1%:
                                    # exact geometry, so a missing tie (+2%) shows
  corner_hz: [1483, 1813]           # computed 1648 Hz (docs/model.md defaults), +-10%
  rules: pass                       # clean Form 2 design-rule check
