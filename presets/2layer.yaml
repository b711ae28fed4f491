# 2layer - the paper's printed corpuscle with 2 layers.
#
# Geometry and materials are the paper's (Barrett-Snyder et al., "Printing a Pacinian
# Corpuscle", Micromachines 12:574, 2021, Table 1, 3D-printed design column) unless a
# comment says "assumed" or "library choice".
pcprint: 1
name: 2layer
description: "Two-layer printable corpuscle (paper geometry, Form 2, Flexible resin)"
printer: form2

length_mm: 20          # Table 1: length 2 cm
end_cap_mm: 1          # library choice: the paper gives none; 1 mm = one lamella wall, seals every gap
core:
  radius_mm: 4         # Table 1: core radius 4 mm
  bore_diameter_mm: 3  # Section 3: "a 3 mm diameter hole ... lengthwise through the core" (piezo cable)

# Innermost first; each layer is a 2 mm fluid gap, then the 1 mm lamella around it
# (Table 1: lamellar thickness 1 mm, interlamellar spacing 2 mm).
layers: {count: 2, gap_mm: 2, wall_mm: 1}

# Spacer ties (library choice; the paper does not describe its spacers):
# - 8 per ring, not 1, 2 or 4: with 1, 2 or 4 ties per ring K_M depends on the load
#   direction (docs/model.md section 5); 8 evenly spaced ties give K_M = n/2 * 4 k_tie for any
#   load angle.
# - 3 rings at the quarter points of the cavity span (z = 5.5, 10, 14.5 mm: on the 0.05 mm
#   layer grid), so the ties sample the sin^2(pi z / L) mode shape evenly.
# - 0.8 mm diameter: above the Form 2 wire floor (0.3 mm at 7 mm height; these are 2 mm
#   spans), about 6 laser spots wide, and thin enough that the ties displace only ~2% of
#   each gap's fluid.
ties: {per_ring: 8, rings: 3, diameter_mm: 0.8, stagger_deg: 0}

lamella_material:
  modulus_pa: 5.5e6      # Table 1: elastic modulus of lamella 5.5 MPa
  density_kg_m3: 1150    # assumed (no source gives the cured resin density)
  poisson_ratio: 0.45    # assumed (near-incompressible elastomer; not in the paper)
fluid:
  viscosity_pa_s: 4.5    # Table 1: fluid viscosity 4.5 Pa s (the uncured resin)
  density_kg_m3: 1100    # assumed (no Formlabs liquid density found)

print:
  orientation: axis-vertical   # cavities stand vertical: no unsupported ceilings (docs/design-rules.md section 5)
  layer_height_mm: 0.05        # allowed for FLFL8001 on the Form 2 (0.05 or 0.1 mm); every axial size is on its grid
  resin: FLFL8001              # inference, not in the paper: E = 5.5 MPa fits only the Flexible family
                               # (Flexible 80A secant modulus ~6 MPa; docs/design-rules.md section 3)
mesh:
  chord_tolerance_mm: 0.005    # the printer cannot see 5 um facets (laser spot 140 um)

meta:
  title: "2-layer printed corpuscle"
  description: "One of the two designs the paper vibration-tested (Fig. 6, left): measured -3 dB near 1.3 kHz, below the 3-layer part."
  source: "Barrett-Snyder et al. 2021, Table 1 (3D-printed design); Fig. 3 (photograph, 2 layers) and Fig. 6 (left, vibration test)"
  tags: [paper, printable]

# Filled from computed values (not tuned); tests/test_presets.py builds, checks and
# predicts this design and checks every line.
expect:
  cavities: 2                       # one sealed cavity per layer
  fluid_ml: [2.863, 2.921]          # computed 2.892 mL (analytic, ties subtracted), +-1%:
                                    # exact geometry, so a missing tie (+2%) shows
  corner_hz: [1401, 1712]           # computed 1556 Hz (docs/model.md defaults), +-10%; below
                                    # the 3-layer part, as in the paper (Fig. 6), which measured
                                    # ~1.3 kHz: 1556 Hz is 20 % above it; ~1.3 kHz is inside
                                    # the 95 % interval 889-2662 Hz (pcprint response)
  rules: pass                       # clean Form 2 design-rule check
