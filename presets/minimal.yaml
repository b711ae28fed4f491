# minimal - the smallest complete printable corpuscle, for smoke tests and first tries.
#
# One layer, half the paper's length, one ring of ties and a coarse (but still
# printer-invisible) chord tolerance, so it builds, checks and predicts in a blink.
# Everything not mentioned is the paper's printed design (Table 1).
pcprint: 1
name: minimal
description: "One-layer, 10 mm smoke-test corpuscle"
printer: form2

length_mm: 10          # library choice: half the paper's 20 mm, so the mesh stays small
end_cap_mm: 1          # seals the gap at both ends (>= the 0.4 mm supported-wall floor)
core:
  radius_mm: 4         # Table 1: core radius 4 mm
  bore_diameter_mm: 3  # Section 3: 3 mm cable bore, kept so the smoke test covers it

layers:
  - {gap_mm: 2, wall_mm: 1}   # Table 1: spacing 2 mm, lamella 1 mm

# One ring of 8 ties at mid-span (z = 5 mm, on the layer grid). 8, not 1, 2 or 4, so the
# response does not depend on the load direction (docs/model.md section 5).
ties: {per_ring: 8, rings: 1, diameter_mm: 0.8, stagger_deg: 0}

lamella_material:
  modulus_pa: 5.5e6      # Table 1
  density_kg_m3: 1150    # assumed
  poisson_ratio: 0.45    # assumed
fluid:
  viscosity_pa_s: 4.5    # Table 1
  density_kg_m3: 1100    # assumed

print:
  orientation: axis-vertical
  layer_height_mm: 0.1   # the coarser of FLFL8001's two Form 2 layer heights: a quick print
  resin: FLFL8001        # inference (Flexible family matches E = 5.5 MPa), as in the paper presets
mesh:
  chord_tolerance_mm: 0.02   # coarse but still far below the 140 um laser spot

meta:
  title: "Minimal smoke-test corpuscle"
  description: "One 2 mm gap, 10 mm long, one ring of ties: the fastest complete design."
  source: "Barrett-Snyder et al. 2021, Table 1 (3D-printed design), shortened; not a design from the paper"
  tags: [smoke-test, printable]

# Filled from computed values (not tuned); tests/test_presets.py builds, checks and
# predicts this design and checks every line.
expect:
  cavities: 1                       # one sealed cavity per layer
  fluid_ml: [0.4897, 0.4996]        # computed 0.4946 mL (analytic, ties subtracted), +-1%:
                                    # exact geometry, so a missing tie (+2%) shows
  corner_hz: [1424, 1741]           # computed 1583 Hz (docs/model.md defaults), +-10%
  rules: pass                       # clean Form 2 design-rule check
