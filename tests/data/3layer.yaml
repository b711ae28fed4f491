pcprint: 1                 # format version, required
name: 3layer               # optional; default: file stem
description: "The paper's printed 3-layer corpuscle"
printer: form2
length_mm: 20              # along the axis (Z)
end_cap_mm: 1              # caps at both ends seal every cavity
core: {radius_mm: 4, bore_diameter_mm: 3}     # bore runs through the whole part
layers:                    # innermost first; each = a fluid gap, then the lamella around it
  - {gap_mm: 2, wall_mm: 1}
  - {gap_mm: 2, wall_mm: 1}
  - {gap_mm: 2, wall_mm: 1}
ties: {per_ring: 8, rings: 3, diameter_mm: 0.8, stagger_deg: 0}   # or `ties: none`
lamella_material: {modulus_pa: 5.5e6, density_kg_m3: 1150, poisson_ratio: 0.45}
fluid: {viscosity_pa_s: 4.5, density_kg_m3: 1100}
print: {orientation: axis-vertical, layer_height_mm: 0.05}
mesh: {chord_tolerance_mm: 0.005}
