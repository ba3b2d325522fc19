# Sourced by bench/scaling.sh and bench/cell_order.sh: scaled_bed_sets SCALE fills the array
# `sets` with the --set overrides that widen examples/bench_bed.toml in x and y by SCALE (the same
# lattice in the same column height: SCALE^2 times the particles).
scaled_bed_sets() {
  local s=$1
  f() { awk -v a="$1" -v s="$s" 'BEGIN {printf "%.6f", a * s}'; }
  sets=(--set "domain.min=[-$(f 0.021),-$(f 0.021),-0.001]" --set "domain.max=[$(f 0.021),$(f 0.021),0.1]"
        --set "walls.x-.point=[-$(f 0.02),0,0]" --set "walls.x+.point=[$(f 0.02),0,0]"
        --set "walls.y-.point=[0,-$(f 0.02),0]" --set "walls.y+.point=[0,$(f 0.02),0]"
        --set "factories.lattice.region_min=[-$(f 0.0185),-$(f 0.0185),0.002]"
        --set "factories.lattice.region_max=[$(f 0.0185),$(f 0.0185),0.075]")
}
