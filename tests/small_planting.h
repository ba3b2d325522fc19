#pragma once
// A coupled planting run small enough for tests (a second or two).

// Bonded soil in a small bin, a two-cup planter whose jaws enter it, with every kind of state a
// checkpoint must carry: a pour factory still pouring, sensors between samples, bonds, mesh
// contacts, the coupling mid-interval and the mechanism.
inline const char* kSmallPlanting = R"([run]
end_time = 0.08
frame_interval = 0.02
progress_interval = 0.0
[library]
materials = "builtin:seed"
[domain]
min = [-0.051, -0.031, -0.001]
max = [0.051, 0.031, 0.4]
[[pairs]]
materials = ["soil", "soil"]
normal = "hertz"
tangential = "mindlin"
rolling = "cdt"
bond = "parallel"
restitution = 0.45
friction = 0.4
rolling_friction = 0.3
bond_time = 0.02
bond_contact_radius = 0.0045
bond_disc_radius = 0.003
[[walls]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "steel"
[[walls]]
point = [-0.05, 0.0, 0.0]
normal = [1.0, 0.0, 0.0]
material = "steel"
[[walls]]
point = [0.05, 0.0, 0.0]
normal = [-1.0, 0.0, 0.0]
material = "steel"
[[walls]]
point = [0.0, -0.03, 0.0]
normal = [0.0, 1.0, 0.0]
material = "steel"
[[walls]]
point = [0.0, 0.03, 0.0]
normal = [0.0, -1.0, 0.0]
material = "steel"
[[factories]]
name = "bed"
type = "fill"
material = "soil"
region_min = [-0.047, -0.027, 0.003]
region_max = [0.047, 0.027, 0.02]
radius_min = 0.0027
radius_max = 0.0033
count = 250
seed = 7
[[factories]]
name = "rain"
type = "pour"
material = "soil"
region_min = [-0.03, -0.02, 0.05]
region_max = [0.03, 0.02, 0.06]
radius = 0.003
mass_rate = 0.05
start = 0.0
end = 0.07
[[sensors]]
name = "flow"
type = "mass_flow_plane"
point = [0.0, 0.0, 0.015]
normal = [0.0, 0.0, 1.0]
interval = 0.007
[[sensors]]
name = "bonds"
type = "bonds"
interval = 0.009
[mechanism]
lambda = 1.068
omega = 1.57
radius = 0.1
cups = 2
axle_height = 0.32
phase = -10.0
[coupling]
substeps = 7
start_time = 0.03
material = "steel"
record_interval = 0.0
)";
