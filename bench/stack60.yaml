# bench/stack60.yaml - 60 layers (the biological layer count) at printable feature sizes,
# for bench_build.py: how the build scales with the layer count, not a design to print
# (at 188 mm across it does not fit the Form 2's build volume).
pcprint: 1
name: stack60
description: "60 layers, 1 mm gaps, 0.5 mm lamellae: build-scaling benchmark"
printer: form2
length_mm: 20
end_cap_mm: 1
core: {radius_mm: 4, bore_diameter_mm: 3}
layers: {count: 60, gap_mm: 1, wall_mm: 0.5}
ties: {per_ring: 8, rings: 3, diameter_mm: 0.4, stagger_deg: 0}
lamella_material: {modulus_pa: 5.5e6, density_kg_m3: 1150, poisson_ratio: 0.45}
fluid: {viscosity_pa_s: 4.5, density_kg_m3: 1100}
print: {orientation: axis-vertical, layer_height_mm: 0.05}
mesh: {chord_tolerance_mm: 0.005}
