#!/usr/bin/env bash
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cd "$W"; M=in/model.osim; K=in/kin.mot; T=in/markers.trc
v() { sed -e "$3" "$2" >"in/$1"; }
idm() { run "${2:-bad}" osim "osim_id_$1" id --model in/$1.osim --kinematics $K --loads in/loads.xml --cutoff 6 --output out/osim_id_$1/id.sto; }
ikm() { run "${2:-bad}" osim "osim_ik_$1" ik --model in/$1.osim --markers $T --output out/osim_ik_$1/ik.mot --marker-errors out/osim_ik_$1/e.sto; }
v h_translation_1e300.osim $M 's|<translation>-0.07 -0.066 0.083</translation>|<translation>-0.07 1e300 0.083</translation>|'; idm h_translation_1e300; ikm h_translation_1e300
v h_spline_y_1e300.osim $M '0,/<y>[^<]*</s//<y>-0.0030 1e300 0.0042 0.0030 -0.0010 -0.0035 -0.0052</'; idm h_spline_y_1e300; ikm h_spline_y_1e300
v h_mass_1e6.osim $M 's|<mass>[^<]*</mass>|<mass>1e6</mass>|g'; idm h_mass_1e6 any
v h_inertia_1e200.osim $M '0,/<inertia>[^<]*</s//<inertia>1e200 1e200 1e200 0 0 0</'; idm h_inertia_1e200
v h_marker_1e300.osim $M 's|<location>0.02 0.02 0.12</location>|<location>1e300 0.02 0.12</location>|'; ikm h_marker_1e300
v h_gravity_1e300.osim $M 's|<gravity>[^<]*<|<gravity>0 -1e300 0<|'; idm h_gravity_1e300
v h_linear_1e300.osim $M '0,/<coefficients> 1 0</s//<coefficients> 1e300 0</'; idm h_linear_1e300; ikm h_linear_1e300
v h_masscenter_1e300.osim $M '0,/<mass_center>[^<]*</s//<mass_center>1e300 0 0</'; idm h_masscenter_1e300
# GRF huge and markers huge
awk 'BEGIN{FS=OFS="\t"} NR>=8{$5=$5*1e300} {print}' in/grf.mot >in/h_cop.mot; sed 's|<datafile>[^<]*<|<datafile>h_cop.mot<|' in/loads.xml >in/h_cop.xml
run bad mot grf_h_cop_1e300 id --model $M --kinematics $K --loads in/h_cop.xml --cutoff 6 --output out/grf_h_cop_1e300/id.sto
awk 'BEGIN{FS=OFS="\t"} NR>=8{$3=$3+1e300} {print}' in/grf.mot >in/h_fx.mot; sed 's|<datafile>[^<]*<|<datafile>h_fx.mot<|' in/loads.xml >in/h_fx.xml
run bad mot grf_h_fx_1e300 id --model $M --kinematics $K --loads in/h_fx.xml --cutoff 6 --output out/grf_h_fx_1e300/id.sto
run bad mot grf_h_fx_trialinfo trial-info --loads in/h_fx.xml
awk 'BEGIN{FS=OFS="\t"} NR>=7{$4=1e300} {print}' $T >in/h_marker.trc
run bad trc trc_h_marker_1e300 ik --model $M --markers in/h_marker.trc --output out/trc_h_marker_1e300/ik.mot --marker-errors out/trc_h_marker_1e300/e.sto
awk 'BEGIN{FS=OFS="\t"} NR>=7{$2=$2*1e-300} {print}' $T >in/h_tiny_time.trc
run bad trc trc_h_tiny_time ik --model $M --markers in/h_tiny_time.trc --output out/trc_h_tiny_time/ik.mot
# study huge numbers
for kv in 'trial.0.kinematics_cutoff=1e-300' 'trial.0.grf_cutoff=1e-300' 'weights.grf=1e308' 'weights.effort=1e308' 'bounds.tendon_force_rate=1e308' 'contact.transition_velocity=1e308' 'effects.mtp_spring.stiffness=1e308' 'weights.com=1e308' 'weights.grf_step=1e308' 'solver.tolerance=1e-320' 'bounds.mtp_reserve=1e-300'; do
  n=$(printf '%s' "$kv" | tr -c 'a-zA-Z0-9' '_' | cut -c1-40)
  run bad toml toml_huge_$n track in/s3_base.toml --output out/toml_huge_$n/run --no-report --set "$kv"
done
